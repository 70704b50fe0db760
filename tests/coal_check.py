"""Independent collision distances with Pinocchio + coal, to re-check what mikp measures.

Pinocchio loads the URDF's ``<collision>`` elements (``pin.buildGeomFromUrdf``); meshes are
replaced by coal's convex hull of their vertices (``coal.Convex.convexHull``, qhull), the shape
mikp uses, so the two agree up to the narrow phase's accuracy (GJK/EPA); ``hulls=False`` keeps
the meshes' triangles (distances to the real, concave meshes; 0 for any overlap). Not with
``buildConvexRepresentation``: it keeps every mesh vertex, and on Talos's torso coal's
support search then stops short (0.53 m where two hull vertices are 0.39 m apart).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import coal  # type: ignore[import-untyped]
import numpy as np
import pinocchio as pin  # type: ignore[import-untyped]

import mikp
from conftest import read_urdf_facts
from pin_fk import pin_configuration


def coal_obstacle(kind: str, pose: np.ndarray, **p: float | Sequence[float]) -> tuple[object, pin.SE3]:
    """coal's shape and placement for an obstacle made with the same parameters."""
    if kind == "box":
        size = np.asarray(p["size"], dtype=float)
        shape = coal.Box(*size)
    elif kind == "sphere":
        shape = coal.Sphere(float(p["radius"]))  # type: ignore[arg-type]
    elif kind == "capsule":
        shape = coal.Capsule(float(p["radius"]), float(p["length"]))  # type: ignore[arg-type]
    elif kind == "cylinder":
        shape = coal.Cylinder(float(p["radius"]), float(p["length"]))  # type: ignore[arg-type]
    elif kind == "half_space":
        # coal's half-space {n . x <= d} is the solid, as mikp's (free side n . x >= offset).
        shape = coal.Halfspace(np.asarray(p["normal"], dtype=float), float(p["offset"]))  # type: ignore[arg-type]
    else:
        raise ValueError(kind)
    return shape, pin.SE3(pose[:3, :3], pose[:3, 3])


class CoalCollision:
    """Signed distances between a mikp robot's links (and obstacles), by coal."""

    def __init__(self, robot: mikp.Robot, urdf: Path | str, package_dir: Path | str, hulls: bool = True) -> None:
        self.robot = robot
        self.facts = read_urdf_facts(urdf)
        self.model = pin.buildModelFromUrdf(str(urdf))
        self.data = self.model.createData()
        self.geom = pin.buildGeomFromUrdf(self.model, str(urdf), pin.GeometryType.COLLISION, package_dirs=[str(package_dir)])
        self.gdata = self.geom.createData()
        self._registered: tuple[tuple[str, str], ...] | None = None
        self.by_link: dict[str, list[int]] = {}
        for k, g in enumerate(self.geom.geometryObjects):
            if hulls and isinstance(g.geometry, coal.BVHModelBase):
                vertices = coal.StdVec_Vec3s()
                for v in np.asarray(g.geometry.vertices()):
                    vertices.append(v)
                g.geometry = coal.Convex.convexHull(vertices, False, "")
            self.by_link.setdefault(self.model.frames[g.parentFrame].name, []).append(k)

    def place(self, q: np.ndarray) -> None:
        qp = pin_configuration(self.model, self.robot, self.facts, np.asarray(q, dtype=float))
        pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata, qp)

    def _distance(self, s1: object, m1: pin.SE3, s2: object, m2: pin.SE3) -> float:
        req, res = coal.DistanceRequest(), coal.DistanceResult()
        return float(coal.distance(s1, coal.Transform3s(m1.rotation, m1.translation), s2, coal.Transform3s(m2.rotation, m2.translation), req, res))

    def link_distance(self, a: str, b: str) -> float:
        """Signed distance of two links (closest pair of their shapes) at the last placement."""
        return min(
            self._distance(self.geom.geometryObjects[i].geometry, self.gdata.oMg[i], self.geom.geometryObjects[j].geometry, self.gdata.oMg[j])
            for i in self.by_link[a]
            for j in self.by_link[b]
        )

    def obstacle_distance(self, a: str, shape: object, placement: pin.SE3) -> float:
        """Signed distance of a link to an obstacle at the last placement."""
        return min(self._distance(self.geom.geometryObjects[i].geometry, self.gdata.oMg[i], shape, placement) for i in self.by_link[a])

    def min_distance(
        self,
        q: np.ndarray,
        pairs: Sequence[tuple[str, str]] = (),
        obstacles: Sequence[tuple[object, pin.SE3, bool]] = (),
        exempt: Sequence[str] = (),
    ) -> float:
        """The smallest distance over ``pairs`` and every link against ``obstacles`` ((shape,
        placement, is_half_space); half-spaces skip the ``exempt`` links) at ``q``. The link
        pairs go through ``pin.computeDistances`` (every pair of their shapes registered once)."""
        key = tuple(pairs)
        if key != self._registered:
            self.geom.removeAllCollisionPairs()
            for a, b in pairs:
                for i in self.by_link[a]:
                    for j in self.by_link[b]:
                        self.geom.addCollisionPair(pin.CollisionPair(i, j))
            self.gdata = self.geom.createData()
            self._registered = key
        qp = pin_configuration(self.model, self.robot, self.facts, np.asarray(q, dtype=float))
        ds = []
        if pairs:
            pin.computeDistances(self.model, self.data, self.geom, self.gdata, qp)
            ds = [r.min_distance for r in self.gdata.distanceResults]
        else:
            pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata, qp)
        for shape, placement, half in obstacles:
            ds += [self.obstacle_distance(a, shape, placement) for a in self.by_link if not (half and a in exempt)]
        return min(ds, default=float("inf"))
