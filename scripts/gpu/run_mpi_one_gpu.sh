#!/usr/bin/env bash
# Several MPI ranks on one GPU: needs .gpu_bundle (an MPI-enabled vapr) and
# .gpu_openmpi (scripts/gpu/bundle_openmpi.sh) unpacked in the repository root. In order, each
# step skipped once BUDGET seconds (default 420) have passed:
#   1. plan-bench, FP32, PROBLEMS problems (default 4) of every environment, one process and under
#      mpirun -np 2 and -np 4: wall time of each, and whether the reports' rows are the same;
#   2. the search on box_panda (20 problems, 16 NSGA-II evaluations, population 8) as one process
#      with --workers 8 and under -np 4 with --workers 2: evaluations/s of each, same answer?
# $OUT gets mpi_one_gpu.tar.gz (<gpu>_mpi_one_gpu/: reports, states, logs) and summary.txt.
set -uo pipefail
OUT=${OUT:-$PWD/mpi_out}
vapr=${VAPR_BIN:-.gpu_bundle/bin/vapr}
budget=${BUDGET:-420}
source "$(dirname "$0")/common.sh"
work=$(mktemp -d)/${tag}_mpi_one_gpu
mkdir -p "$work"
start_summary run_mpi_one_gpu.sh
use_carried_openmpi
dataset=data/mbm/mb_set.json

timed() {  # label command... : step with its wall time in the summary
  if (( $(elapsed) > budget )); then echo "$1: not run (budget)" >> "$summary"; return 0; fi
  step "$@"
}
for np in 1 2 4; do
  launcher=(); (( np > 1 )) && launcher=(mpirun -np "$np" --oversubscribe)
  timed "bench_np$np" "${launcher[@]}" "$vapr" plan-bench --backend cuda --quiet --no-kernel-timing --formats json,csv \
    --dataset "$dataset" --precision fp32 --problems "${PROBLEMS:-4}" --out "$work/bench_np$np"
done
# Same rows whatever the ranks (times aside): the CSV without its time columns.
for np in 2 4; do
  if [[ -f $work/bench_np1.csv && -f $work/bench_np$np.csv ]]; then
    python3 - "$work/bench_np1.csv" "$work/bench_np$np.csv" >> "$summary" <<'PY'
import csv, sys
def rows(f):
    return [{k: v for k, v in r.items() if "ms" not in k and "time" not in k and "_s" not in k} for r in csv.DictReader(open(f))]
a, b = rows(sys.argv[1]), rows(sys.argv[2])
print(f"{sys.argv[2]}: {len(b)} rows, {'the same as one process' if a == b else 'DIFFERENT from one process'}")
PY
  fi
done
timed search_np1 "$vapr" search --backend cuda --workers 8 --env box_panda --problems 20 --evals 16 --population 8 \
  --dataset "$dataset" --max-extra-work -1 --out "$work/search_np1" --quiet
timed search_np4 mpirun -np 4 --oversubscribe "$vapr" search --backend cuda --workers 2 --env box_panda --problems 20 \
  --evals 16 --population 8 --dataset "$dataset" --max-extra-work -1 --out "$work/search_np4" --quiet
for d in search_np1 search_np4; do
  [[ -f $work/$d/box_panda.json ]] && python3 -c "
import json,sys; j=json.load(open('$work/$d/box_panda.json'))
print('$d:', j['best']['config'], 'evaluations/s', j['evaluations']['evaluations_per_s'])" >> "$summary"
done
tar -C "$(dirname "$work")" -czf "$OUT/mpi_one_gpu.tar.gz" "$(basename "$work")"
echo "total $(elapsed) s" >> "$summary"
cat "$summary"
