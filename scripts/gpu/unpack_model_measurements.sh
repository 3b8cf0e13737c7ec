#!/usr/bin/env bash
# Here, after a run_model_measurements.sh call: unpacks its measurements.tar.gz into traces/ and
# derives every report from them with the committed tools.
#   scripts/gpu/unpack_model_measurements.sh FILES_AT
# Writes: traces/<gpu>_model/ (gzipped traces), reports/emulated/<gpu>/ (emulated estimates and
# the CPU-vs-GPU sequence comparison), reports/validation/slices/ (fit.json, which
# `vapr simulate` then reads), reports/simulate/ (regenerated with the fit) and
# reports/validation/sweep/ (validate-model on the batch sweep).
set -euo pipefail
cd "$(dirname "$0")/../.."
from=$1
vapr=build/cli/vapr
tar -C traces -xzf "$from/measurements.tar.gz"
model=$(ls -d traces/*_model | head -1)
tag=$(basename "$model" _model)
cp "$from/summary.txt" "$model/summary.txt"
mkdir -p reports/emulated/"$tag"
{
  echo "# CPU backend against the GPU: the same kernel sequence?"
  echo
  for gpu in "$model"/sequence/*.trace.json.gz; do
    name=$(basename "$gpu" .gz)
    cpu=traces/cpu_emulated/$name.gz
    [[ -f $cpu ]] || continue
    echo "- \`$name\`: $($vapr trace compare "$cpu" "$gpu" || true)"
  done
} > reports/emulated/"$tag"/sequence_compare.md
$vapr simulate --emulated "$model/sequence" --quiet --out /tmp/vapr_emulated_"$tag" > /dev/null
cp /tmp/vapr_emulated_"$tag"/emulated.* reports/emulated/"$tag"/
$vapr validate-slices "$model" --out reports/validation/slices > /dev/null  # the profile the traces name
$vapr simulate --quiet --out reports/simulate > /dev/null
[[ -d $model/sweep ]] && $vapr validate-model --traces "$model/sweep" --proxy none --ncu none \
  --out reports/validation/sweep/model > /dev/null || true
git status --short traces reports | head -40
