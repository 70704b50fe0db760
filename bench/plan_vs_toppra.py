"""Timed plans against toppra (PyPI): the same geometric path and the same joint velocity and
acceleration limits, parameterised by both, without and with the ZMP.

For each plan (the NAO demos, a Talos reach, all with ``Stability``), mikp plans once with the
ZMP kept in the timing and once without (``zmp=False``: joint limits only, the same via points
and path). The path mikp times is handed to toppra as a cubic spline through 4000 of its
configurations (sampled evenly in time and parameterised by their cumulative joint-space
distance), with the plan's limits, on a grid of 1000 points; where mikp's path stops (a
piece of the spline replaced by its linear segment, see docs/planning.md) toppra times each
section between stops from rest to rest. toppra times the path of the plan with the ZMP (the
same as the ``zmp=False`` plan's, or the CoM-aware one the planner keeps when the ZMP slows
the motion, docs/planning.md step 6) with the ZMP as well: the cart-table ZMP ``margin``
inside the hull of the supports' contact points, the
CoM from mikp's forward kinematics with the root placed by the first support, its path
derivatives by central differences (the oracle of the ZMP-constrained duration). Reported:
durations (mikp without the ZMP against toppra's, mikp with the ZMP against toppra's with it,
their ratios), and planning times: mikp's whole plan with and without the ZMP, the same plan
with the minimum-jerk law (the via points and path without the reachability analysis), and
toppra's parameterisation alone. Each repeat runs them all once, alternating; the best of the
repeats is kept.

Beside them, a lower bound on the duration of any motion from the plan's start to its goal
posture under the same ZMP margin, whatever its path (``lipm_bound``): the cart-table model's
CoM accelerates at ``c_dd = g / h (c - zmp)``, so along any horizontal direction ``n`` the
projected CoM moves from rest to rest with its ZMP within the margin polygon's extent along
``n``; the time-optimal such motion is bang-bang (ZMP on the far edge, then on the near one;
the model's eigenvalues are real), with a closed form, and the largest over directions bounds
every motion whose CoM stays at least ``h`` above the ground (``h`` the lowest CoM height along
the plan's path: a larger ``g / h`` only allows more).

    python bench/plan_vs_toppra.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import toppra as ta  # type: ignore[import-untyped]
import toppra.algorithm as algo  # type: ignore[import-untyped]
import toppra.constraint as constraint  # type: ignore[import-untyped]
from scipy.spatial import ConvexHull  # type: ignore[import-untyped]

sys.path.insert(0, str(Path(__file__).parent))
from benchenv import cpu_model, nproc, robots_dir, version  # noqa: E402

import mikp  # noqa: E402
from mikp import demos  # noqa: E402

ta.setup_logging("WARNING")

TALOS_FOOT = np.array([[x, y, 0.0] for x in (-0.1, 0.1) for y in (-0.05, 0.05)])


def cases(robots: Path | None) -> list[tuple[str, mikp.Robot, np.ndarray, list[mikp.Step], float]]:
    nao = mikp.models.nao()
    out = []
    for name in ("raise-hand", "stand-to-sit", "reach"):
        d = demos.DEMOS[name](nao)
        out.append((f"NAO {name}", nao, d.q0, [mikp.Step(d.targets, d.supports)], d.margin))
    if robots is None:
        print("# example-robot-data not found: no Talos reach")
        return out
    talos = mikp.Robot.from_urdf(robots / "talos_data/robots/talos_reduced.urdf")
    feet = [mikp.Support(f, contacts=TALOS_FOOT) for f in ("left_sole_link", "right_sole_link")]
    q0 = talos.neutral()
    hand = "gripper_left_base_link"
    goal = talos.link_pose(q0, hand)[:3, 3] + np.array([0.3, 0.1, -0.1])
    out.append(("Talos reach", talos, q0, [mikp.Step([mikp.Target(hand, goal)], feet)], 0.01))
    return out


G = 9.80665
#: What toppra's ZMP constraint gives up of the margin [m] (see ZmpConstraint).
ZMP_SLACK = 1e-6


class Support:
    """What the ZMP constraint needs of a plan's supports: the root's pose implied by the first
    support (it stays where it is at ``q0``), the CoM from mikp's forward kinematics at that
    pose, and the convex hull of every support's contact points at ``q0`` with its ground
    height."""

    def __init__(self, robot: mikp.Robot, q0: np.ndarray, supports: list[mikp.Support]) -> None:
        self.robot = robot
        self.anchor = supports[0].link
        self.world = robot.link_pose(q0, self.anchor)
        pts = []
        for s in supports:
            pose = robot.link_pose(q0, s.link)
            local = s.contacts if s.contacts is not None else robot.contact_points(s.link)
            pts.append(local @ pose[:3, :3].T + pose[:3, 3])
        contacts = np.vstack(pts)
        hull = ConvexHull(contacts[:, :2])
        # Each edge as n . p <= d (outward unit normal n).
        self.edges = hull.equations[:, :2], -hull.equations[:, 2]
        self.ground = float(contacts[:, 2].mean())

    def com(self, q: np.ndarray) -> np.ndarray:
        base = self.world @ np.linalg.inv(self.robot.link_pose(q, self.anchor))
        return self.robot.com(q, base_pose=base)


class ZmpConstraint(constraint.LinearConstraint):  # type: ignore[misc]
    """The cart-table ZMP (``c - h / g c_dd`` on the ground, ``c_dd = c' u + c'' x``) at least
    ``margin`` inside the support hull, as toppra's canonical linear constraint, with ``c'``
    and ``c''`` by central differences of the CoM along toppra's path."""

    def __init__(self, support: Support, margin: float) -> None:
        super().__init__()
        self.support, self.margin = support, margin
        normals, offsets = support.edges
        self.identical = True
        # 1 um less than the margin: mikp keeps it to about that (the IK's tolerance), and a rest
        # on the boundary of toppra's constraint is numerically uncontrollable.
        # The rows scaled by 1000 (the same set): toppra's solver found rows of millimetres
        # numerically uncontrollable.
        self.F, self.g = 1e3 * normals, 1e3 * (offsets - (margin - ZMP_SLACK))

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):  # type: ignore[no-untyped-def]
        h = 1e-4
        a, b, c = [], [], []
        for s in gridpoints:
            m = float(np.clip(s, path.path_interval[0] + h, path.path_interval[1] - h))
            lo, mid, hi = (self.support.com(path(x)) for x in (m - h, m, m + h))
            here = self.support.com(path(s))
            d1, d2 = (hi - lo) / (2 * h), (hi - 2 * mid + lo) / h**2
            k = (here[2] - self.support.ground) / G
            a.append(-k * d1[:2])
            b.append(-k * d2[:2])
            c.append(here[:2])
        return np.array(a), np.array(b), np.array(c), self.F, self.g, None, None


def lipm_1d(p0: float, p1: float, lo: float, hi: float, omega: float) -> float:
    """The least time from rest at ``p0`` to rest at ``p1`` of ``p_dd = omega^2 (p - z)`` with
    ``z`` in ``[lo, hi]`` (the cart-table model along one direction): ``z = lo`` (accelerating
    towards ``hi``) until the switch, then ``z = hi``, each phase a ``cosh`` orbit about its ZMP;
    at the switch the two orbits' energies agree (``x_s^2 - x_0^2 = y_s^2 - d^2``, with ``x = p -
    lo``, ``y = hi - p`` and ``d = hi - p1``), so ``x_s = (W + (x_0^2 - d^2) / W) / 2``, ``W = hi -
    lo``. Infinite when an end is on the boundary (only approached asymptotically)."""
    if p1 < p0:
        p0, p1, lo, hi = -p0, -p1, -hi, -lo
    x0, d, width = p0 - lo, hi - p1, hi - lo
    if x0 <= 0.0 or d <= 0.0:
        return float("inf")
    xs = 0.5 * (width + (x0**2 - d**2) / width)
    return float(np.arccosh(max(xs / x0, 1.0)) + np.arccosh(max((width - xs) / d, 1.0))) / omega


def lipm_bound(plan: mikp.Plan, support: Support, margin: float) -> float:
    """A lower bound on the duration of any rest-to-rest motion from the plan's first to its last
    posture with the cart-table ZMP ``margin`` inside the support hull (see the module docs): the
    largest over 720 horizontal directions of :func:`lipm_1d`, with the lowest CoM height along
    the plan's path."""
    _, q, _, _, _ = plan.at_rate(plan.duration / 999)
    c = np.array([support.com(qk) for qk in q])
    omega = np.sqrt(G / (c[:, 2] - support.ground).min())
    normals, offsets = support.edges
    # The margin polygon: its vertices from the hull's shrunk edges (each pair of neighbours).
    shrunk = offsets - margin
    corners = []
    for i in range(len(shrunk)):
        for j in range(i + 1, len(shrunk)):
            m = np.array([normals[i], normals[j]])
            if abs(np.linalg.det(m)) > 1e-12:
                v = np.linalg.solve(m, [shrunk[i], shrunk[j]])
                if np.all(normals @ v <= shrunk + 1e-12):
                    corners.append(v)
    vertices = np.array(corners)
    best = 0.0
    for a in np.linspace(0.0, np.pi, 720, endpoint=False):
        n = np.array([np.cos(a), np.sin(a)])
        extent = vertices @ n
        best = max(best, lipm_1d(n @ c[0, :2], n @ c[-1, :2], extent.min(), extent.max(), omega))
    return best


def toppra_duration(plan: mikp.Plan, zmp: ZmpConstraint | None = None) -> tuple[float, float]:
    """toppra's duration of the plan's path under its limits (with ``zmp``, the ZMP constraint
    too), each section between two of the plan's stops from rest to rest (a stop is a corner
    of the path), and its parameterisation time."""
    t, q, _, _, _ = plan.at_rate(plan.duration / 3999)
    vel = np.where(np.isfinite(plan.velocity_limits), plan.velocity_limits, 1e6)
    acc = plan.acceleration_limits
    limits = [
        constraint.JointVelocityConstraint(np.column_stack([-vel, vel])),
        constraint.JointAccelerationConstraint(np.column_stack([-acc, acc])),
    ]
    if zmp is not None:
        limits.append(zmp)
    total, elapsed = 0.0, 0.0
    for a, b in zip(plan.stops[:-1], plan.stops[1:]):
        inside = (t >= a) & (t <= b)
        qs = np.vstack([plan.sample(a)[0], q[inside], plan.sample(b)[0]])
        step = np.linalg.norm(np.diff(qs, axis=0), axis=1)
        qs = qs[np.concatenate([[True], step > 1e-12])]
        if len(qs) < 4:
            continue
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(qs, axis=0), axis=1))])
        t0 = time.perf_counter()
        path = ta.SplineInterpolator(s / s[-1], qs)
        grid = np.linspace(0, 1, max(101, int(1000 * (b - a) / plan.duration)) + 1)
        instance = algo.TOPPRA(limits, path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            traj = instance.compute_trajectory(0, 0)
        elapsed += time.perf_counter() - t0
        total += float(traj.duration) if traj is not None else float("nan")
    return total, elapsed


def same_path(zmp_plan: mikp.Plan, free: mikp.Plan) -> str:
    """Which via points the plan with the ZMP kept: the ``zmp=False`` plan's (the nearest IK
    answers) or the CoM-aware ones, with its numbers of via points and stops."""
    same = len(zmp_plan.waypoints) == len(free.waypoints) and all(
        np.array_equal(a, b) for a, b in zip(zmp_plan.waypoints, free.waypoints)
    )
    return f"{'nearest' if same else 'CoM-aware'} {len(zmp_plan.waypoints)}/{len(zmp_plan.stops)}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3, help="timings are the best of this many runs")
    parser.add_argument("--robots", help="example-robot-data's robots/ folder (default: found)")
    args = parser.parse_args()
    print(f"# {cpu_model()}, {nproc()} CPUs; mikp {version('mikp')}, toppra {version('toppra')}")
    head = (
        f"{'plan':<18} {'via':>4} {'stops':>5} {'mikp no ZMP [s]':>15} {'toppra [s]':>10} {'ratio':>6} "
        f"{'mikp ZMP [s]':>12} {'toppra ZMP [s]':>14} {'ratio':>6} {'bound [s]':>9} {'old law [s]':>11} "
        f"{'mikp plan [ms]':>14} {'no ZMP':>7} {'geometry':>8} {'toppra [ms]':>11} {'ZMP':>6} {'ZMP path (via/stops)':>20}"
    )
    print(head)
    for name, robot, q0, steps, margin in cases(robots_dir(args.robots)):
        kw = {"constraints": [mikp.Stability(margin)]}
        support = Support(robot, q0, steps[0].supports)
        zmp = ZmpConstraint(support, margin)
        # One run of each per repeat, alternating mikp and toppra; the best of each is kept.
        clock: dict[str, list[float]] = {k: [] for k in ("zmp", "free", "geometry", "toppra", "toppra_zmp")}
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            zmp_plan = robot.plan(q0, steps, **kw)  # type: ignore[arg-type]
            t1 = time.perf_counter()
            free = robot.plan(q0, steps, zmp=False, **kw)  # type: ignore[arg-type]
            t2 = time.perf_counter()
            # The same via points and path with the minimum-jerk law (no reachability analysis,
            # no ZMP): what the plan costs before its timing.
            robot.plan(q0, steps, zmp=False, timing="min_jerk_segments", **kw)  # type: ignore[arg-type]
            t3 = time.perf_counter()
            clock["zmp"].append(t1 - t0)
            clock["free"].append(t2 - t1)
            clock["geometry"].append(t3 - t2)
            duration, elapsed = toppra_duration(free)
            clock["toppra"].append(elapsed)
            duration_zmp, elapsed = toppra_duration(zmp_plan, zmp)
            clock["toppra_zmp"].append(elapsed)
        old = robot.plan(q0, steps, timing="min_jerk_segments", interpolation="linear", **kw)  # type: ignore[arg-type]
        ms = {k: min(v) * 1e3 for k, v in clock.items()}
        print(
            f"{name:<18} {len(free.waypoints):>4} {len(free.stops):>5} {free.duration:>15.3f} {duration:>10.3f} "
            f"{free.duration / duration:>6.3f} {zmp_plan.duration:>12.3f} {duration_zmp:>14.3f} "
            f"{zmp_plan.duration / duration_zmp:>6.3f} {lipm_bound(zmp_plan, support, margin):>9.3f} {old.duration:>11.3f} {ms['zmp']:>14.0f} {ms['free']:>7.0f} "
            f"{ms['geometry']:>8.0f} {ms['toppra']:>11.0f} {ms['toppra_zmp']:>6.0f} {same_path(zmp_plan, free):>20}",
            flush=True,
        )
        assert free.success and zmp_plan.success, (free, zmp_plan)


if __name__ == "__main__":
    main()
