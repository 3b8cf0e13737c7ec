#!/usr/bin/env bash
# Why plan-bench under mpirun planned nothing on one GPU (H200, 2026-12-22: every problem "no
# IK solution", the best IK pose at the base with a zero rotation, as if the kernels had
# written nothing): one problem of box_panda and cage_panda, FP32, run as one process, under
# mpirun -np 1 (MPI initialised, no sharding), -np 2, -np 2 with Open MPI's CUDA support and
# its CUDA-capable transports off, and -np 2 on the CPU backend. Each run's successes and the
# best IK pose error of its first problem go to the summary. Needs .gpu_bundle and .gpu_openmpi
# (as run_mpi_one_gpu.sh).
set -uo pipefail
OUT=${OUT:-$PWD/mpi_diag}
vapr=${VAPR_BIN:-.gpu_bundle/bin/vapr}
source "$(dirname "$0")/common.sh"
work=$(mktemp -d)/${tag}_mpi_cuda_diagnosis
mkdir -p "$work"
start_summary run_mpi_cuda_diagnosis.sh
use_carried_openmpi
bench=(plan-bench --quiet --no-kernel-timing --formats csv --dataset data/mbm/mb_set.json --precision fp32
       --problems 1 --envs box_panda cage_panda)
run() {  # label backend launcher... : one plan-bench, its successes to the summary
  local label=$1 backend=$2; shift 2
  step "$label" "$@" "$vapr" "${bench[@]}" --backend "$backend" --out "$work/$label"
  python3 - "$work/$label.csv" "$label" >> "$summary" <<'PY'
import csv, sys
try:
    rows = list(csv.DictReader(open(sys.argv[1])))
except OSError:
    sys.exit(print(f"{sys.argv[2]}: no report"))
ok = sum(r["success"] == "1" for r in rows)
first = rows[0] if rows else {}
print(f"{sys.argv[2]}: {ok} of {len(rows)} planned; first problem: {first.get('reason') or 'ok'}, best IK "
      f"position error {first.get('ik_best_position_error_m')} m, rotation {first.get('ik_best_rotation_error_rad')} rad")
PY
}
run plain cuda
run np1 cuda mpirun -np 1
run np2 cuda mpirun -np 2 --oversubscribe
run np2_no_cuda_transports cuda mpirun -np 2 --oversubscribe --mca opal_cuda_support 0 --mca btl self,vader \
  --mca pml ob1
run np2_cpu cpu mpirun -np 2 --oversubscribe
tar -C "$(dirname "$work")" -czf "$OUT/mpi_cuda_diagnosis.tar.gz" "$(basename "$work")"
cat "$summary"
