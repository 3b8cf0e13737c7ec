#!/usr/bin/env bash
# The motion planner's benchmark on the GPU machine (issue 5): builds the CUDA parts, checks the
# CUDA motion kernels against the CPU ones, then runs `vapr plan-bench --backend cuda` on the
# MotionBenchMaker set at FP32 and FP16 storage, default seeds first, then the large setting
# while time allows (the whole script stays under 9 minutes). Results go to $OUT (8 files):
#   default.json default.csv default.md default_times.dat default_times.gp   (fp32 + fp16, default seeds)
#   large.json large.csv                                                      (fp32 + fp16, 2000 / 100 seeds)
#   summary.txt   (CUDA test result, device, the tables; also printed last)
# Usage (from the repository root): scripts/gpu/run_plan_bench.sh [DATASET]
#   DATASET defaults to shared/mbm/mb_set.json or ../shared/mbm/mb_set.json, whichever exists.
set -uo pipefail
t0=$(date +%s)
OUT=${OUT:-$PWD/plan_bench_out}
mkdir -p "$OUT"
dataset=${1:-}
if [[ -z "$dataset" ]]; then
  for c in shared/mbm/mb_set.json ../shared/mbm/mb_set.json; do
    [[ -f "$c" ]] && { dataset=$c; break; }
  done
fi
[[ -f "$dataset" ]] || { echo "run_plan_bench: no dataset (tried shared/ and ../shared/mbm/mb_set.json)" >&2; exit 2; }
dataset=$(cd "$(dirname "$dataset")" && pwd)/$(basename "$dataset")
# The robot files sit beside the data set: <shared>/robots/franka.
export VAPR_SHARED_DIR=${VAPR_SHARED_DIR:-$(dirname "$(dirname "$dataset")")}
summary="$OUT/summary.txt"
{
  echo "# run_plan_bench.sh $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "dataset: $dataset"
  nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader 2>/dev/null || echo "nvidia-smi: none"
} > "$summary"

cmake -S . -B build-gpu -G Ninja -DVAPR_ENABLE_HW=OFF -DCMAKE_CUDA_ARCHITECTURES=90 -DCMAKE_BUILD_TYPE=Release \
  > "$OUT/.configure.log" 2>&1 || { tail -30 "$OUT/.configure.log"; exit 1; }
ninja -C build-gpu vapr planner_motion_cuda_test > "$OUT/.build.log" 2>&1 || { tail -40 "$OUT/.build.log"; exit 1; }
rm -f "$OUT/.configure.log" "$OUT/.build.log"
echo "build done after $(( $(date +%s) - t0 )) s" >> "$summary"

echo "## CUDA motion kernels vs CPU" >> "$summary"
./build-gpu/tests/planner/motion/planner_motion_cuda_test 2>&1 | grep -E "^\[ *(OK|FAILED|SKIPPED|PASSED) " >> "$summary"

vapr=./build-gpu/cli/vapr
left() { echo $(( 510 - ($(date +%s) - t0) )); }   # seconds until 8.5 minutes
run_bench() {  # name seeds formats
  local budget; budget=$(left)
  if (( budget < 30 )); then echo "$1: skipped, no time left" >> "$summary"; return; fi
  echo "$1: time limit $((budget - 20)) s" >> "$summary"
  timeout $((budget + 15)) "$vapr" plan-bench --dataset "$dataset" --backend cuda --precision fp32 fp16 \
    --seeds "$2" --formats "$3" --out "$OUT/$1" --time-limit $((budget - 20)) --quiet > "$OUT/.$1.md" 2> "$OUT/.$1.err"
  local rc=$?
  echo "$1: exit $rc after $(( $(date +%s) - t0 )) s" >> "$summary"
  (( rc == 0 )) || tail -5 "$OUT/.$1.err" >> "$summary"
}
run_bench default default json,csv,md,plot
run_bench large large json,csv
for name in default large; do
  if [[ -f "$OUT/.$name.md" ]]; then
    echo >> "$summary"
    sed -n '1,/^## Phase/p' "$OUT/.$name.md" | grep -v '^## Phase' >> "$summary"
  fi
  rm -f "$OUT/.$name.md" "$OUT/.$name.err"
done
echo "total $(( $(date +%s) - t0 )) s" >> "$summary"
cat "$summary"
