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
if [[ -d $src/configs ]]; then cp "$src"/configs/*.yaml configs/precision/search/ 2>/dev/null || true; fi
mv "$src/search_log.txt" "$dest/search_log_run$run.txt"
mv "$src/stdout.md" "$dest/search_run$run.md"
rm -rf "$src/configs"
cp "$src"/* "$dest/"
if command -v gnuplot >/dev/null; then
  (cd "$dest" && for gp in *_pareto.gp; do gnuplot "$gp"; done)
else
  echo "unpack_search: gnuplot not found; the Pareto PNGs were not redrawn" >&2
fi
echo "unpack_search: merged into $dest (run $run); review git status, then commit"
