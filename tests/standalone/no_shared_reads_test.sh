#!/usr/bin/env bash
# The repository stands alone: the set-up's CMake configure and the commands that read data (the
# main job, the planner with the robot and the MotionBenchMaker problems, synthesis with a
# liberty file) never look into the team's ../shared folder, not even to find it missing. Each runs under strace, and every path
# it opens, stats or executes is checked; a self-check first shows that the check sees a read
# of ../shared. Usage: no_shared_reads_test.sh VAPR SOURCE_DIR WORK_DIR
set -euo pipefail
vapr=$1 src=$2 work=$3
shared=$(realpath -m "$src/../shared")
rm -rf "$work" && mkdir -p "$work"
cd "$src"  # a relative ../shared would then name the folder

# Lines of an strace log that name the shared folder, absolutely or relatively.
shared_paths() { grep -E "\"(${shared}|([^\"]*/)?\.\./shared)(/[^\"]*)?\"" "$1" || true; }

traced() {  # name command...: run under strace; fails the test if the command fails
  local name=$1; shift
  if ! strace -f -qq -e trace=%file,execve -o "$work/$name.strace" "$@" > "$work/$name.log" 2>&1; then
    echo "FAIL: $name exited non-zero:"; tail -20 "$work/$name.log"; exit 1
  fi
}

strace -f -qq -e trace=%file -o "$work/self.strace" cat "../shared/README.md" > /dev/null 2>&1 || true
if [[ -z $(shared_paths "$work/self.strace") ]]; then
  echo "FAIL: the check did not see cat open ../shared/README.md"; exit 1
fi

traced configure cmake -S "$src" -B "$work/configure" -G Ninja
traced simulate "$vapr" simulate --out "$work/simulate" --quiet
traced plan_bench "$vapr" plan-bench --dataset data/mbm/mb_set.json --backend cpu --envs box_panda --problems 1 --ik-seeds 20 --to-seeds 2 \
  --attempts 1 --ik-iterations 20 --to-iterations 5 --quiet --formats json --out "$work/plan_bench"
ran="configure simulate plan_bench"
if "$vapr" synth --help > /dev/null 2>&1; then
  traced synth "$vapr" synth --unit encode --format e5m2 --library asap7 --work-dir "$work/synth" --quiet
  ran+=" synth"
fi

status=0
# The data did come from the repository's data/ (so a run that read nothing cannot pass).
expect_read() {  # name pattern what
  if ! grep -qE "\"$src/data/$2" "$work/$1.strace"; then echo "FAIL: $1 did not read $3 from $src/data"; status=1; fi
}
expect_read plan_bench 'robots/[^"]*\.urdf"' "the robot's URDF"
[[ $ran == *synth* ]] && expect_read synth 'liberty/[^"]*asap7[^"]*\.lib\.gz"' "the ASAP7 liberty files"
for name in $ran; do
  hits=$(shared_paths "$work/$name.strace")
  if [[ -n $hits ]]; then
    echo "FAIL: $name looked into $shared:"; echo "$hits" | head -10; status=1
  else
    echo "ok: $name ($(wc -l < "$work/$name.strace") file calls, none under $shared)"
  fi
done
exit $status
