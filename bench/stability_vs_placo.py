#!/usr/bin/env python3
"""Benchmark: mikp's whole-body stable reaching vs PlaCo's whole-body kinematics solver.

This is a benchmark script, not a test. On Talos (``talos_full_v2.urdf``) and the Unitree G1
29-DoF (``g1_29dof_rev_1_0.urdf``) from example-robot-data, both libraries solve the same tasks:

* both feet stay where they are in the neutral posture (root at the world origin);
* one hand reaches a 3-D position target drawn uniformly (seeded) in a box 0.2-0.6 m ahead,
  +-0.4 m sideways and +-0.3 m up/down of its neutral position;
* the ground-projected centre of mass (GCoM) stays at least 1 cm inside the support polygon,
  the convex hull of the feet's contact points.

mikp: ``robot.solve([Target(hand, xyz)], supports=feet, q0=neutral,
constraints=[Stability(0.01)], restarts=8)`` (random restarts in parallel on rayon's pool).

PlaCo: ``RobotWrapper`` (floating base) + ``KinematicsSolver`` with a hard frame task per foot
(its neutral pose), a soft position task for the hand, a hard ``add_com_polygon_constraint``
with the same polygon (clockwise) and margin, joint limits on, and ``solver.solve(True)`` +
``robot.update_kinematics()`` iterated from the neutral posture until the hand is within 1e-6 m
of its target (mikp's default ``tol``), the step is below 1e-9 in every coordinate, or
``--placo-max-iter`` iterations (default 200, mikp's ``max_iter``); a ``QPError`` (infeasible QP)
is a failure.

Every answer is checked independently with Pinocchio (a free-flyer model built from the same
URDF; mikp's answer placed with its returned ``base_pose``): hand within ``POS_TOL`` of its
target, both feet within ``POS_TOL`` / ``ROT_TOL`` of their start pose, and the GCoM (CoM of every
body, the root included) at least ``MARGIN - MARGIN_SLACK`` inside the hull, computed by this
script's own convex-hull code from the contact points at the feet's checked poses.

The libraries alternate target by target (mikp first on even targets, PlaCo first on odd
ones). Time is the wall clock around the solve call (mikp) or the iteration loop including the
reset to the start posture (PlaCo); CPU time (``time.process_time``, all threads) is reported
too, since mikp runs its restarts on several threads.

With ``--self-collision M`` (e.g. 0.01) every solve must also keep every checked link pair at
least ``M`` apart:

* the pairs: mikp's ``Robot.collision_pairs`` (Talos loaded with example-robot-data's
  ``talos.srdf``, whose ``disable_collisions`` pairs are exempt; the G1 has no SRDF, so mikp
  samples its pairs), less the pairs that are never ``M`` apart in ``SC_SAMPLES`` random
  configurations (uniform within the joint limits, ``--seed``, the neutral one included) by the
  check below: such a pair (here two per robot, each between links whose relative pose one
  joint sets) makes the task infeasible at every configuration. mikp is loaded again with an
  SRDF written to a temporary file that disables those pairs too, and the script checks that
  its ``collision_pairs`` is then exactly the kept list; ``--all-pairs`` keeps every pair;
* mikp: ``constraints=[Stability(0.01), SelfCollision(M)]``;
* PlaCo: its ``RobotWrapper`` loads the URDF's collision geometry (visuals are still stripped),
  its mesh shapes are replaced by their convex hulls (the shapes mikp uses), the kept pairs are
  loaded with ``load_collision_pairs`` from a temporary JSON file of link-name pairs (PlaCo
  pairs every shape of one link with every shape of the other, as the check does; the script
  checks that PlaCo's geometry pairs are the check's), and a hard
  ``add_avoid_self_collisions_constraint()`` gets ``self_collisions_margin = M`` and
  ``self_collisions_trigger = M + 0.05`` (mikp's default activation distance beyond the margin).
  PlaCo's grippers stay masked (see above), so PlaCo keeps them at their neutral opening while
  mikp may move them;
* the check: Pinocchio's ``buildGeomFromUrdf`` (COLLISION) on the same URDF, every mesh
  replaced by coal's convex hull of its vertices (``BVHModel.buildConvexHull``, qhull), boxes,
  cylinders and spheres kept as coal primitives; ``computeDistances`` over every geometry pair
  of the kept link pairs at the answer; a success needs every pair's distance
  ``>= M - SC_SLACK``. (coal's ``buildConvexRepresentation`` is not used: it takes the mesh's
  own triangles as the polytope and so answers wrong distances for non-convex meshes.)

Usage (PlaCo 0.10.2 needs pin 3.8.0, so it gets its own virtual environment)::

    python3 -m venv /tmp/venv-placo
    /tmp/venv-placo/bin/pip install placo==0.10.2 example-robot-data numpy .
    /tmp/venv-placo/bin/python bench/stability_vs_placo.py            # about 20 s
    /tmp/venv-placo/bin/python bench/stability_vs_placo.py --targets 20   # a quick run
    /tmp/venv-placo/bin/python bench/stability_vs_placo.py --self-collision 0.01

Without ``placo`` installed the script measures mikp alone.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import re
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

import numpy as np

import mikp
from benchenv import cpu_model, nproc, robots_dir, version

try:
    import pinocchio as pin
except ImportError:
    sys.exit("this benchmark needs Pinocchio (pip install pin) for the independent check")

try:
    import placo
except ImportError:  # mikp alone
    placo = None

POS_TOL = 1e-4  # [m], hand and feet, independent check
ROT_TOL = 1e-3  # [rad], feet
MARGIN = 0.01  # [m], required GCoM distance to the support polygon's boundary
MARGIN_SLACK = 1e-6  # [m], the check accepts a margin >= MARGIN - MARGIN_SLACK
LIMIT_SLACK = 1e-6  # a joint value this far outside its limits still counts as within them
BOX_LO = np.array([0.2, -0.4, -0.3])  # target offsets from the neutral hand position [m]
BOX_HI = np.array([0.6, 0.4, 0.3])
PLACO_HAND_TOL = 1e-6  # [m], PlaCo's loop stops when the hand is this close (mikp's tol)
PLACO_STEP_TOL = 1e-9  # PlaCo's loop stops when max |dq| is below this
SC_SLACK = 1e-5  # [m], with --self-collision M the check accepts pair distances >= M - SC_SLACK
SC_ACTIVATION = 0.05  # [m], mikp's default SelfCollision activation; PlaCo's trigger is M + this
SC_SAMPLES = 2000  # random configurations that find the pairs never M apart

# Talos's soles have no collision primitives: a 0.2 m x 0.1 m rectangle centred on the sole frame.
TALOS_SOLE = np.array([[sx * 0.1, sy * 0.05, 0.0] for sx in (1.0, -1.0) for sy in (1.0, -1.0)])


@dataclass
class RobotSpec:
    label: str
    urdf: str  # relative to example-robot-data's robots/ directory
    hand: str
    feet: tuple[str, str]
    contacts: np.ndarray | None  # (k, 3) in each foot frame; None: from the URDF's primitives
    srdf: str | None = None  # relative to robots/; loaded by mikp with --self-collision


ROBOTS = [
    RobotSpec(
        "Talos",
        "talos_data/robots/talos_full_v2.urdf",
        "gripper_left_base_link",
        ("left_sole_link", "right_sole_link"),
        TALOS_SOLE,
        "talos_data/srdf/talos.srdf",
    ),
    RobotSpec(
        "Unitree G1 29-DoF",
        "g1_description/urdf/g1_29dof_rev_1_0.urdf",
        "left_rubber_hand",
        ("left_ankle_roll_link", "right_ankle_roll_link"),
        None,
    ),
]


# --------------------------------------------------------------------------------------------
# Environment
# --------------------------------------------------------------------------------------------


def cpu_jiffies() -> tuple[int, int] | None:
    """(busy, total) clock ticks of all CPUs since boot, from /proc/stat (Linux only)."""
    try:
        fields = [int(x) for x in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    except (OSError, ValueError):
        return None
    idle = fields[3] + (fields[4] if len(fields) > 4 else 0)
    return sum(fields) - idle, sum(fields)


def print_machine() -> None:
    now = datetime.datetime.now(datetime.timezone.utc)
    print(f"- date: {now:%Y-%m-%d %H:%M:%S} UTC")
    print(f"- platform: {platform.platform()}")
    print(f"- CPU: {cpu_model()}; nproc: {nproc()}")
    try:
        print(f"- load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    except OSError:
        pass
    print(
        f"- Python {platform.python_version()}; mikp {mikp.__version__}, placo {version('placo')}, "
        f"pin {version('pin')} (pinocchio {pin.__version__}), numpy {np.__version__}, "
        f"example-robot-data {version('example-robot-data')}"
    )
    try:
        files = metadata.distribution("mikp").files or []
        so = next(f for f in files if f.name.startswith("_mikp"))
        built = datetime.datetime.fromtimestamp(Path(str(so.locate())).stat().st_mtime, datetime.timezone.utc)
        print(f"- mikp extension installed {built:%Y-%m-%d %H:%M} UTC")
    except (StopIteration, OSError, metadata.PackageNotFoundError):
        pass
    threads = os.environ.get("RAYON_NUM_THREADS")
    print(f"- mikp threads: {'RAYON_NUM_THREADS=' + threads if threads else f'rayon default ({nproc()})'}")


# --------------------------------------------------------------------------------------------
# URDF helpers and the independent check
# --------------------------------------------------------------------------------------------


def strip_geometry(xml: str, keep_collision: bool = False) -> str:
    """The URDF without <visual> and (unless ``keep_collision``) <collision>: Pinocchio and
    PlaCo would load those meshes, for nothing when collisions are not checked."""
    xml = re.sub(r"<visual\b.*?</visual>", "", xml, flags=re.S)
    return xml if keep_collision else re.sub(r"<collision\b.*?</collision>", "", xml, flags=re.S)


def rpy_matrix(rpy: list[float]) -> np.ndarray:
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def primitive_contacts(root: ET.Element, link: str) -> np.ndarray:
    """Contact points (k, 3) in the link frame from the link's collision spheres (their bottom
    point along the link's -z) and boxes (their corners), read from the URDF by this script."""
    pts: list[np.ndarray] = []
    for node in root.findall("link"):
        if node.get("name") != link:
            continue
        for col in node.findall("collision"):
            origin = col.find("origin")
            xyz = np.array([float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()])
            rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
            geom = col.find("geometry")
            sphere = geom.find("sphere") if geom is not None else None
            box = geom.find("box") if geom is not None else None
            if sphere is not None:
                pts.append(xyz - np.array([0.0, 0.0, float(sphere.get("radius"))]))
            elif box is not None:
                half = np.array([float(v) for v in box.get("size").split()]) / 2.0
                rot = rpy_matrix(rpy)
                for sx in (-1, 1):
                    for sy in (-1, 1):
                        for sz in (-1, 1):
                            pts.append(xyz + rot @ (half * np.array([sx, sy, sz])))
    if not pts:
        raise SystemExit(f"{link}: no sphere or box collision primitives to take contact points from")
    return np.array(pts)


def mimic_joints(root: ET.Element) -> dict[str, tuple[str, float, float]]:
    """follower -> (leader, multiplier, offset)."""
    out = {}
    for j in root.findall("joint"):
        m = j.find("mimic")
        if m is not None:
            out[j.get("name")] = (m.get("joint"), float(m.get("multiplier", "1")), float(m.get("offset", "0")))
    return out


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Andrew's monotone chain: (h, 2) hull vertices, counter-clockwise, no collinear ones."""
    pts = sorted(set(map(tuple, np.round(points, 12))))
    if len(pts) < 3:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def signed_distance(point: np.ndarray, hull: np.ndarray) -> float:
    """Distance of a 2-D point to a CCW convex polygon's boundary, positive inside."""
    n = len(hull)
    inside = True
    line_dist = np.inf
    seg_dist = np.inf
    for k in range(n):
        a, b = hull[k], hull[(k + 1) % n]
        e = b - a
        length = np.hypot(e[0], e[1])
        d = (e[0] * (point[1] - a[1]) - e[1] * (point[0] - a[0])) / length  # > 0: left of a->b
        inside &= d >= 0
        line_dist = min(line_dist, d)
        t = np.clip(np.dot(point - a, e) / length**2, 0.0, 1.0)
        seg_dist = min(seg_dist, float(np.linalg.norm(point - (a + t * e))))
    return float(line_dist) if inside else -seg_dist


# --------------------------------------------------------------------------------------------
# Self-collision (--self-collision): shapes, the pair list, the independent distance check
# --------------------------------------------------------------------------------------------


def coal_module():
    """Pinocchio's collision library: coal, or hppfcl as it was called before pin 3.4."""
    try:
        import coal
    except ImportError:
        try:
            import hppfcl as coal
        except ImportError:
            raise SystemExit("--self-collision needs Pinocchio with coal (pip install pin)") from None
    return coal


def package_dirs(rdir: Path) -> list[str]:
    """Where ``package://`` mesh paths resolve: example-robot-data's URDFs name
    ``package://example-robot-data/robots/...``, found under share/, two levels above robots/."""
    return [str(rdir.parent.parent), str(rdir)]


def to_convex_hulls(geometry_model) -> int:
    """Replaces (in place) every mesh of a Pinocchio GeometryModel by its convex hull, the shape
    mikp checks, and returns how many meshes there were; boxes, cylinders and spheres stay."""
    coal = coal_module()
    n = 0
    for obj in geometry_model.geometryObjects:
        shape = obj.geometry
        if isinstance(shape, coal.BVHModelBase):
            # qhull's hull of the (scaled) vertices. Not buildConvexRepresentation: it keeps the
            # mesh's own triangles as the polytope, wrong for a non-convex mesh (off by cm here).
            shape.buildConvexHull(False, "Qt")
            obj.geometry = shape.convex
            n += 1
    return n


def link_objects(model, geometry_model) -> dict[str, list[int]]:
    """Link name -> indices of its geometry objects (Pinocchio keeps a frame per URDF link, also
    for links it merges into their parent body through a fixed joint)."""
    out: dict[str, list[int]] = {}
    for k, obj in enumerate(geometry_model.geometryObjects):
        out.setdefault(model.frames[obj.parentFrame].name, []).append(k)
    return out


class PairDistances:
    """Pinocchio + coal distances of link pairs on the convex shapes: every geometry object of
    one link against every one of the other (as PlaCo pairs them), a link pair's distance the
    smallest of its geometry pairs'."""

    def __init__(self, model, urdf: Path, dirs: list[str], pairs: list[tuple[str, str]]):
        self.model, self.data = model, model.createData()
        self.geom = pin.buildGeomFromUrdf(model, str(urdf), pin.GeometryType.COLLISION, package_dirs=dirs)
        self.meshes = to_convex_hulls(self.geom)
        objects = link_objects(model, self.geom)
        missing = sorted({link for pair in pairs for link in pair} - set(objects))
        if missing:
            raise SystemExit(f"{urdf.name}: Pinocchio loaded no collision shape on {missing}")
        self.pairs = list(pairs)
        owner = []  # geometry pair -> its link pair
        for n, (a, b) in enumerate(self.pairs):
            for i in objects[a]:
                for j in objects[b]:
                    self.geom.addCollisionPair(pin.CollisionPair(i, j))
                    owner.append(n)
        self.owner = np.array(owner, dtype=int)
        self.gdata = self.geom.createData()

    def geometry_pairs(self) -> set[frozenset[str]]:
        """The geometry pairs, by geometry object name (to compare with PlaCo's)."""
        names = [obj.name for obj in self.geom.geometryObjects]
        return {frozenset((names[p.first], names[p.second])) for p in self.geom.collisionPairs}

    def link_distances(self, qp: np.ndarray) -> np.ndarray:
        """(len(pairs),) signed distances at Pinocchio configuration ``qp`` [m]."""
        pin.computeDistances(self.model, self.data, self.geom, self.gdata, qp)
        d = np.full(len(self.pairs), np.inf)
        np.minimum.at(d, self.owner, [r.min_distance for r in self.gdata.distanceResults])
        return d

    def closest(self, qp: np.ndarray) -> tuple[float, tuple[str, str]]:
        d = self.link_distances(qp)
        k = int(np.argmin(d))
        return float(d[k]), self.pairs[k]

    def never_clear(self, configurations, margin: float) -> dict[tuple[str, str], float]:
        """The pairs closer than ``margin`` at every Pinocchio configuration of the iterable,
        with the largest distance each reached."""
        best = np.full(len(self.pairs), -np.inf)
        for qp in configurations:
            best = np.maximum(best, self.link_distances(qp))
        return {self.pairs[k]: float(best[k]) for k in np.flatnonzero(best < margin)}


def random_configurations(robot: mikp.Robot, checker, n: int, seed: int):
    """The neutral configuration, then n - 1 uniform within mikp's joint limits (a mimic leader's
    narrowed by its followers'; unbounded joints within +-pi), as Pinocchio configurations."""
    lo = np.clip(robot.lower, -np.pi, np.pi)
    hi = np.clip(robot.upper, -np.pi, np.pi)
    rng = np.random.default_rng(seed)
    yield checker.from_mikp(robot.joint_names, robot.neutral(), np.eye(4))
    for _ in range(n - 1):
        yield checker.from_mikp(robot.joint_names, rng.uniform(lo, hi), np.eye(4))


def with_temp_file(text: str, suffix: str, use):
    """``use(path)`` of a temporary file holding ``text`` (outside the repository), then removed."""
    fd, name = tempfile.mkstemp(suffix=suffix, prefix="stability_vs_placo-")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        return use(name)
    finally:
        os.unlink(name)


def mikp_with_pairs(urdf: Path, srdf: Path | None, keep: list[tuple[str, str]]) -> mikp.Robot:
    """mikp's robot whose ``collision_pairs`` are exactly ``keep``: the shipped SRDF (or an empty
    one) plus a ``disable_collisions`` entry for every other pair mikp would check with it."""
    base = srdf.read_text() if srdf else '<?xml version="1.0"?>\n<robot name="robot">\n</robot>\n'

    def load(text: str) -> mikp.Robot:
        return with_temp_file(text, ".srdf", lambda p: mikp.Robot.from_urdf(urdf, srdf=p))

    wanted = {frozenset(p) for p in keep}
    head, tag, tail = base.rpartition("</robot>")
    extra: list[tuple[str, str]] = []
    robot = load(base)
    # an SRDF with no disable_collisions entry leaves mikp sampling its pairs, one with some does
    # not (more candidates then): disable what is still extra until nothing is
    for _ in range(4):
        more = [p for p in robot.collision_pairs if frozenset(p) not in wanted]
        if not more:
            break
        extra += more
        lines = "".join(f'    <disable_collisions link1="{a}" link2="{b}" reason="Benchmark"/>\n' for a, b in extra)
        robot = load(head + lines + tag + tail)
    got = {frozenset(p) for p in robot.collision_pairs}
    if got != wanted:
        raise SystemExit(f"{urdf.name}: with the written SRDF mikp checks {len(got)} pairs, not the {len(wanted)} asked")
    return robot


def setup_self_collision(spec: RobotSpec, rdir: Path, robot: mikp.Robot, checker, args) -> tuple[mikp.Robot, dict]:
    """The pair list of the three parties, mikp's robot that checks exactly it, and the checker's
    distance model (``checker.collision``)."""
    margin = args.self_collision
    urdf, srdf = rdir / spec.urdf, (rdir / spec.srdf if spec.srdf else None)
    pairs = list(robot.collision_pairs)
    dist = PairDistances(checker.model, urdf, package_dirs(rdir), pairs)
    dropped = {}
    if not args.all_pairs:
        # a pair never `margin` apart makes SelfCollision(margin) infeasible everywhere
        dropped = dist.never_clear(random_configurations(robot, checker, SC_SAMPLES, args.seed), margin)
    if dropped:
        keep = [p for p in pairs if p not in dropped]
        robot = mikp_with_pairs(urdf, srdf, keep)
        dist = PairDistances(checker.model, urdf, package_dirs(rdir), keep)
    checker.collision, checker.sc_margin = dist, margin
    # the start, and mikp's distances against coal's there: the same shapes, so the same numbers
    q0 = robot.neutral()
    d0 = dist.link_distances(checker.from_mikp(robot.joint_names, q0, np.eye(4)))
    mk0 = {frozenset((r.a, r.b)): r.distance for r in robot.distances(q0, base_pose=np.eye(4))}
    k0 = int(np.argmin(d0))
    info = dict(
        source=f"`{Path(spec.srdf).name}`" if srdf else "no SRDF: mikp's sampled pairs",
        candidates=len(pairs),
        dropped=dropped,
        pairs=dist.pairs,
        geometry_pairs=len(dist.owner),
        meshes=dist.meshes,
        start_closest=(float(d0[k0]), dist.pairs[k0]),
        start_below=int(np.sum(d0 < margin)),
        start_agree=max(abs(mk0[frozenset(p)] - d0[k]) for k, p in enumerate(dist.pairs)),
    )
    return robot, info


class Checker:
    """Pinocchio free-flyer model of the URDF; checks a configuration against the task (and,
    once ``collision`` is set, the self-distances: see :func:`setup_self_collision`)."""

    def __init__(self, xml: str, spec: RobotSpec, contacts: np.ndarray, mimic: dict):
        self.model = pin.buildModelFromXML(strip_geometry(xml), pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        self.spec = spec
        self.contacts = contacts
        self.mimic = mimic
        self.hand_id = self.model.getFrameId(spec.hand, pin.BODY)
        self.feet_ids = [self.model.getFrameId(f, pin.BODY) for f in spec.feet]
        self.feet_start: list[pin.SE3] = []
        self.collision: PairDistances | None = None
        self.sc_margin = 0.0

    def q_index(self, joint: str) -> int:
        return self.model.joints[self.model.getJointId(joint)].idx_q

    def from_mikp(self, names: list[str], q: np.ndarray, base_pose: np.ndarray) -> np.ndarray:
        qp = pin.neutral(self.model)
        qp[:3] = base_pose[:3, 3]
        qp[3:7] = pin.Quaternion(base_pose[:3, :3]).normalized().coeffs()  # x, y, z, w
        values = dict(zip(names, q))
        for follower, (leader, mult, off) in self.mimic.items():
            values[follower] = mult * values[leader] + off
        for name, v in values.items():
            qp[self.q_index(name)] = v
        return qp

    def fk(self, qp: np.ndarray) -> None:
        pin.framesForwardKinematics(self.model, self.data, qp)

    def set_start(self, qp: np.ndarray) -> None:
        self.fk(qp)
        self.feet_start = [self.data.oMf[i].copy() for i in self.feet_ids]
        pts = np.array([self.data.oMf[i].act(c) for i in self.feet_ids for c in self.contacts])
        self.hull_start = convex_hull(pts[:, :2])

    def check(self, qp: np.ndarray, target: np.ndarray) -> dict:
        self.fk(qp)
        hand = float(np.linalg.norm(self.data.oMf[self.hand_id].translation - target))
        foot_pos, foot_rot = 0.0, 0.0
        pts = []
        for i, start in zip(self.feet_ids, self.feet_start):
            m = self.data.oMf[i]
            foot_pos = max(foot_pos, float(np.linalg.norm(m.translation - start.translation)))
            foot_rot = max(foot_rot, float(np.linalg.norm(pin.log3(start.rotation.T @ m.rotation))))
            pts += [m.act(c) for c in self.contacts]
        hull = convex_hull(np.array(pts)[:, :2])
        com = pin.centerOfMass(self.model, self.data, qp)  # every body: the root is on the free flyer
        margin = signed_distance(com[:2], hull)
        lo, hi = self.model.lowerPositionLimit[7:], self.model.upperPositionLimit[7:]
        limit_excess = float(max(0.0, np.max(lo - qp[7:]), np.max(qp[7:] - hi)))
        ok = hand <= POS_TOL and foot_pos <= POS_TOL and foot_rot <= ROT_TOL and margin >= MARGIN - MARGIN_SLACK
        out = dict(ok=ok, hand=hand, foot_pos=foot_pos, foot_rot=foot_rot, margin=margin, limit_excess=limit_excess)
        if self.collision is not None:
            out["self_dist"], out["self_pair"] = self.collision.closest(qp)
            out["self_ok"] = out["self_dist"] >= self.sc_margin - SC_SLACK
            out["ok"] = ok and out["self_ok"]
        return out


# --------------------------------------------------------------------------------------------
# The two solvers
# --------------------------------------------------------------------------------------------


@dataclass
class Outcome:
    wall: float
    cpu: float
    check: dict
    info: dict = field(default_factory=dict)


class MikpSide:
    def __init__(
        self,
        robot: mikp.Robot,
        spec: RobotSpec,
        supports,
        q0,
        restarts: int,
        checker: Checker,
        sc_margin: float | None = None,
    ):
        self.robot, self.spec, self.supports, self.q0 = robot, spec, supports, q0
        self.restarts, self.checker = restarts, checker
        self.constraints = [mikp.Stability(MARGIN)]
        if sc_margin is not None:
            self.constraints.append(mikp.SelfCollision(sc_margin))

    def solve(self, target: np.ndarray, restarts: int | None = None, seed: int = 0) -> Outcome:
        goal = [mikp.Target(self.spec.hand, target)]
        c0, t0 = time.process_time(), time.perf_counter()
        sol = self.robot.solve(
            goal,
            supports=self.supports,
            q0=self.q0,
            constraints=self.constraints,
            restarts=self.restarts if restarts is None else restarts,
            seed=seed,
        )
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        qp = self.checker.from_mikp(self.robot.joint_names, sol.q, sol.base_pose)
        info = dict(
            success=sol.success,
            status=sol.status,
            margin=sol.margin,
            residual=sol.residual,
            start=sol.start_index,
            iterations=sol.iterations,
            reported_time=sol.time,
            min_distance=sol.min_distance,
        )
        return Outcome(wall, cpu, self.checker.check(qp, target), info)


class PlacoSide:
    def __init__(
        self,
        xml: str,
        spec: RobotSpec,
        names: list[str],
        q0: np.ndarray,
        hull_ccw,
        mimic,
        checker,
        max_iter,
        step_limit,
        sc_package_dir: str | None = None,
    ):
        """With ``sc_package_dir`` (``--self-collision``): the collision geometry too, its meshes
        found under that directory, and the checker's pairs and margin."""
        sc = checker.collision if sc_package_dir is not None else None
        if sc is None:
            self.robot = placo.RobotWrapper("", placo.Flags.ignore_collisions, strip_geometry(xml))
        else:
            # ignore_collisions: no pairs yet (else PlaCo pairs every two shapes); ours come below
            self.robot = placo.RobotWrapper(sc_package_dir, placo.Flags.ignore_collisions, strip_geometry(xml, True))
            self.meshes = to_convex_hulls(self.robot.collision_model)  # mikp's and the check's shapes
            pairs_json = json.dumps([list(p) for p in sc.pairs])
            with_temp_file(pairs_json, ".json", self.robot.load_collision_pairs)
            model = self.robot.collision_model
            names_g = [obj.name for obj in model.geometryObjects]
            placo_pairs = {frozenset((names_g[p.first], names_g[p.second])) for p in model.collisionPairs}
            if placo_pairs != sc.geometry_pairs() or self.meshes != sc.meshes:
                raise SystemExit(
                    f"{spec.label}: PlaCo checks {len(placo_pairs)} geometry pairs ({self.meshes} hulls), "
                    f"the check {len(sc.geometry_pairs())} ({sc.meshes})"
                )
        for name, v in zip(names, q0):
            self.robot.set_joint(name, float(v))
        for follower, (leader, mult, off) in mimic.items():
            self.robot.set_joint(follower, mult * float(q0[names.index(leader)]) + off)
        self.robot.set_T_world_fbase(np.eye(4))
        self.robot.update_kinematics()
        self.solver = placo.KinematicsSolver(self.robot)
        self.solver.enable_joint_limits(True)
        if step_limit > 0:  # velocity limits with dt = 1: at most step_limit per joint and iteration
            self.robot.set_velocity_limits(step_limit)
            self.solver.dt = 1.0
            self.solver.enable_velocity_limits(True)
        # PlaCo's URDF model keeps mimic joints independent: freeze them and their leaders
        # (the grippers) so that it cannot move them apart.
        self.masked = sorted(set(mimic) | {leader for leader, _, _ in mimic.values()})
        for name in self.masked:
            self.solver.mask_dof(name)
        for foot in spec.feet:
            task = self.solver.add_frame_task(foot, self.robot.get_T_world_frame(foot))
            task.configure(foot, "hard", 1.0, 1.0)
        self.hand_task = self.solver.add_position_task(spec.hand, np.zeros(3))
        self.hand_task.configure("hand", "soft", 1.0)
        clockwise = [np.array(v, dtype=float) for v in hull_ccw[::-1]]
        self.com = self.solver.add_com_polygon_constraint(clockwise, MARGIN)
        self.com.configure("com_polygon", "hard")
        if sc is not None:
            self.avoid = self.solver.add_avoid_self_collisions_constraint()
            self.avoid.self_collisions_margin = checker.sc_margin
            # pairs closer than this get a row, as mikp measures those within its activation
            self.avoid.self_collisions_trigger = checker.sc_margin + SC_ACTIVATION
            self.avoid.configure("self_collisions", "hard")
            got = (self.avoid.self_collisions_margin, self.avoid.self_collisions_trigger)
            if got != (checker.sc_margin, checker.sc_margin + SC_ACTIVATION):
                raise SystemExit(f"{spec.label}: PlaCo's self-collision margin and trigger are {got}")
        self.q0 = self.robot.state.q.copy()
        self.spec, self.checker, self.max_iter = spec, checker, max_iter
        # map PlaCo's q to the checker's q by joint name
        pm, cm = self.robot.model, checker.model
        self.index = [(cm.joints[j].idx_q, pm.joints[pm.getJointId(cm.names[j])].idx_q, cm.joints[j].nq) for j in range(1, cm.njoints)]
        self.sc_agree = self.start_agreement() if sc is not None else None

    def start_agreement(self) -> float:
        """Largest difference between PlaCo's geometry-pair distances and the check's at the start."""
        sc = self.checker.collision
        sc.link_distances(self.to_checker(self.q0))
        names = [obj.name for obj in sc.geom.geometryObjects]
        ours = {
            frozenset((names[p.first], names[p.second])): r.min_distance
            for p, r in zip(sc.geom.collisionPairs, sc.gdata.distanceResults)
        }
        placo_names = [obj.name for obj in self.robot.collision_model.geometryObjects]
        theirs = {frozenset((placo_names[d.objA], placo_names[d.objB])): d.min_distance for d in self.robot.distances()}
        return max(abs(d - ours[k]) for k, d in theirs.items())

    def to_checker(self, q: np.ndarray) -> np.ndarray:
        qp = pin.neutral(self.checker.model)
        for ci, pi, nq in self.index:
            qp[ci : ci + nq] = q[pi : pi + nq]
        return qp

    def solve(self, target: np.ndarray) -> Outcome:
        robot, hand = self.robot, self.spec.hand
        status, it = "max_iterations", 0
        c0, t0 = time.process_time(), time.perf_counter()
        robot.state.q = self.q0.copy()
        robot.update_kinematics()
        self.hand_task.target_world = target
        try:
            for it in range(1, self.max_iter + 1):
                dq = self.solver.solve(True)
                robot.update_kinematics()
                if np.linalg.norm(robot.get_T_world_frame(hand)[:3, 3] - target) < PLACO_HAND_TOL:
                    status = "converged"
                    break
                if np.max(np.abs(dq)) < PLACO_STEP_TOL:
                    status = "stalled"
                    break
        except RuntimeError as e:  # placo's QPError
            status = "QPError" if "nfeasible" in str(e) or "QP" in str(e) else f"error: {e}"
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        qp = self.to_checker(robot.state.q.copy())
        return Outcome(wall, cpu, self.checker.check(qp, target), dict(status=status, iterations=it))


# --------------------------------------------------------------------------------------------
# Main
# --------------------------------------------------------------------------------------------


def pct(x: list[float], p: float) -> float:
    return float(np.percentile(np.asarray(x), p)) if x else float("nan")


def ms(x: float) -> str:
    return "–" if not np.isfinite(x) else (f"{x * 1e3:.2f}" if x < 0.1 else f"{x * 1e3:.0f}")


def mm(x: float) -> str:
    return "–" if not np.isfinite(x) else f"{x * 1e3:.2f}"


def run_robot(spec: RobotSpec, rdir: Path, args) -> dict:
    path = rdir / spec.urdf
    xml = path.read_text()
    root = ET.fromstring(xml)
    mimic = mimic_joints(root)
    sc_on = args.self_collision is not None
    # with --self-collision, the pairs come from the shipped SRDF where there is one
    robot = mikp.Robot.from_urdf(path, srdf=rdir / spec.srdf) if sc_on and spec.srdf else mikp.Robot.from_urdf(path)
    q0 = robot.neutral()
    names = robot.joint_names
    if spec.contacts is None:
        supports = [mikp.Support(f) for f in spec.feet]  # mikp's default: the collision primitives
        contacts = primitive_contacts(root, spec.feet[0])
        if not np.allclose(contacts, primitive_contacts(root, spec.feet[1])):
            raise SystemExit("the two feet have different collision primitives")
        contact_note = f"{len(contacts)} collision primitives per foot (mikp default contacts)"
    else:
        contacts = spec.contacts
        supports = [mikp.Support(f, contacts=contacts) for f in spec.feet]
        contact_note = f"{len(contacts)} given points per foot"

    checker = Checker(xml, spec, contacts, mimic)
    checker.set_start(checker.from_mikp(names, q0, np.eye(4)))
    sc_info = None
    if sc_on:
        robot, sc_info = setup_self_collision(spec, rdir, robot, checker, args)
    hull = checker.hull_start
    # the task is the same for both: mikp's own polygon must be this script's hull
    mikp_hull = robot.support_polygon(q0, supports)
    if len(mikp_hull) != len(hull):
        raise SystemExit(f"{spec.label}: mikp's support polygon {mikp_hull} differs from {hull}")
    shift = int(np.argmin(np.linalg.norm(mikp_hull - hull[0], axis=1)))
    poly_diff = float(np.max(np.abs(np.roll(mikp_hull, -shift, axis=0) - hull)))
    gcom0 = pin.centerOfMass(checker.model, checker.data, checker.from_mikp(names, q0, np.eye(4)))[:2]
    margin0 = signed_distance(gcom0, hull)
    mass_urdf = sum(float(m.get("value")) for m in root.iter("mass"))
    mass_pin = pin.computeTotalMass(checker.model)
    hand0 = robot.link_pose(q0, spec.hand)[:3, 3]

    rng = np.random.default_rng(args.seed)
    targets = [hand0 + rng.uniform(BOX_LO, BOX_HI) for _ in range(args.targets)]

    ms_side = MikpSide(robot, spec, supports, q0, args.restarts, checker, args.self_collision)
    pl_side = None
    if placo is not None:
        pl_side = PlacoSide(
            xml,
            spec,
            names,
            q0,
            hull,
            mimic,
            checker,
            args.placo_max_iter,
            args.placo_step_limit,
            package_dirs(rdir)[0] if sc_on else None,  # PlaCo takes one directory
        )
        # same start: PlaCo's feet and hand where the checker puts them
        pl_side.robot.update_kinematics()
        for foot, start in zip(spec.feet, checker.feet_start):
            d = np.max(np.abs(pl_side.robot.get_T_world_frame(foot) - start.homogeneous))
            if d > 1e-9:
                raise SystemExit(f"{spec.label}: PlaCo's start pose of {foot} differs by {d}")

    # warm-up (thread pool, caches) on targets outside the measured set
    warm = np.random.default_rng(args.seed + 1000)
    for _ in range(3):
        t = hand0 + warm.uniform(BOX_LO, BOX_HI)
        ms_side.solve(t)
        if pl_side:
            pl_side.solve(t)

    mk: list[Outcome] = []
    pl: list[Outcome] = []
    for i, t in enumerate(targets):
        if i % 2 == 0 or pl_side is None:
            mk.append(ms_side.solve(t))
            if pl_side:
                pl.append(pl_side.solve(t))
        else:
            pl.append(pl_side.solve(t))
            mk.append(ms_side.solve(t))

    # diagnosis of mikp's failures: more restarts, another seed (not timed in the table)
    retry = []
    if args.diagnose_restarts > 0:
        for i, o in enumerate(mk):
            if not o.check["ok"]:
                r = ms_side.solve(targets[i], restarts=args.diagnose_restarts, seed=1)
                retry.append((i, r))
    return dict(
        spec=spec,
        dof=robot.dof,
        contact_note=contact_note,
        hull=hull,
        poly_diff=poly_diff,
        margin0=margin0,
        mass=(mass_urdf, mass_pin, robot.total_mass),
        masked=pl_side.masked if pl_side else [],
        placo_sc_agree=pl_side.sc_agree if pl_side else None,
        hand0=hand0,
        targets=targets,
        mikp=mk,
        placo=pl,
        retry=retry,
        sc=sc_info,
    )


def summary_row(label: str, lib: str, outs: list[Outcome], self_distance: bool = False) -> str:
    n = len(outs)
    ok = [o for o in outs if o.check["ok"]]
    margins = [o.check["margin"] for o in outs]
    walls = [o.wall for o in outs]
    cpus = [o.cpu for o in outs]
    ok_walls = [o.wall for o in ok]
    return (
        f"| {label} | {lib} | {len(ok)}/{n} ({100 * len(ok) / n:.0f}%) | {mm(pct(margins, 50))} | "
        f"{mm(pct([o.check['margin'] for o in ok], 50))} | {ms(pct(walls, 50))} | {ms(pct(walls, 95))} | "
        f"{ms(pct(ok_walls, 50))} | {ms(pct(cpus, 50))} |"
        + (f" {mm(pct([o.check['self_dist'] for o in outs], 50))} |" if self_distance else "")
    )


def ratio(a: float, b: float) -> str:
    return f"{a / b:.2f}" if np.isfinite(a) and np.isfinite(b) and b > 0 else "–"


def ratio_row(r: dict) -> str:
    """mikp's median over PlaCo's, of the wall time (all answers, successes) and the CPU time."""
    mk, pl = r["mikp"], r["placo"]

    def med(outs, key, only_ok=False):
        return pct([getattr(o, key) for o in outs if o.check["ok"] or not only_ok], 50)

    return (
        f"| {r['spec'].label} | {ratio(med(mk, 'wall'), med(pl, 'wall'))} | "
        f"{ratio(med(mk, 'wall', True), med(pl, 'wall', True))} | {ratio(med(mk, 'cpu'), med(pl, 'cpu'))} |"
    )


def print_sc_agreement(mk: list[Outcome], margin: float) -> None:
    """mikp's own smallest distance (``Solution.min_distance``) against the check's, every answer."""
    diffs = [abs(o.info["min_distance"] - o.check["self_dist"]) for o in mk if o.info["min_distance"] is not None]
    if not diffs:
        return
    worst = max(range(len(mk)), key=lambda i: abs(mk[i].info["min_distance"] - mk[i].check["self_dist"]))
    claims = sum(1 for o in mk if o.info["min_distance"] >= margin - SC_SLACK and not o.check["self_ok"])
    w = mk[worst]
    print(
        f"- mikp `Solution.min_distance` vs the checked closest pair, every answer: max |difference| "
        f"{max(diffs):.1e} m (target {worst}: mikp {w.info['min_distance'] * 1e3:.3f} mm, coal "
        f"{w.check['self_dist'] * 1e3:.3f} mm, `{w.check['self_pair'][0]}`-`{w.check['self_pair'][1]}`); "
        f"mikp clear but the check not: {claims}"
    )


def print_close_pairs(lib: str, checks: list[dict]) -> None:
    """Which pairs were too close in the failures, the most frequent first."""
    counts: dict[tuple[str, str], int] = {}
    for x in checks:
        if not x["self_ok"]:
            counts[x["self_pair"]] = counts.get(x["self_pair"], 0) + 1
    if counts:
        top = sorted(counts.items(), key=lambda kv: -kv[1])[:4]
        listed = ", ".join(f"`{a}`-`{b}` {n}" for (a, b), n in top)
        print(f"- {lib} closest pair in the failures with a pair too close: {listed}")


def print_sc_setup(r: dict, margin: float) -> None:
    sc = r["sc"]
    dropped = ", ".join(f"`{a}`-`{b}` (at most {d * 1e3:.1f} mm)" for (a, b), d in sc["dropped"].items())
    d0, (a0, b0) = sc["start_closest"]
    print(
        f"- {r['spec'].label} self-collision: {sc['candidates']} link pairs from mikp's `collision_pairs` "
        f"({sc['source']}); "
        + (
            f"dropped {len(sc['dropped'])} never {margin * 1e3:g} mm apart in {SC_SAMPLES} random configurations: "
            f"{dropped}; "
            if sc["dropped"]
            else "none dropped; "
        )
        + f"{len(sc['pairs'])} checked by all three ({sc['geometry_pairs']} geometry pairs, {sc['meshes']} meshes as "
        f"convex hulls); at the start the closest is `{a0}`-`{b0}` at {d0 * 1e3:.1f} mm, {sc['start_below']} pairs "
        f"closer than the margin; there mikp's `distances` and coal's differ by at most {sc['start_agree']:.1e} m "
        f"on every pair"
        + (
            f", PlaCo's `distances` and coal's by at most {r['placo_sc_agree']:.1e} m on every geometry pair"
            if r["placo_sc_agree"] is not None
            else ""
        )
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--targets", type=int, default=100, help="random hand targets per robot (default 100)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the targets (default 0)")
    ap.add_argument("--restarts", type=int, default=8, help="mikp's restarts (default 8)")
    ap.add_argument("--placo-max-iter", type=int, default=200, help="PlaCo iteration budget (default 200)")
    ap.add_argument(
        "--placo-step-limit",
        type=float,
        default=0.0,
        help="PlaCo variant: velocity limits with dt=1, i.e. at most this change per joint and iteration "
        "[rad or m] (default 0: off, PlaCo's defaults)",
    )
    ap.add_argument(
        "--diagnose-restarts",
        type=int,
        default=64,
        help="re-solve mikp's failures with this many restarts and seed 1 (0: skip; default 64)",
    )
    ap.add_argument(
        "--self-collision",
        type=float,
        metavar="MARGIN",
        help="also keep every checked link pair MARGIN [m] apart (mikp's SelfCollision, PlaCo's "
        "avoid-self-collisions constraint, checked with Pinocchio + coal on convex hulls); default off",
    )
    ap.add_argument(
        "--all-pairs",
        action="store_true",
        help=f"with --self-collision: keep the pairs never MARGIN apart in {SC_SAMPLES} random configurations "
        "(the task is then infeasible everywhere)",
    )
    ap.add_argument("--robots-dir", help="example-robot-data's robots/ directory")
    ap.add_argument("--verbose", action="store_true", help="print every failure")
    args = ap.parse_args()
    sc_on = args.self_collision is not None
    if args.all_pairs and not sc_on:
        ap.error("--all-pairs needs --self-collision")
    if sc_on and not args.self_collision > 0:
        ap.error("--self-collision needs a positive margin")

    rdir = robots_dir(args.robots_dir)
    if rdir is None:
        sys.exit("example-robot-data's robots/ directory not found (pip install example-robot-data or --robots-dir)")

    title = "# mikp vs PlaCo: whole-body reaching with static stability"
    print(title + (" and self-collision" if sc_on else "") + "\n")
    print_machine()
    if placo is None:
        print("- placo not installed: mikp alone")
    print(
        f"- {args.targets} targets per robot (seed {args.seed}), offsets from the neutral hand position in "
        f"[{BOX_LO[0]}, {BOX_HI[0]}] x [{BOX_LO[1]}, {BOX_HI[1]}] x [{BOX_LO[2]}, {BOX_HI[2]}] m; "
        f"mikp restarts={args.restarts}; PlaCo budget {args.placo_max_iter} iterations"
        + (f", step limit {args.placo_step_limit:g} per iteration" if args.placo_step_limit > 0 else "")
    )
    print(
        f"- check (Pinocchio): hand <= {POS_TOL:g} m, feet <= {POS_TOL:g} m / {ROT_TOL:g} rad, "
        f"GCoM margin >= {MARGIN:g} - {MARGIN_SLACK:g} m"
        + (
            f", every checked link pair >= {args.self_collision:g} - {SC_SLACK:g} m apart (coal; meshes as convex "
            f"hulls, primitives exact); PlaCo: hard self-collision constraint, margin {args.self_collision:g} m, "
            f"trigger {args.self_collision + SC_ACTIVATION:g} m"
            if sc_on
            else ""
        )
        + "\n"
    )

    busy0 = cpu_jiffies()
    cpu0 = time.process_time()
    wall0 = time.perf_counter()
    results = [run_robot(spec, rdir, args) for spec in ROBOTS]
    wall = time.perf_counter() - wall0
    busy1 = cpu_jiffies()

    print("## Setup\n")
    for r in results:
        s = r["spec"]
        m_urdf, m_pin, m_mikp = r["mass"]
        print(
            f"- {s.label}: mikp dof {r['dof']}, hand `{s.hand}`, feet `{s.feet[0]}`/`{s.feet[1]}`, "
            f"{r['contact_note']}; support polygon {len(r['hull'])} vertices, "
            f"x [{r['hull'][:, 0].min():.4f}, {r['hull'][:, 0].max():.4f}], "
            f"y [{r['hull'][:, 1].min():.4f}, {r['hull'][:, 1].max():.4f}] m "
            f"(mikp's `support_polygon` differs by {r['poly_diff']:.1e}); neutral GCoM margin "
            f"{r['margin0'] * 1e3:.1f} mm; mass URDF {m_urdf:.4f} / Pinocchio {m_pin:.4f} / mikp {m_mikp:.4f} kg; "
            f"neutral hand at ({', '.join(f'{v:.3f}' for v in r['hand0'])})"
            + (f"; PlaCo masks {len(r['masked'])} gripper joints" if r["masked"] else "")
        )
    if sc_on:
        for r in results:
            print_sc_setup(r, args.self_collision)
    print()

    print("## Results\n")
    print(
        "| robot | library | success | median margin, all [mm] | median margin, successes [mm] | "
        "median time [ms] | p95 time [ms] | median time, successes [ms] | median CPU time [ms] |"
        + (" median closest pair [mm] |" if sc_on else "")
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|" + ("---:|" if sc_on else ""))
    for r in results:
        print(summary_row(r["spec"].label, f"mikp (restarts={args.restarts})", r["mikp"], sc_on))
        if r["placo"]:
            print(summary_row(r["spec"].label, "PlaCo", r["placo"], sc_on))
    print()
    if sc_on and any(r["placo"] for r in results):
        print("Ratio of medians, mikp / PlaCo:\n")
        print("| robot | time | time, successes | CPU time |")
        print("|---|---:|---:|---:|")
        for r in results:
            if r["placo"]:
                print(ratio_row(r))
        print()

    print("## Outcomes\n")
    for r in results:
        label = r["spec"].label
        mk, pl = r["mikp"], r["placo"]
        both = sum(1 for i in range(len(mk)) if mk[i].check["ok"] and pl and pl[i].check["ok"])
        only_m = sum(1 for i in range(len(mk)) if mk[i].check["ok"] and pl and not pl[i].check["ok"])
        only_p = sum(1 for i in range(len(mk)) if not mk[i].check["ok"] and pl and pl[i].check["ok"])
        neither = sum(1 for i in range(len(mk)) if not mk[i].check["ok"] and pl and not pl[i].check["ok"])
        print(f"### {label}\n")
        if pl:
            print(f"- both succeed: {both}; mikp only: {only_m}; PlaCo only: {only_p}; neither: {neither}")
        starts = [o.info["start"] for o in mk if o.check["ok"]]
        print(f"- mikp successes from q0 (start 0): {starts.count(0)}, from a random restart: {len(starts) - starts.count(0)}")
        mstat: dict[str, int] = {}
        for o in mk:
            key = f"{o.info['status']}/{'ok' if o.info['success'] else 'fail'}"
            mstat[key] = mstat.get(key, 0) + 1
        print(f"- mikp status/success: {', '.join(f'{k}: {v}' for k, v in sorted(mstat.items()))}")
        if pl:
            pstat: dict[str, int] = {}
            for o in pl:
                key = f"{o.info['status']}/{'ok' if o.check['ok'] else 'fail'}"
                pstat[key] = pstat.get(key, 0) + 1
            print(f"- PlaCo loop status/check: {', '.join(f'{k}: {v}' for k, v in sorted(pstat.items()))}")
            its = [o.info["iterations"] for o in pl if o.check["ok"]]
            if its:
                print(f"- PlaCo iterations on successes: median {np.median(its):.0f}, max {max(its)}")
        ok_m = [o for o in mk if o.check["ok"]]
        if ok_m:
            print(
                f"- mikp on successes: iterations median {np.median([o.info['iterations'] for o in ok_m]):.0f}; "
                f"its own `Solution.time` median {np.median([o.info['reported_time'] for o in ok_m]) * 1e3:.2f} ms; "
                f"max |Solution.margin - checked margin| {max(abs(o.info['margin'] - o.check['margin']) for o in ok_m):.1e} m"
            )
        if sc_on:
            print_sc_agreement(mk, args.self_collision)
        for lib, outs in (("mikp", mk), ("PlaCo", pl)):
            bad = [o for o in outs if not o.check["ok"]]
            if bad:
                c = [o.check for o in bad]

                def placed(x):  # hand and feet where they must be
                    return x["hand"] <= POS_TOL and x["foot_pos"] <= POS_TOL and x["foot_rot"] <= ROT_TOL

                print(
                    f"- {lib} failures: {len(bad)}, time median {np.median([o.wall for o in bad]) * 1e3:.1f} ms; "
                    f"hand off (> {POS_TOL:g} m): {sum(x['hand'] > POS_TOL for x in c)}, "
                    f"feet moved: {sum(x['foot_pos'] > POS_TOL or x['foot_rot'] > ROT_TOL for x in c)} "
                    f"(max {max(x['foot_pos'] for x in c) * 1e3:.1f} mm / {max(x['foot_rot'] for x in c):.3f} rad), "
                    f"margin short: {sum(x['margin'] < MARGIN - MARGIN_SLACK for x in c)} "
                    f"(negative: {sum(x['margin'] < 0 for x in c)}), "
                    f"only the margin short: {sum(placed(x) and x.get('self_ok', True) for x in c)}"
                    + (
                        f", a pair too close: {sum(not x['self_ok'] for x in c)} "
                        f"(closest {min(x['self_dist'] for x in c) * 1e3:.2f} mm), only a pair too close: "
                        f"{sum(placed(x) and x['margin'] >= MARGIN - MARGIN_SLACK and not x['self_ok'] for x in c)}"
                        if sc_on
                        else ""
                    )
                )
                if sc_on:
                    print_close_pairs(lib, c)
        # disagreements between mikp's verdict and the check
        for i, o in enumerate(mk):
            if o.info["success"] != o.check["ok"]:
                c = o.check
                print(
                    f"- **mikp verdict differs from the check** on target {i} {np.round(r['targets'][i], 6).tolist()}: "
                    f"success={o.info['success']}, check hand {c['hand']:.2e} m, feet {c['foot_pos']:.2e} m / "
                    f"{c['foot_rot']:.2e} rad, margin {c['margin']:.6f} (mikp {o.info['margin']})"
                    + (
                        f", closest pair `{c['self_pair'][0]}`-`{c['self_pair'][1]}` {c['self_dist']:.6f} "
                        f"(mikp {o.info['min_distance']})"
                        if sc_on
                        else ""
                    )
                )
            if o.check["limit_excess"] > LIMIT_SLACK:
                print(f"- mikp target {i}: a joint {o.check['limit_excess']:.2e} outside its limits")
        for i, o in enumerate(pl):
            if o.check["limit_excess"] > LIMIT_SLACK:
                print(f"- PlaCo target {i}: a joint {o.check['limit_excess']:.2e} outside its limits")
        fails = [(i, o) for i, o in enumerate(mk) if not o.check["ok"]]
        if fails:
            res = [o.info["residual"] for _, o in fails]
            marg = [o.check["margin"] for _, o in fails]
            hand = [o.check["hand"] for _, o in fails]
            print(
                f"- mikp failures in detail: hand error median {np.median(hand):.3f} m "
                f"(min {min(hand):.2e}, max {max(hand):.3f}); residual median {np.median(res):.3f}; "
                f"checked margin median {np.median(marg) * 1e3:.2f} mm (min {min(marg) * 1e3:.2f}, max {max(marg) * 1e3:.2f})"
                + (f"; closest pair median {np.median([o.check['self_dist'] for _, o in fails]) * 1e3:.2f} mm" if sc_on else "")
            )
            near = [i for i, o in fails if o.check["hand"] < 0.01]
            if near:
                print(f"- mikp failures with the hand within 1 cm: {len(near)} (targets {near})")
        if r["retry"]:
            fixed = [i for i, o in r["retry"] if o.check["ok"]]
            print(
                f"- mikp failures re-solved with restarts={args.diagnose_restarts}, seed 1: "
                f"{len(fixed)}/{len(r['retry'])} succeed"
                + (f" (targets {fixed})" if fixed else "")
                + f"; re-solve time median {np.median([o.wall for _, o in r['retry']]) * 1e3:.0f} ms"
            )
        if args.verbose:
            for i, o in fails:
                p = pl[i] if pl else None
                print(
                    f"  - target {i} offset {np.round(r['targets'][i] - r['hand0'], 3).tolist()}: mikp {o.info['status']} "
                    f"residual {o.info['residual']:.3e}, hand {o.check['hand']:.3e} m, feet {o.check['foot_pos'] * 1e3:.1f} mm / "
                    f"{o.check['foot_rot']:.3f} rad, margin {o.check['margin'] * 1e3:.2f} mm "
                    f"(Solution.margin {o.info['margin'] * 1e3:.2f}), start {o.info['start']}, {o.wall * 1e3:.1f} ms"
                    + (f", closest pair {o.check['self_dist'] * 1e3:.2f} mm" if sc_on else "")
                    + (f" | PlaCo {p.info['status']} ok={p.check['ok']} hand {p.check['hand']:.2e}" if p else "")
                )
        print()

    cpu = time.process_time() - cpu0
    if busy0 and busy1:
        busy = (busy1[0] - busy0[0]) / max(1, busy1[1] - busy0[1]) * nproc()
        other = max(0.0, busy - cpu / wall)
        print(f"Run time {wall:.0f} s; other processes used about {100 * other / nproc():.0f}% of the CPUs.")
    else:
        print(f"Run time {wall:.0f} s.")


if __name__ == "__main__":
    main()
