#!/usr/bin/env bash
# The memory-traffic model against the traffic-proxy sweep (traces/h100_proxy_sweep/: 2^14..2^26
# values, packed widths, on the whole H100 and on MPS slices), with the two baselines beside it.
# One `vapr validate-model` per slice into reports/validation/proxy_sweep/<slice>/, then a table
# of the tool's own summary lines in reports/validation/proxy_sweep/README.md.
#   scripts/validate_proxy_sweep.sh [VAPR]
# Note: each point's prediction is calibrated on the FP32 run of the same size and slice, so this
# scores the narrow-format part of the model only; it is not the model's held-out validation
# (a split fixed before fitting).
set -euo pipefail
cd "$(dirname "$0")/.."
vapr=${1:-build/cli/vapr}
out=reports/validation/proxy_sweep
mkdir -p "$out"
table=$(mktemp)
for slice in sm100 mps50 mps25 mps12 mps6; do
  "$vapr" validate-model --proxy "traces/h100_proxy_sweep/$slice" --ncu none --out "$out/$slice/model" > /dev/null
  rm -f "$out/$slice/model_shapes.csv"  # the trace comparisons are those of reports/validation/
  {
    echo "### $slice"
    echo
    grep -E '^## Traffic proxy|^Mean / worst|^Over the' "$out/$slice/model.md" | sed 's/^## //'
    echo
  } >> "$table"
done
{
  echo "# The model on the traffic-proxy sweep, beside the no-change and byte-ratio predictors"
  echo
  echo "Made by \`scripts/validate_proxy_sweep.sh\` from \`traces/h100_proxy_sweep/\` (H100, 2026-12-16,"
  echo "\`scripts/gpu/run_baseline_measurements.sh\`). Each slice's \`model.md\` holds every point; below are the"
  echo "summary lines \`vapr validate-model\` computed. Each point's prediction is calibrated on the FP32 run of"
  echo "the same size on the same slice: this scores the narrow-format part of the model, not the held-out"
  echo "held-out validation asks for."
  echo
  cat "$table"
} > "$out/README.md.tmp"
mv "$out/README.md.tmp" "$out/README.md"
rm -f "$table"
cat "$out/README.md"
