"""Mesh hulls against convex decompositions: for each robot, every checked pair's distance
with each collision mesh as its convex hull (the default) and as its VHACD parts
(``Robot.decomposed_collision``), against coal's distance between the real meshes (their
triangles, ``pin.buildGeomFromUrdf`` as loaded), over random configurations; and the time of
one ``distances`` call and of the decomposition. Prints a Markdown table for
docs/collision.md.

    python bench/collision_decomposition.py [--samples 100] [--robots DIR] [--max-parts 8]
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import coal  # type: ignore[import-untyped]
import numpy as np
import pinocchio as pin  # type: ignore[import-untyped]

import mikp
from benchenv import cpu_model, nproc, robots_dir
from collision_simplify import per_call

ROBOTS = {
    "Panda": ("panda_description/urdf/panda.urdf", "panda_description/srdf/panda.srdf"),
    "Talos": ("talos_data/robots/talos_reduced.urdf", "talos_data/srdf/talos.srdf"),
}

#: Pairs whose mesh distance is below this [m] are left out: coal's distance between two
#: triangle meshes is 0 for any overlap, not a penetration depth.
SEPARATED = 1e-3


class MeshDistances:
    """coal's distances between the links' real collision meshes (and primitives)."""

    def __init__(self, robot: mikp.Robot, urdf: Path, package_dir: Path) -> None:
        self.robot = robot
        self.model = pin.buildModelFromUrdf(str(urdf))
        self.data = self.model.createData()
        self.geom = pin.buildGeomFromUrdf(self.model, str(urdf), pin.GeometryType.COLLISION, package_dirs=[str(package_dir)])
        self.gdata = self.geom.createData()
        self.by_link: dict[str, list[int]] = {}
        for k, g in enumerate(self.geom.geometryObjects):
            self.by_link.setdefault(self.model.frames[g.parentFrame].name, []).append(k)

    def place(self, q: np.ndarray) -> None:
        values = self.robot.joint_values(q)
        qp = pin.neutral(self.model)
        for j in range(1, self.model.njoints):
            if self.model.names[j] in values:
                qp[self.model.joints[j].idx_q] = values[self.model.names[j]]
        pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata, qp)

    def link_distance(self, a: str, b: str) -> float:
        best = np.inf
        for i in self.by_link[a]:
            for j in self.by_link[b]:
                mi, mj = self.gdata.oMg[i], self.gdata.oMg[j]
                best = min(
                    best,
                    coal.distance(
                        self.geom.geometryObjects[i].geometry,
                        coal.Transform3s(mi.rotation, mi.translation),
                        self.geom.geometryObjects[j].geometry,
                        coal.Transform3s(mj.rotation, mj.translation),
                        coal.DistanceRequest(),
                        coal.DistanceResult(),
                    ),
                )
        return float(best)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--samples", type=int, default=100)
    parser.add_argument("--robots", help="example-robot-data's robots/ folder")
    parser.add_argument("--max-parts", type=int, default=8)
    args = parser.parse_args()
    d = robots_dir(args.robots)
    if d is None:
        raise SystemExit("example-robot-data not found (pass --robots)")
    print(f"{time.strftime('%Y-%m-%d')}, {cpu_model()}, {nproc()} CPUs, mikp {mikp.__version__}, {args.samples} configurations")
    print()
    print(
        "| robot | meshes as | mesh - mikp distance [mm]: median | 95 % | max | min | pairs compared | distances() time | build time |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    rng = np.random.default_rng(0)
    for name, (urdf, srdf) in ROBOTS.items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", mikp.ModelWarning)
            hull = mikp.Robot.from_urdf(d / urdf, srdf=d / srdf if srdf else None)
        start = time.perf_counter()
        parts = hull.decomposed_collision(max_parts=args.max_parts)
        t_build = time.perf_counter() - start
        oracle = MeshDistances(hull, d / urdf, d.parent.parent)
        lo, hi = np.maximum(hull.lower, -np.pi), np.minimum(hull.upper, np.pi)
        qs = [rng.uniform(lo, hi) for _ in range(args.samples)]
        truth = {}
        for k, q in enumerate(qs):
            oracle.place(q)
            for a, b in hull.collision_pairs:
                truth[k, a, b] = oracle.link_distance(a, b)
        t_hull = per_call(hull, qs)
        for label, robot, t, build in [("hull", hull, t_hull, None), (f"VHACD <= {args.max_parts}", parts, per_call(parts, qs), t_build)]:
            gaps = []
            for k, q in enumerate(qs):
                for r in robot.distances(q):
                    ref = truth.get((k, r.a, r.b))
                    if ref is not None and ref > SEPARATED:
                        gaps.append(ref - r.distance)
            g = np.asarray(gaps) * 1e3
            ratio = "" if build is None else f" ({t_hull / t:.2f}x)"
            print(
                f"| {name} | {label} | {np.median(g):.2f} | {np.percentile(g, 95):.1f} | {g.max():.1f} | {g.min():.3f} | "
                f"{len(g)} | {t * 1e6:.0f} µs{ratio} | {'' if build is None else f'{build:.1f} s'} |"
            )


if __name__ == "__main__":
    main()
