#!/usr/bin/env bash
# What quantized feasibility checks do to the shipped configurations, in one device call (about
# 5 minutes on an H100). Default seeds, planner seed 1, uninstrumented, 100 problems per
# environment:
#   1. each environment's search answer (configs/precision/search/<env>.yaml) beside FP32, with
#      the checks quantized (the default now) and in FP32 (--checks fp32, how the search chose it);
#   2. the same answers on the perturbed copy s1 (problems the search never saw), quantized;
#   3. the shipped default (configs/precision/vapr_default.yaml) and native FP16 / FP8 (E4M3)
#      storage on all environments with quantized checks, and the shipped default with FP32 checks.
# Binary: VAPR_BIN (a bundle). Stops starting runs after BUDGET seconds (default 500).
# $OUT gets checks_effect.tar.gz (traces/<gpu>_checks_effect/: one JSON + CSV per run) and summary.txt.
set -uo pipefail
OUT=${OUT:-$PWD/checks_out}
vapr=${VAPR_BIN:-.gpu_bundle/bin/vapr}
budget=${BUDGET:-500}
source "$(dirname "$0")/common.sh"
work=$(mktemp -d)/${tag}_checks_effect
mkdir -p "$work"
start_summary run_checks_effect.sh
run() {  # label plan-bench-args...
  local label=$1; shift
  plan_bench_step "$label" --seeds default --seed 1 --problems 100 "$@"
}
mbm=data/mbm/mb_set.json
s1=data/mbm/perturbed/mb_set_perturbed_s1.json
for yaml in configs/precision/search/*.yaml; do
  env=$(basename "$yaml" .yaml)
  run "answer_${env}_quantized" --dataset $mbm --envs "$env" --precision fp32 "$yaml" --checks quantized
  run "answer_${env}_fp32checks" --dataset $mbm --envs "$env" --precision "$yaml" --checks fp32
done
for yaml in configs/precision/search/*.yaml; do
  env=$(basename "$yaml" .yaml)
  run "perturbed_s1_${env}_quantized" --dataset $s1 --envs "$env" --precision fp32 "$yaml" --checks quantized
done
run shipped_quantized --dataset $mbm --precision configs/precision/vapr_default.yaml fp16 e4m3 --checks quantized
run shipped_fp32checks --dataset $mbm --precision configs/precision/vapr_default.yaml --checks fp32
tar -C "$(dirname "$work")" -czf "$OUT/checks_effect.tar.gz" "$(basename "$work")"
echo "total $(elapsed) s" >> "$summary"
cat "$summary"
