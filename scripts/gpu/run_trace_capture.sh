#!/usr/bin/env bash
# Trace capture on the GPU machine, one device call (about 5 minutes):
#   1. traces: default seeds, all eight environments, FP32 / FP16 / FP8 (E4M3) native storage,
#      TRACE_PROBLEMS problems each (default 6), with tensor dumps of the FP32 runs;
#   2. traces: the large setting (2000 / 100) for box_panda and table_pick_panda, 3 problems;
#   3. a batch-size sweep on box_panda (IK/TO seeds 400/20, 1000/50, 4000/200): traces and
#      uninstrumented benchmark runs (phase times) at FP32 / FP16 / FP8;
#   4. traffic_proxy (bench/traffic_proxy.cu): kernels moving only a narrow format's bytes;
#   5. ncu: DRAM bytes and L2 hit rate of the first IK and TO kernels of one box_panda
#      problem (FP32 and FP16), L2 not flushed between kernels (--cache-control none).
# Binary: VAPR_BIN (a bundle from bundle_planner_checks.sh). Data: data/ (VAPR_DATA_DIR).
# $OUT gets traces.tar.gz (traces/h100/, traces/h100_sweep/, traces/h100_proxy/), dumps.tar.gz,
# bench.tar.gz, ncu.tar.gz, search.tar.gz (6: `vapr search` in the time left, CALL_BUDGET s
# in all, resumed from reports/search/h100/search_state.json) and summary.txt.
set -uo pipefail
OUT=${OUT:-$PWD/trace_out}
vapr=${VAPR_BIN:-.gpu_bundle/bin/vapr}
dataset=${DATASET:-data/mbm/mb_set.json}
problems=${TRACE_PROBLEMS:-6}
# tag: the GPU's folder, traces/h100 or traces/h200 (the model calibrates on the card named there).
source "$(dirname "$0")/common.sh"
work=$(mktemp -d)
mkdir -p "$work/traces/$tag" "$work/traces/${tag}_sweep" "$work/traces/${tag}_proxy" "$work/dumps" "$work/bench" "$work/ncu"
start_summary run_trace_capture.sh
common=(--dataset "$dataset" --backend cuda --quiet)
step default "$vapr" plan-bench "${common[@]}" --precision fp32 fp16 e4m3 --seeds default --problems "$problems" \
  --trace-dir "$work/traces/$tag" --dump-tensors "$work/dumps" --dump-values 2048 --formats json --out "$work/bench/capture_default"
step large "$vapr" plan-bench "${common[@]}" --precision fp32 fp16 e4m3 --seeds large --problems 3 \
  --envs box_panda table_pick_panda --trace-dir "$work/traces/$tag" --formats json --out "$work/bench/capture_large"
for size in 400:20 1000:50 4000:200; do
  ik=${size%:*}; to=${size#*:}
  mkdir -p "$work/traces/${tag}_sweep/ik${ik}_to${to}"
  step "sweep_trace_$ik" "$vapr" plan-bench "${common[@]}" --precision fp32 fp16 e4m3 --envs box_panda --problems 3 \
    --ik-seeds "$ik" --to-seeds "$to" --trace-dir "$work/traces/${tag}_sweep/ik${ik}_to${to}" --formats json \
    --out "$work/bench/capture_ik${ik}_to${to}"
  step "sweep_bench_$ik" "$vapr" plan-bench "${common[@]}" --precision fp32 fp16 e4m3 --envs box_panda --problems 10 \
    --ik-seeds "$ik" --to-seeds "$to" --no-kernel-timing --formats json,csv --out "$work/bench/bench_ik${ik}_to${to}"
done
step bench_default "$vapr" plan-bench "${common[@]}" --precision fp32 fp16 e4m3 --envs box_panda --problems 10 \
  --no-kernel-timing --formats json,csv --out "$work/bench/bench_ik100_to2"
proxy=${PROXY_BIN:-$(dirname "$vapr")/traffic_proxy}
step proxy "$proxy" --out "$work/traces/${tag}_proxy" --repeats 50 --alu 4
cp "$work/proxy.log" "$work/traces/${tag}_proxy/proxy_table.txt"
if command -v ncu > /dev/null; then
  metrics=dram__bytes_read.sum,dram__bytes_write.sum,lts__t_sector_hit_rate.pct,gpu__time_duration.sum
  for p in fp32 fp16; do
    for window in "0 400" "1150 400"; do
      read -r skip count <<< "$window"
      step "ncu_${p}_$skip" timeout 150 ncu --csv --metrics "$metrics" --cache-control none --launch-skip "$skip" \
        --launch-count "$count" --log-file "$work/ncu/ncu_${p}_skip${skip}.csv" \
        "$vapr" plan-bench "${common[@]}" --precision "$p" --envs box_panda --problems 1 --no-geometric --formats json \
        --out "$work/ncu/plan_${p}_skip${skip}"
    done
  done
else
  echo "ncu: not found" >> "$summary"
fi
# 6. The VaPr search in the time left, resumed from the committed state.
search_budget=$(( ${CALL_BUDGET:-560} - $(elapsed) - 25 ))
mkdir -p "$work/search"
[[ -f reports/search/$tag/search_state.json ]] && cp reports/search/$tag/search_state.json "$work/search/"
if (( search_budget > 30 )); then
  step search "$vapr" search --backend cuda --workers 8 --problems "${SEARCH_PROBLEMS:-20}" --evals "${SEARCH_EVALS:-200}" \
    --seed 1 --dataset "$dataset" --out "$work/search" --config-out "$work/search/configs" --time-limit "$search_budget"
  cp "$work/search.log" "$work/search/search_log.txt"
else
  echo "search: skipped, ${search_budget} s left" >> "$summary"
fi
tar -C "$work" -czf "$OUT/search.tar.gz" search
cp "$work"/*.log "$work/bench/" 2>/dev/null
tar -C "$work" -czf "$OUT/traces.tar.gz" traces
tar -C "$work" -czf "$OUT/dumps.tar.gz" dumps
tar -C "$work" -czf "$OUT/bench.tar.gz" bench
tar -C "$work" -czf "$OUT/ncu.tar.gz" ncu
{
  echo "traces: $(find "$work/traces" -name '*.trace.json' | wc -l) files, $(du -sh "$work/traces" | cut -f1)"
  echo "dumps: $(find "$work/dumps" -name manifest.json | wc -l) environments, $(du -sh "$work/dumps" | cut -f1)"
  ls -la "$OUT"
  echo "total $(elapsed) s"
} >> "$summary"
cat "$summary"
