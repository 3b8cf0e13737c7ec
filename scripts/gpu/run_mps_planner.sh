#!/usr/bin/env bash
# The planner on SM slices of the GPU through CUDA MPS (active-thread percentage 100 / 50 / 25 /
# 12 / 6), FP32 and native FP16 / FP8 (E4M3) storage, default seeds, PROBLEMS problems per
# environment (default 5), uninstrumented: how planning time scales with SMs, the stand-in for
# smaller GPUs. MPS pipe and log folders under /tmp; the daemon is stopped at the end. No device
# setting is changed. Stops starting runs after BUDGET seconds (default 150).
# $OUT gets mps_planner.tar.gz (traces/<gpu>_mps_planner/: JSON + CSV per slice) and summary.txt.
set -uo pipefail
OUT=${OUT:-$PWD/mps_out}
vapr=${VAPR_BIN:-.gpu_bundle/bin/vapr}
budget=${BUDGET:-150}
source "$(dirname "$0")/common.sh"
work=$(mktemp -d)/${tag}_mps_planner
mkdir -p "$work"
start_summary run_mps_planner.sh
export CUDA_MPS_PIPE_DIRECTORY=/tmp/vapr-mps-pipe CUDA_MPS_LOG_DIRECTORY=/tmp/vapr-mps-log
mkdir -p "$CUDA_MPS_PIPE_DIRECTORY" "$CUDA_MPS_LOG_DIRECTORY"
if nvidia-cuda-mps-control -d; then
  for pct in 100 50 25 12 6; do
    CUDA_MPS_ACTIVE_THREAD_PERCENTAGE=$pct plan_bench_step "mps$pct" --dataset data/mbm/mb_set.json \
      --precision fp32 fp16 e4m3 --seeds default --problems "${PROBLEMS:-5}"
  done
  echo quit | nvidia-cuda-mps-control
  echo "mps: daemon stopped" >> "$summary"
else
  echo "mps: nvidia-cuda-mps-control failed to start" >> "$summary"
fi
tar -C "$(dirname "$work")" -czf "$OUT/mps_planner.tar.gz" "$(basename "$work")"
echo "total $(elapsed) s" >> "$summary"
cat "$summary"
