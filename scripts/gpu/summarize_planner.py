#!/usr/bin/env python3
"""Markdown summary of scripts/gpu/run_planner_checks.sh's results folder (argument 1):
the GPU, the test verdicts with their recorded figures, and kernel time / bandwidth tables."""
import json, os, sys

out = sys.argv[1]
def load(name):
    try:
        with open(os.path.join(out, name)) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None

print("# Planner GPU checks\n")
try:
    gpu = open(os.path.join(out, "gpu.txt")).read().strip().splitlines()
    print("GPU (nvidia-smi): `" + (gpu[1] if len(gpu) > 1 else " ".join(gpu)) + "`\n")
except OSError:
    print("GPU: unknown\n")

for name in ("planner_cpu_tests.json", "planner_cuda_tests.json"):
    doc = load(name)
    if doc is None:
        print(f"{name}: missing\n"); continue
    print(f"## {name}: {doc.get('tests', 0)} tests, {doc.get('failures', 0)} failures, {doc.get('disabled', 0)} disabled\n")
    print("| test | result | figures |\n|---|---|---|")
    for suite in doc.get("testsuites", []):
        for t in suite.get("testsuite", []):
            res = "FAILED" if t.get("failures") else ("SKIPPED" if t.get("result") == "SKIPPED" else "ok")
            skip = {"name", "file", "line", "status", "result", "timestamp", "time", "classname", "failures", "value_param", "type_param"}
            figs = ", ".join(f"{k}={v}" for k, v in t.items() if k not in skip)
            print(f"| {suite['name']}.{t['name']} | {res} | {figs[:300]} |")
    print()

bench = load("planner_kernels_bench.json")
if bench:
    rows = {}
    copy = None
    for b in bench.get("benchmarks", []):
        name = b["name"].replace("/min_time:0.050", "").replace("/manual_time", "")
        if name.startswith("copy_bandwidth"):
            copy = b.get("bandwidth", 0) / 1e9
            continue
        phase, kernel, prec, shape = name.split("/")
        rows.setdefault((phase, kernel, shape), {})[prec] = (b["real_time"], b.get("bandwidth", 0) / 1e9, b.get("bytes", 0))
    ctx = bench.get("context", {})
    print(f"## Kernel times (us per launch) and achieved bandwidth (GB/s); device copy bandwidth {copy or 0:.0f} GB/s\n")
    precs = ["fp32", "fake_e4m3", "fp16_storage", "fp8_e4m3_storage"]
    print("| phase | kernel | shape | " + " | ".join(f"{p} us (GB/s)" for p in precs) + " | fp32 MB |")
    print("|---|---|---|" + "---|" * (len(precs) + 1))
    def key(k):
        return (k[0], k[1], int(k[2][1:].split("x")[0]))
    for k in sorted(rows, key=key):
        r = rows[k]
        cells = [f"{r[p][0]:.1f} ({r[p][1]:.0f})" if p in r else "-" for p in precs]
        mb = r.get("fp32", (0, 0, 0))[2] / 1e6
        print(f"| {k[0]} | {k[1]} | {k[2]} | " + " | ".join(cells) + f" | {mb:.2f} |")
