#!/usr/bin/env bash
# The motion planner's benchmark on the GPU machine: `vapr plan-bench --backend cuda`
# on the MotionBenchMaker set at FP32 and FP16 storage, default seeds and the large setting
# (2000 / 100), inside one device call (PLAN_BENCH_BUDGET seconds, default 540).
#
# Every run covers all eight environments: a short probe per seed setting measures the wall
# time of one problem, and each run then plans the first N problems of every environment
# with N (<= 100, all) fitted to its share of the budget. Benchmark runs time phases only
# (--no-kernel-timing: no events around kernels, so the timings are uninstrumented); the
# per-kernel times come from the trace capture (traces/).
#
# Binary: VAPR_BIN (a bundle from bundle_planner_checks.sh), else it builds build-gpu here.
# Results go to $OUT: default.{json,csv,md,_times.dat,_times.gp}, large.{json,csv,md},
# probe_*.csv, summary.txt (device, N per run, the tables; also printed last).
# PLAN_BENCH_PROBLEMS=N skips the probes and plans N problems per environment;
# PLAN_BENCH_RUNS picks the runs ("default large", the default; or one of them).
# Usage (from the repository root): scripts/gpu/run_plan_bench.sh [DATASET]
#   DATASET defaults to data/mbm/mb_set.json (the robot is read from data/, or $VAPR_DATA_DIR).
set -uo pipefail
t0=$(date +%s)
budget_total=${PLAN_BENCH_BUDGET:-540}
OUT=${OUT:-$PWD/plan_bench_out}
mkdir -p "$OUT"
dataset=${1:-data/mbm/mb_set.json}
[[ -f "$dataset" ]] || { echo "run_plan_bench: no dataset $dataset" >&2; exit 2; }
dataset=$(cd "$(dirname "$dataset")" && pwd)/$(basename "$dataset")
# A bundle built on another machine looks for data/ where it was built: point it here.
export VAPR_DATA_DIR=${VAPR_DATA_DIR:-$PWD/data}
summary="$OUT/summary.txt"
{
  echo "# run_plan_bench.sh $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "dataset: $dataset"
  nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader 2>/dev/null || echo "nvidia-smi: none"
} > "$summary"

vapr=${VAPR_BIN:-}
if [[ -z "$vapr" ]]; then
  cmake -S . -B build-gpu -G Ninja -DVAPR_ENABLE_HW=OFF -DCMAKE_CUDA_ARCHITECTURES=90 -DCMAKE_BUILD_TYPE=Release \
    > "$OUT/.configure.log" 2>&1 || { tail -30 "$OUT/.configure.log"; exit 1; }
  ninja -C build-gpu vapr > "$OUT/.build.log" 2>&1 || { tail -40 "$OUT/.build.log"; exit 1; }
  rm -f "$OUT/.configure.log" "$OUT/.build.log"
  vapr=./build-gpu/cli/vapr
  echo "build done after $(( $(date +%s) - t0 )) s" >> "$summary"
fi

elapsed() { echo $(( $(date +%s) - t0 )); }
bench() {  # name seeds problems time_limit formats precisions...
  local name=$1 seeds=$2 problems=$3 limit=$4 formats=$5; shift 5
  local s; s=$(date +%s%N)
  timeout $((limit + 30)) "$vapr" plan-bench --dataset "$dataset" --backend cuda --precision "$@" \
    --seeds "$seeds" --problems "$problems" --formats "$formats" --out "$OUT/$name" --time-limit "$limit" \
    --no-kernel-timing --quiet > "$OUT/.$name.md" 2> "$OUT/.$name.err"
  local rc=$?
  local wall; wall=$(awk -v a="$s" -v b="$(date +%s%N)" 'BEGIN { printf "%.1f", (b - a) / 1e9 }')
  echo "$name: seeds $seeds, $problems problems/env, precision $*, exit $rc, wall ${wall} s (at $(elapsed) s)" >> "$summary"
  (( rc == 0 )) || tail -5 "$OUT/.$name.err" >> "$summary"
  echo "$wall"
}
fit() {  # wall_of_probe probe_problems share_seconds runs -> problems per env (1..100)
  # Each environment's run also pays one warm-up plan, counted as one more problem.
  awk -v w="$1" -v p="$2" -v s="$3" -v r="$4" 'BEGIN { per = w / (8 * (p + 1)); n = int(s / (8 * per * r)) - 1;
    if (n > 100) n = 100; if (n < 1) n = 1; print n }'
}

runs=${PLAN_BENCH_RUNS:-default large}
if [[ -n ${PLAN_BENCH_PROBLEMS:-} ]]; then
  # A stated problem count per environment (e.g. 100: all) for the runs named in
  # PLAN_BENCH_RUNS, each given the rest of the budget; no probes.
  n_default=$PLAN_BENCH_PROBLEMS n_large=$PLAN_BENCH_PROBLEMS
  share_default=$(( budget_total - $(elapsed) - 15 ))
  [[ $runs == *large* ]] && share_default=$(( share_default * 45 / 100 ))
  echo "stated: $PLAN_BENCH_PROBLEMS problems/env for: $runs" >> "$summary"
else
  # Probes: 1 problem per environment, FP32, each seed setting (includes warm-up and start-up,
  # so N errs low).
  wd=$(bench probe_default default 1 60 csv fp32)
  wl=$(bench probe_large large 1 90 csv fp32)
  left=$(( budget_total - $(elapsed) - 20 ))
  share_default=$(( left * 45 / 100 ))
  share_large=$(( left - share_default ))
  n_default=$(fit "$wd" 1 "$share_default" 2)
  n_large=$(fit "$wl" 1 "$share_large" 2)
  echo "fitted: default $n_default problems/env in ${share_default} s, large $n_large in ${share_large} s" >> "$summary"
fi
[[ $runs == *default* ]] && bench default default "$n_default" "$share_default" json,csv,md,plot fp32 fp16 > /dev/null
left=$(( budget_total - $(elapsed) - 15 ))
[[ $runs == *large* ]] && bench large large "$n_large" "$left" json,csv,md fp32 fp16 > /dev/null
for name in default large; do
  if [[ -f "$OUT/.$name.md" ]]; then
    echo >> "$summary"
    sed -n '1,/^## Phase/p' "$OUT/.$name.md" | grep -v '^## Phase' >> "$summary"
  fi
done
rm -f "$OUT"/.*.md "$OUT"/.*.err
echo "total $(elapsed) s" >> "$summary"
cat "$summary"
