#!/usr/bin/env python3
"""Tables of scripts/gpu/run_checks_effect.sh: the shipped configurations with quantized and FP32 checks.

  summarize_checks_effect.py --runs traces/h100_checks_effect --out reports/checks_effect/h100

Every <label>.csv of plan-bench holds one or more runs (precision/seeds); each (label, run,
environment) becomes a row: problems planned, successes (validator with the grasp-target rule),
the drop against the FP32 run of the same label and environment where the label has one,
planner attempts (the extra work a configuration causes), median planning time, and failures
by reason. Writes OUT/README.md and OUT/checks_effect.json (schema vapr.checks-effect/1).
"""
import argparse
import collections
import json
import os
import sys

from atomic_write import write_atomically
from plan_bench_runs import device_call, labels_in, read_run

SCHEMA = "vapr.checks-effect/1"
PROGRAM = "summarize_checks_effect"


def rows_of(folder, label):
    records, meta = read_run(PROGRAM, folder, label,
                             ("run", "env", "skipped", "success", "attempts", "planning_ms", "reason"))
    checks = meta.get("policies", {}).get("feasibility_checks", "?")
    groups = collections.defaultdict(list)
    for r in records:
        if r["skipped"] == "0":
            groups[(r["run"].split("/")[0], r["env"])].append(r)
    out = []
    for (run, env), rs in sorted(groups.items()):
        times = sorted(float(r["planning_ms"]) for r in rs)
        out.append({"label": label, "dataset": os.path.basename(meta.get("dataset", "?")), "device": meta.get("device", "?"),
                    "checks": "fp32" if checks == "fp32" else "quantized", "precision": run, "env": env,
                    "problems": len(rs), "success": sum(r["success"] == "1" for r in rs),
                    "attempts": sum(int(r["attempts"]) for r in rs), "median_ms": times[len(times) // 2],
                    "failures": dict(collections.Counter(r["reason"] for r in rs if r["success"] != "1"))})
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", required=True, help="folder of <label>.csv/.json from run_checks_effect.sh")
    ap.add_argument("--out", required=True, help="output folder")
    args = ap.parse_args()
    labels = labels_in(PROGRAM, args.runs)
    rows = [row for label in labels for row in rows_of(args.runs, label)]
    fp32 = {(r["dataset"], r["env"]): r for r in rows if r["precision"] == "fp32"}
    for r in rows:
        base = fp32.get((r["dataset"], r["env"]))
        r["fp32_success"] = base["success"] if base and r["precision"] != "fp32" else None
        r["fp32_attempts"] = base["attempts"] if base and r["precision"] != "fp32" else None
    measured = device_call(args.runs)
    command = "scripts/gpu/summarize_checks_effect.py " + " ".join(sys.argv[1:])
    lines = ["# Quantized feasibility checks: the shipped configurations planned under them", "",
             f"- made by: `{command}` from `{os.path.relpath(args.runs)}` (`scripts/gpu/run_checks_effect.sh`)",
             f"- measured: {measured[0].lstrip('# ')}; {measured[1] if len(measured) > 1 else ''}",
             f"- GPU: {rows[0]['device']}; default seeds, planner seed 1, `--no-kernel-timing`, first 100 problems "
             "per environment; success = the FP32 validator with the grasp-target rule",
             "- checks: `quantized` = the configuration applies to every read of the five tensors, the planner's own "
             "checks included (the default now); `fp32` = `--checks fp32`, how the committed search chose its answers",
             "- FP32 column: the FP32 run on the same problems (same dataset and environment); attempts: planner "
             "attempts summed over the problems", "",
             "| dataset | env | precision | checks | planned | success | FP32 success | attempts | FP32 attempts | "
             "median ms | failures |", "|---|---|---|---|---:|---:|---:|---:|---:|---:|---|"]
    for r in sorted(rows, key=lambda r: (r["dataset"], r["env"], r["precision"] == "fp32", r["precision"], r["checks"])):
        fails = "; ".join(f"{k}: {v}" for k, v in sorted(r["failures"].items())) or "none"
        lines.append(f"| {r['dataset']} | {r['env']} | {r['precision']} | {r['checks']} | {r['problems']} | "
                     f"{r['success']} | {'' if r['fp32_success'] is None else r['fp32_success']} | {r['attempts']} | "
                     f"{'' if r['fp32_attempts'] is None else r['fp32_attempts']} | {r['median_ms']:.1f} | {fails} |")
    write_atomically(os.path.join(args.out, "README.md"), "\n".join(lines) + "\n")
    write_atomically(os.path.join(args.out, "checks_effect.json"),
                     json.dumps({"schema": SCHEMA, "command": command, "measured": measured, "rows": rows}, indent=1) + "\n")
    for r in rows:
        if r["precision"] != "fp32":
            print(f"{r['dataset']:28s} {r['env']:24s} {r['precision']:24s} {r['checks']:9s} "
                  f"{r['success']}/{r['problems']} (FP32 {r['fp32_success']})")


if __name__ == "__main__":
    main()
