#!/usr/bin/env python3
"""Perturbed copies of a MotionBenchMaker problem set, each with an independently proven goal.

    perturb_mbm.py --dataset data/mbm/mb_set.json --seed S --out FILE.json [--report FILE.json]
                   [--envs ENV ...] [--limit N] [--identity] [--sphere-buffer M]

For every problem (issue "The planner: robust off the benchmark"):

1. One rigid transform about the base: T(p) = Rz(yaw) p + (dx, dy, 0), i.e. a yaw about the z axis
   through the panda_link0 origin, then an x/y shift. yaw ~ U(-0.05, 0.05) rad, dx, dy ~ U(-0.02,
   0.02) m, drawn from numpy.random.Generator(PCG64(S)) in this order: sets in file order (the
   order json.load gives, which is the sorted order of mb_set.json and of the C++ loader), problems
   in index order, three draws per problem (yaw, dx, dy) with Generator.uniform. Every problem of
   every set draws, selected or not (--envs/--limit) and skipped or not, so a problem's transform
   depends only on S and its position in the file.
2. T moves every obstacle (cuboids and cylinders, position and orientation) except the robot stand
   and moves the goal pose (position and orientation, q' = q_yaw * q). The stand is the cuboid with
   the dims [0.3, 0.25, 0.8] and pose [-0.05, 0, -0.4, 1, 0, 0, 0] that data/mbm/README.md
   documents (matched by value, 1e-9; its name in mb_set.json is cube_robot_stand). The start is
   left as it is.
3. A goal configuration is searched with this file's own code, which shares nothing with the
   planner (planner/motion/*): FK from its own reading of the URDF (xml.etree) and of spheres.yaml
   (a small YAML-subset reader below), a batched Levenberg-Marquardt IK in numpy, and, when an IK
   solution collides, a few null-space steps that push the spheres out while holding the pose.
   IK seeds, in this order: the problem's own goal_ik entries with joint 0 turned by yaw, the
   start, then --random-seeds configurations uniform inside the URDF limits from
   Generator(PCG64([S, set number, problem index])). The first seed, in this order, whose
   result passes the check below is kept as the moved problem's `goal_ik: [q]`.
4. The check (check_configuration), mirroring the planner's policies (file of each rule in the
   comments at POLICY): hand pose within --ik-position-tol (1 mm) and --ik-rotation-tol
   (0.01 rad) of the moved goal, tighter than the benchmark's success tolerances (5 mm,
   0.05 rad); every joint inside the URDF limits; no sphere of a moving link (panda_link0's
   spheres are left out) within --clearance-margin (10 um) of an obstacle box (cuboids; cylinders
   as their 2r x 2r x h bounding boxes), with the sphere buffer (default 0 m, the benchmark's), the
   grasp target left out; no self-collision between spheres of link pairs not in
   self_collision_ignore. The moved start must pass the same collision and limit checks (a start
   in collision makes the problem unsolvable), else the problem is dropped.

A problem without a valid goal (or with a start in collision) is dropped; the report lists it with
the reason. Kept problems carry `source_index` (index in the input set) and `perturbation`
({seed, yaw, dx, dy, seed_kind, errors and clearance of the goal}); the C++ loader
(planner/world.cpp parse_problem) reads only the keys it knows, so these extra keys are ignored
by it. Nothing here changes `collision_buffer_ik`, `world_frame` or the obstacle names.

--identity uses yaw = dx = dy = 0 (the unmoved set) and also checks the committed goal_ik
entries as they are: the sanity check of the checker against the planner's policies.

Outputs are written atomically (temporary file in the same folder, then os.replace). A malformed
dataset exits with status 2 and a message naming the file, the problem (set[index]) and field.
"""
import argparse
import hashlib
import json
import math
import os
import platform
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

# Small matrices only: keep BLAS from spawning threads on a shared 2-core machine.
for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")
import numpy as np  # noqa: E402

SCHEMA_REPORT = "vapr.mbm-perturb-report/1"
YAW_MAX = 0.05       # rad, the bound
SHIFT_MAX = 0.02     # m
STAND_DIMS = (0.3, 0.25, 0.8)                       # data/mbm/README.md
STAND_POSE = (-0.05, 0.0, -0.4, 1.0, 0.0, 0.0, 0.0)  # data/mbm/README.md

# POLICY: the planner's constants this file mirrors (read from the C++ sources, not shared with
# them):
#   success tolerances 5 mm / 0.05 rad ......... planner/include/vapr/planner/motion/motion_planner.h PlannerOptions
#                                                 (position_tolerance, rotation_tolerance), used by
#                                                 the validator (planner/include/vapr/planner/motion/validator.h)
#   sphere buffer 0 m ........................... planner/include/vapr/planner/motion/plan_bench.h BenchOptions::
#                                                 sphere_buffer (validator and checks), stated in
#                                                 reports/plan_bench/h100/README.md
#   grasp-target rule (extent 10 cm, distance 6 cm, tcp offset 10 cm along hand z) ...
#                                                 planner/include/vapr/planner/world.h GraspRule, planner/world.cpp
#                                                 grasp_target(); on by default in the planner
#                                                 (motion_planner.h grasp_rule) and in plan-bench's
#                                                 reported success (plan_bench.cpp)
#   base link spheres out of world collision .... planner/include/vapr/planner/robot.h RobotOptions::
#                                                 exclude_base_spheres, planner/motion/validator.cpp
#                                                 (spheres of links no actuated joint moves)
#   world test r + buffer - d > 0 collides ...... planner/motion/validator.cpp penetration();
#                                                 the planner's own check (motion_planner.cpp
#                                                 check_configs, kernels/collision.h) uses an
#                                                 activation of 1e-6 m, i.e. d - r - buffer < 1e-6
#                                                 collides: CLEARANCE_MARGIN (1e-5) covers both
#   cylinders as 2r x 2r x h boxes .............. planner/world.cpp parse_problem / world.h
#   self-collision: spheres on different links, pair not in self_collision_ignore, collides when
#                   |ci - cj| < ri + rj (+ buffer in the planner's check) ...
#                                                 planner/motion/validator.cpp, planner/robot.cpp,
#                                                 kernels/collision.h self_collision_row
#   fingers held at finger_positions ............ planner/robot.cpp (prismatic joints held)
#   joint limits: URDF lower/upper, inclusive ... planner/motion/validator.cpp check()
#   goal frame panda_hand ....................... planner/include/vapr/planner/robot.h RobotOptions::ee_link
#   marked problems: collision_buffer_ik < 0 ... planner/include/vapr/planner/world.h MbmProblem::marked_skip()
SUCCESS_POSITION_TOL = 0.005
SUCCESS_ROTATION_TOL = 0.05
GRASP_MAX_EXTENT = 0.10
GRASP_MAX_DISTANCE = 0.06
GRASP_TCP_OFFSET = 0.10
CLEARANCE_MARGIN = 1e-5
EE_LINK = "panda_hand"


class DatasetError(Exception):
    pass


# ---------------------------------------------------------------------------------------------
# A reader for the YAML subset of spheres.yaml: block mappings and block lists by indentation,
# flow lists [..] and flow maps {..}, numbers and plain strings, # comments.

def _flow(text, pos, where):
    def skip(p):
        while p < len(text) and text[p] in " \t":
            p += 1
        return p

    pos = skip(pos)
    if pos >= len(text):
        raise ValueError(f"{where}: value expected")
    c = text[pos]
    if c in "[{":
        close = "]" if c == "[" else "}"
        items = [] if c == "[" else {}
        pos = skip(pos + 1)
        if pos < len(text) and text[pos] == close:
            return items, pos + 1
        while True:
            if c == "{":
                colon = text.find(":", pos)
                if colon < 0:
                    raise ValueError(f"{where}: ':' expected in a flow mapping")
                key = text[pos:colon].strip()
                value, pos = _flow(text, colon + 1, where)
                items[key] = value
            else:
                value, pos = _flow(text, pos, where)
                items.append(value)
            pos = skip(pos)
            if pos < len(text) and text[pos] == ",":
                pos = skip(pos + 1)
                continue
            if pos < len(text) and text[pos] == close:
                return items, pos + 1
            raise ValueError(f"{where}: ',' or '{close}' expected")
    end = pos
    while end < len(text) and text[end] not in ",]}":
        end += 1
    return _scalar(text[pos:end].strip()), end


def _scalar(s):
    try:
        return int(s)
    except ValueError:
        pass
    try:
        return float(s)
    except ValueError:
        return s.strip("'\"")


def read_yaml_subset(path):
    lines = []
    with open(path, encoding="utf-8") as f:
        for number, raw in enumerate(f, 1):
            text = raw.split("#", 1)[0].rstrip()
            if text.strip():
                lines.append((len(text) - len(text.lstrip(" ")), text.strip(), number))

    def block(i, indent):
        where = f"{path}:{lines[i][2]}"
        if lines[i][1].startswith("- "):
            out = []
            while i < len(lines) and lines[i][0] == indent and lines[i][1].startswith("- "):
                value, end = _flow(lines[i][1], 2, f"{path}:{lines[i][2]}")
                out.append(value)
                i += 1
            return out, i
        out = {}
        while i < len(lines) and lines[i][0] == indent:
            text, where = lines[i][1], f"{path}:{lines[i][2]}"
            if ":" not in text:
                raise ValueError(f"{where}: 'key: value' expected")
            key, rest = text.split(":", 1)
            key = key.strip()
            if rest.strip():
                value, end = _flow(rest, 0, where)
                out[key] = value
                i += 1
            else:
                i += 1
                if i < len(lines) and lines[i][0] > indent:
                    out[key], i = block(i, lines[i][0])
                else:
                    out[key] = None
        return out, i

    if not lines:
        return {}
    doc, i = block(0, lines[0][0])
    if i != len(lines):
        raise ValueError(f"{path}:{lines[i][2]}: unexpected indentation")
    return doc


# ---------------------------------------------------------------------------------------------
# Robot: URDF joints, spheres, batched FK and Jacobians.

def _rpy_matrix(r, p, y):
    # URDF: R = Rz(yaw) Ry(pitch) Rx(roll).
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _triple(elem, key, default):
    if elem is None or elem.get(key) is None:
        return np.array(default, dtype=float)
    vals = [float(v) for v in elem.get(key).split()]
    if len(vals) != 3:
        raise ValueError(f"<{elem.tag} {key}=...> needs three numbers")
    return np.array(vals)


class Robot:
    def __init__(self, urdf_path, spheres_path):
        root = ET.parse(urdf_path).getroot()
        links = [l.get("name") for l in root.findall("link")]
        joints = []
        for j in root.findall("joint"):
            origin = j.find("origin")
            t = np.eye(4)
            t[:3, :3] = _rpy_matrix(*_triple(origin, "rpy", [0, 0, 0]))
            t[:3, 3] = _triple(origin, "xyz", [0, 0, 0])
            axis = _triple(j.find("axis"), "xyz", [1, 0, 0])
            if j.get("type") != "fixed":
                axis = axis / np.linalg.norm(axis)
            lim = j.find("limit")
            joints.append({"name": j.get("name"), "type": j.get("type"), "parent": j.find("parent").get("link"),
                           "child": j.find("child").get("link"), "origin": t, "axis": axis,
                           "lower": float(lim.get("lower")) if lim is not None and lim.get("lower") else None,
                           "upper": float(lim.get("upper")) if lim is not None and lim.get("upper") else None})
        children = {j["child"] for j in joints}
        roots = [l for l in links if l not in children]
        if len(roots) != 1:
            raise ValueError(f"{urdf_path}: expected one root link, found {roots}")
        self.root = roots[0]
        # Actuated joints in URDF file order (as validator.cpp reads q); prismatic held.
        self.actuated = [j for j in joints if j["type"] in ("revolute", "continuous")]
        self.lower = np.array([j["lower"] for j in self.actuated])
        self.upper = np.array([j["upper"] for j in self.actuated])
        self.dof = len(self.actuated)
        doc = read_yaml_subset(spheres_path)
        fingers = doc.get("finger_positions") or []
        prismatic = [j for j in joints if j["type"] == "prismatic"]
        for k, j in enumerate(prismatic):
            j["value"] = float(fingers[k]) if k < len(fingers) else 0.0
        for k, j in enumerate(self.actuated):
            j["index"] = k
        # Topological order from the root.
        by_parent = {}
        for j in joints:
            by_parent.setdefault(j["parent"], []).append(j)
        self.order = []
        frontier = [self.root]
        while frontier:
            link = frontier.pop(0)
            for j in by_parent.get(link, []):
                self.order.append(j)
                frontier.append(j["child"])
        # Which actuated joints move each link.
        self.movers = {self.root: []}
        for j in self.order:
            self.movers[j["child"]] = self.movers[j["parent"]] + ([j["index"]] if "index" in j else [])
        # Spheres (file order).
        sph = doc.get("collision_spheres")
        if not isinstance(sph, dict) or not sph:
            raise ValueError(f"{spheres_path}: collision_spheres missing")
        self.sphere_link, centres, radii = [], [], []
        for link, items in sph.items():
            if link not in self.movers:
                raise ValueError(f"{spheres_path}: collision_spheres: unknown link {link}")
            for s in items:
                self.sphere_link.append(link)
                centres.append([float(v) for v in s["center"]])
                radii.append(float(s["radius"]))
        self.sphere_centre = np.array(centres)
        self.sphere_radius = np.array(radii)
        self.sphere_links = sorted(set(self.sphere_link), key=self.sphere_link.index)
        self.sphere_moving = np.array([bool(self.movers[l]) for l in self.sphere_link])
        ignore = set()
        for a, bs in (doc.get("self_collision_ignore") or {}).items():
            for b in bs:
                ignore.add((a, b))
                ignore.add((b, a))
        n = len(self.sphere_link)
        pairs = [(i, k) for i in range(n) for k in range(i + 1, n)
                 if self.sphere_link[i] != self.sphere_link[k] and (self.sphere_link[i], self.sphere_link[k]) not in ignore]
        self.pair_i = np.array([p[0] for p in pairs])
        self.pair_k = np.array([p[1] for p in pairs])
        self.retract = np.array(doc.get("retract_config") or [0.0] * self.dof, dtype=float)
        # Jacobian masks: sphere s depends on joint j when j moves its link.
        self.sphere_mask = np.zeros((n, self.dof))
        for s, l in enumerate(self.sphere_link):
            self.sphere_mask[s, self.movers[l]] = 1.0
        self.ee_mask = np.zeros(self.dof)
        self.ee_mask[self.movers[EE_LINK]] = 1.0

    def fk(self, q):
        """q (N, dof) -> (link poses {link: (N,4,4)}, joint axes (N,dof,3), joint origins (N,dof,3))."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        n = q.shape[0]
        poses = {self.root: np.broadcast_to(np.eye(4), (n, 4, 4))}
        axes = np.zeros((n, self.dof, 3))
        origins = np.zeros((n, self.dof, 3))
        for j in self.order:
            frame = poses[j["parent"]] @ j["origin"]
            if j["type"] in ("revolute", "continuous"):
                k = j["index"]
                a = j["axis"]
                th = q[:, k]
                c, s = np.cos(th), np.sin(th)
                kx = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
                rot = (np.eye(3)[None] + s[:, None, None] * kx[None] + (1 - c)[:, None, None] * (kx @ kx)[None])
                m = np.zeros((n, 4, 4))
                m[:, :3, :3] = rot
                m[:, 3, 3] = 1
                axes[:, k] = frame[:, :3, :3] @ a
                origins[:, k] = frame[:, :3, 3]
                poses[j["child"]] = frame @ m
            elif j["type"] == "prismatic":
                m = np.eye(4)
                m[:3, 3] = j["axis"] * j["value"]
                poses[j["child"]] = frame @ m
            else:
                poses[j["child"]] = frame
        return poses, axes, origins

    def spheres(self, poses):
        """World sphere centres (N, S, 3)."""
        n = next(iter(poses.values())).shape[0]
        out = np.zeros((n, len(self.sphere_link), 3))
        for link in self.sphere_links:
            idx = [s for s, l in enumerate(self.sphere_link) if l == link]
            t = poses[link]
            out[:, idx] = np.einsum("nij,sj->nsi", t[:, :3, :3], self.sphere_centre[idx]) + t[:, None, :3, 3]
        return out


# ---------------------------------------------------------------------------------------------
# Geometry helpers.

def quat_to_matrix(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def yaw_quat_mul(yaw, q):
    """q_yaw * q for q = [w, x, y, z] (rotation about the world z axis applied after q)."""
    c, s = math.cos(yaw / 2), math.sin(yaw / 2)
    w, x, y, z = q
    return [c * w - s * z, c * x - s * y, c * y + s * x, c * z + s * w]


def rigid_point(yaw, dx, dy, p):
    c, s = math.cos(yaw), math.sin(yaw)
    return [c * p[0] - s * p[1] + dx, s * p[0] + c * p[1] + dy, p[2]]


def rotation_vector(r):
    """Batched log map of rotation matrices (N,3,3) -> (N,3), robust near pi."""
    tr = np.trace(r, axis1=1, axis2=2)
    cos = np.clip((tr - 1) / 2, -1.0, 1.0)
    ang = np.arccos(cos)
    v = np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1]], axis=1)
    s = np.sin(ang)
    out = np.zeros_like(v)
    small = ang < 1e-6
    out[small] = 0.5 * v[small]
    mid = (~small) & (ang < math.pi - 1e-3)
    out[mid] = (ang[mid] / (2 * s[mid]))[:, None] * v[mid]
    big = (~small) & (~mid)
    for i in np.nonzero(big)[0]:
        m = (r[i] + np.eye(3)) / 2
        k = int(np.argmax(np.diag(m)))
        axis = m[:, k] / math.sqrt(max(m[k, k], 1e-12))
        axis /= np.linalg.norm(axis)
        if np.dot(axis, v[i]) < 0:
            axis = -axis
        out[i] = ang[i] * axis
    return out


def geodesic_angle(ra, rb):
    return float(math.acos(max(-1.0, min(1.0, (np.trace(ra.T @ rb) - 1) / 2))))


# ---------------------------------------------------------------------------------------------
# The world of one problem.

class World:
    """Obstacle boxes of a problem without the grasp target (the planner's default world)."""

    def __init__(self, obstacles, goal_p, goal_r, sphere_buffer):
        self.all = obstacles
        self.grasp = grasp_target(obstacles, goal_p, goal_r)
        boxes = [o for k, o in enumerate(obstacles) if k != self.grasp]
        self.names = [o["name"] for o in boxes]
        self.rot = np.array([o["rot"] for o in boxes]).reshape(-1, 3, 3)
        self.pos = np.array([o["pose"][:3] for o in boxes]).reshape(-1, 3)
        self.half = np.array([np.asarray(o["dims"]) / 2 for o in boxes]).reshape(-1, 3)
        self.buffer = sphere_buffer

    def signed_distance(self, points):
        """points (N,S,3) -> signed distance (N,S,B) and outward gradient (N,S,B,3), box frames."""
        local = np.einsum("bji,nsbj->nsbi", self.rot, points[:, :, None, :] - self.pos[None, None])
        q = np.abs(local) - self.half[None, None]
        outside = np.maximum(q, 0.0)
        dist_out = np.linalg.norm(outside, axis=-1)
        inside = np.minimum(q.max(axis=-1), 0.0)
        return dist_out + inside, local, q


def grasp_target(obstacles, goal_p, goal_r):
    """Mirror of planner/world.cpp grasp_target(): obstacle with every full extent <= 10 cm whose
    centre is within 6 cm of the goal moved 10 cm along the hand z axis; the nearest (last on ties)."""
    g = np.asarray(goal_p) + goal_r[:, 2] * GRASP_TCP_OFFSET
    best, best_d = -1, GRASP_MAX_DISTANCE
    for k, o in enumerate(obstacles):
        if max(o["dims"]) > GRASP_MAX_EXTENT:
            continue
        d = float(np.linalg.norm(np.asarray(o["pose"][:3]) - g))
        if d <= best_d:
            best, best_d = k, d
    return best


def check_configuration(robot, world, q, goal_p=None, goal_r=None, pos_tol=None, rot_tol=None):
    """The validity check of one configuration. Returns (ok, reason, info)."""
    q = np.asarray(q, dtype=float)
    info = {}
    poses, _, _ = robot.fk(q[None])
    if goal_p is not None:
        hand = poses[EE_LINK][0]
        info["position_error"] = float(np.linalg.norm(hand[:3, 3] - goal_p))
        info["rotation_error"] = geodesic_angle(goal_r, hand[:3, :3])
    bad = [(k, q[k]) for k in range(robot.dof) if not (robot.lower[k] <= q[k] <= robot.upper[k])]
    centres = robot.spheres(poses)
    worst = math.inf
    worst_name = None
    if len(world.names):
        d, _, _ = world.signed_distance(centres)
        clearance = d[0] - robot.sphere_radius[:, None] - world.buffer
        clearance[~robot.sphere_moving] = math.inf
        s, b = np.unravel_index(np.argmin(clearance), clearance.shape)
        worst = float(clearance[s, b])
        worst_name = (world.names[b], robot.sphere_link[s])
    info["min_clearance"] = worst
    diff = centres[0, robot.pair_i] - centres[0, robot.pair_k]
    self_pen = robot.sphere_radius[robot.pair_i] + robot.sphere_radius[robot.pair_k] + world.buffer - np.linalg.norm(diff, axis=1)
    p = int(np.argmax(self_pen))
    info["self_penetration"] = float(self_pen[p])
    if bad:
        k, v = bad[0]
        return False, f"joint limits (joint {k + 1} = {v:.4f} outside [{robot.lower[k]:.4f}, {robot.upper[k]:.4f}])", info
    if worst < CLEARANCE_MARGIN:
        return False, f"collision with {worst_name[0]} ({worst_name[1]}, clearance {worst * 1e3:.2f} mm)", info
    if self_pen[p] > 0:
        return False, (f"self-collision {robot.sphere_link[robot.pair_i[p]]} / {robot.sphere_link[robot.pair_k[p]]} "
                       f"({self_pen[p] * 1e3:.2f} mm)"), info
    if goal_p is not None:
        if info["position_error"] > pos_tol:
            return False, f"position error {info['position_error'] * 1e3:.3f} mm", info
        if info["rotation_error"] > rot_tol:
            return False, f"rotation error {info['rotation_error']:.4f} rad", info
    return True, "", info


# ---------------------------------------------------------------------------------------------
# IK: batched Levenberg-Marquardt on the hand pose inside the limits, then null-space repair.

def pose_error(robot, q, goal_p, goal_r):
    poses, axes, origins = robot.fk(q)
    hand = poses[EE_LINK]
    e_pos = goal_p[None] - hand[:, :3, 3]
    e_rot = rotation_vector(goal_r[None] @ np.transpose(hand[:, :3, :3], (0, 2, 1)))
    return np.concatenate([e_pos, e_rot], axis=1), poses, axes, origins


def hand_jacobian(robot, poses, axes, origins):
    p = poses[EE_LINK][:, :3, 3]
    jv = np.cross(axes, p[:, None, :] - origins)          # (N, dof, 3)
    jac = np.concatenate([jv, axes], axis=2).transpose(0, 2, 1)  # (N, 6, dof)
    return jac * robot.ee_mask[None, None]


def solve_ik(robot, q0, goal_p, goal_r, iterations=150, limit_margin=1e-4, bounded=True):
    """Batched LM from the rows of q0, inside the URDF limits less limit_margin (or, bounded=False,
    without limits); returns (q, position error, rotation error)."""
    lo, hi = robot.lower + limit_margin, robot.upper - limit_margin
    if not bounded:
        lo, hi = lo - 1e3, hi + 1e3
    q = np.clip(np.array(q0, dtype=float), lo, hi)
    n = q.shape[0]
    lam = np.full(n, 1e-2)
    err, poses, axes, origins = pose_error(robot, q, goal_p, goal_r)
    cost = np.einsum("ni,ni->n", err, err)
    eye = np.eye(6)
    for _ in range(iterations):
        if np.all(cost < 1e-18):
            break
        jac = hand_jacobian(robot, poses, axes, origins)
        # Active set: a joint at a bound whose step points out of the limits is frozen and the
        # step solved again without it (twice, enough for the few bound joints of a 7-dof arm).
        free = np.ones((n, robot.dof))
        for _ in range(3):
            jf = jac * free[:, None, :]
            jjt = jf @ jf.transpose(0, 2, 1) + (lam ** 2)[:, None, None] * eye
            dq = np.einsum("nji,nj->ni", jf, np.linalg.solve(jjt, err[..., None])[..., 0])
            out = ((q <= lo + 1e-12) & (dq < 0)) | ((q >= hi - 1e-12) & (dq > 0))
            if not out.any():
                break
            free = free * (~out)
        step = np.abs(dq).max(axis=1)
        dq *= np.minimum(1.0, 0.5 / np.maximum(step, 1e-12))[:, None]
        qn = np.clip(q + dq, lo, hi)
        errn, posesn, axesn, originsn = pose_error(robot, qn, goal_p, goal_r)
        costn = np.einsum("ni,ni->n", errn, errn)
        better = costn < cost
        q[better] = qn[better]
        err[better] = errn[better]
        cost[better] = costn[better]
        for k in poses:
            poses[k] = np.where(better[:, None, None], posesn[k], poses[k])
        axes[better] = axesn[better]
        origins[better] = originsn[better]
        lam = np.where(better, np.maximum(lam * 0.5, 1e-6), np.minimum(lam * 4.0, 1e3))
    pos = np.linalg.norm(err[:, :3], axis=1)
    rot = np.linalg.norm(err[:, 3:], axis=1)
    return q, pos, rot


def repair(robot, world, q, goal_p, goal_r, steps=60, target=2e-3, limit_margin=1e-4):
    """Null-space steps that raise the worst world/self clearance of one configuration to `target`
    while LM corrections hold the hand pose. Returns the new configuration."""
    lo, hi = robot.lower + limit_margin, robot.upper - limit_margin
    q = q.copy()
    for _ in range(steps):
        err, poses, axes, origins = pose_error(robot, q[None], goal_p, goal_r)
        centres = robot.spheres(poses)[0]
        grad = np.zeros(robot.dof)
        active = False
        # World: penetration (target + r + buffer - d) > 0 of moving spheres.
        if len(world.names):
            d, local, qv = world.signed_distance(centres[None])
            d, local, qv = d[0], local[0], qv[0]
            viol = target + robot.sphere_radius[:, None] + world.buffer - d
            viol[~robot.sphere_moving] = -1
            for s, b in zip(*np.nonzero(viol > 0)):
                active = True
                o = np.maximum(qv[s, b], 0)
                if np.linalg.norm(o) > 0:
                    n_local = np.sign(local[s, b]) * o / np.linalg.norm(o)
                else:
                    k = int(np.argmax(qv[s, b]))
                    n_local = np.zeros(3)
                    n_local[k] = np.sign(local[s, b, k]) or 1.0
                normal = world.rot[b] @ n_local
                jc = np.cross(axes[0], centres[s][None] - origins[0]) * robot.sphere_mask[s][:, None]
                grad += viol[s, b] * (jc @ normal)  # d(distance)/dq, pushes outward
        # Self.
        diff = centres[robot.pair_i] - centres[robot.pair_k]
        dist = np.linalg.norm(diff, axis=1)
        pen = target + robot.sphere_radius[robot.pair_i] + robot.sphere_radius[robot.pair_k] + world.buffer - dist
        for p in np.nonzero(pen > 0)[0]:
            active = True
            i, k = robot.pair_i[p], robot.pair_k[p]
            u = diff[p] / max(dist[p], 1e-9)
            ji = np.cross(axes[0], centres[i][None] - origins[0]) * robot.sphere_mask[i][:, None]
            jk = np.cross(axes[0], centres[k][None] - origins[0]) * robot.sphere_mask[k][:, None]
            grad += pen[p] * ((ji - jk) @ u)
        if not active:
            break
        jac = hand_jacobian(robot, poses, axes, origins)[0]
        jp = np.linalg.pinv(jac, rcond=1e-6)
        null = np.eye(robot.dof) - jp @ jac
        dn = null @ grad
        nrm = np.linalg.norm(dn)
        if nrm < 1e-12:
            break
        dq = 0.05 * dn / nrm + jp @ err[0]
        q = np.clip(q + dq, lo, hi)
    q, _, _ = solve_ik(robot, q[None], goal_p, goal_r, iterations=50, limit_margin=limit_margin)
    return q[0]


# ---------------------------------------------------------------------------------------------
# Dataset reading and checking.

def _fail(source, where, field, what):
    raise DatasetError(f"{source}: problem {where}: field {field}: {what}")


def _numbers(v, count, source, where, field):
    if not isinstance(v, list) or (count and len(v) != count):
        _fail(source, where, field, f"expected a list of {count} numbers")
    for x in v:
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            _fail(source, where, field, f"{json.dumps(x)} is not a finite number")
    return [float(x) for x in v]


def load_dataset(path):
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except OSError as e:
        raise DatasetError(f"{path}: cannot read: {e.strerror}")
    except json.JSONDecodeError as e:
        raise DatasetError(f"{path}: not valid JSON: {e}")
    if not isinstance(doc, dict):
        raise DatasetError(f"{path}: expected an object of problem sets")
    for name, problems in doc.items():
        if not isinstance(problems, list):
            raise DatasetError(f"{path}: set {name}: expected a list of problems")
        for i, p in enumerate(problems):
            where = f"{name}[{i}]"
            if not isinstance(p, dict):
                _fail(path, where, "(problem)", "expected an object")
            for key in ("start", "goal_ik", "goal_pose", "obstacles"):
                if key not in p:
                    _fail(path, where, key, "missing")
            _numbers(p["start"], 7, path, where, "start")
            if not isinstance(p["goal_ik"], list):
                _fail(path, where, "goal_ik", "expected a list of joint configurations")
            for k, g in enumerate(p["goal_ik"]):
                _numbers(g, 7, path, where, f"goal_ik[{k}]")
            gp = p["goal_pose"]
            if not isinstance(gp, dict):
                _fail(path, where, "goal_pose", "expected an object")
            for key, n in (("position_xyz", 3), ("quaternion_wxyz", 4)):
                if key not in gp:
                    _fail(path, where, f"goal_pose.{key}", "missing")
                _numbers(gp[key], n, path, where, f"goal_pose.{key}")
            if not np.linalg.norm(gp["quaternion_wxyz"]) > 1e-6:
                _fail(path, where, "goal_pose.quaternion_wxyz", "quaternion has zero length")
            if "collision_buffer_ik" in p and (isinstance(p["collision_buffer_ik"], bool) or
                                                not isinstance(p["collision_buffer_ik"], (int, float))):
                _fail(path, where, "collision_buffer_ik", "expected a number")
            obs = p["obstacles"]
            if not isinstance(obs, dict):
                _fail(path, where, "obstacles", "expected an object of cuboid and cylinder")
            for kind, group in obs.items():
                if kind not in ("cuboid", "cylinder"):
                    _fail(path, where, f"obstacles.{kind}", "unknown obstacle kind (cuboid, cylinder)")
                if not isinstance(group, dict):
                    _fail(path, where, f"obstacles.{kind}", "expected an object of named obstacles")
                for oname, o in group.items():
                    field = f"obstacles.{kind}.{oname}"
                    if not isinstance(o, dict):
                        _fail(path, where, field, "expected an object")
                    if "pose" not in o:
                        _fail(path, where, field + ".pose", "missing")
                    pose = _numbers(o["pose"], 7, path, where, field + ".pose")
                    if not np.linalg.norm(pose[3:]) > 1e-6:
                        _fail(path, where, field + ".pose", "quaternion has zero length")
                    if kind == "cuboid":
                        if "dims" not in o:
                            _fail(path, where, field + ".dims", "missing")
                        if min(_numbers(o["dims"], 3, path, where, field + ".dims")) < 0:
                            _fail(path, where, field + ".dims", "negative extent")
                    else:
                        for key in ("height", "radius"):
                            v = o.get(key)
                            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v >= 0:
                                _fail(path, where, f"{field}.{key}", "expected a number >= 0")
    return doc


def is_stand(kind, o):
    if kind != "cuboid":
        return False
    return (all(abs(a - b) <= 1e-9 for a, b in zip(o["dims"], STAND_DIMS)) and
            all(abs(a - b) <= 1e-9 for a, b in zip(o["pose"], STAND_POSE)))


def obstacle_list(obstacles):
    """Obstacles as boxes in the C++ loader's order (kind in key order, names in key order)."""
    out = []
    for kind in sorted(obstacles):
        for name in sorted(obstacles[kind]):
            o = obstacles[kind][name]
            dims = o["dims"] if kind == "cuboid" else [2 * o["radius"], 2 * o["radius"], o["height"]]
            out.append({"name": name, "kind": kind, "dims": [float(v) for v in dims], "pose": [float(v) for v in o["pose"]],
                        "rot": quat_to_matrix(np.asarray(o["pose"][3:], dtype=float))})
    return out


def move_problem(p, yaw, dx, dy):
    """The moved copy of problem p (a new dict) and the name of its stand (or None)."""
    out = json.loads(json.dumps(p))
    stand = None
    for kind, group in out["obstacles"].items():
        for name, o in group.items():
            if is_stand(kind, o):
                stand = name
                continue
            pose = o["pose"]
            o["pose"] = rigid_point(yaw, dx, dy, pose[:3]) + yaw_quat_mul(yaw, pose[3:])
    gp = out["goal_pose"]
    gp["position_xyz"] = rigid_point(yaw, dx, dy, gp["position_xyz"])
    gp["quaternion_wxyz"] = yaw_quat_mul(yaw, gp["quaternion_wxyz"])
    return out, stand


def draw_transforms(doc, seed, identity, yaw_max=YAW_MAX, shift_max=SHIFT_MAX):
    """{(set, index): (yaw, dx, dy)} for every problem of the file (see the module docstring)."""
    rng = np.random.Generator(np.random.PCG64(seed))
    out = {}
    for name, problems in doc.items():
        for i in range(len(problems)):
            yaw = float(rng.uniform(-yaw_max, yaw_max))
            dx = float(rng.uniform(-shift_max, shift_max))
            dy = float(rng.uniform(-shift_max, shift_max))
            out[(name, i)] = (0.0, 0.0, 0.0) if identity else (yaw, dx, dy)
    return out


def goal_of(p):
    gp = p["goal_pose"]
    return np.asarray(gp["position_xyz"], dtype=float), quat_to_matrix(np.asarray(gp["quaternion_wxyz"], dtype=float))


def world_of(p, sphere_buffer):
    gpos, grot = goal_of(p)
    return World(obstacle_list(p["obstacles"]), gpos, grot, sphere_buffer), gpos, grot


def find_goal(robot, p, seeds_first, rng, args):
    """Search a valid goal configuration of the (moved) problem p. Returns (q, kind, info, reason)."""
    world, gpos, grot = world_of(p, args.sphere_buffer)
    starts, kinds = [], []
    for k, g in enumerate(seeds_first):
        starts.append(g)
        kinds.append(f"goal_ik[{k}] turned by yaw")
    starts.append(p["start"])
    kinds.append("start")
    rand = robot.lower + (robot.upper - robot.lower) * rng.random((args.random_seeds, robot.dof))
    reasons = []
    batches = [(np.array(starts), kinds)]
    for b in range(0, args.random_seeds, 16):
        batches.append((rand[b:b + 16], [f"random {b + k}" for k in range(min(16, args.random_seeds - b))]))
    for q0, names in batches:
        q, pos, rot = solve_ik(robot, q0, gpos, grot)
        for k in range(q.shape[0]):
            if pos[k] > args.ik_position_tol or rot[k] > args.ik_rotation_tol:
                reasons.append(("ik did not converge", math.inf))
                continue
            ok, why, info = check_configuration(robot, world, q[k], gpos, grot, args.ik_position_tol, args.ik_rotation_tol)
            if ok:
                return q[k], names[k], info, None
            qr = repair(robot, world, q[k], gpos, grot)
            ok, why2, info2 = check_configuration(robot, world, qr, gpos, grot, args.ik_position_tol, args.ik_rotation_tol)
            if ok:
                return qr, names[k] + " + repair", info2, None
            badness = -min(info["min_clearance"] - CLEARANCE_MARGIN, -info["self_penetration"])
            reasons.append((why, badness))
    # Nothing valid: the reason of the nearest miss (converged, least penetration), else IK.
    converged = [r for r in reasons if r[0] != "ik did not converge"]
    if converged:
        return None, None, None, min(converged, key=lambda r: r[1])[0]
    # Did IK only fail inside the limits? Try the first seed without limits.
    q, pos, rot = solve_ik(robot, np.array(starts[:1]), gpos, grot, bounded=False)
    if pos[0] <= args.ik_position_tol and rot[0] <= args.ik_rotation_tol:
        ok, why, _ = check_configuration(robot, world, q[0], gpos, grot, args.ik_position_tol, args.ik_rotation_tol)
        if why.startswith("joint limits"):
            return None, None, None, (why.replace("joint limits (", "joint limits (no IK solution inside the limits from "
                                                  f"{len(starts) + args.random_seeds} seeds; without limits: ", 1))
    return None, None, None, f"ik did not converge ({len(starts) + args.random_seeds} seeds)"


def write_atomically(path, text):
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=os.path.basename(path) + ".", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would make the result private
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def cpu_name():
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def main(argv=None):
    ap = argparse.ArgumentParser(
        description="Perturbed copy of a MotionBenchMaker problem set: obstacles (not the robot stand) and goal "
                    "moved by one rigid transform per problem (yaw about the base z axis, then an x/y shift), each "
                    "kept problem with an independently proven valid goal_ik.",
        epilog="See the module docstring and data/mbm/perturbed/README.md for the transform, the draw order and "
               "the check.")
    ap.add_argument("--dataset", required=True, help="input problem file (schema of data/mbm/mb_set.json)")
    ap.add_argument("--seed", type=int, required=True, help="seed of numpy's Generator(PCG64(seed))")
    ap.add_argument("--out", required=True, help="output problem file (same layout as the input)")
    ap.add_argument("--report", help="report JSON: counts per environment, survival rate, dropped problems")
    ap.add_argument("--envs", nargs="+", help="only these sets (transforms are drawn for all, as in a full run)")
    ap.add_argument("--limit", type=int, default=0, help="only the first N problems of each set (0: all)")
    ap.add_argument("--identity", action="store_true",
                    help="no motion (yaw = dx = dy = 0), and check the committed goal_ik entries: sanity check")
    ap.add_argument("--yaw-max", type=float, default=YAW_MAX,
                    help=f"yaw drawn from U(-M, M) rad (default {YAW_MAX}, the issue's)")
    ap.add_argument("--shift-max", type=float, default=SHIFT_MAX,
                    help=f"dx, dy drawn from U(-M, M) m (default {SHIFT_MAX}, the issue's)")
    ap.add_argument("--sphere-buffer", type=float, default=0.0,
                    help="sphere buffer (m) of the collision check; the benchmark's is 0 (default)")
    ap.add_argument("--ik-position-tol", type=float, default=0.001,
                    help="accepted hand position error (m), under the benchmark's 5 mm (default 0.001)")
    ap.add_argument("--ik-rotation-tol", type=float, default=0.01,
                    help="accepted geodesic rotation error (rad), under the benchmark's 0.05 (default 0.01)")
    ap.add_argument("--random-seeds", type=int, default=64, help="random IK starts after goal_ik and the start")
    ap.add_argument("--urdf", default=None, help="URDF (default: data/robots/franka/franka_panda.urdf)")
    ap.add_argument("--spheres", default=None, help="sphere file (default: data/robots/franka/spheres.yaml)")
    ap.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    args = ap.parse_args(argv)
    if args.ik_position_tol > SUCCESS_POSITION_TOL or args.ik_rotation_tol > SUCCESS_ROTATION_TOL:
        ap.error("the IK tolerances must not exceed the benchmark's success tolerances (5 mm, 0.05 rad)")
    repo = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
    urdf = args.urdf or os.path.join(repo, "data", "robots", "franka", "franka_panda.urdf")
    spheres = args.spheres or os.path.join(repo, "data", "robots", "franka", "spheres.yaml")
    t0 = time.time()
    try:
        doc = load_dataset(args.dataset)
    except DatasetError as e:
        print(f"perturb_mbm: {e}", file=sys.stderr)
        return 2
    try:
        robot = Robot(urdf, spheres)
    except (OSError, ValueError, KeyError, ET.ParseError) as e:
        print(f"perturb_mbm: robot: {e}", file=sys.stderr)
        return 2
    if args.envs:
        unknown = [e for e in args.envs if e not in doc]
        if unknown:
            print(f"perturb_mbm: {args.dataset}: no set {', '.join(unknown)} (sets: {', '.join(doc)})", file=sys.stderr)
            return 2
    with open(args.dataset, "rb") as f:
        digest = hashlib.sha256(f.read()).hexdigest()
    transforms = draw_transforms(doc, args.seed, args.identity, args.yaw_max, args.shift_max)
    out_doc, per_env, dropped, seed_kinds = {}, {}, [], {}
    committed = {"checked": 0, "passed": 0, "failures": []}
    clearances = []
    for set_number, (name, problems) in enumerate(doc.items()):
        if args.envs and name not in args.envs:
            continue
        chosen = problems[:args.limit] if args.limit > 0 else problems
        kept = []
        counts = {"problems": len(chosen), "kept": 0, "dropped": 0}
        for i, p in enumerate(chosen):
            yaw, dx, dy = transforms[(name, i)]
            moved, stand = move_problem(p, yaw, dx, dy)
            record = {"env": name, "index": i, "yaw": yaw, "dx": dx, "dy": dy}
            world, gpos, grot = world_of(moved, args.sphere_buffer)
            if args.identity:
                for k, g in enumerate(p["goal_ik"]):
                    committed["checked"] += 1
                    ok, why, info = check_configuration(robot, world, g, gpos, grot, SUCCESS_POSITION_TOL,
                                                        SUCCESS_ROTATION_TOL)
                    committed["passed"] += ok
                    if not ok:
                        committed["failures"].append({"env": name, "index": i, "goal_ik": k, "reason": why})
            if stand is None:
                record["note"] = "no robot stand found (all obstacles moved)"
            ok, why, _ = check_configuration(robot, world, moved["start"])
            if not ok:
                dropped.append(dict(record, reason="start: " + why))
                counts["dropped"] += 1
                continue
            rng = np.random.Generator(np.random.PCG64([args.seed, set_number, i]))
            seeds_first = [[g[0] + yaw] + list(g[1:]) for g in p["goal_ik"]]
            q, kind, info, reason = find_goal(robot, moved, seeds_first, rng, args)
            if q is None:
                dropped.append(dict(record, reason=reason))
                counts["dropped"] += 1
                if not args.quiet:
                    print(f"[{name}][{i}] dropped: {reason}", file=sys.stderr)
                continue
            kind_key = kind.split(" ")[0] + (" + repair" if "repair" in kind else "")
            seed_kinds[kind_key] = seed_kinds.get(kind_key, 0) + 1
            clearances.append(info["min_clearance"])
            moved["goal_ik"] = [[float(v) for v in q]]
            moved["source_index"] = i
            moved["perturbation"] = {
                "seed": args.seed, "yaw": yaw, "dx": dx, "dy": dy, "stand": stand,
                "goal_ik_seed": kind, "position_error": info["position_error"],
                "rotation_error": info["rotation_error"], "min_clearance": info["min_clearance"],
                "grasp_target": world.all[world.grasp]["name"] if world.grasp >= 0 else None}
            kept.append(moved)
            counts["kept"] += 1
        counts["survival"] = counts["kept"] / counts["problems"] if counts["problems"] else None
        per_env[name] = counts
        out_doc[name] = kept
        if not args.quiet:
            print(f"[{name}] kept {counts['kept']} of {counts['problems']} ({time.time() - t0:.1f} s)", file=sys.stderr)
    total = sum(c["problems"] for c in per_env.values())
    kept_total = sum(c["kept"] for c in per_env.values())
    write_atomically(args.out, json.dumps(out_doc, sort_keys=True) + "\n")
    seconds = time.time() - t0
    if args.report:
        report = {
            "schema": SCHEMA_REPORT,
            "dataset": args.dataset, "dataset_sha256": digest, "seed": args.seed, "identity": args.identity,
            "out": args.out,
            "command": " ".join(["scripts/perturb/perturb_mbm.py"] + (argv if argv is not None else sys.argv[1:])),
            "transform": {"order": "p' = Rz(yaw) p + (dx, dy, 0); q' = q_yaw * q",
                          "yaw": [-args.yaw_max, args.yaw_max], "dx": [-args.shift_max, args.shift_max],
                          "dy": [-args.shift_max, args.shift_max],
                          "rng": "numpy Generator(PCG64(seed)).uniform: sets in file order, problems in order, "
                                 "yaw then dx then dy, for every problem of the file",
                          "stand": {"dims": list(STAND_DIMS), "pose": list(STAND_POSE)}},
            "check": {"ik_position_tol": args.ik_position_tol, "ik_rotation_tol": args.ik_rotation_tol,
                      "success_position_tol": SUCCESS_POSITION_TOL, "success_rotation_tol": SUCCESS_ROTATION_TOL,
                      "sphere_buffer": args.sphere_buffer, "clearance_margin": CLEARANCE_MARGIN,
                      "grasp_rule": {"max_extent": GRASP_MAX_EXTENT, "max_distance": GRASP_MAX_DISTANCE,
                                     "tcp_offset": GRASP_TCP_OFFSET},
                      "random_seeds": args.random_seeds},
            "environments": per_env,
            "total": {"problems": total, "kept": kept_total, "dropped": total - kept_total,
                      "survival": kept_total / total if total else None},
            "dropped": dropped,
            "goal_ik_seed_used": seed_kinds,
            "goal_min_clearance_m": {"min": min(clearances), "median": float(np.median(clearances))} if clearances else None,
            "seconds": round(seconds, 1),
            "machine": f"{cpu_name()}, {os.cpu_count()} cores, Python {platform.python_version()}, numpy {np.__version__}",
        }
        if args.identity:
            report["committed_goal_ik"] = committed
        write_atomically(args.report, json.dumps(report, indent=1) + "\n")
    if not args.quiet:
        print(f"kept {kept_total} of {total} ({100.0 * kept_total / max(total, 1):.1f}%), {seconds:.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
