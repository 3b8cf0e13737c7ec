#!/usr/bin/env bash
# Held-out check of the search's answers: each environment's best configuration
# (CONFIG_DIR/<env>.yaml, found on the first 20 problems) planned on all 100 problems of its
# environment beside FP32, in one plan-bench run per environment on this GPU (planner seed 1,
# default seeds: the search's settings, so problems 0-19 repeat the search's evaluation).
# Writes OUT_DIR/<env>.{json,csv,md}; scripts/gpu/summarize_holdout.py tabulates them.
#   scripts/gpu/run_search_holdout.sh CONFIG_DIR OUT_DIR [SECONDS]
set -uo pipefail
# A bundle built on another machine looks for data/ where it was built: point it here.
export VAPR_DATA_DIR=${VAPR_DATA_DIR:-$PWD/data}
configs=${1:?usage: run_search_holdout.sh CONFIG_DIR OUT_DIR [SECONDS]}
out=${2:?usage: run_search_holdout.sh CONFIG_DIR OUT_DIR [SECONDS]}
budget=${3:-300}
vapr=${VAPR_BIN:-.gpu_bundle/bin/vapr}
mkdir -p "$out"
start=$SECONDS
for yaml in "$configs"/*.yaml; do
  env=$(basename "$yaml" .yaml)
  left=$((budget - (SECONDS - start)))
  if ((left < 15)); then echo "holdout: no time left for $env"; continue; fi
  "$vapr" plan-bench --dataset "${DATASET:-data/mbm/mb_set.json}" --backend cuda --envs "$env" --problems 100 \
    --precision fp32 "$yaml" --seeds default --seed 1 --out "$out/$env" --formats json,csv,md \
    --no-kernel-timing --quiet --time-limit "$left" > /dev/null 2> "$out/$env.log"
  echo "holdout $env: exit $? after $((SECONDS - start)) s"
done
