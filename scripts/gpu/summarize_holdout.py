#!/usr/bin/env python3
"""Tabulate the held-out check of the search's answers (scripts/gpu/run_search_holdout.sh).

Reads DIR/<env>.csv (plan-bench rows of FP32 and of the env's best configuration, problems
0..99) and writes DIR/holdout.md and DIR/holdout.json: per environment the successes on the
search's problems (index < SEARCH_PROBLEMS) and on the held-out rest, FP32 against the
configuration, and the problems where exactly one of them failed.

    scripts/gpu/summarize_holdout.py DIR [--search-problems 20] [--gpu NAME]
(the GPU defaults to the device plan-bench wrote in DIR/<env>.json)
"""
import argparse
import csv
import json
import os
import sys

from atomic_write import write_atomically


def read_runs(path):
    """{run name: {problem index: (counted, success)}} from one plan-bench CSV (skipped problems
    are not counted; a problem the planner found no trajectory for counts as a failure)."""
    runs = {}
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        for field in ("run", "index", "skipped", "success"):
            if field not in (reader.fieldnames or []):
                sys.exit(f"summarize_holdout: {path}: column '{field}' missing")
        for line, row in enumerate(reader, start=2):
            try:
                runs.setdefault(row["run"], {})[int(row["index"])] = (row["skipped"] != "1", row["success"] == "1")
            except ValueError:
                sys.exit(f"summarize_holdout: {path}:{line}: index '{row['index']}' is not an integer")
    return runs


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--search-problems", type=int, default=20)
    ap.add_argument("--gpu", default="", help="default: the device named in DIR/<env>.json")
    a = ap.parse_args()
    envs = sorted(f[:-4] for f in os.listdir(a.dir) if f.endswith(".csv"))
    if not envs:
        sys.exit(f"summarize_holdout: {a.dir}: no <env>.csv files")
    if not a.gpu:  # the device plan-bench names in its JSON
        devices = set()
        for env in envs:
            try:
                with open(os.path.join(a.dir, env + ".json")) as f:
                    devices.add(json.load(f).get("device", "").removeprefix("cuda:"))
            except (OSError, json.JSONDecodeError):
                pass
        a.gpu = ", ".join(sorted(d for d in devices if d))
    rows = []
    for env in envs:
        runs = read_runs(os.path.join(a.dir, env + ".csv"))
        fp32 = next((r for n, r in runs.items() if n.startswith("fp32/")), None)
        others = [r for n, r in runs.items() if not n.startswith("fp32/")]
        if fp32 is None or len(others) != 1:
            sys.exit(f"summarize_holdout: {a.dir}/{env}.csv: needs an fp32 run and one configuration's run")
        config = others[0]
        both = sorted(i for i in fp32 if i in config and fp32[i][0] and config[i][0])
        def count(run, part):
            return sum(1 for i in part if run[i][1])
        search = [i for i in both if i < a.search_problems]
        held = [i for i in both if i >= a.search_problems]
        rows.append({
            "env": env,
            "search_problems": len(search), "fp32_search": count(fp32, search), "config_search": count(config, search),
            "heldout_problems": len(held), "fp32_heldout": count(fp32, held), "config_heldout": count(config, held),
            "config_only_failed": [i for i in both if fp32[i][1] and not config[i][1]],
            "fp32_only_failed": [i for i in both if config[i][1] and not fp32[i][1]],
        })
    md = [f"# Held-out check of the search's answers{' on ' + a.gpu if a.gpu else ''}", "",
          f"Each environment's best configuration (found on problems 0-{a.search_problems - 1}) and FP32, planned "
          "in one `vapr plan-bench` run on the first 100 problems of the environment (planner seed 1, default "
          "seeds: the search's settings). Successes with the grasp-target rule.", "",
          "| env | search problems: FP32 | config | held-out problems | FP32 | config | failed only with the config | failed only in FP32 |",
          "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['env']} | {r['fp32_search']}/{r['search_problems']} | {r['config_search']}/{r['search_problems']} "
                  f"| {r['heldout_problems']} | {r['fp32_heldout']}/{r['heldout_problems']} "
                  f"| {r['config_heldout']}/{r['heldout_problems']} "
                  f"| {', '.join(map(str, r['config_only_failed'])) or '-'} | {', '.join(map(str, r['fp32_only_failed'])) or '-'} |")
    tot = {k: sum(r[k] for r in rows) for k in ("fp32_heldout", "config_heldout", "heldout_problems")}
    n = max(tot["heldout_problems"], 1)
    md += ["", f"Held-out total: FP32 {tot['fp32_heldout']}/{tot['heldout_problems']} "
               f"({100 * tot['fp32_heldout'] / n:.1f}%), the searched configurations "
               f"{tot['config_heldout']}/{tot['heldout_problems']} ({100 * tot['config_heldout'] / n:.1f}%). "
               "Skipped problems are not counted; a problem without a trajectory counts as a failure.", ""]
    write_atomically(os.path.join(a.dir, "holdout.md"), "\n".join(md))
    write_atomically(os.path.join(a.dir, "holdout.json"),
                     json.dumps({"schema": "vapr.search-holdout/1", "gpu": a.gpu, "search_problems": a.search_problems,
                                 "environments": rows, "totals": tot}, indent=1) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
