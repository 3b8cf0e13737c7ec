# Shared by the device-call scripts (source it): the GPU's folder tag, the call summary, and
# steps that log their output, time themselves and stop starting work past a budget.
# Expects: $OUT; sets: tag (h100 | h200), summary ($OUT/summary.txt), t0. Data: the
# repository's data/ (a bundle built on another machine looks for it where it was built).
export VAPR_DATA_DIR=${VAPR_DATA_DIR:-$PWD/data}
t0=$(date +%s)
gpu_name=$(nvidia-smi --query-gpu=name --format=csv,noheader 2>/dev/null | head -1)
case "$gpu_name" in *H200*) tag=h200 ;; *) tag=h100 ;; esac
summary="$OUT/summary.txt"

elapsed() { echo $(( $(date +%s) - t0 )); }

start_summary() {  # script-name
  mkdir -p "$OUT"
  {
    echo "# $1 $(date -u +%Y-%m-%dT%H:%M:%SZ)"
    nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv,noheader 2>/dev/null
  } > "$summary"
}

step() {  # label command... : output to $work/label.log, a line with exit status and seconds to the summary
  local label=$1; shift
  local s; s=$(date +%s)
  "$@" > "$work/$label.log" 2>&1
  local rc=$?
  echo "$label: exit $rc, $(( $(date +%s) - s )) s (at $(elapsed) s)" >> "$summary"
  (( rc == 0 )) || tail -5 "$work/$label.log" >> "$summary"
  return $rc
}

plan_bench_step() {  # label plan-bench-args... : one uninstrumented CUDA run to $work/label.{json,csv}, within $budget
  local label=$1; shift
  if (( $(elapsed) > ${budget:-540} )); then echo "$label: not run (budget)" >> "$summary"; return 0; fi
  step "$label" "$vapr" plan-bench --backend cuda --quiet --no-kernel-timing --formats json,csv \
    --out "$work/$label" "$@"
}

use_carried_openmpi() {  # mpirun and its libraries from .gpu_openmpi (scripts/gpu/bundle_openmpi.sh), as root
  export OPAL_PREFIX=$PWD/.gpu_openmpi/prefix
  export PATH=$OPAL_PREFIX/bin:$PATH
  export LD_LIBRARY_PATH=$PWD/.gpu_openmpi/deps:$OPAL_PREFIX/lib/x86_64-linux-gnu/openmpi/lib:${LD_LIBRARY_PATH:-}
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
}
