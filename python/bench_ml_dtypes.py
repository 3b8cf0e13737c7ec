#!/usr/bin/env python3
"""vapr.quantize against ml_dtypes round trips (x.astype(dtype).astype(float32)) on 10^7 FP32
values, one thread, median of 5 runs per format; prints a table and writes it as Markdown and
JSON when --out PREFIX is given. Inputs: normal values of scale 1 with a tail to 1e3 (seeded).
Usage: bench_ml_dtypes.py MODULE_DIR [--out PREFIX] [--values N]
"""
import argparse
import json
import os
import platform
import statistics
import sys
import time

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("module_dir")
parser.add_argument("--out")
parser.add_argument("--values", type=int, default=10_000_000)
args = parser.parse_args()
os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, args.module_dir)
import numpy as np  # noqa: E402
import ml_dtypes  # noqa: E402
import vapr  # noqa: E402

rng = np.random.default_rng(1)
x = (rng.standard_normal(args.values) * np.exp(rng.uniform(0, 7, args.values))).astype(np.float32)
cases = [("e4m3fn", ml_dtypes.float8_e4m3fn), ("e5m2", ml_dtypes.float8_e5m2), ("e2m3fn", ml_dtypes.float6_e2m3fn),
         ("e3m2fn", ml_dtypes.float6_e3m2fn), ("e2m1fn", ml_dtypes.float4_e2m1fn), ("fp16", np.float16)]


def median_seconds(fn, runs=5):
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.processor())
rows = []
for name, dtype in cases:
    ours = median_seconds(lambda: vapr.quantize(x, name))
    theirs = median_seconds(lambda: x.astype(dtype).astype(np.float32))
    rows.append({"format": name, "values": args.values, "vapr_s": ours, "ml_dtypes_s": theirs, "ratio": theirs / ours})
header = f"{args.values} values, one thread, median of 5 runs, {cpu}; numpy {np.__version__}, ml_dtypes {ml_dtypes.__version__}"
lines = [header, "", "| format | vapr.quantize (ms) | ml_dtypes round trip (ms) | ml_dtypes / vapr |", "|---|---|---|---|"]
for r in rows:
    lines.append(f"| {r['format']} | {1e3 * r['vapr_s']:.1f} | {1e3 * r['ml_dtypes_s']:.1f} | {r['ratio']:.2f}x |")
text = "\n".join(lines) + "\n"
print(text)
if args.out:
    command = "python/bench_ml_dtypes.py " + " ".join(sys.argv[1:])
    for path, content in [(args.out + ".md", f"# vapr.quantize against ml_dtypes\n\nCommand: `{command}`\n\n{text}"),
                          (args.out + ".json", json.dumps({"schema": "vapr.python-bench/1", "command": command, "machine": cpu, "rows": rows}, indent=1) + "\n")]:
        tmp = path + ".tmp"
        with open(tmp, "w") as f:
            f.write(content)
        os.replace(tmp, path)
