#!/usr/bin/env python3
"""Benchmark: reachability-map poses per second, local vs Ray, and the extrapolated cost of a
Reuleaux-equivalent map of the Kinova arm (issue 19).

This is a benchmark script, not a test. The robot is the Kinova Jaco (``j2s6s200``, 6 DOF) of
example-robot-data, the link its ``j2s6s200_end_effector``. Its workspace box is the bounding
box of the end effector over ``--samples`` random configurations within the limits (padded by
one voxel). Reuleaux's reachability map puts 50 poses on a sphere per voxel
(``make_sphere_poses``: 10 azimuths x 5 elevations, no roll; ros-industrial-attic/reuleaux,
map_creator/src/sphere_discretization.cpp), so the map here uses 50 orientations
(:func:`mikp.maps.orientation_set` ``(50, 1)``).

The measured map is the same box with ``--voxel`` voxels (coarser than 0.025 m, so that it
runs in a minute, with the same mix of reachable and unreachable poses); the local and Ray
backends solve it alternately ``--repeats`` times each (Ray started once, with every CPU of this
machine, before the first run; each Ray run includes starting its actor, which a one-voxel Ray
map run after each round measures). The cost of the
0.025 m map is extrapolated from the local runs' CPU time (``time.process_time``: every thread
of this process, so what other jobs on a shared machine take is not counted) per pose; the
wall-clock rate is printed beside it. Both backends' maps are compared bit for bit, and a local
map without the position prefilter (``prefilter=False``) is compared with the prefiltered one:
how many poses the prefilter reports unreached that a full solve reaches; and a map without the
flood fill (``flood=False``: each pose with the solve's restarts) with the flood-filled one.

Usage::

    python bench/reachability.py --voxel 0.1 --repeats 3
"""

from __future__ import annotations

import argparse
import datetime
import platform
import time
import warnings

import numpy as np

import mikp
from benchenv import cpu_model, nproc, robots_dir, version

TIP = "j2s6s200_end_effector"
REULEAUX_ORIENTATIONS = 50


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--voxel", type=float, default=0.1)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--samples", type=int, default=20000)
    ap.add_argument("--chunk", type=int, default=2048)
    ap.add_argument("--max-iter", type=int, default=None, help="the solves' max_iter (default: solve's own)")
    ap.add_argument("--restarts", type=int, default=None, help="the solves' restarts (default: solve's own)")
    ap.add_argument("--robots", default=None, help="example-robot-data's robots/ directory")
    ap.add_argument(
        "--slab", type=float, default=0.0, help="also map a horizontal slab this thick [m] through the box's middle at 0.025 m (the extrapolation checked at Reuleaux's voxel)"
    )
    args = ap.parse_args()
    robots = robots_dir(args.robots)
    assert robots is not None, "example-robot-data is not installed"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mikp.ModelWarning)
        kinova = mikp.Robot.from_urdf(robots / "kinova_description/robots/kinova.urdf")
    rng = np.random.default_rng(0)
    lo = np.where(np.isfinite(kinova.lower), kinova.lower, -np.pi)
    hi = np.where(np.isfinite(kinova.upper), kinova.upper, np.pi)
    qs = rng.uniform(lo, hi, (args.samples, kinova.dof))
    tips = kinova.link_pose_batch(qs, TIP)[:, :3, 3]
    lower, upper = tips.min(axis=0) - 0.025, tips.max(axis=0) + 0.025
    reuleaux_voxels = int(np.prod(np.ceil((upper - lower) / 0.025)))
    box = dict(lower=lower, upper=upper, voxel=args.voxel, orientations=(REULEAUX_ORIENTATIONS, 1), chunk=args.chunk)
    if args.max_iter is not None:
        box["max_iter"] = args.max_iter
    if args.restarts is not None:
        box["restarts"] = args.restarts

    import ray

    ray.init(num_cpus=nproc(), include_dashboard=False, log_to_driver=False, configure_logging=False)
    times: dict[str, list[float]] = {"local": [], "ray": [], "ray start": []}
    cpu: list[float] = []
    one_voxel = box | dict(lower=np.zeros(3), upper=np.full(3, args.voxel))
    maps: dict[str, mikp.maps.ReachabilityMap] = {}
    for r in range(args.repeats):
        for backend in ("local", "ray") if r % 2 == 0 else ("ray", "local"):
            t0, c0 = time.perf_counter(), time.process_time()
            maps[backend] = mikp.maps.reachability(kinova, TIP, backend=backend, **box)  # type: ignore[arg-type]
            times[backend].append(time.perf_counter() - t0)
            if backend == "local":
                cpu.append(time.process_time() - c0)
        t0 = time.perf_counter()
        mikp.maps.reachability(kinova, TIP, backend="ray", **one_voxel)  # type: ignore[arg-type]
        times["ray start"].append(time.perf_counter() - t0)
    ray.shutdown()
    t0, c0 = time.perf_counter(), time.process_time()
    full = mikp.maps.reachability(kinova, TIP, prefilter=False, **box)  # type: ignore[arg-type]
    full_wall, full_cpu = time.perf_counter() - t0, time.process_time() - c0
    t0, c0 = time.perf_counter(), time.process_time()
    plain = mikp.maps.reachability(kinova, TIP, flood=False, **box)  # type: ignore[arg-type]
    plain_wall, plain_cpu = time.perf_counter() - t0, time.process_time() - c0
    first = mikp.maps.reachability(kinova, TIP, flood=False, **(box | {"restarts": box.get("restarts", mikp.maps.FLOOD_RESTARTS)}))  # type: ignore[arg-type]
    a, b = maps["local"], maps["ray"]
    identical = np.array_equal(a.reached, b.reached) and all(np.array_equal(x, y, equal_nan=True) for x, y in zip(a.solutions, b.solutions))
    poses = a.reached.size
    best = {k: min(v) for k, v in times.items()}
    rate = poses / best["local"]
    total = reuleaux_voxels * REULEAUX_ORIENTATIONS
    core_hours = total * min(cpu) / poses / 3600
    print(f"machine: {cpu_model()}, {nproc()} CPUs, {platform.python_version()}; {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC")
    print(f"mikp {version('mikp')}, ray {version('ray')}; max_iter {args.max_iter or 'default'}, restarts {'default' if args.restarts is None else args.restarts}")
    print(f"workspace box {np.round(lower, 3).tolist()} .. {np.round(upper, 3).tolist()} m")
    print(f"measured map: {a.shape} voxels of {args.voxel} m x {REULEAUX_ORIENTATIONS} orientations = {poses} poses, {a.reached.mean():.1%} reached")
    for k in ("local", "ray"):
        print(f"  {k:5s}: best {best[k]:.2f} s of {[round(t, 2) for t in times[k]]} -> {poses / best[k]:,.0f} poses/s")
    print(f"  Ray / local time: {best['ray'] / best['local']:.3f} (overhead {best['ray'] / best['local'] - 1:+.1%}); maps identical: {identical}")
    steady = (best["ray"] - best["ray start"]) / best["local"]
    print(f"  a one-voxel Ray map (actor start + one chunk): best {best['ray start']:.2f} s; without it Ray / local = {steady:.3f}")
    lost = int((full.reached & ~a.reached).sum())
    print(f"  local CPU time: best {min(cpu):.2f} s of {[round(t, 2) for t in cpu]} ({min(cpu) / poses * 1e6:.0f} core-us per pose)")
    print(
        f"  without the prefilter: {full_wall:.2f} s, CPU {full_cpu:.2f} s ({full_cpu / min(cpu):.2f}x), {full.reached.mean():.1%} reached; "
        f"poses it reaches that the prefilter skipped: {lost}; reached with the prefilter, not without: {int((a.reached & ~full.reached).sum())}"
    )
    print(
        f"  without the flood fill (each pose with the solve's restarts, {box.get('restarts', 'default')}): {plain_wall:.2f} s, "
        f"CPU {plain_cpu:.2f} s ({plain_cpu / min(cpu):.2f}x the flood fill's), {int(plain.reached.sum()):,} poses reached against the flood fill's "
        f"{int(a.reached.sum()):,} ({a.reached.sum() / plain.reached.sum():.2%}); reached only by it: {int((plain.reached & ~a.reached).sum())}, "
        f"only by the flood fill: {int((a.reached & ~plain.reached).sum())}; the first pass alone reached {int(first.reached.sum()):,}"
    )
    points = rng.uniform(lower, upper, (10000, 3))
    goals = np.tile(np.eye(4), (len(points), 1, 1))
    goals[:, :3, :3] = mikp.maps.orientation_set(len(points))
    goals[:, :3, 3] = points
    for what, queries in (("point", points), ("pose", goals)):
        t0 = time.perf_counter()
        for x in queries:
            a.query(x)
        print(f"  query a {what}: {(time.perf_counter() - t0) / len(queries) * 1e6:.1f} us per call (mean of {len(queries)})")
    if args.slab > 0:
        mid = 0.5 * (lower[2] + upper[2])
        slab = box | dict(lower=[lower[0], lower[1], mid - args.slab / 2], upper=[upper[0], upper[1], mid + args.slab / 2], voxel=0.025)
        t0, c0 = time.perf_counter(), time.process_time()
        fine = mikp.maps.reachability(kinova, TIP, **slab)  # type: ignore[arg-type]
        fine_wall, fine_cpu = time.perf_counter() - t0, time.process_time() - c0
        print(
            f"  a 0.025 m slab of the box {args.slab} m thick: {fine.reached.size:,} poses, {fine.reached.mean():.1%} reached, {fine_wall:.1f} s, "
            f"CPU {fine_cpu:.1f} s ({fine_cpu / fine.reached.size * 1e6:.0f} core-us per pose; {total * fine_cpu / fine.reached.size / 3600:.2f} core-hours at that rate)"
        )
    print(f"Reuleaux-equivalent map: {reuleaux_voxels:,} voxels of 0.025 m x {REULEAUX_ORIENTATIONS} = {total:,} poses")
    print(f"  at {rate:,.0f} poses/s (wall) on {nproc()} CPUs: {total / rate / 3600:.2f} h here; by CPU time {core_hours:.2f} core-hours")
    print(f"  Reuleaux's ~280 core-hours (14 h on 20 threads) / mikp's: {280 / core_hours:.0f}x")


if __name__ == "__main__":
    main()
