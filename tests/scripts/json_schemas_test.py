#!/usr/bin/env python3
"""Report JSON against docs/schemas/: every committed output with a vapr.* schema tag validates
against docs/schemas/<tag>.schema.json (and every tag has one), and so do fresh outputs of the
commands: `vapr simulate` and `vapr simulate --emulated` on the committed traces, a tiny CPU
`vapr plan-bench` with a trace, and the fit of `vapr validate-slices` on synthetic slices.
Usage: json_schemas_test.py REPO VAPR WORK_DIR
"""
import gzip
import json
import os
import shutil
import subprocess
import sys

import jsonschema

repo, vapr, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
schemas = {}
for name in sorted(n for n in os.listdir(os.path.join(repo, "docs", "schemas")) if n.endswith(".schema.json")):
    s = json.load(open(os.path.join(repo, "docs", "schemas", name)))
    jsonschema.Draft202012Validator.check_schema(s)
    schemas[s["title"]] = jsonschema.Draft202012Validator(s)
failures = []


def validate(path):
    doc = json.load(gzip.open(path) if path.endswith(".gz") else open(path))
    if not isinstance(doc, dict) or not str(doc.get("schema", "")).startswith("vapr."):
        return False
    tag = doc["schema"]
    if tag not in schemas:
        failures.append(f"{path}: no docs/schemas file for {tag}")
        return True
    errors = sorted(schemas[tag].iter_errors(doc), key=lambda e: list(e.path))
    for e in errors[:3]:
        failures.append(f"{path}: {'/'.join(map(str, e.path))}: {e.message[:200]}")
    return True


committed = subprocess.check_output(["git", "ls-files", "*.json", "*.json.gz"], cwd=repo, text=True).split()
count = sum(validate(os.path.join(repo, f)) for f in committed if not f.startswith(("data/", "tests/", "docs/")))
print(f"committed: {count} tagged outputs checked")


def run(*args):
    subprocess.run([vapr, *args], check=True, cwd=repo, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


run("simulate", "--quiet", "--out", os.path.join(work, "simulate"))
run("simulate", "--quiet", "--device", "h100_sxm5_80gb", "--emulated", "traces/cpu_emulated", "--out", os.path.join(work, "emulated"))
run("plan-bench", "--dataset", "data/mbm/mb_set.json", "--backend", "cpu", "--envs", "box_panda", "--problems", "1",
    "--ik-seeds", "16", "--to-seeds", "2", "--ik-iterations", "5", "--to-iterations", "5", "--quiet",
    "--formats", "json", "--trace-dir", os.path.join(work, "traces"), "--out", os.path.join(work, "bench"))
# Synthetic MPS slices: one kernel, FP32, two environments, whole GPU and three slices.
for sms in (132, 66, 32, 8):
    for env in ("a", "b"):
        d = os.path.join(work, "slices", f"mps{sms}", "trial1")
        os.makedirs(d, exist_ok=True)
        trace = {"schema": "vapr.trace/1", "source": {"storage": "fp32", "env": env, "seeds": "default", "sms": str(sms),
                                                      "gpu": "NVIDIA H100 80GB HBM3"},
                 "invocations": [{"kernel": "k", "phase": "ik", "attempt": 0, "iteration": 0, "grid": [200, 1, 1],
                                  "block": [128, 1, 1], "time_us": 2 + 10 * max(1, 0.5 * 132 / min(200, sms)), "tensors": []}]}
        json.dump(trace, open(os.path.join(d, f"{env}_default_fp32.trace.json"), "w"))
run("validate-slices", os.path.join(work, "slices"), "--test-env", "b", "--out", os.path.join(work, "slices_out"))
fresh = [os.path.join(work, "simulate", "simulate.json"), os.path.join(work, "emulated", "emulated.json"),
         os.path.join(work, "bench.json"), os.path.join(work, "traces", "box_panda_default_fp32.trace.json"),
         os.path.join(work, "slices_out", "fit.json")]
for f in fresh:
    if not validate(f):
        failures.append(f"{f}: no vapr.* schema tag")
print(f"fresh: {len(fresh)} outputs checked")
for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
