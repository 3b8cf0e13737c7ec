"""Reading the plan-bench runs that the GPU scripts bring back: LABEL.csv (one row per problem)
beside LABEL.json (settings, policies, device), as the report scripts tabulate them."""
import csv
import json
import os
import sys


def fail(program, message):
    """One line on stderr naming the program, exit 2 (bad input, as the vapr commands do)."""
    print(f"{program}: {message}", file=sys.stderr)
    sys.exit(2)


def labels_in(program, folder):
    """The LABEL of every LABEL.csv in `folder`, sorted; an error when there is none."""
    if not os.path.isdir(folder):
        fail(program, f"{folder}: not a folder")
    labels = sorted(f[:-4] for f in os.listdir(folder) if f.endswith(".csv"))
    if not labels:
        fail(program, f"{folder}: no <label>.csv files")
    return labels


def read_run(program, folder, label, columns):
    """(rows, meta) of one run; every name in `columns` must be a CSV column."""
    csv_path = os.path.join(folder, label + ".csv")
    try:
        with open(csv_path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
        with open(os.path.join(folder, label + ".json"), encoding="utf-8") as f:
            meta = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        fail(program, f"{label}: {e}")
    for key in columns:
        if rows and key not in rows[0]:
            fail(program, f"{csv_path}: column '{key}' missing")
    return rows, meta


def device_call(folder):
    """The first two lines of the call's summary.txt (when and on which GPU), as committed."""
    path = os.path.join(folder, "device_call_summary.txt")
    if not os.path.exists(path):
        return ["unknown", "unknown"]
    lines = open(path, encoding="utf-8").read().splitlines()
    return (lines + ["unknown", "unknown"])[:2]
