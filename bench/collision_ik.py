"""Collision-free IK throughput: the Panda among a table and a shelf, and Talos on both feet with
stability and self-collision.

Panda: random reachable hand poses (forward kinematics of random configurations at least 1.5 cm
clear of the scene and of the arm itself), solved with ``SelfCollision(0.01)`` and
``Collision(scene, 0.01)``, a 5 ms budget each, as one ``solve_batch`` on every core. Reports
the success rate, collision-free solutions per second of wall time and the CPU time per
collision-free solution. Talos: hand targets within 30 cm of half-sitting, both feet,
``Stability(0.01)`` and ``SelfCollision(0.01)``: success and median time of single solves.

Run: ``python bench/collision_ik.py [--n 2000]``.
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import numpy as np

import mikp
from benchenv import cpu_model, nproc, robots_dir


def table_and_shelf() -> list[mikp.Obstacle]:
    """A table in front of the arm, a two-board shelf beside it, the floor 2 cm below the base."""
    out = []
    for name, size, centre in [
        ("table", [0.6, 1.2, 0.04], [0.6, 0.0, 0.25]),
        ("shelf-low", [0.3, 0.6, 0.02], [0.0, 0.6, 0.4]),
        ("shelf-high", [0.3, 0.6, 0.02], [0.0, 0.6, 0.8]),
    ]:
        pose = np.eye(4)
        pose[:3, 3] = centre
        out.append(mikp.Obstacle.box(size, pose=pose, name=name))
    out.append(mikp.Obstacle.half_space([0.0, 0.0, 1.0], -0.02, name="floor"))
    return out


def panda(d: Path, n: int, budget: float) -> None:
    robot = mikp.Robot.from_urdf(d / "panda_description/urdf/panda.urdf", srdf=d / "panda_description/srdf/panda.srdf")
    scene = table_and_shelf()
    rng = np.random.default_rng(0)
    lo, hi = robot.lower, robot.upper
    targets = []
    while len(targets) < n:
        q = rng.uniform(lo, hi)
        if not robot.in_collision(q, obstacles=scene, margin=0.015):
            targets.append(mikp.Target("panda_hand", robot.link_pose(q, "panda_hand")))
    cons = [mikp.SelfCollision(0.01), mikp.Collision(scene, 0.01)]
    robot.solve_batch(targets[:50], constraints=cons, restarts=1000, timeout=budget)  # warm-up
    t, cpu = time.perf_counter(), time.process_time()
    sols = robot.solve_batch(targets, constraints=cons, restarts=1000, timeout=budget)
    wall, cpu = time.perf_counter() - t, time.process_time() - cpu
    ok = [s for s in sols if s.success]
    clear = all(s.min_distance is not None and s.min_distance >= 0.01 - 1e-6 for s in ok)
    times = np.array([s.time for s in sols]) * 1e3
    print(f"Panda, table + shelf + floor, {n} targets, {budget * 1e3:g} ms budget, {nproc()} threads")
    print(f"  success {len(ok) / n:.2%}, every success >= 1 cm clear: {clear}")
    print(f"  {len(ok) / wall:.0f} collision-free solutions per second (wall {wall:.2f} s)")
    # CPU time is what a loaded machine does not stretch as it does the wall clock (it still
    # cuts the budget's starts short).
    print(f"  {cpu / max(len(ok), 1) * 1e3:.2f} ms of CPU per collision-free solution (CPU {cpu:.2f} s)")
    print(f"  per solve: median {np.median(times):.2f} ms, p95 {np.percentile(times, 95):.2f} ms")


def talos(d: Path, n: int) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mikp.ModelWarning)
        robot = mikp.Robot.from_urdf(d / "talos_data/robots/talos_reduced.urdf", srdf=d / "talos_data/srdf/talos.srdf")
    q0 = robot.postures["half_sitting"]
    feet = [mikp.Support("left_sole_link"), mikp.Support("right_sole_link")]
    cons = [mikp.Stability(0.01), mikp.SelfCollision(0.01)]
    rng = np.random.default_rng(1)
    times, ok = [], 0
    for k in range(n):
        hand = ("arm_left_7_link", "arm_right_7_link")[k % 2]
        goal = robot.link_pose(q0, hand)[:3, 3] + rng.uniform(-0.3, 0.3, 3)
        s = robot.solve(mikp.Target(hand, goal), supports=feet, q0=q0, constraints=cons, restarts=5, timeout=0.05)
        ok += s.success
        times.append(s.time)
    print(f"Talos, both feet, CoM 1 cm inside, self-collision 1 cm ({len(robot.collision_pairs)} pairs), {n} hand targets")
    print(f"  success {ok / n:.1%}, median {np.median(times) * 1e3:.2f} ms")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=2000, help="Panda targets")
    parser.add_argument("--budget", type=float, default=0.005, help="time budget of one Panda solve [s]")
    parser.add_argument("--n-talos", type=int, default=200, help="Talos targets")
    parser.add_argument("--robots-dir", help="example-robot-data's robots/ folder")
    args = parser.parse_args()
    d = robots_dir(args.robots_dir)
    if d is None:
        raise SystemExit("example-robot-data not found: pip install example-robot-data, or pass --robots-dir")
    print(f"mikp {mikp.__version__}, {cpu_model()}, {nproc()} CPUs")
    panda(d, args.n, args.budget)
    talos(d, args.n_talos)


if __name__ == "__main__":
    main()
