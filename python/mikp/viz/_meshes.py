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
    #: (m, 3) RGB in [0, 1] of each triangle: its visual's URDF material, else its mesh file's
    #: own colour; NaN where neither gives one.
    face_colors: _FloatArray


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


def urdf_colors(urdf: Path) -> dict[str, list[_FloatArray | None]]:
    """The RGB colour of each ``<visual>`` of each link of a URDF file, in file order: its
    ``<material>``'s ``<color rgba>``, or that of the material of the same name defined
    elsewhere in the file (at the top level or in another visual); ``None`` for a visual
    without one. A file that cannot be parsed gives no colours.

    Example:
        >>> import tempfile, pathlib
        >>> f = pathlib.Path(tempfile.mkdtemp()) / "r.urdf"
        >>> _ = f.write_text('<robot name="r"><material name="red"><color rgba="1 0 0 1"/></material>'
        ...     '<link name="a"><visual><geometry><box size="1 1 1"/></geometry><material name="red"/></visual></link></robot>')
        >>> urdf_colors(f)["a"][0].tolist()
        [1.0, 0.0, 0.0]
    """
    try:
        root = ElementTree.parse(urdf).getroot()
    except (OSError, ElementTree.ParseError):
        return {}

    def rgb(material: ElementTree.Element) -> _FloatArray | None:
        color = material.find("color")
        try:
            values = [float(v) for v in (color.get("rgba", "") if color is not None else "").split()]
        except ValueError:
            return None
        return np.clip(np.array(values[:3]), 0.0, 1.0) if len(values) >= 3 else None

    named = {m.get("name"): c for m in root.iter("material") if (c := rgb(m)) is not None}
    out: dict[str, list[_FloatArray | None]] = {}
    for link in root.findall("link"):
        colors: list[_FloatArray | None] = []
        for visual in link.findall("visual"):
            material = visual.find("material")
            own = rgb(material) if material is not None else None
            colors.append(own if own is not None or material is None else named.get(material.get("name")))
        out[str(link.get("name"))] = colors
    return out


def _file_color(mesh: trimesh.Trimesh) -> _FloatArray | None:
    """The main colour a mesh file gives its mesh (COLLADA and OBJ materials), or None."""
    visual = mesh.visual
    kind = str(getattr(visual, "kind", None))
    main = getattr(visual, "main_color", None) if kind in ("face", "vertex") else None
    if main is None:
        main = getattr(getattr(visual, "material", None), "main_color", None)
    return None if main is None else np.asarray(main, dtype=float)[:3] / 255.0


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
    geometries = robot.geometries("visual")
    materials = urdf_colors(urdf) if urdf is not None and geometries else {}
    shapes: list[tuple[str, trimesh.Trimesh, _FloatArray | None]] = []
    failures: list[str] = []
    seen: dict[str, int] = {}
    for geometry in geometries:
        link = str(geometry["link"])
        index = seen[link] = seen.get(link, -1) + 1
        colors = materials.get(link, [])
        # the file's visuals are the model's, in order; a count that differs gives no colours
        material = colors[index] if len(colors) == sum(str(g["link"]) == link for g in geometries) else None
        try:
            mesh = _shape(geometry, urdf)
        except Exception as exc:  # trimesh and its loaders raise many kinds; any means "skip"
            failures.append(f"{link}: {exc}")
            continue
        color = material if material is not None else _file_color(mesh)
        mesh.apply_transform(_floats(geometry["origin"]))
        shapes.append((link, mesh, color))
    if failures:
        warnings.warn(
            f"mikp.viz: {len(failures)} visual(s) of {robot.name} cannot be drawn, their links are drawn as sticks: "
            + "; ".join(failures),
            stacklevel=3,
        )
    by_link: dict[str, list[tuple[trimesh.Trimesh, _FloatArray | None]]] = {}
    for link, mesh, color in _simplified(shapes, max_faces):
        by_link.setdefault(link, []).append((mesh, color))
    return [_merged(link, by_link[link]) for link in robot.link_names if link in by_link]


_Shape = tuple[str, trimesh.Trimesh, "_FloatArray | None"]


def _simplified(shapes: Sequence[_Shape], max_faces: int) -> list[_Shape]:
    """Each mesh decimated to its share of ``max_faces`` (in proportion to its triangles)."""
    total = sum(len(m.faces) for _, m, _ in shapes)
    if total <= max_faces:
        return list(shapes)
    out = []
    for link, mesh, color in shapes:
        share = max(int(len(mesh.faces) * max_faces / total), 12)
        out.append((link, mesh.simplify_quadric_decimation(face_count=share) if len(mesh.faces) > share else mesh, color))
    return out


def _merged(link: str, meshes: Sequence[tuple[trimesh.Trimesh, _FloatArray | None]]) -> LinkMesh:
    """One link's meshes as a single vertex and face array, each face with its mesh's colour."""
    offsets = np.cumsum([0] + [len(m.vertices) for m, _ in meshes[:-1]])
    vertices = np.concatenate([np.asarray(m.vertices, dtype=float) for m, _ in meshes])
    faces = np.concatenate([np.asarray(m.faces, dtype=np.int64) + o for (m, _), o in zip(meshes, offsets)])
    colors = np.concatenate([np.tile(np.full(3, np.nan) if c is None else c, (len(m.faces), 1)) for m, c in meshes])
    return LinkMesh(link, vertices, faces, colors)


def obstacle_mesh(obstacle: mikp.Obstacle, centre: npt.ArrayLike, half: float) -> tuple[_FloatArray, _IntArray]:
    """An obstacle as a triangle mesh in the world: ``(vertices (n, 3), faces (m, 3))``.

    Shapes are tessellated as URDF visuals are, a convex obstacle is its vertices' hull, and a
    half-space (unbounded) is the square of side ``2 * half`` on its plane around the point of
    the plane closest to ``centre`` (the scene's middle)."""
    p = obstacle.parameters
    if obstacle.kind == "half_space":
        normal = np.asarray(p["normal"], dtype=float)
        c = np.asarray(centre, dtype=float)
        foot = c - (normal @ c - float(p["offset"])) * normal
        helper = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        u = np.cross(normal, helper)
        u /= np.linalg.norm(u)
        v = np.cross(normal, u)
        corners = np.array([foot + half * (a * u + b * v) for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
        return corners, np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int64)
    if obstacle.kind == "convex":
        mesh = trimesh.convex.convex_hull(np.asarray(p["vertices"], dtype=float))
    else:
        mesh = _shape({"type": obstacle.kind, **p}, None)
    pose = obstacle.pose
    return np.asarray(mesh.vertices) @ pose[:3, :3].T + pose[:3, 3], np.asarray(mesh.faces, dtype=np.int64)
