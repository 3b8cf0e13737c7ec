#!/usr/bin/env bash
# The planner issue's targets, one device call, FP32, uninstrumented (--no-kernel-timing),
# each step skipped once BUDGET seconds (default 520) have passed:
#   1. default seeds: the benchmark (data/mbm/mb_set.json) and the three perturbed copies
#      (data/mbm/perturbed/), every problem;
#   2. larger seed counts on a named subset, 3 problems of every environment: IK / TO seeds
#      default, 20000 / 400, 100000 / 2000, 2000 / 1000 and 2000 / 4000 (successes must be at
#      least the default's minus one);
#   3. the large setting (2000 / 100) on every problem of the benchmark.
# Per run, summary.txt gets planned / successes of the problems, median and 98th percentile
# planning time, and the failures by reason.
# RUNS (default: all) names the runs to make (mbm s1 s2 s3 subset_default subset_ik20000_to400
# subset_ik100000_to2000 subset_ik2000_to1000 subset_ik2000_to4000 mbm_large).
# Binary: VAPR_BIN (a bundle). $OUT gets planner_targets.tar.gz (<tag>_planner_targets/: one
# JSON + CSV + log per run), packed again as each run ends so that a call cut short keeps the
# finished runs (the device call returns at most 8 files, so not the files themselves), and
# summary.txt.
set -uo pipefail
OUT=${OUT:-$PWD/targets_out}
vapr=${VAPR_BIN:-.gpu_bundle/bin/vapr}
budget=${BUDGET:-520}
source "$(dirname "$0")/common.sh"
work=$(mktemp -d)/${tag}_planner_targets
mkdir -p "$work"
start_summary run_planner_targets.sh

runs=" ${RUNS:-} "
run() {  # label dataset plan-bench-args... : one run and its line in the summary
  local label=$1 dataset=$2; shift 2
  [[ $runs == "  " || $runs == *" $label "* ]] || return 0
  plan_bench_step "$label" --dataset "$dataset" --precision fp32 "$@"
  python3 - "$work/$label.csv" "$label" >> "$summary" <<'PY'
import collections, csv, statistics, sys
try:
    rows = list(csv.DictReader(open(sys.argv[1])))
except OSError:
    sys.exit(print(f"{sys.argv[2]}: no report"))
tried = [r for r in rows if r["skipped"] != "1"]
ok = [r for r in tried if r["success"] == "1"]
times = sorted(float(r["planning_ms"]) for r in ok)
p98 = times[min(len(times) - 1, int(0.98 * len(times)))] if times else float("nan")
reasons = collections.Counter(r["reason"] for r in tried if r["success"] != "1")
print(f"{sys.argv[2]}: {len(ok)} of {len(rows)} succeeded ({len(rows) - len(tried)} skipped); "
      f"over successes median {statistics.median(times) if times else float('nan'):.1f} ms, p98 {p98:.1f} ms; "
      f"failures {dict(reasons)}")
PY
  tar -C "$(dirname "$work")" -czf "$OUT/planner_targets.tar.gz.tmp" "$(basename "$work")" &&
    mv "$OUT/planner_targets.tar.gz.tmp" "$OUT/planner_targets.tar.gz"
}

# 1. Default seeds, every problem.
run mbm data/mbm/mb_set.json
for s in 1 2 3; do run "s$s" "data/mbm/perturbed/mb_set_perturbed_s$s.json"; done

# 2. Larger seed counts, 3 problems of every environment.
run subset_default data/mbm/mb_set.json --problems 3
for size in 20000:400 100000:2000 2000:1000 2000:4000; do
  run "subset_ik${size%:*}_to${size#*:}" data/mbm/mb_set.json --problems 3 --ik-seeds "${size%:*}" \
    --to-seeds "${size#*:}"
done

# 3. The large setting on the whole benchmark.
run mbm_large data/mbm/mb_set.json --seeds large

echo "total $(elapsed) s" >> "$summary"
cat "$summary"
