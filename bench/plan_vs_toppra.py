"""Timed plans against toppra (PyPI): the same geometric path and the same joint velocity and
acceleration limits, parameterised by both.

For each plan (the NAO demos, a Talos reach, all with ``Stability``), mikp plans once with the
ZMP kept in the timing and once without (``zmp=False``: joint limits only, the same via points
and path). The path mikp times is handed to toppra as a cubic spline through 4000 of its
configurations (sampled evenly in time and parameterised by their cumulative joint-space
distance), with the plan's limits, on a grid of 1000 points; where mikp's path stops (a
piece of the spline replaced by its linear segment, see docs/planning.md) toppra times each
section between stops from rest to rest. Reported: durations (mikp without
the ZMP against toppra's, their ratio, and mikp with the ZMP beside them), mikp's whole
planning time (IK of the via points, certification, timing) and toppra's parameterisation time.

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

sys.path.insert(0, str(Path(__file__).parent))
from benchenv import cpu_model, nproc, robots_dir, version  # noqa: E402

import mikp  # noqa: E402
from mikp import demos  # noqa: E402

ta.setup_logging("WARNING")

TALOS_FOOT = np.array([[x, y, 0.0] for x in (-0.1, 0.1) for y in (-0.05, 0.05)])


def cases(robots: Path | None) -> list[tuple[str, mikp.Robot, np.ndarray, list[mikp.Step], float]]:
    nao = mikp.models.nao()
    out = []
    for name in demos.DEMOS:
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


def toppra_duration(plan: mikp.Plan) -> tuple[float, float]:
    """toppra's duration of the plan's path under its limits, each section between two of the
    plan's stops from rest to rest (a stop is a corner of the path), and its
    parameterisation time."""
    t, q, _, _, _ = plan.at_rate(plan.duration / 3999)
    vel = np.where(np.isfinite(plan.velocity_limits), plan.velocity_limits, 1e6)
    acc = plan.acceleration_limits
    limits = [
        constraint.JointVelocityConstraint(np.column_stack([-vel, vel])),
        constraint.JointAccelerationConstraint(np.column_stack([-acc, acc])),
    ]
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3, help="timings are the best of this many runs")
    parser.add_argument("--robots", help="example-robot-data's robots/ folder (default: found)")
    args = parser.parse_args()
    print(f"# {cpu_model()}, {nproc()} CPUs; mikp {version('mikp')}, toppra {version('toppra')}")
    head = (
        f"{'plan':<18} {'via':>4} {'stops':>5} {'mikp no ZMP [s]':>15} {'toppra [s]':>10} {'ratio':>6} "
        f"{'mikp ZMP [s]':>12} {'old law [s]':>11} {'mikp plan [ms]':>14} {'toppra [ms]':>11}"
    )
    print(head)
    for name, robot, q0, steps, margin in cases(robots_dir(args.robots)):
        kw = {"constraints": [mikp.Stability(margin)]}
        times, zmp_plan = [], None
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            zmp_plan = robot.plan(q0, steps, **kw)  # type: ignore[arg-type]
            times.append(time.perf_counter() - t0)
        assert zmp_plan is not None
        free = robot.plan(q0, steps, zmp=False, **kw)  # type: ignore[arg-type]
        old = robot.plan(q0, steps, timing="min_jerk_segments", interpolation="linear", **kw)  # type: ignore[arg-type]
        tp = [toppra_duration(free) for _ in range(args.repeat)]
        duration = tp[0][0]
        print(
            f"{name:<18} {len(free.waypoints):>4} {len(free.stops):>5} {free.duration:>15.3f} {duration:>10.3f} "
            f"{free.duration / duration:>6.3f} {zmp_plan.duration:>12.3f} {old.duration:>11.3f} "
            f"{min(times) * 1e3:>14.0f} {min(t for _, t in tp) * 1e3:>11.0f}"
        )
        assert free.success and zmp_plan.success, (free, zmp_plan)


if __name__ == "__main__":
    main()
