#!/usr/bin/env python3
"""Builds mb_set.json (CuRobo's MotionBenchMaker schema, see README.md here) from the raw
MotionBenchMaker scenes: MoveIt YAML scene + request files in a .tar.bz2.

    convert_raw_mbm.py --raw raw_mbm_problems.tar.bz2 \\
        --urdf ../robots/franka/franka_panda.urdf --out mb_set.json

Starts, goal configurations and obstacles are copied from the raw files; goal_pose is the
forward kinematics of the goal configuration (panda_hand in panda_link0) from the URDF. What
the raw files cannot give is applied as the named conventions below, each stated in README.md.
Anything the raw files use that this mapping does not cover (frame offsets, several primitives
per object, other primitive types) is refused with the file's name rather than mapped wrongly.
"""
import argparse
import io
import json
import math
import os
import re
import sys
import tarfile
import tempfile
import xml.etree.ElementTree as ET

try:
    import numpy as np
    import yaml
except ImportError as e:
    sys.exit(f"convert_raw_mbm.py: error: {e.name} is required (pip: numpy, pyyaml; "
             "Debian: python3-numpy, python3-yaml)")

# The C loader parses the 1,400 files about 7x faster; both build the same Python values.
YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

BASE_LINK = "panda_link0"  # README: goal_pose is "in panda_link0"; also the file's world_frame
GOAL_FRAME = "panda_hand"  # README: goal_pose {frame: panda_hand, ...}

# README, Provenance: "a robot stand cuboid (dims [0.3,0.25,0.8], pose [-0.05,0,-0.4,1,0,0,0])
# is appended as the published set does". MBM's scenes have no stand.
ROBOT_STAND_NAME = "cube_robot_stand"
ROBOT_STAND = {"dims": [0.3, 0.25, 0.8], "pose": [-0.05, 0.0, -0.4, 1.0, 0.0, 0.0, 0.0]}

# README, Conventions: the published set models every can (MoveIt id "Can1", "Can2", ...) 2 cm
# thinner in radius than the MBM scene does (0.03 m -> 0.01 m); other cylinders (table_pick's
# Object1, r = 0.05 m) keep theirs. Nothing in the raw files says which objects are cans but
# their ids.
CAN_ID_PREFIX = "Can"
CAN_RADIUS_REDUCTION_M = 0.02

# README, schema: "problems with a negative value are skipped by convention"; every problem is
# kept (0) except the one the published set skips. README, Provenance: "table_under_pick_panda[74]
# carries collision_buffer_ik = -1 (skipped), as in the published set" -- the raw request and
# scene of that problem (request0075/scene0075) are like the others, so the mark is not derivable.
DEFAULT_COLLISION_BUFFER_IK = 0
SKIPPED_PROBLEMS = {("table_under_pick_panda", 74): -1.0}

# README, Provenance: "box_panda_flipped is box_panda with start and goal swapped".
FLIP_SOURCE, FLIPPED_SET = "box_panda", "box_panda_flipped"

MEMBER_RE = re.compile(r"^(?:.*/)?([^/]+)/(scene|request)(\d+)\.ya?ml$")


class ConvertError(Exception):
    """Malformed input; the message names the file (and the entry) at fault."""


# --- URDF and forward kinematics -----------------------------------------------------------

def _floats(text, count, where):
    try:
        values = [float(v) for v in (text or "").split()]
    except ValueError:
        values = []
    if len(values) != count:
        raise ConvertError(f"{where}: expected {count} numbers, got {text!r}")
    return values


def _rpy_matrix(roll, pitch, yaw):
    """URDF's fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _axis_rotation(axis, angle):
    """Rodrigues: rotation by angle (rad) about the unit axis."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)


def load_chain(urdf_path):
    """The joints from BASE_LINK to GOAL_FRAME as [(name, origin 4x4, axis or None)], and the
    names of the moving ones in chain order (these name the 7 entries of start and goal_ik)."""
    try:
        root = ET.parse(urdf_path).getroot()
    except (OSError, ET.ParseError) as e:
        raise ConvertError(f"{urdf_path}: cannot read URDF: {e}")
    by_child = {}
    for joint in root.iter("joint"):
        child = joint.find("child")
        if child is not None:
            by_child[child.get("link")] = joint
    chain, link = [], GOAL_FRAME
    while link != BASE_LINK:
        joint = by_child.get(link)
        if joint is None:
            raise ConvertError(f"{urdf_path}: no joint chain from {BASE_LINK} to {GOAL_FRAME} "
                               f"(nothing has child link {link!r})")
        name, kind = joint.get("name"), joint.get("type")
        where = f"{urdf_path}: joint {name!r}"
        origin = joint.find("origin")
        xyz = _floats(origin.get("xyz", "0 0 0") if origin is not None else "0 0 0", 3,
                      where + " origin xyz")
        rpy = _floats(origin.get("rpy", "0 0 0") if origin is not None else "0 0 0", 3,
                      where + " origin rpy")
        transform = np.eye(4)
        transform[:3, :3] = _rpy_matrix(*rpy)
        transform[:3, 3] = xyz
        if kind in ("revolute", "continuous"):
            axis_el = joint.find("axis")
            axis = np.array(_floats(axis_el.get("xyz") if axis_el is not None else "1 0 0", 3,
                                    where + " axis"))
            norm = np.linalg.norm(axis)
            if norm == 0:
                raise ConvertError(f"{where}: zero axis")
            axis = axis / norm
        elif kind == "fixed":
            axis = None
        else:
            raise ConvertError(f"{where}: joint type {kind!r} on the arm chain is not supported")
        chain.append((name, transform, axis))
        parent = joint.find("parent")
        link = parent.get("link") if parent is not None else None
    chain.reverse()
    return chain, [name for name, _, axis in chain if axis is not None]


def forward_kinematics(chain, q):
    """Pose of GOAL_FRAME in BASE_LINK (4x4) at joint angles q (rad, chain order)."""
    pose, i = np.eye(4), 0
    for _, origin, axis in chain:
        pose = pose @ origin
        if axis is not None:
            rotation = np.eye(4)
            rotation[:3, :3] = _axis_rotation(axis, q[i])
            pose = pose @ rotation
            i += 1
    return pose


def quaternion_wxyz(r):
    """Unit quaternion of rotation matrix r (Shepperd: divide by the largest component, so no
    branch loses precision). q and -q are one rotation: w >= 0 is chosen, as mb_set.json has."""
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        q = [(r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s]
    elif r[1, 1] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
        q = [(r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
        q = [(r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s]
    sign = -1.0 if q[0] < 0 else 1.0
    return [float(sign * v) for v in q]


def goal_pose(chain, q):
    pose = forward_kinematics(chain, q)
    return {"frame": GOAL_FRAME, "position_xyz": [float(v) for v in pose[:3, 3]],
            "quaternion_wxyz": quaternion_wxyz(pose[:3, :3])}


# --- raw MoveIt YAML ----------------------------------------------------------------------

def _get(node, key, where):
    if not isinstance(node, dict) or key not in node:
        raise ConvertError(f"{where}: missing '{key}'")
    return node[key]


def _list(node, key, where, length=None):
    value = _get(node, key, where)
    if not isinstance(value, list) or (length is not None and len(value) != length):
        expected = f"a list of {length}" if length is not None else "a list"
        raise ConvertError(f"{where}.{key}: expected {expected}, got {value!r}")
    return value


def _number(value, where):
    # YAML 1.1 reads e.g. "1e-3" (no dot) as a string: refuse it here rather than downstream.
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConvertError(f"{where}: expected a finite number, got {value!r}")
    return float(value)


def _numbers(values, where):
    return [_number(v, f"{where}[{i}]") for i, v in enumerate(values)]


def _is_identity(translation, rotation_xyzw):
    return list(translation) == [0, 0, 0] and list(rotation_xyzw) == [0, 0, 0, 1]


def _orientation_xyzw(node, where):
    """MoveIt YAML writes a quaternion as [x, y, z, w] (or as a mapping of x, y, z, w)."""
    if isinstance(node, dict):
        node = [node.get(k) for k in "xyzw"]
    if not isinstance(node, list) or len(node) != 4:
        raise ConvertError(f"{where}: expected a quaternion [x, y, z, w], got {node!r}")
    return _numbers(node, where)


def joint_values(names, values, wanted, where):
    """The values of the wanted joints, in the wanted order, from parallel name/value lists."""
    by_name = {}
    for name, value in zip(names, values):
        if not isinstance(name, str):
            raise ConvertError(f"{where}: joint name {name!r} is not a string")
        if name in by_name:
            raise ConvertError(f"{where}: joint {name!r} given twice")
        by_name[name] = value
    missing = [n for n in wanted if n not in by_name]
    if missing:
        raise ConvertError(f"{where}: missing joint(s) {', '.join(missing)}")
    return [_number(by_name[n], f"{where}: {n}") for n in wanted]


def read_request(data, joints, where):
    """(start, goal) joint angles of a MoveIt MotionPlanRequest."""
    state = _get(data, "start_state", where)
    js = _get(state, "joint_state", where + ": start_state")
    names = _list(js, "name", where + ": start_state.joint_state")
    positions = _list(js, "position", where + ": start_state.joint_state", len(names))
    start = joint_values(names, positions, joints, where + ": start_state.joint_state")
    # The start state's virtual joint places the robot in the scene; an offset would move
    # every obstacle relative to panda_link0, which this mapping does not do.
    mdof = state.get("multi_dof_joint_state") if isinstance(state, dict) else None
    for i, tf in enumerate((mdof.get("transforms") if isinstance(mdof, dict) else None) or []):
        w = f"{where}: start_state.multi_dof_joint_state.transforms[{i}]"
        if not _is_identity(_list(tf, "translation", w, 3), _list(tf, "rotation", w, 4)):
            raise ConvertError(f"{w}: a robot base offset is not supported")

    goals = _list(data, "goal_constraints", where)
    if len(goals) != 1:
        raise ConvertError(f"{where}: goal_constraints: expected one goal, got {len(goals)}")
    constraints = _list(goals[0], "joint_constraints", where + ": goal_constraints[0]")
    w = where + ": goal_constraints[0].joint_constraints"
    goal = joint_values([_get(c, "joint_name", f"{w}[{i}]") for i, c in enumerate(constraints)],
                        [_get(c, "position", f"{w}[{i}]") for i, c in enumerate(constraints)],
                        joints, w)
    return start, goal


def read_scene(data, where):
    """obstacles {cuboid, cylinder} of a MoveIt PlanningScene, named cube<k>/cylinder<k> in the
    order the scene lists them (MoveIt writes objects sorted by id)."""
    for i, tf in enumerate(data.get("fixed_frame_transforms") or []):
        w = f"{where}: fixed_frame_transforms[{i}]"
        t = _get(tf, "transform", w)
        if not _is_identity(_list(t, "translation", w + ".transform", 3),
                            _list(t, "rotation", w + ".transform", 4)):
            raise ConvertError(f"{w}: an offset world frame is not supported")
    objects = _list(_get(data, "world", where), "collision_objects", where + ": world")
    cuboids, cylinders = {}, {}
    for i, obj in enumerate(objects):
        w = f"{where}: world.collision_objects[{i}]"
        oid = _get(obj, "id", w)
        w = f"{w} ({oid})"
        header = obj.get("header")
        frame = header.get("frame_id", "") if isinstance(header, dict) else ""
        if frame not in ("", "world", BASE_LINK):
            raise ConvertError(f"{w}: frame {frame!r} is not supported")
        if "pose" in obj:
            p = obj["pose"]
            if not _is_identity(_list(p, "position", w + ".pose", 3),
                                _orientation_xyzw(_get(p, "orientation", w + ".pose"), w)):
                raise ConvertError(f"{w}: an object pose (beside its primitive pose) is not "
                                   "supported")
        primitives = _list(obj, "primitives", w, 1)
        poses = _list(obj, "primitive_poses", w, 1)
        position = _numbers(_list(poses[0], "position", w + ".primitive_poses[0]", 3),
                            w + ".primitive_poses[0].position")
        x, y, z, qw = _orientation_xyzw(_get(poses[0], "orientation", w + ".primitive_poses[0]"),
                                        w + ".primitive_poses[0].orientation")
        pose = position + [qw, x, y, z]  # mb_set.json: [x y z qw qx qy qz]
        kind = _get(primitives[0], "type", w + ".primitives[0]")
        if kind == "box":
            # MoveIt's BOX dimensions are full side lengths, as mb_set.json's dims are.
            dims = _numbers(_list(primitives[0], "dimensions", w + ".primitives[0]", 3),
                            w + ".primitives[0].dimensions")
            cuboids[f"cube{len(cuboids)}"] = {"dims": dims, "pose": pose}
        elif kind == "cylinder":
            # MoveIt's CYLINDER dimensions are [height, radius].
            height, radius = _numbers(_list(primitives[0], "dimensions", w + ".primitives[0]", 2),
                                      w + ".primitives[0].dimensions")
            if str(oid).startswith(CAN_ID_PREFIX):
                radius -= CAN_RADIUS_REDUCTION_M
                if radius <= 0:
                    raise ConvertError(f"{w}: radius too small for the can convention")
            cylinders[f"cylinder{len(cylinders)}"] = {"height": height, "radius": radius,
                                                      "pose": pose}
        else:
            raise ConvertError(f"{w}: primitive type {kind!r} is not supported (box, cylinder)")
    cuboids[ROBOT_STAND_NAME] = {"dims": list(ROBOT_STAND["dims"]),
                                 "pose": list(ROBOT_STAND["pose"])}
    return {"cuboid": cuboids, "cylinder": cylinders}


def read_tarball(path):
    """{set: {number: {"scene": data, "request": data}}} from problems/<set>/<kind>NNNN.yaml."""
    sets = {}
    try:
        with tarfile.open(path, "r:*") as tar:
            for member in tar:
                if member.isdir():
                    continue
                where = f"{path}: {member.name}"
                match = MEMBER_RE.match(member.name)
                if not member.isfile() or not match:
                    raise ConvertError(f"{where}: not a <set>/sceneNNNN.yaml or "
                                       "<set>/requestNNNN.yaml file")
                name, kind, number = match.group(1), match.group(2), int(match.group(3))
                try:
                    data = yaml.load(io.TextIOWrapper(tar.extractfile(member), "utf-8"),
                                     Loader=YAML_LOADER)
                except (yaml.YAMLError, UnicodeDecodeError) as e:
                    raise ConvertError(f"{where}: invalid YAML: {e}")
                if not isinstance(data, dict):
                    raise ConvertError(f"{where}: expected a YAML mapping")
                entry = sets.setdefault(name, {}).setdefault(number, {})
                if kind in entry:
                    raise ConvertError(f"{where}: {kind} {number} given twice")
                entry[kind] = (data, where)
    except (tarfile.TarError, EOFError, OSError) as e:
        raise ConvertError(f"{path}: cannot read the tarball: {e}")
    if not sets:
        raise ConvertError(f"{path}: no scene or request files")
    return sets


def convert(raw_path, urdf_path):
    chain, joints = load_chain(urdf_path)
    result = {}
    for name, numbered in sorted(read_tarball(raw_path).items()):
        problems = []
        # Problem i is sceneNNNN + requestNNNN with the i-th smallest NNNN (0001 -> index 0).
        for index, number in enumerate(sorted(numbered)):
            entry = numbered[number]
            for kind in ("scene", "request"):
                if kind not in entry:
                    other = entry["request" if kind == "scene" else "scene"][1]
                    raise ConvertError(f"{other}: no matching {kind}{number:04d}.yaml")
            start, goal = read_request(entry["request"][0], joints, entry["request"][1])
            problems.append({
                "start": start,
                "goal_ik": [goal],
                "goal_pose": goal_pose(chain, goal),
                "obstacles": read_scene(*entry["scene"]),
                "collision_buffer_ik": SKIPPED_PROBLEMS.get((name, index),
                                                            DEFAULT_COLLISION_BUFFER_IK),
                "world_frame": BASE_LINK,
            })
        result[name] = problems
    if FLIP_SOURCE not in result:
        raise ConvertError(f"{raw_path}: no {FLIP_SOURCE} problems, which {FLIPPED_SET} is "
                           "built from")
    # Same scenes and buffers; the start becomes the goal (its pose by FK) and the goal the start.
    result[FLIPPED_SET] = [dict(p, start=p["goal_ik"][0], goal_ik=[p["start"]],
                                goal_pose=goal_pose(chain, p["start"]))
                           for p in result[FLIP_SOURCE]]
    return result


def write_atomically(path, text):
    """Readers of path see the old file or the whole new one, never a partial write."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=os.path.basename(path) + ".tmp.")
    try:
        # mkstemp makes the file 0600; give it the mode a plain open() would.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Convert raw MotionBenchMaker problems (MoveIt YAML scenes and requests "
                    "in a tarball) into mb_set.json (see data/mbm/README.md).")
    parser.add_argument("--raw", required=True, metavar="TARBALL",
                        help="tarball of <set>/sceneNNNN.yaml and <set>/requestNNNN.yaml")
    parser.add_argument("--urdf", required=True, metavar="URDF",
                        help="robot URDF; its panda_link0 -> panda_hand chain gives goal_pose")
    parser.add_argument("--out", required=True, metavar="OUT.json",
                        help="file to write (replaced atomically; its folder must exist)")
    args = parser.parse_args(argv)
    try:
        if not os.path.isdir(os.path.dirname(os.path.abspath(args.out))):
            raise ConvertError(f"{args.out}: its folder does not exist")
        result = convert(args.raw, args.urdf)
        # Sorted keys, default separators: the layout of the committed mb_set.json.
        text = json.dumps(result, sort_keys=True)
        try:
            write_atomically(args.out, text)
        except OSError as e:
            raise ConvertError(f"{args.out}: cannot write: {e}")
    except ConvertError as e:
        print(f"convert_raw_mbm.py: error: {e}", file=sys.stderr)
        return 1
    print(f"wrote {args.out}: {len(result)} sets, "
          f"{sum(len(p) for p in result.values())} problems")
    return 0


if __name__ == "__main__":
    sys.exit(main())
