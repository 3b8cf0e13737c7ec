#!/usr/bin/env bash
# The planner's GPU work with the least device time: build the CUDA binaries on this (CPU)
# machine for sm_90, bundle them with their non-libc shared libraries into .gpu_bundle/, and
# print how to run them on the GPU machine (carry .gpu_bundle with the call; the data travels
# as the repository's data/, which the binaries find through VAPR_DATA_DIR).
#   scripts/gpu/bundle_planner_checks.sh [BUILD_DIR]
# Bundles: planner_cuda_test, planner_motion_cuda_test, planner_kernels_bench, traffic_proxy
# and the `vapr` CLI (for run_plan_bench.sh and run_trace_capture.sh; VAPR_BIN=.gpu_bundle/bin/vapr).
set -euo pipefail
cd "$(dirname "$0")/../.."
build="${1:-build-gpu}"
cmake -S . -B "$build" -G Ninja -DVAPR_ENABLE_HW=OFF -DCMAKE_CUDA_ARCHITECTURES=90 -DCMAKE_BUILD_TYPE=Release >/dev/null
ninja -C "$build" planner_cuda_test planner_motion_cuda_test planner_kernels_bench traffic_proxy vapr
rm -rf .gpu_bundle && mkdir -p .gpu_bundle/bin .gpu_bundle/lib
cp "$build/tests/planner/planner_cuda_test" "$build/tests/planner/motion/planner_motion_cuda_test" \
   "$build/bench/planner_kernels_bench" "$build/bench/traffic_proxy" "$build/cli/vapr" .gpu_bundle/bin/
ldd .gpu_bundle/bin/* | awk '/=>/ {print $3}' | sort -u |
  grep -vE '/(libc|libm|libdl|libpthread|librt|libgcc_s|libstdc\+\+)\.so' | xargs -r -I{} cp -L {} .gpu_bundle/lib/
cat <<'CMD'
On the GPU machine (carry .gpu_bundle), from the repository root:
export LD_LIBRARY_PATH=$PWD/.gpu_bundle/lib VAPR_DATA_DIR=$PWD/data
VAPR_FAKEQUANT_INPUTS=$((1<<28)) .gpu_bundle/bin/planner_cuda_test --gtest_output=json:$OUT/planner_cuda_tests.json
.gpu_bundle/bin/planner_motion_cuda_test --gtest_output=json:$OUT/planner_motion_cuda_tests.json
.gpu_bundle/bin/planner_kernels_bench --benchmark_min_time=0.05 \
  --benchmark_filter='copy_bandwidth|/B(100|2000)/|/B(2|100)xH32/' > $OUT/planner_kernels_bench.txt
VAPR_BIN=.gpu_bundle/bin/vapr scripts/gpu/run_plan_bench.sh
CMD
