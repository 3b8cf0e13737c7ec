#!/usr/bin/env python3
"""Tables of scripts/gpu/run_ik_diagnosis.sh's plan-bench runs: success, time and failures.

  summarize_ik_diagnosis.py --runs traces/h100_ik_diagnosis --out reports/planner_robustness/h100

For every run (one <label>.csv + <label>.json pair): problems planned (skipped ones counted
apart), successes with the grasp-target rule, median / p98 planning time, failures by reason,
and each "no IK solution" failure classified from the per-problem IK columns:
  - "no candidate reached the pose": no IK candidate came within 0.8 x the pose tolerances;
  - "reached the pose, none free": some did, but none of those passed the collision and limit
    check (an acceptance problem, not a convergence one).
Writes OUT/README.md and OUT/ik_diagnosis.json (schema vapr.ik-diagnosis/1); prints the table.
"""
import argparse
import collections
import json
import os
import sys

from atomic_write import write_atomically
from plan_bench_runs import device_call, labels_in, read_run

SCHEMA = "vapr.ik-diagnosis/1"
PROGRAM = "summarize_ik_diagnosis"
ORDER = ["mbm", "s1", "s2", "s3", "s1_limit_margin0", "s1_ik_buffer0", "s1_both0", "s1_attempts12", "s1_ik_seeds1000"]


def percentile(sorted_values, q):
    """Nearest-rank percentile, as plan-bench reports it."""
    if not sorted_values:
        return float("nan")
    k = max(0, min(len(sorted_values) - 1, int(round(q * len(sorted_values) + 0.5)) - 1))
    return sorted_values[k]


def summarize_run(folder, label):
    rows, meta = read_run(PROGRAM, folder, label,
                          ("skipped", "success", "planning_ms", "reason", "ik_pose_ok", "ik_accepted", "ik_seeds",
                           "attempts"))
    planned = [r for r in rows if r["skipped"] == "0"]
    times = sorted(float(r["planning_ms"]) for r in planned)
    failures = [r for r in planned if r["success"] != "1"]
    reasons = collections.Counter(r["reason"] for r in failures)
    ik = [r for r in failures if r["reason"] == "no IK solution"]
    ik_classes = collections.Counter(
        "no candidate reached the pose" if int(r["ik_pose_ok"]) == 0 else "reached the pose, none free" for r in ik)
    return {
        "label": label, "dataset": meta.get("dataset", "?"), "device": meta.get("device", "?"),
        "ik_seeds": sorted({int(r["ik_seeds"]) for r in planned}),
        "max_attempts": meta.get("planner", {}).get("max_attempts"),
        "limit_margin_rad": meta.get("planner", {}).get("limit_margin_rad"),
        "ik_buffer_m": meta.get("planner", {}).get("ik_buffer_m"),
        "problems": len(planned), "skipped": len(rows) - len(planned),
        "success": len(planned) - len(failures),
        "median_ms": percentile(times, 0.5), "p98_ms": percentile(times, 0.98),
        "failures": dict(reasons), "ik_failures": dict(ik_classes),
        "failed_problems": [{"env": r["env"], "index": int(r["index"]), "reason": r["reason"],
                             "ik_pose_ok": int(r["ik_pose_ok"]), "ik_free": int(r.get("ik_free", 0)),
                             "ik_accepted": int(r["ik_accepted"])} for r in failures],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", required=True, help="folder of <label>.csv/.json from run_ik_diagnosis.sh")
    ap.add_argument("--out", required=True, help="output folder")
    args = ap.parse_args()
    labels = sorted(labels_in(PROGRAM, args.runs), key=lambda l: (ORDER.index(l) if l in ORDER else len(ORDER), l))
    runs = [summarize_run(args.runs, l) for l in labels]
    measured = device_call(args.runs)
    command = "scripts/gpu/summarize_ik_diagnosis.py " + " ".join(sys.argv[1:])
    lines = ["# Planner robustness: the benchmark, three perturbed copies, and the IK levers", "",
             f"- made by: `{command}` from `{os.path.relpath(args.runs)}` (`scripts/gpu/run_ik_diagnosis.sh`)",
             f"- measured: {measured[0].lstrip('# ')}; {measured[1] if len(measured) > 1 else ''}",
             f"- GPU: {runs[0]['device']}; FP32, default seeds, `--no-kernel-timing`; success = the validator with "
             "the grasp-target rule", "",
             "| run | dataset | IK seeds | attempts | limit margin rad | IK buffer m | planned | success | rate | "
             "median ms | p98 ms | failures | no-IK failures |",
             "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---|"]
    for r in runs:
        fails = "; ".join(f"{k}: {v}" for k, v in sorted(r["failures"].items())) or "none"
        ikf = "; ".join(f"{k}: {v}" for k, v in sorted(r["ik_failures"].items())) or "none"
        lines.append(f"| {r['label']} | `{os.path.basename(r['dataset'])}` | {','.join(map(str, r['ik_seeds']))} | "
                     f"{r['max_attempts']} | {r['limit_margin_rad']:.3g} | {r['ik_buffer_m']:.3g} | "
                     f"{r['problems']} (+{r['skipped']} skipped) | {r['success']} | "
                     f"{100.0 * r['success'] / max(1, r['problems']):.1f}% | {r['median_ms']:.1f} | {r['p98_ms']:.1f} | "
                     f"{fails} | {ikf} |")
    lines += ["", "## Failed problems", "", "| run | env | index | reason | IK pose ok | IK free | IK accepted |",
              "|---|---|---:|---|---:|---:|---:|"]
    for r in runs:
        for p in r["failed_problems"]:
            lines.append(f"| {r['label']} | {p['env']} | {p['index']} | {p['reason']} | {p['ik_pose_ok']} | "
                         f"{p['ik_free']} | {p['ik_accepted']} |")
    write_atomically(os.path.join(args.out, "README.md"), "\n".join(lines) + "\n")
    write_atomically(os.path.join(args.out, "ik_diagnosis.json"),
                     json.dumps({"schema": SCHEMA, "command": command, "measured": measured, "runs": runs}, indent=1) + "\n")
    for r in runs:
        print(f"{r['label']:18s} {r['success']}/{r['problems']} {100.0 * r['success'] / max(1, r['problems']):5.1f}% "
              f"median {r['median_ms']:.1f} ms p98 {r['p98_ms']:.1f} ms  {r['failures']}")


if __name__ == "__main__":
    main()
