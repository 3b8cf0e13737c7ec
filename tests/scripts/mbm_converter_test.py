#!/usr/bin/env python3
"""Checks data/mbm/convert_raw_mbm.py: converting the committed raw tarball gives the committed
mb_set.json, and malformed input is refused with the file named.

    mbm_converter_test.py MBM_DIR URDF [WORK_DIR]

MBM_DIR holds convert_raw_mbm.py, raw_mbm_problems.tar.bz2 and mb_set.json; WORK_DIR (emptied
first) defaults to a temporary folder.

Tolerances. start, goal_ik, obstacles, collision_buffer_ik and world_frame must be exactly equal:
they are the raw files' decimals read by the same float parsing (the can radius is one
subtraction, done the same way), so any difference is a mapping error, not rounding.
goal_pose is forward kinematics, which the committed file computed with other arithmetic (exact
pi/2 where the URDF writes 1.57079632679): position within 1e-6 m, quaternion within 1e-6 per
component up to sign (q and -q are one rotation).
"""
import atexit
import io
import json
import os
import shutil
import subprocess
import sys
import tarfile
import tempfile
import time

POSITION_TOL_M = 1e-6
QUATERNION_TOL = 1e-6
# README, Provenance: box_panda_flipped's goal is the hand pose at this configuration.
FLIPPED_GOAL = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]

if len(sys.argv) not in (3, 4):
    sys.exit(__doc__)
mbm, urdf = sys.argv[1], sys.argv[2]
converter = os.path.join(mbm, "convert_raw_mbm.py")
raw = os.path.join(mbm, "raw_mbm_problems.tar.bz2")
reference_path = os.path.join(mbm, "mb_set.json")
if len(sys.argv) == 4:
    work = sys.argv[3]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
else:
    work = tempfile.mkdtemp(prefix="mbm_converter_test.")
    atexit.register(shutil.rmtree, work, ignore_errors=True)
passed, failures = 0, []


def check(what, ok, detail=""):
    global passed
    print(("ok    " if ok else "FAIL  ") + what + (f" ({detail})" if detail and not ok else ""))
    if ok:
        passed += 1
    else:
        failures.append(what)
    return ok


def convert(raw_path, out_path):
    return subprocess.run([sys.executable, converter, "--raw", raw_path, "--urdf", urdf,
                           "--out", out_path], capture_output=True, text=True)


def first_difference(a, b, path):
    """Path and values of the first place where a and b differ (numbers exactly), or None."""
    if isinstance(a, dict) and isinstance(b, dict):
        if sorted(a) != sorted(b):
            return f"{path}: keys {sorted(a)} vs {sorted(b)}"
        for k in a:
            d = first_difference(a[k], b[k], f"{path}.{k}")
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{path}: {len(a)} vs {len(b)} entries"
        for i, (x, y) in enumerate(zip(a, b)):
            d = first_difference(x, y, f"{path}[{i}]")
            if d:
                return d
        return None
    # 0 and 0.0 are one value (the committed file writes the stand's qy as 0).
    same = (a == b and isinstance(a, bool) == isinstance(b, bool)
            and isinstance(a, str) == isinstance(b, str))
    return None if same else f"{path}: {a!r} vs {b!r}"


# --- the committed tarball gives the committed file --------------------------------------
r = subprocess.run([sys.executable, converter, "--help"], capture_output=True, text=True)
check("--help exits 0 and lists the options",
      r.returncode == 0 and all(o in r.stdout for o in ("--raw", "--urdf", "--out")))

out = os.path.join(work, "mb_set.json")
began = time.monotonic()
r = convert(raw, out)
seconds = time.monotonic() - began
if not check(f"converts {os.path.basename(raw)} ({seconds:.1f} s)", r.returncode == 0,
             r.stderr.strip()):
    print(f"{passed} passed, {len(failures)} failed")
    sys.exit(1)
check("no temporary file left beside the output", os.listdir(work) == ["mb_set.json"],
      str(os.listdir(work)))
with open(out) as f:
    got = json.load(f)
with open(reference_path) as f:
    want = json.load(f)

check("same sets, in the same order", list(got) == list(want), f"{list(got)} vs {list(want)}")
counts = {name: (len(got.get(name, [])), len(problems)) for name, problems in want.items()}
check("same problem count in every set", all(a == b for a, b in counts.values()), str(counts))

exact = {"start", "goal_ik", "obstacles", "collision_buffer_ik", "world_frame"}
field_diffs = {}
for name in want:
    for i, (g, w) in enumerate(zip(got.get(name, []), want[name])):
        d = first_difference(sorted(g), sorted(w), f"{name}[{i}] keys")
        for key in sorted(exact & set(w)):
            d = d or first_difference(g.get(key), w[key], f"{name}[{i}].{key}")
        if d:
            field_diffs.setdefault(name, d)
check("problem order, starts, goal_ik, obstacles, buffers and frames exactly equal",
      not field_diffs, "; ".join(field_diffs.values()))

max_position = max_quaternion = 0.0
frames_ok = True
for name in want:
    for g, w in zip(got.get(name, []), want[name]):
        gp, wp = g["goal_pose"], w["goal_pose"]
        frames_ok &= gp["frame"] == wp["frame"] and sorted(gp) == sorted(wp)
        max_position = max(max_position, *(abs(a - b) for a, b in
                                           zip(gp["position_xyz"], wp["position_xyz"])))
        gq, wq = gp["quaternion_wxyz"], wp["quaternion_wxyz"]
        max_quaternion = max(max_quaternion, min(max(abs(a - b) for a, b in zip(gq, wq)),
                                                 max(abs(a + b) for a, b in zip(gq, wq))))
check("goal_pose frames and keys equal", frames_ok)
check(f"goal_pose positions within {POSITION_TOL_M:g} m (max {max_position:.2e} m)",
      max_position <= POSITION_TOL_M)
check(f"goal_pose quaternions within {QUATERNION_TOL:g} up to sign (max {max_quaternion:.2e})",
      max_quaternion <= QUATERNION_TOL)
check("box_panda_flipped: goal_ik is the README's configuration, start box_panda's goal",
      all(p["goal_ik"] == [FLIPPED_GOAL] and p["start"] == b["goal_ik"][0]
          for p, b in zip(got.get("box_panda_flipped", []), got.get("box_panda", []))))

# --- malformed input ----------------------------------------------------------------------
truncated = os.path.join(work, "truncated.tar.bz2")
with open(raw, "rb") as f:
    data = f.read()
with open(truncated, "wb") as f:
    f.write(data[:len(data) // 2])
bad_out = os.path.join(work, "bad.json")
r = convert(truncated, bad_out)
check("a truncated tarball: non-zero exit, the tarball named, nothing written",
      r.returncode != 0 and "truncated.tar.bz2" in r.stderr and "Traceback" not in r.stderr
      and not os.path.exists(bad_out), r.stderr.strip())

# One real scene with a request that has no goal; an existing output must survive the failure.
with tarfile.open(raw, "r:bz2") as tar:
    scene = tar.extractfile("problems/box_panda/scene0001.yaml").read()
request = b"""start_state:
  joint_state:
    name: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6,
           panda_joint7]
    position: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
group_name: panda_arm
"""
no_goal = os.path.join(work, "no_goal.tar.bz2")
with tarfile.open(no_goal, "w:bz2") as tar:
    for name, content in (("problems/box_panda/scene0001.yaml", scene),
                          ("problems/box_panda/request0001.yaml", request)):
        info = tarfile.TarInfo(name)
        info.size = len(content)
        tar.addfile(info, io.BytesIO(content))
with open(bad_out, "w") as f:
    f.write("previous")
r = convert(no_goal, bad_out)
with open(bad_out) as f:
    kept = f.read() == "previous"
check("a request without its goal: non-zero exit, the member and the key named",
      r.returncode != 0 and "problems/box_panda/request0001.yaml" in r.stderr
      and "goal_constraints" in r.stderr and "Traceback" not in r.stderr, r.stderr.strip())
check("... and the existing output is left as it was", kept)

print(f"{passed} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
