#!/usr/bin/env bash
# The VaPr search on the GPU machine, resumed from the committed state: plans only
# what reports/<gpu>/search_state.json does not hold yet, stops cleanly before SEARCH_BUDGET
# seconds (default 540), and returns search.tar.gz (reports, state, configs, logs) in $OUT.
# SEARCH_EVALS is one NSGA-II budget or several run in turn ("200 500"): all share the state
# file, so the larger budget replays the smaller one from it and continues. The 200-evaluation
# reports go to search/, another budget N's to search/evals<N>/.
# Budgets stop early to leave HOLDOUT_BUDGET seconds (default 0) for the held-out check;
# HOLDOUT=1 runs it in whatever time the search stages leave.
# Unpack it with scripts/gpu/unpack_search.sh and commit; repeat until no environment is
# "incomplete".
#   LD_LIBRARY_PATH=$PWD/.gpu_bundle/lib VAPR_DATA_DIR=$PWD/data scripts/gpu/run_search.sh
set -uo pipefail
# A bundle built on another machine looks for data/ where it was built: point it here.
export VAPR_DATA_DIR=${VAPR_DATA_DIR:-$PWD/data}
OUT=${OUT:-$PWD/search_out}
vapr=${VAPR_BIN:-.gpu_bundle/bin/vapr}
budget=${SEARCH_BUDGET:-540}
gpu_name=$(nvidia-smi --query-gpu=name --format=csv,noheader 2>/dev/null | head -1)
case "$gpu_name" in *H200*) tag=h200 ;; *) tag=h100 ;; esac
# STATE_TAG continues another GPU's state (the state records each run's device).
tag=${STATE_TAG:-$tag}
work=$(mktemp -d)/search
mkdir -p "$work"
[[ -f reports/search/$tag/search_state.json ]] && cp "reports/search/$tag/search_state.json" "$work/"
start=$SECONDS
search() {  # search OUT_DIR TIME_LIMIT EXTRA_ARGS...: the committed settings, reports in OUT_DIR
  local out=$1 limit=$2; shift 2
  "$vapr" search --backend cuda --workers 8 --problems "${SEARCH_PROBLEMS:-20}" --seed 1 \
    --dataset "${DATASET:-data/mbm/mb_set.json}" --out "$out" --config-out "$out/configs" \
    --time-limit "$limit" "$@" > "$out/stdout.md" 2> "$out/search_log.txt"
}
# RECHECK_ENV=E: first search E again from an empty state (200 evaluations, same seed), so
# scripts/gpu/compare_search_states.py can show that the results repeat on this GPU.
if [[ -n ${RECHECK_ENV:-} ]]; then
  mkdir -p "$work/recheck"
  search "$work/recheck" 120 --evals 200 --env "$RECHECK_ENV"
  echo "recheck $RECHECK_ENV: exit $? after $((SECONDS - start)) s"
fi
for evals in ${SEARCH_EVALS:-200}; do
  left=$((budget - ${HOLDOUT_BUDGET:-0} - (SECONDS - start)))
  if ((left < 20)); then echo "search: no time left for --evals $evals"; break; fi
  out=$work
  [[ $evals != 200 ]] && out=$work/evals$evals
  mkdir -p "$out"
  search "$out" "$left" --evals "$evals" --state "$work/search_state.json"
  echo "search --evals $evals: exit $? on $gpu_name after $((SECONDS - start)) s"
  head -14 "$out/stdout.md"
done
# HOLDOUT_BUDGET > 0: then the held-out check of the answers (scripts/gpu/run_search_holdout.sh)
# in search/holdout/, within SEARCH_BUDGET.
left=$((budget - (SECONDS - start)))
holdout=${HOLDOUT_BUDGET:-0}
# HOLDOUT=1: the held-out check gets whatever the search stages left.
[[ ${HOLDOUT:-0} == 1 ]] && holdout=$left
((holdout > left)) && holdout=$left
if ((holdout > 30)) && compgen -G "$work/configs/*.yaml" > /dev/null; then
  VAPR_BIN=$vapr scripts/gpu/run_search_holdout.sh "$work/configs" "$work/holdout" "$holdout"
fi
tar -C "$(dirname "$work")" -czf "$OUT/search.tar.gz" search
