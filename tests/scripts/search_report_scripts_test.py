#!/usr/bin/env python3
"""Checks compare_search_states.py and summarize_holdout.py on inputs whose answers are known.

    search_report_scripts_test.py SCRIPTS_DIR WORK_DIR
"""
import json
import os
import shutil
import subprocess
import sys

scripts, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def check(what, ok):
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok:
        failures.append(what)


def run(*args):
    return subprocess.run([sys.executable, *args], capture_output=True, text=True)


def state(path, evaluations, settings=None):
    with open(path, "w") as f:
        json.dump({"schema": "vapr.search-state/1", "settings": settings or {"problems": 20},
                   "environments": {"e": {"evaluations": [
                       {"config": c, "successes": s, "problems": 20, "seconds": 1.0} for c, s in evaluations],
                       "runs": [{"new": len(evaluations), "evaluation_s": 2.0, "device": "gpu", "workers": 8}]}}}, f)


compare = os.path.join(scripts, "compare_search_states.py")
a, b, c, d = (os.path.join(work, n) for n in ("a.json", "b.json", "c.json", "d.json"))
state(a, [("E8M23,E8M23,E8M23,E8M23,E8M23", 20), ("E2M1,E8M23,E8M23,E8M23,E8M23", 5)])
state(b, [("E8M23,E8M23,E8M23,E8M23,E8M23", 20), ("E3M1,E8M23,E8M23,E8M23,E8M23", 9)])
state(c, [("E8M23,E8M23,E8M23,E8M23,E8M23", 20), ("E2M1,E8M23,E8M23,E8M23,E8M23", 6)])
state(d, [("E8M23,E8M23,E8M23,E8M23,E8M23", 20)], settings={"problems": 5})
r = run(compare, a, b)
check("states that agree on what they share: exit 0", r.returncode == 0)
check("... and one shared configuration counted", "| e | 1 | 1 | 0 |" in r.stdout)
r = run(compare, a, c)
check("a configuration with other successes: exit 1", r.returncode == 1)
check("... and the configuration named", "E2M1,E8M23,E8M23,E8M23,E8M23: 5 vs 6" in r.stdout)
r = run(compare, a, d)
check("states of other settings are refused", r.returncode not in (0, 1) and "different settings" in r.stderr)
with open(os.path.join(work, "broken.json"), "w") as f:
    f.write("{not json")
r = run(compare, a, os.path.join(work, "broken.json"))
check("a broken state names its file", r.returncode not in (0, 1) and "broken.json" in r.stderr)

# Held-out: problems 0-3, search problems 0-1; problem 2 fails only with the configuration,
# problem 3 fails in both, and problem 1 is skipped (counted in neither).
holdout = os.path.join(work, "holdout")
os.makedirs(holdout)
rows = ["run,env,index,skipped,planned,success"]
for run_name, results in (("fp32/default", [1, 1, 1, 0]), ("search-e/default", [1, 1, 0, 0])):
    for i, ok in enumerate(results):
        rows.append(f"{run_name},e,{i},{1 if i == 1 else 0},{ok},{ok}")
with open(os.path.join(holdout, "e.csv"), "w") as f:
    f.write("\n".join(rows) + "\n")
r = run(os.path.join(scripts, "summarize_holdout.py"), holdout, "--search-problems", "2", "--gpu", "test gpu")
check("summarize_holdout runs", r.returncode == 0)
with open(os.path.join(holdout, "holdout.json")) as f:
    j = json.load(f)["environments"][0]
check("search part: one problem counted, solved by both",
      (j["search_problems"], j["fp32_search"], j["config_search"]) == (1, 1, 1))
check("held-out part: two problems, FP32 1, configuration 0",
      (j["heldout_problems"], j["fp32_heldout"], j["config_heldout"]) == (2, 1, 0))
check("problem 2 failed only with the configuration", j["config_only_failed"] == [2] and j["fp32_only_failed"] == [])
with open(os.path.join(holdout, "e.csv"), "w") as f:
    f.write("run,env,skipped,success\nfp32/default,e,0,1\n")
r = run(os.path.join(scripts, "summarize_holdout.py"), holdout)
check("a CSV without an index column is refused, naming the column", r.returncode != 0 and "'index'" in r.stderr)

print(f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
