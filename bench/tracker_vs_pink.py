#!/usr/bin/env python3
"""Benchmark: mikp's tracker vs Pink's differential IK, per control frame, on the Unitree G1.

This is a benchmark script, not a test. Both follow the same synthetic hand trajectory (both
hands: a 4 cm circle at 0.5 Hz around their start, with a reach 1.2 m forward, out of the
workspace, every 1000 frames) at ``dt = 0.01`` s from the same neutral start:

* mikp: ``robot.tracker(supports=both feet, constraints=[Stability(0.01)], dt=0.01)`` and one
  ``tracker.update([left hand, right hand])`` per frame (position targets; each frame within
  the velocity limits, feet fixed, the GCoM 1 cm inside the support polygon);
* Pink (``pin-pink``, QP solver ``quadprog``): the G1 with a free-flyer root, ``FrameTask``s
  holding both feet (position and orientation), ``FrameTask``s on both hands (position), a
  ``ComTask`` holding the start's CoM (Pink has no support-polygon constraint; this is its usual
  stand-in), a light ``PostureTask``, and Pink's default configuration and velocity limits;
  one ``solve_ik`` + ``integrate_inplace`` per frame.

The two are alternated frame by frame (the order swaps each frame); each frame is timed with
``time.perf_counter_ns`` around the Python call(s). The table gives median, p99 and max per
frame in microseconds, and the hand error and feet drift each ends with.

Usage::

    python bench/tracker_vs_pink.py --frames 100000
"""

from __future__ import annotations

import argparse
import datetime
import platform
import time

import numpy as np
import pinocchio as pin  # type: ignore[import-untyped]

import mikp
import mikp._mikp
from benchenv import cpu_model, nproc, robots_dir, version

FEET = ("left_ankle_roll_link", "right_ankle_roll_link")
HANDS = ("left_rubber_hand", "right_rubber_hand")
DT = 0.01


def goal(start: np.ndarray, side: float, k: int) -> np.ndarray:
    """Frame ``k`` of the hand trajectory (period 1000 frames for the excursion)."""
    t, j = k * DT, k % 1000
    circle = 0.04 * np.array([0.0, side * np.sin(np.pi * t), np.cos(np.pi * t) - 1.0])
    ramp = np.clip((j - 150) / 50.0, 0.0, 1.0) - np.clip((j - 300) / 50.0, 0.0, 1.0)
    return start + circle + np.array([1.2 * ramp, 0.0, 0.0])


def stats(ns: list[int]) -> tuple[float, float, float]:
    a = np.asarray(ns, dtype=float) / 1e3
    return float(np.median(a)), float(np.percentile(a, 99)), float(a.max())


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=100_000)
    ap.add_argument("--robots-dir", default=None)
    ap.add_argument("--timeout", type=float, default=None, help="per frame [s]")
    ap.add_argument("--max-iter", type=int, default=mikp._mikp.defaults()["frame"]["max_iter"], help="per frame (default the tracker's)")
    args = ap.parse_args()
    import pink  # type: ignore[import-untyped]
    from pink.tasks import ComTask, FrameTask, PostureTask  # type: ignore[import-untyped]

    robots = robots_dir(args.robots_dir)
    if robots is None:
        raise SystemExit("example-robot-data not found: pip install example-robot-data or pass --robots-dir")
    urdf = str(robots / "g1_description/urdf/g1_29dof_rev_1_0.urdf")
    robot = mikp.Robot.from_urdf(urdf)
    q0 = robot.neutral()
    supports = [mikp.Support(f) for f in FEET]
    tracker = robot.tracker(supports=supports, constraints=[mikp.Stability(0.01)], dt=DT, q0=q0, max_iter=args.max_iter, timeout=args.timeout)
    starts = {h: robot.link_pose(q0, h)[:3, 3] for h in HANDS}

    model = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())
    data = model.createData()
    qp = pin.neutral(model)
    conf = pink.Configuration(model, data, qp)
    feet = [FrameTask(f, position_cost=100.0, orientation_cost=100.0) for f in FEET]
    for t in feet:
        t.set_target_from_configuration(conf)
    hands = {h: FrameTask(h, position_cost=1.0, orientation_cost=0.0) for h in HANDS}
    com = ComTask(cost=10.0)
    com.set_target_from_configuration(conf)
    posture = PostureTask(cost=1e-3)
    posture.set_target_from_configuration(conf)
    tasks = [*feet, *hands.values(), com, posture]
    feet0 = [conf.get_transform_frame_to_world(f).translation.copy() for f in FEET]

    mikp_ns: list[int] = []
    pink_ns: list[int] = []
    mikp_fail = 0
    mikp_ok: list[bool] = []
    pink_err = mikp_err = 0.0
    pink_drift = 0.0
    for k in range(args.frames):
        goals = {h: goal(starts[h], s, k) for h, s in zip(HANDS, (1.0, -1.0))}
        targets = [mikp.Target(h, g) for h, g in goals.items()]

        def run_mikp() -> None:
            nonlocal mikp_fail
            t0 = time.perf_counter_ns()
            sol = tracker.update(targets)
            mikp_ns.append(time.perf_counter_ns() - t0)
            mikp_fail += not sol.success
            mikp_ok.append(sol.success)

        def run_pink() -> None:
            t0 = time.perf_counter_ns()
            for h, g in goals.items():
                hands[h].set_target(pin.SE3(np.eye(3), g))
            v = pink.solve_ik(conf, tasks, DT, solver="quadprog")
            conf.integrate_inplace(v, DT)
            pink_ns.append(time.perf_counter_ns() - t0)

        for run in (run_mikp, run_pink) if k % 2 == 0 else (run_pink, run_mikp):
            run()
        if k % 1000 == 100:  # in reach: compare the tracking errors
            q = tracker.q
            mikp_err = max(mikp_err, max(
                np.linalg.norm(robot.link_pose(q, h, base_pose=tracker_base(robot, q, q0))[:3, 3] - g)
                for h, g in goals.items()
            ))
            pink_err = max(pink_err, max(
                np.linalg.norm(conf.get_transform_frame_to_world(h).translation - g) for h, g in goals.items()
            ))
        pink_drift = max(pink_drift, *(np.linalg.norm(conf.get_transform_frame_to_world(f).translation - p) for f, p in zip(FEET, feet0)))
    m, p = stats(mikp_ns), stats(pink_ns)
    print(f"# tracker vs Pink, G1, {args.frames} frames, {datetime.date.today()}, {cpu_model()} ({nproc()} cores), "
          f"Python {platform.python_version()}, mikp {mikp.__version__}, pin-pink {version('pin-pink')}, pin {version('pin')}")
    print("| per frame [us] | median | p99 | max |")
    print("|---|---|---|---|")
    print(f"| mikp tracker.update | {m[0]:.1f} | {m[1]:.1f} | {m[2]:.1f} |")
    print(f"| Pink solve_ik + integrate | {p[0]:.1f} | {p[1]:.1f} | {p[2]:.1f} |")
    ok = [t for t, s in zip(mikp_ns, mikp_ok) if s]
    bad = [t for t, s in zip(mikp_ns, mikp_ok) if not s]
    for name, part in (("reached", ok), ("out of reach", bad)):
        if part:
            a = stats(part)
            print(f"| mikp, frames {name} ({len(part)}) | {a[0]:.1f} | {a[1]:.1f} | {a[2]:.1f} |")
    print(f"| ratio Pink/mikp | {p[0] / m[0]:.1f}x | {p[1] / m[1]:.1f}x | {p[2] / m[2]:.1f}x |")
    print(f"\nmikp: {mikp_fail} frames success=False (the excursions); worst in-reach hand error {mikp_err:.2e} m")
    print(f"Pink: worst in-reach hand error {pink_err:.2e} m, worst feet drift {pink_drift:.2e} m")


def tracker_base(robot: mikp.Robot, q: np.ndarray, q0: np.ndarray) -> np.ndarray:
    """The root's pose that keeps the left foot where it was at ``q0`` (with the root at the
    identity there)."""
    return robot.link_pose(q0, FEET[0]) @ np.linalg.inv(robot.link_pose(q, FEET[0]))


if __name__ == "__main__":
    main()
