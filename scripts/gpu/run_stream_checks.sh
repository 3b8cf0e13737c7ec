#!/usr/bin/env bash
# Does allocating on the backend's own stream (StreamMemory::allocate, cudaMemsetAsync since
# 2026-12-22) mend the three GPU failures seen before it? One device call, each step skipped
# once BUDGET seconds (default 540) have passed:
#   1. the CUDA suites (planner_cuda_test at its default 2^22 fake-quant inputs, planner_motion_cuda_test);
#   2. run-to-run: the same plan-bench twice (box_panda and cage_panda, 3 problems, FP32), and
#      whether the rows (times aside) agree;
#   3. several ranks on one GPU: run_mpi_cuda_diagnosis.sh (plain, -np 1, -np 2, -np 2 without
#      CUDA transports, -np 2 on the CPU backend), each with its successes;
#   4. large seeds: box_panda, cage_panda and table_pick_panda, 3 problems each, IK / TO seeds
#      20000 / 400 and 2000 / 1000 (both planned 0 of 9 on an H200 before the change);
#   5. run_mpi_one_gpu.sh with what is left of the budget.
# Needs .gpu_bundle and .gpu_openmpi unpacked in the repository root (bundle_openmpi.sh).
# $OUT gets stream_checks.tar.gz (<tag>_stream_checks/), the diagnosis's and the MPI run's
# archives, and summary.txt.
set -uo pipefail
OUT=${OUT:-$PWD/stream_out}
vapr=${VAPR_BIN:-.gpu_bundle/bin/vapr}
budget=${BUDGET:-540}
dataset=data/mbm/mb_set.json
source "$(dirname "$0")/common.sh"
work=$(mktemp -d)/${tag}_stream_checks
mkdir -p "$work"
start_summary run_stream_checks.sh

gtest_counts() {  # label json : passed / failed test counts of one GoogleTest JSON report
  python3 - "$2" "$1" >> "$summary" <<'PY'
import json, sys
try:
    j = json.load(open(sys.argv[1]))
except (OSError, ValueError):
    sys.exit(print(f"{sys.argv[2]}: no report"))
cases = [t for s in j["testsuites"] for t in s["testsuite"]]
failed = [f"{t['classname']}.{t['name']}" for t in cases if t.get("failures")]
print(f"{sys.argv[2]}: {len(cases) - len(failed)} passed, {len(failed)} failed {' '.join(failed)}")
PY
}

# 1. The CUDA suites.
step cuda_suite .gpu_bundle/bin/planner_cuda_test \
  --gtest_output="json:$work/planner_cuda_tests.json"
gtest_counts cuda_suite "$work/planner_cuda_tests.json"
step motion_suite .gpu_bundle/bin/planner_motion_cuda_test --gtest_output="json:$work/planner_motion_cuda_tests.json"
gtest_counts motion_suite "$work/planner_motion_cuda_tests.json"

# 2. The same run twice.
for k in 1 2; do
  plan_bench_step "repeat$k" --dataset "$dataset" --precision fp32 --problems 3 --envs box_panda cage_panda
done
python3 - "$work/repeat1.csv" "$work/repeat2.csv" >> "$summary" <<'PY'
import csv, sys
def rows(f):
    return [{k: v for k, v in r.items() if "ms" not in k and "time" not in k and "_s" not in k}
            for r in csv.DictReader(open(f))]
try:
    a, b = rows(sys.argv[1]), rows(sys.argv[2])
except OSError:
    sys.exit(print("repeat: a report is missing"))
ok = [sum(r["success"] == "1" for r in x) for x in (a, b)]
print(f"repeat: {ok[0]} / {ok[1]} of {len(a)} planned; rows {'the same' if a == b else 'DIFFERENT'}")
PY

# 3. Ranks on one GPU.
if (( $(elapsed) < budget )); then
  OUT=$work bash "$(dirname "$0")/run_mpi_cuda_diagnosis.sh" > /dev/null 2>&1
  sed -n '3,$p' "$work/summary.txt" | sed 's/^/mpi_diag /' >> "$summary"
fi

# 4. Large seeds.
for size in 20000:400 2000:1000; do
  plan_bench_step "large_ik${size%:*}_to${size#*:}" --dataset "$dataset" --precision fp32 --problems 3 \
    --envs box_panda cage_panda table_pick_panda --ik-seeds "${size%:*}" --to-seeds "${size#*:}"
  python3 - "$work/large_ik${size%:*}_to${size#*:}.csv" "large $size" >> "$summary" <<'PY'
import collections, csv, sys
try:
    rows = list(csv.DictReader(open(sys.argv[1])))
except OSError:
    sys.exit(print(f"{sys.argv[2]}: no report"))
reasons = collections.Counter(r["reason"] or "ok" for r in rows)
print(f"{sys.argv[2]}: {sum(r['success'] == '1' for r in rows)} of {len(rows)} planned; {dict(reasons)}")
PY
done

# 5. MPI on one GPU with what is left.
left=$(( budget - $(elapsed) ))
if (( left > 60 )); then
  mkdir -p "$work/mpi"
  OUT=$work/mpi BUDGET=$(( left - 40 )) bash "$(dirname "$0")/run_mpi_one_gpu.sh" > /dev/null 2>&1
  sed -n '3,$p' "$work/mpi/summary.txt" | sed 's/^/mpi_one_gpu /' >> "$summary"
else
  echo "mpi_one_gpu: not run (budget)" >> "$summary"
fi

tar -C "$(dirname "$work")" -czf "$OUT/stream_checks.tar.gz" "$(basename "$work")"
echo "total $(elapsed) s" >> "$summary"
cat "$summary"
