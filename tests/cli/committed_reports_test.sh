#!/usr/bin/env bash
# The committed reports/simulate/ must be what the code computes from the committed traces: run
# `vapr simulate` (the main job's defaults) into a scratch folder and compare every CSV.
# Usage: committed_reports_test.sh VAPR SOURCE_DIR WORK_DIR
set -euo pipefail
vapr=$1 src=$2 work=$3
rm -rf "$work"
(cd "$src" && "$vapr" simulate --quiet --out "$work" > /dev/null)
status=0
for f in speedups.csv phases.csv kernels.csv tensor_sizes.csv tensor_sizes_sweep.csv; do
  if ! cmp -s "$work/$f" "$src/reports/simulate/$f"; then
    echo "reports/simulate/$f differs from what vapr simulate computes now:"
    diff "$src/reports/simulate/$f" "$work/$f" | head -5
    status=1
  fi
done
if ((status)); then
  echo "regenerate it: vapr simulate --out reports/simulate (and commit it with the change that moved it)"
else
  echo "reports/simulate: 5 CSVs equal to a fresh vapr simulate"
fi
exit $status
