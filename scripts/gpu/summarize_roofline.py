#!/usr/bin/env python3
"""A roofline per planner kernel from the ncu CSVs of scripts/gpu/run_baseline_measurements.sh.

For every (seed setting, kernel) it reports launches, the median duration, grid and block, the
achieved DRAM and L2 throughput and the SM issue utilisation (each as % of peak, medians over
the kernel's launches), occupancy, and a regime by a rule fixed before looking at the data:

  memory-bound   max(DRAM %, L2 %) >= 60
  compute-bound  SM issue %        >= 60   (and not memory-bound)
  latency-bound  otherwise: neither the memory system nor the issue slots are near their peak,
                 so the kernel waits on dependent latency (too little parallel work in flight,
                 a grid below one wave, serial loops).

  summarize_roofline.py --ncu-dir traces/h100_roofline --out reports/roofline/h100 [--gnuplot]

Writes OUT/roofline.md, roofline.csv, roofline.json (schema vapr.roofline/1) and, with gnuplot
on PATH, roofline.png (horizontal bars of the three utilisations per kernel, default and large
seeds). Every number comes from the CSVs; the command, the ncu version and the GPU are recorded.
"""
import argparse
import csv
import gzip
import io
import json
import os
import re
import shutil
import statistics
import subprocess
import sys

from atomic_write import write_atomically

SCHEMA = "vapr.roofline/1"
MEMORY_BOUND_PCT = 60.0
COMPUTE_BOUND_PCT = 60.0
METRICS = {
    "gpu__time_duration.sum": "time_ns",
    "dram__throughput.avg.pct_of_peak_sustained_elapsed": "dram_pct",
    "lts__throughput.avg.pct_of_peak_sustained_elapsed": "l2_pct",
    "sm__inst_issued.avg.pct_of_peak_sustained_active": "issue_pct",
    "sm__throughput.avg.pct_of_peak_sustained_elapsed": "sm_pct",
    "sm__warps_active.avg.pct_of_peak_sustained_active": "occupancy_pct",
    "dram__bytes_read.sum": "dram_read_bytes",
    "dram__bytes_write.sum": "dram_write_bytes",
    "lts__t_bytes.sum": "l2_bytes",
    "lts__t_sector_hit_rate.pct": "l2_hit_pct",
    "launch__waves_per_multiprocessor": "waves",
    "launch__registers_per_thread": "registers",
}
FILE_PATTERN = re.compile(r"ncu_(?P<storage>\w+?)_(?P<seeds>default|large)_skip(?P<skip>\d+)\.csv(\.gz)?$")


def fail(message):
    print(f"summarize_roofline: {message}", file=sys.stderr)
    sys.exit(2)


def read_csv(path):
    """The CSV rows of one ncu --csv log (ncu writes warnings before the header)."""
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt", encoding="utf-8") as f:
        lines = f.read().splitlines()
    start = next((i for i, line in enumerate(lines) if line.startswith('"ID"')), None)
    if start is None:
        fail(f"{path}: no ncu CSV header (a line starting with \"ID\")")
    rows = list(csv.DictReader(io.StringIO("\n".join(lines[start:]))))
    for key in ("ID", "Kernel Name", "Metric Name", "Metric Value", "Grid Size", "Block Size"):
        if rows and key not in rows[0]:
            fail(f"{path}: column '{key}' missing")
    return rows


def number(text, where):
    try:
        return float(text.replace(",", ""))
    except ValueError:
        fail(f"{where}: metric value '{text}' is not a number")


def short_kernel(name):
    """'motion::<unnamed>::candidates_kernel(motion::LbfgsView, ...)' -> 'candidates_kernel'."""
    base = name.split("(")[0]
    base = re.sub(r"<[^<>]*>", "", base) if "<" in base and "::" not in base.split("<")[-1] else base
    return base.split("::")[-1].strip() or name


def launches_of(path):
    """One dict per profiled launch: kernel, grid, block and the metrics."""
    per_id = {}
    for row in read_csv(path):
        launch = per_id.setdefault(row["ID"], {"kernel": short_kernel(row["Kernel Name"]),
                                               "grid": row["Grid Size"], "block": row["Block Size"]})
        field = METRICS.get(row["Metric Name"])
        if field:
            launch[field] = number(row["Metric Value"], f"{path}: launch {row['ID']} {row['Metric Name']}")
    return list(per_id.values())


def regime(dram_pct, l2_pct, issue_pct):
    if max(dram_pct, l2_pct) >= MEMORY_BOUND_PCT:
        return "memory"
    if issue_pct >= COMPUTE_BOUND_PCT:
        return "compute"
    return "latency"


def median(values):
    return statistics.median(values) if values else float("nan")


def summarize(files):
    groups = {}
    for path in files:
        m = FILE_PATTERN.search(os.path.basename(path))
        if not m:
            fail(f"{path}: name is not ncu_<storage>_<default|large>_skip<N>.csv[.gz]")
        for launch in launches_of(path):
            # One row per launch shape: IK and trajectory optimisation call the same kernels on
            # batches of different sizes, and their regimes differ.
            key = (m["storage"], m["seeds"], launch["kernel"], launch["grid"])
            launch["window"] = int(m["skip"])
            groups.setdefault(key, []).append(launch)
    rows = []
    for (storage, seeds, kernel, grid), launches in sorted(groups.items()):
        def med(field):
            return median([l[field] for l in launches if field in l])
        total_ns = sum(l.get("time_ns", 0.0) for l in launches)
        row = {
            "storage": storage, "seeds": seeds, "kernel": kernel, "launches": len(launches),
            "grid": grid, "block": sorted({l["block"] for l in launches}),
            "launch_skip": sorted({l["window"] for l in launches}),
            "median_us": med("time_ns") / 1000.0, "total_us": total_ns / 1000.0,
            "dram_pct": med("dram_pct"), "l2_pct": med("l2_pct"), "issue_pct": med("issue_pct"),
            "sm_pct": med("sm_pct"), "occupancy_pct": med("occupancy_pct"), "waves": med("waves"),
            "l2_hit_pct": med("l2_hit_pct"),
            "dram_bytes": med("dram_read_bytes") + med("dram_write_bytes"), "l2_bytes": med("l2_bytes"),
        }
        row["regime"] = regime(row["dram_pct"], row["l2_pct"], row["issue_pct"])
        rows.append(row)
    return rows


def markdown(rows, meta):
    out = [f"# Planner kernels on the {meta['gpu']}: roofline baseline", "",
           f"- made by: `{meta['command']}`",
           f"- from: `{meta['ncu_dir']}` ({', '.join(meta['files'])}), {meta['ncu_version']}",
           f"- measured: {meta['measured']}",
           "- each row: median over the kernel's profiled launches (ncu replays every launch; L2 not flushed, "
           "clocks not locked); utilisations are % of the GPU's sustained peak",
           f"- regime rule (fixed in advance): memory-bound if max(DRAM %, L2 %) >= {MEMORY_BOUND_PCT:.0f}, "
           f"compute-bound if SM issue % >= {COMPUTE_BOUND_PCT:.0f}, otherwise latency-bound", ""]
    for seeds in ("default", "large"):
        sel = [r for r in rows if r["seeds"] == seeds]
        if not sel:
            continue
        counts = {k: sum(1 for r in sel if r["regime"] == k) for k in ("memory", "compute", "latency")}
        # (kernel, launch shape) rows
        time = {k: sum(r["total_us"] for r in sel if r["regime"] == k) for k in counts}
        total = sum(time.values()) or 1.0
        out += [f"## {seeds} seeds", "",
                "Profiled kernel time by regime: " + ", ".join(
                    f"{k} {counts[k]} kernel shapes / {100 * time[k] / total:.1f}%" for k in counts), "",
                "| kernel | launches | grid | median us | DRAM % | L2 % | SM issue % | occupancy % | waves | "
                "L2 hit % | regime |", "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---|"]
        for r in sorted(sel, key=lambda r: -r["total_us"]):
            out.append(f"| {r['kernel']} | {r['launches']} | {r['grid']} | {r['median_us']:.2f} | {r['dram_pct']:.1f} | "
                       f"{r['l2_pct']:.1f} | {r['issue_pct']:.1f} | {r['occupancy_pct']:.1f} | {r['waves']:.2f} | "
                       f"{r['l2_hit_pct']:.1f} | {r['regime']} |")
        out.append("")
    return "\n".join(out) + "\n"


def plot(rows, out_dir):
    """Horizontal bars, one panel per seed setting: DRAM, L2 and SM issue % for each kernel shape."""
    gnuplot = shutil.which("gnuplot")
    if not gnuplot:
        return "gnuplot not found on PATH: no roofline.png"
    panels = [(seeds, sorted((r for r in rows if r["seeds"] == seeds), key=lambda r: r["total_us"]))
              for seeds in ("default", "large")]
    panels = [(seeds, sel) for seeds, sel in panels if sel]
    height = 160 + 18 * max(len(sel) for _, sel in panels)
    lines = [f'set terminal pngcairo size {700 * len(panels)},{height} font ",9"',
             f'set output "{os.path.join(out_dir, "roofline.png")}"',
             f"set multiplot layout 1,{len(panels)} title "
             '"Planner kernels on the GPU: achieved % of peak (median over launches; longest total time on top)"',
             "set style fill solid 0.85 border -1", "set xrange [0:100]", "set grid xtics",
             'set xlabel "% of peak"', "set key bottom right box opaque"]
    for seeds, sel in panels:
        dat = os.path.join(out_dir, f"roofline_{seeds}.dat")
        with open(dat, "w", encoding="utf-8") as f:
            f.write("# y dram_pct l2_pct issue_pct label\n")
            for i, r in enumerate(sel):
                label = f"{r['kernel']} {r['grid'].replace(', 1, 1)', ')')}"
                f.write(f'{i} {r["dram_pct"]:.2f} {r["l2_pct"]:.2f} {r["issue_pct"]:.2f} "{label}"\n')
        lines += [f'set title "{seeds} seeds"', f"set yrange [-1:{len(sel)}]", "set ytics noenhanced",
                  f"set arrow 1 from {MEMORY_BOUND_PCT},graph 0 to {MEMORY_BOUND_PCT},graph 1 nohead dt 2 lc rgb '#aa0000'",
                  f'plot "{dat}" using (0):($1+0.27):(0):2:($1+0.18):($1+0.36):ytic(5) with boxxyerror title "DRAM", '
                  f'"" using (0):($1):(0):3:($1-0.09):($1+0.09) with boxxyerror title "L2", '
                  f'"" using (0):($1-0.27):(0):4:($1-0.36):($1-0.18) with boxxyerror title "SM issue"']
    lines.append("unset multiplot")
    result = subprocess.run([gnuplot], input="\n".join(lines) + "\n", text=True, capture_output=True)
    if result.returncode != 0:
        return f"gnuplot failed: {result.stderr.strip()[:300]}"
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--ncu-dir", required=True, help="folder with ncu_<storage>_<seeds>_skip<N>.csv[.gz]")
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--gnuplot", action="store_true", help="also draw roofline.png")
    args = ap.parse_args()
    if not os.path.isdir(args.ncu_dir):
        fail(f"--ncu-dir {args.ncu_dir}: not a folder")
    files = sorted(os.path.join(args.ncu_dir, f) for f in os.listdir(args.ncu_dir) if FILE_PATTERN.search(f))
    if not files:
        fail(f"{args.ncu_dir}: no ncu_<storage>_<seeds>_skip<N>.csv[.gz] files")
    rows = summarize(files)
    version_file = os.path.join(args.ncu_dir, "ncu_version.txt")
    version = open(version_file).read().strip().splitlines()[-1] if os.path.exists(version_file) else "ncu version unknown"
    summary_file = os.path.join(args.ncu_dir, "device_call_summary.txt")
    measured, gpu = "unknown", "GPU unknown"
    if os.path.exists(summary_file):
        lines = open(summary_file).read().splitlines()
        measured = lines[0].lstrip("# ") if lines else measured
        gpu = lines[1].split(",")[0] if len(lines) > 1 else gpu
    meta = {"schema": SCHEMA, "gpu": gpu, "measured": measured, "ncu_version": version,
            "ncu_dir": os.path.relpath(args.ncu_dir), "files": [os.path.basename(f) for f in files],
            "command": "scripts/gpu/summarize_roofline.py " + " ".join(sys.argv[1:]),
            "rule": {"memory_bound_pct": MEMORY_BOUND_PCT, "compute_bound_pct": COMPUTE_BOUND_PCT}}
    write_atomically(os.path.join(args.out, "roofline.md"), markdown(rows, meta))
    write_atomically(os.path.join(args.out, "roofline.json"), json.dumps({**meta, "kernels": rows}, indent=1) + "\n")
    fields = ["storage", "seeds", "kernel", "grid", "launches", "median_us", "total_us", "dram_pct", "l2_pct", "issue_pct",
              "sm_pct", "occupancy_pct", "waves", "l2_hit_pct", "dram_bytes", "l2_bytes", "regime"]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=fields, extrasaction="ignore")
    w.writeheader()
    w.writerows(rows)
    write_atomically(os.path.join(args.out, "roofline.csv"), buf.getvalue())
    if args.gnuplot:
        note = plot(rows, args.out)
        if note:
            print(f"summarize_roofline: {note}", file=sys.stderr)
    for seeds in ("default", "large"):
        sel = [r for r in rows if r["seeds"] == seeds]
        if sel:
            print(f"{seeds}: " + ", ".join(f"{k} {sum(1 for r in sel if r['regime'] == k)}"
                                           for k in ("memory", "compute", "latency")) + f" of {len(sel)} kernel shapes")


if __name__ == "__main__":
    main()
