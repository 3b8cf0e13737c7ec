#!/usr/bin/env bash
# Merge what scripts/gpu/run_search.sh returned (search.tar.gz) into the repository: the
# reports and state into reports/search/<gpu>/, the best configurations into
# configs/precision/search/, the run's log and summary kept under a run number, and the
# Pareto plots redrawn with gnuplot (when installed).
#   scripts/gpu/unpack_search.sh PATH/search.tar.gz [h100|h200] RUN_NUMBER
set -euo pipefail
cd "$(dirname "$0")/../.."
tarball=${1:?usage: unpack_search.sh PATH/search.tar.gz [h100|h200] RUN_NUMBER}
tag=${2:-h100}
run=${3:?usage: unpack_search.sh PATH/search.tar.gz [h100|h200] RUN_NUMBER}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
tar -C "$tmp" -xzf "$tarball"
src=$tmp/search
[[ -f $src/search_state.json ]] || { echo "unpack_search: $tarball holds no search/search_state.json" >&2; exit 1; }
dest=reports/search/$tag
mkdir -p "$dest" configs/precision/search
# One folder per NSGA-II budget: search/ (200 evaluations, the shipped configurations) and
# search/evals<N>/ (configurations kept beside that report).
merge() {  # merge FROM TO CONFIG_DIR
  local from=$1 to=$2 configs=$3
  mkdir -p "$to" "$configs"
  if [[ -d $from/configs ]]; then cp "$from"/configs/*.yaml "$configs/" 2>/dev/null || true; rm -rf "$from/configs"; fi
  if [[ -f $from/search_log.txt ]]; then mv "$from/search_log.txt" "$to/search_log_run$run.txt"; fi
  if [[ -f $from/stdout.md ]]; then mv "$from/stdout.md" "$to/search_run$run.md"; fi
  find "$from" -maxdepth 1 -type f -exec cp {} "$to/" \;
  if command -v gnuplot >/dev/null; then
    (cd "$to" && for gp in *_pareto.gp; do if [[ -f $gp ]]; then gnuplot "$gp"; fi; done)
  else
    echo "unpack_search: gnuplot not found; the Pareto PNGs were not redrawn" >&2
  fi
}
for sub in "$src"/evals*/; do
  [[ -d $sub ]] || continue
  name=$(basename "$sub")
  merge "$sub" "$dest/$name" "$dest/$name/configs"
  rm -rf "$sub"
done
if [[ -d $src/recheck ]]; then
  # The environment searched again from an empty state, compared with the committed state.
  rm -rf "$src/recheck/configs"
  mkdir -p "$dest/recheck_run$run"
  cp "$src"/recheck/* "$dest/recheck_run$run/"
  rm -rf "$src/recheck"
  python3 scripts/gpu/compare_search_states.py "$dest/search_state.json" "$dest/recheck_run$run/search_state.json" \
    --out "$dest/recheck_run$run/compare.md" || echo "unpack_search: the recheck differs from the state, or could not be compared (see above)" >&2
fi
if [[ -d $src/holdout ]]; then
  mkdir -p "$dest/holdout"
  cp "$src"/holdout/* "$dest/holdout/"
  rm -rf "$src/holdout"
  python3 scripts/gpu/summarize_holdout.py "$dest/holdout" > /dev/null
fi
merge "$src" "$dest" configs/precision/search
echo "unpack_search: merged into $dest (run $run); review git status, then commit"
