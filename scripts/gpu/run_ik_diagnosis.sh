#!/usr/bin/env bash
# Why does IK fail on the perturbed MotionBenchMaker copies? One device call (about 6 minutes on
# an H100), FP32, default seeds, uninstrumented (--no-kernel-timing):
#   1. the benchmark and the three perturbed copies (data/mbm/perturbed/) as the planner is;
#   2. on copy s1, one lever at a time: no joint-limit margin in the costs (--limit-margin 0),
#      no IK sphere buffer (--ik-buffer 0), both, 3x the attempts (--attempts 12) and 10x the IK
#      seeds (--ik-seeds 1000).
# Every run's CSV has, per problem, what IK's candidates did (ik_candidates, ik_free, ik_pose_ok,
# ik_accepted, best pose errors), so a failure reads as "no candidate reaches the pose" or
# "candidates reach it but collide or leave the limits".
# Binary: VAPR_BIN (a bundle). Stops starting runs after BUDGET seconds (default 540).
# $OUT gets ik_diagnosis.tar.gz (traces/<gpu>_ik_diagnosis/: one JSON + CSV per run) and summary.txt.
set -uo pipefail
OUT=${OUT:-$PWD/ik_out}
vapr=${VAPR_BIN:-.gpu_bundle/bin/vapr}
budget=${BUDGET:-540}
source "$(dirname "$0")/common.sh"
work=$(mktemp -d)/${tag}_ik_diagnosis
mkdir -p "$work"
start_summary run_ik_diagnosis.sh
run() {  # label dataset extra-args...
  local label=$1 dataset=$2; shift 2
  plan_bench_step "$label" --dataset "$dataset" --precision fp32 --seeds default "$@"
}
p=data/mbm/perturbed
run mbm data/mbm/mb_set.json
run s1 $p/mb_set_perturbed_s1.json
run s1_limit_margin0 $p/mb_set_perturbed_s1.json --limit-margin 0
run s1_ik_buffer0 $p/mb_set_perturbed_s1.json --ik-buffer 0
run s1_both0 $p/mb_set_perturbed_s1.json --limit-margin 0 --ik-buffer 0
run s1_attempts12 $p/mb_set_perturbed_s1.json --attempts 12
run s1_ik_seeds1000 $p/mb_set_perturbed_s1.json --ik-seeds 1000
run s2 $p/mb_set_perturbed_s2.json
run s3 $p/mb_set_perturbed_s3.json
tar -C "$(dirname "$work")" -czf "$OUT/ik_diagnosis.tar.gz" "$(basename "$work")"
echo "total $(elapsed) s" >> "$summary"
cat "$summary"
