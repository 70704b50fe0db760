"""The URDF visuals of a robot as triangle meshes in their link frames, for the viewer.

Mesh files are found the way ROS tools find them (``package://`` URIs, ``file://`` URIs, plain
paths relative to the URDF) and loaded with trimesh; primitive shapes are tessellated. Meshes are
simplified so that the whole robot stays within a triangle budget (a browser redraws every vertex
of every animation frame).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import numpy.typing as npt
import trimesh

import mikp

_FloatArray = npt.NDArray[np.float64]
_IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True)
class LinkMesh:
    """All visuals of one link merged into one triangle mesh, in the link frame."""

    link: str
    #: (n, 3) vertex positions in the link frame [m].
    vertices: _FloatArray
    #: (m, 3) vertex indices of each triangle.
    faces: _IntArray


def resolve_mesh_path(filename: str, urdf: Path | None) -> Path | None:
    """The file a URDF mesh ``filename`` names, or None when it cannot be found.

    ``package://pkg/rest`` is looked up in the URDF's ancestor directories named ``pkg``, then in
    ``ROS_PACKAGE_PATH`` (an entry named ``pkg``, or containing ``pkg``); ``file://`` and absolute
    paths are taken as they are; other names are relative to the URDF's directory.

    Example:
        >>> resolve_mesh_path("package://nowhere/mesh.stl", None) is None
        True
    """
    if filename.startswith("package://"):
        package, _, rest = filename.removeprefix("package://").lstrip("/").partition("/")
        roots = [a for a in urdf.parents if a.name == package] if urdf is not None else []
        for entry in filter(None, os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep)):
            roots += [Path(entry)] if Path(entry).name == package else [Path(entry) / package]
        candidates = [root / rest for root in roots]
    else:
        path = Path(filename.removeprefix("file://"))
        candidates = [path] if path.is_absolute() or urdf is None else [urdf.parent / path]
    return next((c for c in candidates if c.is_file()), None)


def _shape(geometry: dict[str, object], urdf: Path | None) -> trimesh.Trimesh:
    """One visual as a mesh in its own frame (before its ``origin``); raises when it cannot be
    drawn."""
    kind = geometry["type"]
    mesh: trimesh.Trimesh
    if kind == "box":
        mesh = trimesh.creation.box(extents=_floats(geometry["size"]))
    elif kind == "sphere":
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=_floats(geometry["radius"]).item())
    elif kind == "cylinder":
        mesh = trimesh.creation.cylinder(radius=_floats(geometry["radius"]).item(), height=_floats(geometry["length"]).item(), sections=24)
    elif kind == "capsule":
        mesh = trimesh.creation.capsule(height=_floats(geometry["length"]).item(), radius=_floats(geometry["radius"]).item())
    elif kind == "mesh":
        filename = str(geometry["filename"])
        path = resolve_mesh_path(filename, urdf)
        if path is None:
            raise FileNotFoundError(f"mesh file {filename!r} not found")
        mesh = trimesh.load_mesh(path)
        if len(mesh.faces) == 0:
            raise ValueError(f"mesh file {path} has no triangles")
        mesh.merge_vertices()  # files often repeat vertices per face; simplification needs them shared
        if path.suffix.lower() == ".dae":
            mesh.apply_transform(_z_up(path))
        mesh.apply_transform(np.diag([*_floats(geometry["scale"]), 1.0]))
    else:
        raise ValueError(f"unknown visual type {kind!r}")
    return mesh


#: Rotation from a COLLADA file's up axis to URDF's z up (trimesh keeps the file's axes).
_TO_Z_UP = {
    "X_UP": np.array([[0.0, -1.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]),
    "Y_UP": np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]),
}


def _z_up(path: Path) -> _FloatArray:
    """The rotation bringing a COLLADA file's ``<up_axis>`` (in its ``<asset>`` header, Y_UP by
    the format's default) to z up, as ROS viewers do."""
    for _, element in ElementTree.iterparse(path):
        if element.tag.endswith("}up_axis"):
            return _TO_Z_UP.get((element.text or "").strip(), np.eye(4))
        if element.tag.endswith("}asset"):
            break
    return _TO_Z_UP["Y_UP"]


def _floats(value: object) -> _FloatArray:
    """A shape parameter (the geometry dictionaries are typed ``object``) as a float array."""
    return np.asarray(value, dtype=float)


def link_meshes(robot: mikp.Robot, max_faces: int) -> list[LinkMesh]:
    """The robot's visuals, one merged mesh per link that has any, in ``robot.link_names`` order.

    Meshes are simplified (quadric decimation) so that the robot has about ``max_faces``
    triangles in all. A visual that cannot be drawn (file missing or unreadable) is left out, and
    one warning lists every such visual; its link then has no mesh (the viewer draws it as a
    stick).

    Example:
        >>> link_meshes(mikp.models.nao(), max_faces=20000)   # a D-H model has no visuals
        []
    """
    urdf = Path(robot.source_path) if robot.source_path is not None else None
    shapes: list[tuple[str, trimesh.Trimesh]] = []
    failures: list[str] = []
    for geometry in robot.geometries("visual"):
        link = str(geometry["link"])
        try:
            mesh = _shape(geometry, urdf)
        except Exception as exc:  # trimesh and its loaders raise many kinds; any means "skip"
            failures.append(f"{link}: {exc}")
            continue
        mesh.apply_transform(_floats(geometry["origin"]))
        shapes.append((link, mesh))
    if failures:
        warnings.warn(
            f"mikp.viz: {len(failures)} visual(s) of {robot.name} cannot be drawn, their links are drawn as sticks: "
            + "; ".join(failures),
            stacklevel=3,
        )
    by_link: dict[str, list[trimesh.Trimesh]] = {}
    for link, mesh in _simplified(shapes, max_faces):
        by_link.setdefault(link, []).append(mesh)
    return [_merged(link, by_link[link]) for link in robot.link_names if link in by_link]


def _simplified(shapes: Sequence[tuple[str, trimesh.Trimesh]], max_faces: int) -> list[tuple[str, trimesh.Trimesh]]:
    """Each mesh decimated to its share of ``max_faces`` (in proportion to its triangles)."""
    total = sum(len(m.faces) for _, m in shapes)
    if total <= max_faces:
        return list(shapes)
    out = []
    for link, mesh in shapes:
        share = max(int(len(mesh.faces) * max_faces / total), 12)
        out.append((link, mesh.simplify_quadric_decimation(face_count=share) if len(mesh.faces) > share else mesh))
    return out


def _merged(link: str, meshes: Sequence[trimesh.Trimesh]) -> LinkMesh:
    """One link's meshes as a single vertex and face array."""
    offsets = np.cumsum([0] + [len(m.vertices) for m in meshes[:-1]])
    vertices = np.concatenate([np.asarray(m.vertices, dtype=float) for m in meshes])
    faces = np.concatenate([np.asarray(m.faces, dtype=np.int64) + o for m, o in zip(meshes, offsets)])
    return LinkMesh(link, vertices, faces)
