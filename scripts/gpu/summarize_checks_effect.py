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
import csv
import json
import os
import sys
import tempfile

SCHEMA = "vapr.checks-effect/1"


def fail(message):
    print(f"summarize_checks_effect: {message}", file=sys.stderr)
    sys.exit(2)


def write_atomically(path, text):
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=os.path.basename(path) + ".tmp.")
    with os.fdopen(fd, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def rows_of(folder, label):
    path = os.path.join(folder, label + ".csv")
    meta_path = os.path.join(folder, label + ".json")
    try:
        with open(path, newline="", encoding="utf-8") as f:
            records = list(csv.DictReader(f))
        with open(meta_path, encoding="utf-8") as f:
            meta = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        fail(f"{label}: {e}")
    for key in ("run", "env", "skipped", "success", "attempts", "planning_ms", "reason"):
        if records and key not in records[0]:
            fail(f"{path}: column '{key}' missing")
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
    if not os.path.isdir(args.runs):
        fail(f"--runs {args.runs}: not a folder")
    labels = sorted(f[:-4] for f in os.listdir(args.runs) if f.endswith(".csv"))
    if not labels:
        fail(f"{args.runs}: no <label>.csv files")
    rows = [row for label in labels for row in rows_of(args.runs, label)]
    fp32 = {(r["dataset"], r["env"]): r for r in rows if r["precision"] == "fp32"}
    for r in rows:
        base = fp32.get((r["dataset"], r["env"]))
        r["fp32_success"] = base["success"] if base and r["precision"] != "fp32" else None
        r["fp32_attempts"] = base["attempts"] if base and r["precision"] != "fp32" else None
    call = os.path.join(args.runs, "device_call_summary.txt")
    measured = open(call).read().splitlines()[:2] if os.path.exists(call) else ["unknown", "unknown"]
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
