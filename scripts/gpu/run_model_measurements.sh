#!/usr/bin/env bash
# Measurements where the model's answer is not 1.00 (model issue, item 2) and the emulated-run
# check (emulation issue, item 2), one device call of under 10 minutes. In order of priority,
# each step skipped once BUDGET seconds (default 520) have passed:
#   1. sequence: kernel traces of FP32, the shipped configuration (configs/precision/vapr_default.yaml)
#      and the box_panda search answer (fake-quant, quantized checks) on 2 problems of box_panda
#      and cage_panda, and of FP32 and the bookshelf_thin_panda answer on 10 of its problems, to
#      compare the kernel sequence with the CPU backend's and price the extra work;
#   2. large seeds: box_panda, cage_panda and table_pick_panda, 3 problems each, IK / TO seeds
#      20000 / 400, 100000 / 2000 and 2000 / 1000 beside the default, uninstrumented (planner issue: more seeds
#      must not plan fewer problems);
#   3. SM slices: CUDA MPS at 100 / 50 / 25 / 12 / 6% active threads, traces of box_panda,
#      cage_panda and bookshelf_small_panda (1 problem, default seeds) and of box_panda at the
#      large setting (2000 / 100), FP32 / native FP16 / native E4M3, TRIALS trials (default 3);
#   4. batch sweep (whole GPU): traces of box_panda and cage_panda (1 problem) at IK / TO seeds
#      100/2, 1000/50, 4000/200, 10000/500, 30000/1500, 100000/4000, FP32 / FP16 / E4M3, TRIALS trials.
# STEPS (default "1 2 3 4") picks the steps to run; SWEEP (default the six sizes above) the batch
# sweep's IK:TO sizes.
# Traces are instrumented (events around every call); a trial repeats the same run, so the
# kernel sequence is identical and only the times spread. No device setting is changed; the MPS
# daemon (pipe and log folders under /tmp) is stopped before the call ends.
# $OUT gets measurements.tar.gz (<tag>_model/: sequence/, large_seeds/, mps<P>/trial<k>/,
# sweep/ik<I>_to<T>/trial<k>/, traces gzipped) and summary.txt.
set -uo pipefail
OUT=${OUT:-$PWD/model_out}
vapr=${VAPR_BIN:-.gpu_bundle/bin/vapr}
budget=${BUDGET:-520}
trials=${TRIALS:-3}
steps=" ${STEPS:-1 2 3 4} "
want() { [[ $steps == *" $1 "* ]]; }  # step-number : whether STEPS asks for it
dataset=data/mbm/mb_set.json
source "$(dirname "$0")/common.sh"
work=$(mktemp -d)/${tag}_model
mkdir -p "$work"
start_summary run_model_measurements.sh

capture() {  # label dir plan-bench-args... : one instrumented capture run into dir, within the budget
  local label=$1 dir=$2; shift 2
  if (( $(elapsed) > budget )); then echo "$label: not run (budget)" >> "$summary"; return 0; fi
  mkdir -p "$dir"
  step "$label" "$vapr" plan-bench --backend cuda --quiet --dataset "$dataset" --formats json \
    --trace-dir "$dir" --out "$dir/bench_$label" "$@"
}

# 1. The kernel sequence under the shipped configuration, to compare with the CPU backend.
want 1 && capture sequence "$work/sequence" --precision fp32 configs/precision/vapr_default.yaml \
  configs/precision/search/box_panda.yaml --envs box_panda cage_panda --problems 2
want 1 && capture sequence_thin "$work/sequence" --precision fp32 configs/precision/search/bookshelf_thin_panda.yaml \
  --envs bookshelf_thin_panda --problems 10

# 2. More seeds must not plan fewer problems.
mkdir -p "$work/large_seeds"
want 2 && for size in default 20000:400 100000:2000 2000:1000; do
  args=(); name=default
  if [[ $size != default ]]; then args=(--ik-seeds "${size%:*}" --to-seeds "${size#*:}"); name="ik${size%:*}_to${size#*:}"; fi
  plan_bench_step "large_seeds_$name" --dataset "$dataset" --precision fp32 --problems 3 \
    --envs box_panda cage_panda table_pick_panda "${args[@]}"
  mv "$work/large_seeds_$name".* "$work/large_seeds/" 2>/dev/null
done

# 3. SM slices through CUDA MPS.
export CUDA_MPS_PIPE_DIRECTORY=/tmp/vapr-mps-pipe CUDA_MPS_LOG_DIRECTORY=/tmp/vapr-mps-log
mkdir -p "$CUDA_MPS_PIPE_DIRECTORY" "$CUDA_MPS_LOG_DIRECTORY"
if ! want 3; then
  :
elif nvidia-cuda-mps-control -d; then
  for pct in 100 50 25 12 6; do
    for k in $(seq 1 "$trials"); do
      d="$work/mps$pct/trial$k"
      CUDA_MPS_ACTIVE_THREAD_PERCENTAGE=$pct capture "mps${pct}_default_t$k" "$d" --precision fp32 fp16 e4m3 \
        --envs box_panda cage_panda bookshelf_small_panda --problems 1
      CUDA_MPS_ACTIVE_THREAD_PERCENTAGE=$pct capture "mps${pct}_large_t$k" "$d" --precision fp32 fp16 e4m3 \
        --seeds large --envs box_panda --problems 1
    done
  done
  echo quit | nvidia-cuda-mps-control
  echo "mps: daemon stopped" >> "$summary"
else
  echo "mps: nvidia-cuda-mps-control failed to start" >> "$summary"
fi

# 4. Batch sweep on the whole GPU, small sizes first.
want 4 && for size in ${SWEEP:-100:2 1000:50 4000:200 10000:500 30000:1500 100000:4000}; do
  ik=${size%:*}; to=${size#*:}
  for k in $(seq 1 "$trials"); do
    capture "sweep_ik${ik}_t$k" "$work/sweep/ik${ik}_to${to}/trial$k" --precision fp32 fp16 e4m3 \
      --envs box_panda cage_panda --problems 1 --ik-seeds "$ik" --to-seeds "$to"
  done
done

find "$work" -name '*.trace.json' -exec gzip -9 {} +
echo "traces: $(find "$work" -name '*.trace.json.gz' | wc -l) files, $(du -sh "$work" | cut -f1)" >> "$summary"
tar -C "$(dirname "$work")" -czf "$OUT/measurements.tar.gz" "$(basename "$work")"
echo "total $(elapsed) s" >> "$summary"
cat "$summary"
