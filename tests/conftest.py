"""Shared helpers for the cross-check tests: locating example-robot-data and reading URDF facts.

The URDF robots come from the ``example-robot-data`` package (installed by the README's test
command). It is not optional: when it is missing, the tests that need it fail with a message
saying how to install it; nothing is skipped.
"""

from __future__ import annotations

import site
import sys
import sysconfig
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import numpy as np
import pytest

import mikp

_RELATIVE = Path("cmeel.prefix") / "share" / "example-robot-data" / "robots"

#: Test robots: id -> path under example-robot-data's ``robots`` directory.
URDF_ROBOTS: dict[str, str] = {
    "panda": "panda_description/urdf/panda.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "talos": "talos_data/robots/talos_full_v2.urdf",
    "g1": "g1_description/urdf/g1_29dof_rev_1_0.urdf",
    "icub": "icub_description/robots/icub.urdf",
}


def _candidate_site_dirs() -> list[Path]:
    dirs = [sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]]
    try:
        dirs += site.getsitepackages()
    except AttributeError:  # some virtualenv flavours
        pass
    dirs.append(site.getusersitepackages())
    dirs += [p for p in sys.path if p]
    dirs.append(sys.prefix)
    out: list[Path] = []
    for d in dirs:
        p = Path(d)
        if p not in out:
            out.append(p)
    return out


@cache
def find_robots_dir() -> Path | None:
    """example-robot-data's ``robots`` directory, or None when the package is not installed."""
    for d in _candidate_site_dirs():
        cand = d / _RELATIVE
        if cand.is_dir():
            return cand
    return None


def robots_dir() -> Path:
    """Like :func:`find_robots_dir`, but fails the calling test when the data is missing."""
    d = find_robots_dir()
    if d is None:
        searched = "\n  ".join(str(p / _RELATIVE) for p in _candidate_site_dirs())
        pytest.fail(
            "example-robot-data is not installed (needed by the URDF cross-checks); install the "
            "test extras, e.g. `pip install -e '.[test]'` or `pip install example-robot-data`. "
            f"Searched:\n  {searched}",
            pytrace=False,
        )
    return d


def urdf_path(robot_id: str) -> Path:
    """Absolute path of a test robot's URDF; fails the test when it is missing."""
    p = robots_dir() / URDF_ROBOTS[robot_id]
    if not p.is_file():
        pytest.fail(f"example-robot-data has no {URDF_ROBOTS[robot_id]} (looked at {p})", pytrace=False)
    return p


@dataclass(frozen=True)
class UrdfFacts:
    """What the tests need to know about a URDF, read with the standard library only."""

    #: joint name -> (parent link, child link, type)
    joints: dict[str, tuple[str, str, str]]
    #: follower joint name -> (leader joint name, multiplier, offset), as written in the file
    mimic: dict[str, tuple[str, float, float]]
    #: child link -> joint name (the joint whose child it is)
    parent_joint: dict[str, str] = field(default_factory=dict)

    def resolved_mimic(self, joint: str) -> tuple[str, float, float] | None:
        """(independent leader, multiplier, offset) of a mimic joint, following mimic chains."""
        if joint not in self.mimic:
            return None
        leader, mult, off = self.mimic[joint]
        while leader in self.mimic:  # value = mult * (m2 * l2 + o2) + off
            l2, m2, o2 = self.mimic[leader]
            leader, mult, off = l2, mult * m2, mult * o2 + off
        return leader, mult, off

    def ancestor_joints(self, link: str) -> list[str]:
        """Joints (movable and fixed) from the root down to ``link``."""
        out = []
        while link in self.parent_joint:
            j = self.parent_joint[link]
            out.append(j)
            link = self.joints[j][0]
        return out[::-1]

    def path_coordinates(self, support: str, target: str) -> set[str]:
        """Independent joints whose column of the support->target relative Jacobian may be non-zero:
        those on the tree path between the two links, or leading a mimic joint that is."""
        a, b = set(self.ancestor_joints(support)), set(self.ancestor_joints(target))
        out = set()
        for j in a ^ b:
            if self.joints[j][2] == "fixed":
                continue
            m = self.resolved_mimic(j)
            out.add(m[0] if m else j)
        return out


def read_urdf_facts(path: Path | str) -> UrdfFacts:
    root = ET.parse(path).getroot()
    joints: dict[str, tuple[str, str, str]] = {}
    mimic: dict[str, tuple[str, float, float]] = {}
    parent_joint: dict[str, str] = {}
    for j in root.findall("joint"):
        name = j.attrib["name"]
        parent = j.find("parent").attrib["link"]  # type: ignore[union-attr]
        child = j.find("child").attrib["link"]  # type: ignore[union-attr]
        joints[name] = (parent, child, j.attrib["type"])
        parent_joint[child] = name
        m = j.find("mimic")
        if m is not None and j.attrib["type"] != "fixed":
            mimic[name] = (
                m.attrib["joint"],
                float(m.attrib.get("multiplier", 1.0)),
                float(m.attrib.get("offset", 0.0)),
            )
    return UrdfFacts(joints=joints, mimic=mimic, parent_joint=parent_joint)


def random_configurations(robot: mikp.Robot, n: int, rng: np.random.Generator, margin: float = 0.0) -> np.ndarray:
    """(n, dof) configurations uniform within the limits ([-pi, pi] where a limit is infinite),
    ``margin`` away from each finite limit (to leave room for finite-difference steps)."""
    lo = np.where(np.isfinite(robot.lower), robot.lower + margin, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper - margin, np.pi)
    assert np.all(lo <= hi), "joint range narrower than the requested margin"
    return rng.uniform(lo, hi, size=(n, robot.dof))


def random_rigid(rng: np.random.Generator, scale: float = 1.0) -> np.ndarray:
    """A random rigid (4, 4) transform (uniform rotation via a random unit quaternion)."""
    w, x, y, z = rng.normal(size=4) / 1.0
    n = np.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    rot = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    t = np.eye(4)
    t[:3, :3] = rot
    t[:3, 3] = rng.uniform(-scale, scale, size=3)
    return t


def skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def hull(points: np.ndarray, merge: float = 1e-9) -> np.ndarray:
    """Andrew's monotone chain: counter-clockwise hull vertices of 2-D points [m], points closer
    than ``merge`` counting as one and a point within ``merge`` of the line through its
    neighbours not a vertex (one vertex for coincident points, two for collinear ones)."""
    kept: list[np.ndarray] = []
    for p in np.asarray(points, dtype=float):
        if all(np.linalg.norm(p - k) >= merge for k in kept):
            kept.append(p)
    pts = sorted((float(p[0]), float(p[1])) for p in kept)
    if len(pts) < 3:
        return np.array(pts)

    def half(seq: list[tuple[float, float]]) -> list[tuple[float, float]]:
        out: list[tuple[float, float]] = []
        for p in seq:
            # Pop while the last point turns right of, or lies within merge of, the line to p.
            while len(out) >= 2:
                (ax, ay), (bx, by) = out[-2], out[-1]
                if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) > merge * np.hypot(p[0] - ax, p[1] - ay):
                    break
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


def signed_distance(h: np.ndarray, p: np.ndarray) -> float:
    """Distance to the boundary of the convex polygon ``h`` (CCW), positive inside; a point or a
    segment hull (one or two vertices) has no inside."""
    if len(h) == 1:
        return -float(np.linalg.norm(p - h[0]))
    d = []
    inside = len(h) >= 3
    for a, b in zip(h, np.roll(h, -1, axis=0)):
        e = b - a
        n = np.array([-e[1], e[0]]) / np.linalg.norm(e)
        s = float(n @ (p - a))
        inside &= s >= 0
        t = np.clip((p - a) @ e / (e @ e), 0.0, 1.0)
        d.append((s, float(np.linalg.norm(p - (a + t * e)))))
    return min(s for s, _ in d) if inside else -min(x for _, x in d)


def rotation_angle(a: np.ndarray, b: np.ndarray) -> float:
    """The angle [rad] between the rotations of two (4, 4) poses (from both its sine and cosine,
    accurate at small angles too)."""
    r = a[:3, :3].T @ b[:3, :3]
    sine = np.linalg.norm([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / 2.0
    return float(np.arctan2(sine, (np.trace(r) - 1.0) / 2.0))


def within_limits(robot: mikp.Robot, q: np.ndarray) -> bool:
    """Whether every entry of ``q`` lies within the robot's joint limits."""
    return bool(np.all(q >= robot.lower) and np.all(q <= robot.upper))


@pytest.fixture(scope="session")
def nao() -> mikp.Robot:
    """The built-in NAO (immutable, so one for the whole session)."""
    return mikp.models.nao()


def chain_urdf(links: int) -> str:
    """The URDF of a chain of ``links`` links ``l0`` ... (``links - 1`` revolute joints 1 mm apart,
    alternating about x and y, limits [-0.5, 0.5], 10 g per moving link)."""
    parts = ['<robot name="deep"><link name="l0"/>']
    for i in range(1, links):
        parts.append(
            f'<link name="l{i}"><inertial><mass value="0.01"/>'
            '<inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>'
            f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
            f'<origin xyz="0 0 0.001"/><axis xyz="{(1, 0, 0)[i % 2]} {(0, 1, 0)[i % 2]} 0"/>'
            '<limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>'
        )
    parts.append("</robot>")
    return "".join(parts)
