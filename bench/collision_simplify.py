"""What simplified collision shapes give away: for each robot, the checked pairs' distances
with the exact convex shapes (mesh hulls, URDF primitives) against those with bounding
capsules and spheres (``Robot.simplified_collision``), over random configurations, and the
time of one ``distances`` call with each. Prints a Markdown table for docs/collision.md.

    python bench/collision_simplify.py [--samples 200] [--robots DIR]
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import numpy as np

import mikp
from benchenv import cpu_model, nproc, robots_dir

ROBOTS = {
    "Panda": ("panda_description/urdf/panda.urdf", "panda_description/srdf/panda.srdf"),
    "Talos": ("talos_data/robots/talos_reduced.urdf", "talos_data/srdf/talos.srdf"),
    "G1": ("g1_description/urdf/g1_29dof_rev_1_0.urdf", None),
}


def load(d: Path, urdf: str, srdf: str | None) -> mikp.Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mikp.ModelWarning)
        return mikp.Robot.from_urdf(d / urdf, srdf=d / srdf if srdf else None)


def per_call(robot: mikp.Robot, qs: list[np.ndarray]) -> float:
    start = time.perf_counter()
    for q in qs:
        robot.distances(q)
    return (time.perf_counter() - start) / len(qs)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--samples", type=int, default=200)
    parser.add_argument("--robots", help="example-robot-data's robots/ folder")
    args = parser.parse_args()
    d = robots_dir(args.robots)
    if d is None:
        raise SystemExit("example-robot-data not found (pass --robots)")
    print(f"{time.strftime('%Y-%m-%d')}, {cpu_model()}, {nproc()} CPUs, mikp {mikp.__version__}, {args.samples} configurations")
    print()
    print("| robot | shapes | pairs | exact - simplified distance [mm]: median | 95 % | max | min | false alarms at 0 | exact collisions missed | distances() time |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    rng = np.random.default_rng(0)
    for name, (urdf, srdf) in ROBOTS.items():
        exact = load(d, urdf, srdf)
        lo, hi = np.maximum(exact.lower, -np.pi), np.minimum(exact.upper, np.pi)
        qs = [rng.uniform(lo, hi) for _ in range(args.samples)]
        pairs = exact.collision_pairs
        base = {q.tobytes(): {(r.a, r.b): r.distance for r in exact.distances(q)} for q in qs}
        t_exact = per_call(exact, qs)
        print(f"| {name} | exact | {len(pairs)} | | | | | | | {t_exact * 1e6:.0f} µs |")
        for kind in ("capsules", "spheres"):
            simple = exact.simplified_collision(kind)
            gaps, alarms, missed, n = [], 0, 0, 0
            for q in qs:
                ref = base[q.tobytes()]
                for r in simple.distances(q):
                    if (r.a, r.b) not in ref:
                        continue  # a pair only the simplified shapes check
                    exact_d = ref[(r.a, r.b)]
                    gaps.append(exact_d - r.distance)
                    alarms += r.distance < 0 <= exact_d
                    missed += exact_d < 0 <= r.distance
                    n += 1
            g = np.asarray(gaps) * 1e3
            t = per_call(simple, qs)
            print(
                f"| {name} | {kind} | {len(simple.collision_pairs)} | {np.median(g):.1f} | {np.percentile(g, 95):.1f} | "
                f"{g.max():.1f} | {g.min():.3f} | {alarms / n:.1%} | {missed} | {t * 1e6:.0f} µs ({t_exact / t:.1f}x) |"
            )


if __name__ == "__main__":
    main()
