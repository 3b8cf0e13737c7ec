#!/usr/bin/env python3
"""Compare the evaluations two search state files hold for the same environments.

A configuration evaluated in both must have the same successes: the planner's result depends
only on the configuration, the problem and the seed, so a difference means a run (another GPU,
another binary) did not repeat. Prints the comparison as markdown; exit 1 on a difference,
2 on input that cannot be compared.

    scripts/gpu/compare_search_states.py REFERENCE.json OTHER.json [--out FILE.md]
"""
import argparse
import json
import sys

from atomic_write import write_atomically


def fail(message):
    print(f"compare_search_states: {message}", file=sys.stderr)
    sys.exit(2)


def load(path):
    try:
        with open(path) as f:
            state = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        fail(f"{path}: {e}")
    if state.get("schema") != "vapr.search-state/1":
        fail(f"{path}: field schema: expected vapr.search-state/1")
    out = {}
    for env, entry in state.get("environments", {}).items():
        runs = entry.get("runs", [])
        out[env] = ({e["config"]: e["successes"] for e in entry.get("evaluations", [])},
                    sorted({r.get("device", "?") for r in runs}))
    return out, state.get("settings", {})


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("reference")
    ap.add_argument("other")
    ap.add_argument("--out")
    a = ap.parse_args()
    ref, ref_settings = load(a.reference)
    other, other_settings = load(a.other)
    if ref_settings != other_settings:
        fail("the two states were made with different settings")
    lines = ["| env | configurations in both | same successes | different | reference devices | other devices |",
             "|---|---|---|---|---|---|"]
    differ = 0
    for env in sorted(set(ref) & set(other)):
        (r, rdev), (o, odev) = ref[env], other[env]
        both = sorted(set(r) & set(o))
        bad = [c for c in both if r[c] != o[c]]
        differ += len(bad)
        lines.append(f"| {env} | {len(both)} | {len(both) - len(bad)} | {len(bad)} | {', '.join(rdev)} | {', '.join(odev)} |")
        for c in bad[:10]:
            lines.append(f"|  | {c}: {r[c]} vs {o[c]} | | | | |")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if a.out:
        write_atomically(a.out, text)
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
