#!/usr/bin/env python3
"""Checks scripts/perturb/perturb_mbm.py on a few problems of data/mbm/mb_set.json.

    perturb_mbm_test.py REPO_DIR WORK_DIR

Reproducibility (same seed, identical files), the draw order of the transforms, the stand left
in place, every other obstacle and the goal moved by the problem's one rigid transform within the
bounds, the start unchanged, each kept goal_ik passing the checker, the report's counts, the
identity sanity check, and malformed datasets refused with a message naming the file and entry.
Exits non-zero on any failure.
"""
import copy
import json
import math
import os
import shutil
import subprocess
import sys

repo, work = sys.argv[1], sys.argv[2]
script = os.path.join(repo, "scripts", "perturb", "perturb_mbm.py")
dataset = os.path.join(repo, "data", "mbm", "mb_set.json")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []
ENVS = ["box_panda_flipped", "cage_panda", "table_pick_panda"]
LIMIT = 3
SEED = 7


def check(what, ok):
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok:
        failures.append(what)


def run(*args):
    return subprocess.run([sys.executable, script, *args], capture_output=True, text=True)


def rz(yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    return [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]


def mat(q):
    w, x, y, z = q
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def apply(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def moved_ok(yaw, dx, dy, p0, q0, p1, q1, tol=1e-9):
    """Whether (p1, q1) is (p0, q0) moved by p -> Rz(yaw) p + (dx, dy, 0), checked on matrices."""
    r = rz(yaw)
    want_p = apply(r, p0)
    want_p = [want_p[0] + dx, want_p[1] + dy, want_p[2]]
    want_r = mul(r, mat(q0))
    got_r = mat(q1)
    return (all(abs(a - b) <= tol for a, b in zip(want_p, p1)) and
            all(abs(want_r[i][j] - got_r[i][j]) <= tol for i in range(3) for j in range(3)))


def is_stand(kind, o):
    return (kind == "cuboid" and o["dims"] == [0.3, 0.25, 0.8] and
            all(abs(a - b) <= 1e-12 for a, b in zip(o["pose"], [-0.05, 0, -0.4, 1, 0, 0, 0])))


# 1. Two runs with one seed: identical files.
out_a, out_b = os.path.join(work, "a.json"), os.path.join(work, "b.json")
rep_a, rep_b = os.path.join(work, "ra.json"), os.path.join(work, "rb.json")
common = ["--dataset", dataset, "--seed", str(SEED), "--envs", *ENVS, "--limit", str(LIMIT), "--quiet"]
r1 = run(*common, "--out", out_a, "--report", rep_a)
check("generator exits 0", r1.returncode == 0)
if r1.returncode != 0:
    print(r1.stderr)
    sys.exit(1)
r2 = run(*common, "--out", out_b, "--report", rep_b)
with open(out_a, "rb") as f:
    text_a = f.read()
with open(out_b, "rb") as f:
    text_b = f.read()
check("same seed: byte-identical output", r2.returncode == 0 and text_a == text_b)
report_a, report_b = json.load(open(rep_a)), json.load(open(rep_b))
for k in ("seconds", "command", "out"):
    report_a.pop(k, None)
    report_b.pop(k, None)
check("same seed: same report (time and paths aside)", report_a == report_b)
r3 = run(*[("8" if a == str(SEED) else a) for a in common], "--out", os.path.join(work, "c.json"))
check("another seed: another output", r3.returncode == 0 and open(os.path.join(work, "c.json"), "rb").read() != text_a)
check("no temporary files left", sorted(n for n in os.listdir(work) if n.endswith(".tmp")) == [])

# 2. The output against the input.
src = json.load(open(dataset))
out = json.loads(text_a)
check("output has exactly the selected sets", sorted(out) == sorted(ENVS))
check("every output set is a list (the C++ loader's layout)", all(isinstance(v, list) for v in out.values()))

# The documented draw order: Generator(PCG64(seed)).uniform, sets in file order, problems in
# order, yaw then dx then dy, for every problem of the file.
import numpy as np  # noqa: E402

rng = np.random.Generator(np.random.PCG64(SEED))
drawn = {}
for name, problems in src.items():
    for i in range(len(problems)):
        drawn[(name, i)] = (rng.uniform(-0.05, 0.05), rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02))

kept_count = 0
all_ok = {k: True for k in ("index", "draw", "bounds", "stand", "obstacles", "goal", "start", "fields", "schema")}
for name in ENVS:
    last = -1
    for p in out[name]:
        kept_count += 1
        i = p.get("source_index")
        if not isinstance(i, int) or not last < i < LIMIT:
            all_ok["index"] = False
            continue
        last = i
        o = src[name][i]
        t = p["perturbation"]
        yaw, dx, dy = t["yaw"], t["dx"], t["dy"]
        all_ok["draw"] &= t["seed"] == SEED and (yaw, dx, dy) == drawn[(name, i)]
        all_ok["bounds"] &= abs(yaw) <= 0.05 and abs(dx) <= 0.02 and abs(dy) <= 0.02
        stands = 0
        for kind, group in o["obstacles"].items():
            if set(group) != set(p["obstacles"].get(kind, {})):
                all_ok["obstacles"] = False
                continue
            for oname, ob in group.items():
                mb = p["obstacles"][kind][oname]
                same_shape = all(ob.get(k) == mb.get(k) for k in ("dims", "height", "radius"))
                if is_stand(kind, ob):
                    stands += 1
                    all_ok["stand"] &= mb == ob
                else:
                    all_ok["obstacles"] &= same_shape and moved_ok(yaw, dx, dy, ob["pose"][:3], ob["pose"][3:],
                                                                    mb["pose"][:3], mb["pose"][3:])
        all_ok["stand"] &= stands == 1 and t.get("stand") == "cube_robot_stand"
        g0, g1 = o["goal_pose"], p["goal_pose"]
        all_ok["goal"] &= g1["frame"] == g0["frame"] and moved_ok(yaw, dx, dy, g0["position_xyz"], g0["quaternion_wxyz"],
                                                                   g1["position_xyz"], g1["quaternion_wxyz"])
        all_ok["start"] &= p["start"] == o["start"]
        all_ok["fields"] &= (p["collision_buffer_ik"] == o["collision_buffer_ik"] and p["world_frame"] == o["world_frame"]
                             and len(p["goal_ik"]) == 1)
        all_ok["schema"] &= (len(p["start"]) == 7 and all(len(g) == 7 for g in p["goal_ik"]) and
                             set(p["obstacles"]) <= {"cuboid", "cylinder"} and len(g1["position_xyz"]) == 3 and
                             len(g1["quaternion_wxyz"]) == 4)
check("kept problems keep their source_index, in order, within --limit", all_ok["index"])
check("transforms are the documented draws of Generator(PCG64(seed))", all_ok["draw"])
check("yaw within 0.05 rad, dx and dy within 2 cm", all_ok["bounds"])
check("the robot stand (found by dims and pose) is not moved", all_ok["stand"])
check("every other obstacle moved by the problem's rigid transform, shapes kept", all_ok["obstacles"])
check("the goal pose moved by the same transform", all_ok["goal"])
check("the start is unchanged", all_ok["start"])
check("collision_buffer_ik and world_frame kept, one goal_ik", all_ok["fields"])
check("fields the C++ loader requires are well formed", all_ok["schema"])
check("cage_panda's grasp target is recorded", all(p["perturbation"]["grasp_target"] == "cube0" for p in out["cage_panda"]))

rep = json.load(open(rep_a))
dropped = rep["dropped"]
check("report: kept + dropped = selected problems",
      rep["total"]["problems"] == len(ENVS) * LIMIT and rep["total"]["kept"] == kept_count and
      rep["total"]["dropped"] == len(dropped) and kept_count + len(dropped) == len(ENVS) * LIMIT)
check("report: every dropped problem named with a reason, none also kept",
      all(d["env"] in ENVS and isinstance(d["reason"], str) and d["reason"] and
          d["index"] not in [p["source_index"] for p in out[d["env"]]] for d in dropped))
check("report: per-environment counts add up",
      all(c["kept"] + c["dropped"] == c["problems"] == LIMIT and c["kept"] == len(out[e])
          for e, c in rep["environments"].items()))

# 3. Each kept goal_ik passes the generator's checker, and the tolerance bounds hold.
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(script))
import perturb_mbm as pm  # noqa: E402

robot = pm.Robot(os.path.join(repo, "data", "robots", "franka", "franka_panda.urdf"),
                 os.path.join(repo, "data", "robots", "franka", "spheres.yaml"))
passes = True
for name in ENVS:
    for p in out[name]:
        world, gp, gr = pm.world_of(p, 0.0)
        ok, why, info = pm.check_configuration(robot, world, p["goal_ik"][0], gp, gr, 0.001, 0.01)
        passes &= ok and info["position_error"] <= 0.001 and info["rotation_error"] <= 0.01
        if not ok:
            print(f"  {name}[{p['source_index']}]: {why}")
check("each kept goal_ik passes the checker (1 mm, 0.01 rad, limits, collisions)", passes)

# The checker itself: a configuration outside the limits and one in collision are refused.
p0 = out["table_pick_panda"][0] if out["table_pick_panda"] else None
if p0 is not None:
    world, gp, gr = pm.world_of(p0, 0.0)
    q = list(p0["goal_ik"][0])
    q[3] = -0.05
    ok, why, _ = pm.check_configuration(robot, world, q)
    check("checker: joint 4 above its upper limit is refused", not ok and why.startswith("joint limits"))
    box = [{"name": "probe", "kind": "cuboid", "dims": [0.2, 0.2, 0.2], "pose": list(gp) + [1, 0, 0, 0],
            "rot": np.eye(3)}]
    ok, why, _ = pm.check_configuration(robot, pm.World(box, gp + 1.0, gr, 0.0), p0["goal_ik"][0])
    check("checker: a box around the hand is a collision", not ok and why.startswith("collision with probe"))
try:
    import yaml  # noqa: F401  (optional: PyYAML is not required by the generator)

    ref = yaml.safe_load(open(os.path.join(repo, "data", "robots", "franka", "spheres.yaml")))
    check("the YAML-subset reader agrees with PyYAML on spheres.yaml",
          pm.read_yaml_subset(os.path.join(repo, "data", "robots", "franka", "spheres.yaml")) == ref)
except ImportError:
    print("skip  YAML-subset reader against PyYAML (not installed)")

# 4. Identity: nothing moves and the committed goal_ik entries are checked.
rid = os.path.join(work, "id.json")
r = run("--dataset", dataset, "--seed", "1", "--identity", "--envs", "box_panda", "--limit", "2", "--quiet",
        "--out", os.path.join(work, "id_out.json"), "--report", rid)
rep_id = json.load(open(rid)) if r.returncode == 0 else {}
out_id = json.load(open(os.path.join(work, "id_out.json"))) if r.returncode == 0 else {}
check("identity: committed goal_ik checked and passing",
      rep_id.get("committed_goal_ik", {}).get("checked") == 2 and rep_id["committed_goal_ik"]["passed"] == 2)
check("identity: obstacles and goal unchanged",
      r.returncode == 0 and all(p["obstacles"] == src["box_panda"][p["source_index"]]["obstacles"] and
                                p["goal_pose"] == src["box_panda"][p["source_index"]]["goal_pose"]
                                for p in out_id["box_panda"]))

# 5. Malformed datasets: non-zero exit, the file and the entry named, no output written.
small = {"box_panda": copy.deepcopy(src["box_panda"][:2])}
bad = copy.deepcopy(small)
bad["box_panda"][1]["goal_pose"]["position_xyz"] = [0.1, 0.2]
bad_path = os.path.join(work, "bad_goal.json")
json.dump(bad, open(bad_path, "w"))
bad_out = os.path.join(work, "bad_out.json")
r = run("--dataset", bad_path, "--seed", "1", "--out", bad_out)
check("malformed goal: non-zero exit naming the file, problem and field",
      r.returncode != 0 and bad_path in r.stderr and "box_panda[1]" in r.stderr and "goal_pose.position_xyz" in r.stderr)
check("malformed goal: no output written", not os.path.exists(bad_out))
bad = copy.deepcopy(small)
bad["box_panda"][0]["obstacles"]["cuboid"]["cube0"]["pose"][2] = "high"
json.dump(bad, open(bad_path, "w"))
r = run("--dataset", bad_path, "--seed", "1", "--out", bad_out)
check("malformed obstacle pose: named (set[index] and obstacle)",
      r.returncode != 0 and "box_panda[0]" in r.stderr and "obstacles.cuboid.cube0.pose" in r.stderr)
bad = copy.deepcopy(small)
bad["box_panda"][0]["obstacles"]["sphere"] = {}
json.dump(bad, open(bad_path, "w"))
r = run("--dataset", bad_path, "--seed", "1", "--out", bad_out)
check("unknown obstacle kind refused as the C++ loader does",
      r.returncode != 0 and "obstacles.sphere" in r.stderr)
with open(bad_path, "w") as f:
    f.write('{"box_panda": [')
r = run("--dataset", bad_path, "--seed", "1", "--out", bad_out)
check("broken JSON: non-zero exit naming the file", r.returncode != 0 and bad_path in r.stderr)
r = run("--dataset", os.path.join(work, "missing.json"), "--seed", "1", "--out", bad_out)
check("missing dataset: non-zero exit naming the file", r.returncode != 0 and "missing.json" in r.stderr)
r = run("--dataset", dataset, "--seed", "1", "--envs", "no_such_set", "--out", bad_out)
check("unknown --envs set: non-zero exit naming it", r.returncode != 0 and "no_such_set" in r.stderr)

print(f"{len(failures)} failed" if failures else "all passed")
sys.exit(1 if failures else 0)
