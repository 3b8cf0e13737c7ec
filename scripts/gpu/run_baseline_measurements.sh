#!/usr/bin/env bash
# Measurements that do not depend on the planner's coming changes, in one device call
# (about 6 minutes on an H100):
#   1. the traffic proxy (bench/traffic_proxy.cu) from 2^14 to 2^26 values, every packed width
#      plus native FP16 and FP8 (E4M3), 3 trials a point, on the whole GPU;
#   2. the same proxy on SM slices through CUDA MPS (active-thread percentage 6 / 12 / 25 / 50,
#      about 8 / 16 / 33 / 66 SMs of 132): the daemon's pipe and log folders under /tmp, stopped
#      at the end of the call; no device setting is changed;
#   3. a baseline roofline of the planner's kernels with ncu: one box_panda problem at default
#      seeds and at the large setting (2000 / 100), FP32, two windows of 300 launches each
#      (IK at the start, trajectory optimisation later), L2 not flushed between kernels.
# Binaries: VAPR_BIN and PROXY_BIN (a bundle from bundle_planner_checks.sh). Data: data/ (VAPR_DATA_DIR).
# $OUT gets proxy.tar.gz (traces/<gpu>_proxy_sweep/), ncu.tar.gz (traces/<gpu>_roofline/),
# logs.tar.gz and summary.txt.
set -uo pipefail
OUT=${OUT:-$PWD/baseline_out}
vapr=${VAPR_BIN:-.gpu_bundle/bin/vapr}
proxy=${PROXY_BIN:-$(dirname "$vapr")/traffic_proxy}
dataset=${DATASET:-data/mbm/mb_set.json}
source "$(dirname "$0")/common.sh"
work=$(mktemp -d)
sweep="$work/traces/${tag}_proxy_sweep"
roof="$work/traces/${tag}_roofline"
mkdir -p "$sweep" "$roof"
start_summary run_baseline_measurements.sh

# 1. The whole GPU.
mkdir -p "$sweep/sm100"
step proxy_100 "$proxy" --out "$sweep/sm100" --repeats 50 --trials 3 --log2-sizes 14:26
cp "$work/proxy_100.log" "$sweep/sm100/proxy_table.txt"

# 2. SM slices through MPS.
export CUDA_MPS_PIPE_DIRECTORY=/tmp/vapr-mps-pipe CUDA_MPS_LOG_DIRECTORY=/tmp/vapr-mps-log
mkdir -p "$CUDA_MPS_PIPE_DIRECTORY" "$CUDA_MPS_LOG_DIRECTORY"
if command -v nvidia-cuda-mps-control > /dev/null && nvidia-cuda-mps-control -d; then
  echo "mps: daemon started" >> "$summary"
  for pct in 50 25 12 6; do
    mkdir -p "$sweep/mps$pct"
    CUDA_MPS_ACTIVE_THREAD_PERCENTAGE=$pct step "proxy_mps$pct" "$proxy" --out "$sweep/mps$pct" --repeats 50 \
      --trials 3 --log2-sizes 14:26
    cp "$work/proxy_mps$pct.log" "$sweep/mps$pct/proxy_table.txt"
  done
  echo quit | nvidia-cuda-mps-control
  sleep 2
  echo "mps: daemon stopped" >> "$summary"
else
  echo "mps: nvidia-cuda-mps-control missing or failed to start" >> "$summary"
fi
unset CUDA_MPS_PIPE_DIRECTORY CUDA_MPS_LOG_DIRECTORY

# 3. The roofline baseline.
if command -v ncu > /dev/null; then
  metrics=gpu__time_duration.sum,dram__throughput.avg.pct_of_peak_sustained_elapsed
  metrics+=,lts__throughput.avg.pct_of_peak_sustained_elapsed,sm__throughput.avg.pct_of_peak_sustained_elapsed
  metrics+=,sm__inst_issued.avg.pct_of_peak_sustained_active,sm__warps_active.avg.pct_of_peak_sustained_active
  metrics+=,dram__bytes_read.sum,dram__bytes_write.sum,lts__t_bytes.sum,lts__t_sector_hit_rate.pct
  metrics+=,smsp__inst_executed.sum,launch__grid_size,launch__block_size,launch__registers_per_thread
  metrics+=,launch__waves_per_multiprocessor,sm__cycles_elapsed.avg.per_second
  ncu --version > "$roof/ncu_version.txt" 2>&1
  for seeds in default large; do
    for window in "0 300" "1150 300"; do
      read -r skip count <<< "$window"
      step "ncu_${seeds}_$skip" timeout 110 ncu --csv --metrics "$metrics" --cache-control none --clock-control none \
        --launch-skip "$skip" --launch-count "$count" --log-file "$roof/ncu_fp32_${seeds}_skip${skip}.csv" \
        "$vapr" plan-bench --dataset "$dataset" --backend cuda --quiet --precision fp32 --seeds "$seeds" \
        --envs box_panda --problems 1 --no-geometric --formats json --out "$work/plan_${seeds}_$skip"
    done
  done
else
  echo "ncu: not found" >> "$summary"
fi

tar -C "$work/traces" -czf "$OUT/proxy.tar.gz" "${tag}_proxy_sweep"
tar -C "$work/traces" -czf "$OUT/ncu.tar.gz" "${tag}_roofline"
(cd "$work" && tar -czf "$OUT/logs.tar.gz" ./*.log)
{
  for f in "$sweep"/*/proxy_table.txt; do echo "== $f"; grep -E '^#|^ +(262144|4194304|67108864) ' "$f"; done
  echo "total $(elapsed) s"
} >> "$summary"
cat "$summary"
