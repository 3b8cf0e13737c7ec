#!/usr/bin/env bash
# The VaPr search (issue 9) on the GPU machine, resumed from the committed state: plans only
# what reports/<gpu>/search_state.json does not hold yet, stops cleanly before SEARCH_BUDGET
# seconds (default 540), and returns search.tar.gz (reports, state, configs, log) in $OUT.
# Unpack it over reports/search/<gpu>/ (configs/ into configs/precision/search/) and commit;
# repeat until no environment is "incomplete".
#   LD_LIBRARY_PATH=$PWD/.gpu_bundle/lib VAPR_SHARED_DIR=$PWD/shared scripts/gpu/run_search.sh
set -uo pipefail
OUT=${OUT:-$PWD/search_out}
vapr=${VAPR_BIN:-.gpu_bundle/bin/vapr}
gpu_name=$(nvidia-smi --query-gpu=name --format=csv,noheader 2>/dev/null | head -1)
case "$gpu_name" in *H200*) tag=h200 ;; *) tag=h100 ;; esac
work=$(mktemp -d)/search
mkdir -p "$work"
[[ -f reports/search/$tag/search_state.json ]] && cp "reports/search/$tag/search_state.json" "$work/"
"$vapr" search --backend cuda --workers 8 --problems "${SEARCH_PROBLEMS:-20}" --evals "${SEARCH_EVALS:-200}" --seed 1 \
  --dataset "${DATASET:-shared/mbm/mb_set.json}" --out "$work" --config-out "$work/configs" \
  --time-limit "${SEARCH_BUDGET:-540}" > "$work/stdout.md" 2> "$work/search_log.txt"
echo "search: exit $? on $gpu_name"
tar -C "$(dirname "$work")" -czf "$OUT/search.tar.gz" search
head -14 "$work/stdout.md"
