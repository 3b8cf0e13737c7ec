#!/usr/bin/env bash
# Planner GPU checks, run on the GPU machine from the repository root:
#   OUT=/some/folder scripts/gpu/run_planner_checks.sh
# Builds the CUDA parts (hardware tools off), runs the planner's CPU suite and its CUDA suite
# (CPU == GPU, GPU fake-quant == format library on 2^28 inputs per format, FP16/FP8 storage ==
# fake-quant) and the kernel benchmarks, and writes into $OUT (6 files, no folders):
#   gpu.txt                     nvidia-smi's name, driver, memory and clocks
#   build.log                   configure + build output
#   planner_cpu_tests.json      GoogleTest JSON of planner_test
#   planner_cuda_tests.json     GoogleTest JSON of planner_cuda_test (properties hold the figures)
#   planner_kernels_bench.json  Google Benchmark JSON (time, bytes, bandwidth per kernel)
#   planner_gpu_summary.md      the tables, also printed last
# Reads the repository's data/ (or VAPR_DATA_DIR). Target: under 8 minutes on an H100.
set -uo pipefail
OUT="${OUT:-$PWD/gpu-results}"
mkdir -p "$OUT"
BUILD=build-gpu
start=$(date +%s)
status=0

nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm,clocks.max.mem --format=csv > "$OUT/gpu.txt" 2>&1 || echo "nvidia-smi failed" >> "$OUT/gpu.txt"

{
  cmake -S . -B "$BUILD" -G Ninja -DVAPR_ENABLE_HW=OFF -DCMAKE_CUDA_ARCHITECTURES=90 -DCMAKE_BUILD_TYPE=Release &&
  cmake --build "$BUILD" -j "$(nproc)" --target planner_test planner_cuda_test planner_kernels_bench
} > "$OUT/build.log" 2>&1 || { echo "build failed, see $OUT/build.log"; tail -30 "$OUT/build.log"; exit 1; }
echo "built in $(( $(date +%s) - start )) s"

"$BUILD/tests/planner/planner_test" --gtest_output="json:$OUT/planner_cpu_tests.json" > /dev/null 2>&1 || status=1
echo "CPU suite done ($(( $(date +%s) - start )) s, status $status)"
VAPR_FAKEQUANT_INPUTS=$((1 << 28)) "$BUILD/tests/planner/planner_cuda_test" \
  --gtest_output="json:$OUT/planner_cuda_tests.json" 2>&1 | grep -E "^\[ *(OK|FAILED|SKIPPED) " || true
[ "${PIPESTATUS[0]}" = 0 ] || status=1
echo "CUDA suite done ($(( $(date +%s) - start )) s, status $status)"
"$BUILD/bench/planner_kernels_bench" --benchmark_out="$OUT/planner_kernels_bench.json" \
  --benchmark_out_format=json > /dev/null 2>&1 || status=1
echo "benchmarks done ($(( $(date +%s) - start )) s, status $status)"

python3 scripts/gpu/summarize_planner.py "$OUT" > "$OUT/planner_gpu_summary.md" || status=1
cat "$OUT/planner_gpu_summary.md"
exit $status
