#!/usr/bin/env bash
# The search over 1, 2, 4 and 8 GPUs of one host (MPI issue, item 5), for a multi-GPU kind
# (nvidia-h100-x2/x4/x8): one rank per GPU (a rank's CUDA backend takes device
# local-rank % GPUs), the same environment, problems, NSGA-II budget and seed at every count, each
# from an empty state. Every count's state file is compared with the one-GPU run's (same
# configurations, same successes), and the summary gets evaluations/s per GPU count with the
# speedup and scaling efficiency against one GPU.
# Needs .gpu_bundle and .gpu_openmpi unpacked in the repository root (bundle_openmpi.sh).
# Settings (environment): ENV (box_panda), PROBLEMS (20), EVALS (64), POPULATION (16), WORKERS per
# rank (8), COUNTS (the GPU counts to run, default 1 2 4 8 up to the GPUs present), BACKEND (cuda;
# cpu checks the script on a machine without GPUs), BUDGET (540 s: no count starts after it).
# $OUT gets <tag>_mpi_scaling/ (per count: the search folder and log; the comparisons) and
# summary.txt, with scaling.md and scaling.json (schema vapr.mpi-scaling/1) beside them.
set -uo pipefail
OUT=${OUT:-$PWD/mpi_scaling_out}
vapr=${VAPR_BIN:-.gpu_bundle/bin/vapr}
budget=${BUDGET:-540}
backend=${BACKEND:-cuda}
source "$(dirname "$0")/common.sh"
work=$OUT/${tag}_mpi_scaling
mkdir -p "$work"
start_summary run_mpi_scaling.sh
[[ -d .gpu_openmpi ]] && use_carried_openmpi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
gpus=$(nvidia-smi --query-gpu=name --format=csv,noheader 2>/dev/null | wc -l)
counts=${COUNTS:-}
if [[ -z $counts ]]; then
  for n in 1 2 4 8; do (( n == 1 || n <= gpus )) && counts+=" $n"; done
fi
echo "GPUs present: $gpus; counts:$counts; backend $backend" >> "$summary"
search=(search --backend "$backend" --workers "${WORKERS:-8}" --env "${ENV:-box_panda}" --problems "${PROBLEMS:-20}"
        --evals "${EVALS:-64}" --population "${POPULATION:-16}" --dataset data/mbm/mb_set.json --max-extra-work -1 --quiet)
for n in $counts; do
  if (( $(elapsed) > budget )); then echo "np$n: not run (budget)" >> "$summary"; continue; fi
  step "np$n" mpirun -np "$n" --oversubscribe "$vapr" "${search[@]}" --out "$work/np$n"
  rm -f "$work/np$n/search_state.json.lock"
  if (( n > 1 )) && [[ -f $work/np1/search_state.json && -f $work/np$n/search_state.json ]]; then
    python3 "$(dirname "$0")/compare_search_states.py" "$work/np1/search_state.json" "$work/np$n/search_state.json" \
      --out "$work/np1_vs_np$n.md" > /dev/null
    echo "np$n against np1: exit $? ($work/np1_vs_np$n.md)" >> "$summary"
  fi
done
python3 - "$work" "${ENV:-box_panda}" "$gpu_name" "$counts" <<'PY' >> "$summary"
import json, os, sys
work, env, gpu, counts = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4].split()
rows = []
for n in map(int, counts):
    try:
        j = json.load(open(f"{work}/np{n}/{env}.json"))
    except (OSError, ValueError):
        continue
    e = j["evaluations"]
    rows.append({"gpus": n, "evaluations": e.get("new"), "evaluations_per_s": e["evaluations_per_s"],
                 "answer": j["best"]["config"]})
base = next((r["evaluations_per_s"] for r in rows if r["gpus"] == 1), None)
for r in rows:
    r["speedup"] = r["evaluations_per_s"] / base if base else None
    r["efficiency"] = r["speedup"] / r["gpus"] if base else None
doc = {"schema": "vapr.mpi-scaling/1", "gpu": gpu, "env": env, "runs": rows}
tmp = f"{work}/scaling.json.tmp"
with open(tmp, "w") as f:
    json.dump(doc, f, indent=1)
os.replace(tmp, f"{work}/scaling.json")
lines = [f"# Search scaling over GPUs ({gpu}, {env})", "",
         "| GPUs | evaluations/s | speedup | efficiency | answer |", "|---:|---:|---:|---:|---|"]
for r in rows:
    fmt = lambda v: "n/a" if v is None else f"{v:.2f}"
    lines.append(f"| {r['gpus']} | {r['evaluations_per_s']:.2f} | {fmt(r['speedup'])} | {fmt(r['efficiency'])} | {r['answer']} |")
tmp = f"{work}/scaling.md.tmp"
open(tmp, "w").write("\n".join(lines) + "\n")
os.replace(tmp, f"{work}/scaling.md")
print("\n".join(lines))
PY
echo "total $(elapsed) s" >> "$summary"
cat "$summary"
