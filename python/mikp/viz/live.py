"""A live 3D view for loops: :class:`LiveViewer` shows a robot in a meshcat scene (a browser tab
served from this machine) and :meth:`LiveViewer.display` moves it to a new configuration, many
times a second, as Pink and PlaCo users do with meshcat.

Only the links' poses travel on each call (one 4x4 transform per drawn link); the meshes are
sent once. The page works on a headless machine too: open :attr:`LiveViewer.url` from a browser
elsewhere (an SSH tunnel to the port), or leave it unopened: nothing blocks.

Needs the ``viz`` extra (``meshcat``)::

    viewer = mikp.viz.LiveViewer(robot)          # prints nothing, opens nothing
    print(viewer.url)                            # http://127.0.0.1:7000/static/
    for q in trajectory:
        viewer.display(q)
"""

from __future__ import annotations

import contextlib
import io
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

import mikp
from mikp.viz._meshes import link_meshes, obstacle_mesh
from mikp.viz.viewer import OBSTACLE_COLOR, ROBOT_COLOR, _rgb

__all__ = ["LiveViewer"]

_FloatArray = npt.NDArray[np.float64]


def _hex(rgb: Sequence[float] | _FloatArray) -> int:
    """RGB in [0, 1] as the integer colour meshcat takes (``0xrrggbb``)."""
    r, g, b = (int(round(255 * float(c))) for c in rgb[:3])
    return (r << 16) | (g << 8) | b


class LiveViewer:
    """A robot in a meshcat scene, moved by :meth:`display`.

    Links with URDF visuals are drawn as their meshes (URDF material colours, as in
    :func:`mikp.viz.figure`); the others as a sphere at their origin and a rod to their
    parent's. The scene lives under the path ``prefix`` (default ``"mikp/<robot name>"``), so
    several robots can share one viewer.

    Args:
        robot: The robot.
        zmq_url: A running ``meshcat-server``'s ZMQ address; default: start one (a
            subprocess, ended by :meth:`close`).
        prefix: The scene path of the robot.
        color: One colour for the whole robot (``"#rrggbb"``); default the URDF's.
        max_faces: Triangle budget of the robot's meshes (default 20000).
        obstacles: Obstacles to draw, fixed in the world (one or a sequence of
            :class:`mikp.Obstacle`), under ``<prefix>/obstacles/<name>`` (``"obstacle i"``
            without a name, as :meth:`mikp.Robot.distances` calls them); a half-space as a square
            of four times the robot's size on its plane, under the robot.

    Raises:
        ImportError: meshcat is not installed (``pip install "mikp[viz]"``).
    """

    def __init__(
        self,
        robot: mikp.Robot,
        *,
        zmq_url: str | None = None,
        prefix: str | None = None,
        color: str | None = None,
        max_faces: int = 20000,
        obstacles: mikp.Obstacle | Sequence[mikp.Obstacle] | None = None,
    ) -> None:
        try:
            with warnings.catch_warnings():  # meshcat 0.3 imports pyzmq's deprecated ioloop module
                warnings.simplefilter("ignore", DeprecationWarning)
                import meshcat  # type: ignore[import-untyped]
                import meshcat.geometry as g  # type: ignore[import-untyped]
        except ImportError as exc:
            raise ImportError("mikp.viz.LiveViewer needs meshcat: pip install 'mikp[viz]'") from exc
        self.robot = robot
        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its URL: see .url
            self._vis = meshcat.Visualizer(zmq_url=zmq_url)
        self._started = zmq_url is None
        self.prefix = prefix if prefix is not None else f"mikp/{''.join(c if c.isalnum() else '_' for c in robot.name)}"
        self._root = self._vis[self.prefix]
        self._root.delete()
        forced = None if color is None else _hex(_rgb(color))
        default = _hex(_rgb(ROBOT_COLOR))
        meshes = link_meshes(robot, max_faces)
        #: Links drawn as meshes: scene node name -> link.
        self._meshes: dict[str, str] = {}
        for m in meshes:
            groups = _by_color(m.face_colors)
            for k, (rgb, faces) in enumerate(groups):
                node = f"{m.link}/visual{k}"
                geometry = g.TriangularMeshGeometry(m.vertices, m.faces[faces])
                colour = forced if forced is not None else (default if rgb is None else _hex(rgb))
                self._root[node].set_object(geometry, g.MeshLambertMaterial(color=colour))
            self._meshes[m.link] = m.link
        drawn = {m.link for m in meshes}
        parents = dict(zip(robot.link_names, robot.link_parents))
        #: Links drawn as sticks: (link, parent or None).
        self._sticks = [(link, parents[link]) for link in robot.link_names if link not in drawn]
        stick = forced if forced is not None else default
        for link, parent in self._sticks:
            self._root[f"sticks/{link}/joint"].set_object(g.Sphere(0.008), g.MeshLambertMaterial(color=stick))
            if parent is not None:  # a unit rod along y (meshcat's cylinder axis), scaled per display
                self._root[f"sticks/{link}/rod"].set_object(g.Cylinder(1.0, 0.005), g.MeshLambertMaterial(color=stick))
        # The camera at a distance that fits the robot (meshcat's default suits a 3 m scene);
        # its "rotated" frame is three.js's y-up one.
        origins = np.array([p[:3, 3] for p in robot.fk(robot.neutral()).values()])
        size = max(float(np.max(np.ptp(origins, axis=0))), 0.3)
        self._vis["/Cameras/default/rotated/<object>"].set_property("position", [1.65 * size, 1.2 * size, 1.65 * size])
        given = [] if obstacles is None else [obstacles] if isinstance(obstacles, mikp.Obstacle) else list(obstacles)
        #: The obstacles' scene node names (below :attr:`prefix`).
        self.obstacle_nodes: list[str] = []
        for i, obstacle in enumerate(given):
            vertices, faces = obstacle_mesh(obstacle, origins.mean(axis=0), 2.0 * size)
            node = f"obstacles/{(obstacle.name or f'obstacle {i}').replace('/', '_')}"
            material = g.MeshLambertMaterial(color=_hex(_rgb(OBSTACLE_COLOR)), opacity=0.6, transparent=True)
            self._root[node].set_object(g.TriangularMeshGeometry(vertices, faces), material)
            self.obstacle_nodes.append(node)

    @property
    def url(self) -> str:
        """The address of the page showing the scene."""
        return str(self._vis.url())

    def transforms(self, q: npt.ArrayLike, base_pose: npt.ArrayLike | None = None) -> dict[str, _FloatArray]:
        """The (4, 4) transform :meth:`display` gives each scene node below :attr:`prefix` at
        ``q``: each meshed link's world pose, each stick's joint sphere at its link's origin
        and its rod from the parent's origin to the link's (a scaled unit cylinder)."""
        poses = self.robot.fk(q, base_pose)
        out = {link: poses[link] for link in self._meshes}
        for link, parent in self._sticks:
            at = np.eye(4)
            at[:3, 3] = poses[link][:3, 3]
            out[f"sticks/{link}/joint"] = at
            if parent is not None:
                out[f"sticks/{link}/rod"] = _rod(poses[parent][:3, 3], poses[link][:3, 3])
        return out

    def display(self, q: npt.ArrayLike, base_pose: npt.ArrayLike | None = None) -> None:
        """Moves the robot to ``q`` with the root at ``base_pose`` (default the identity)."""
        for node, transform in self.transforms(q, base_pose).items():
            self._root[node].set_transform(transform)

    def static_html(self) -> str:
        """The scene as it is now, as one page that needs no server (meshcat's snapshot): to
        keep a view, or to check in a headless browser what the live page shows."""
        return str(self._vis.static_html())

    def close(self) -> None:
        """Removes the robot from the scene and ends the meshcat server this viewer started."""
        self._root.delete()
        self._vis.window.zmq_socket.close(linger=0)
        proc: Any = getattr(self._vis.window, "server_proc", None)
        if self._started and proc is not None:
            proc.terminate()
            proc.wait(timeout=10)

    def __enter__(self) -> LiveViewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _by_color(face_colors: _FloatArray) -> list[tuple[_FloatArray | None, npt.NDArray[np.intp]]]:
    """A link's faces grouped by colour (``None``: no colour of their own)."""
    keys = np.where(np.isnan(face_colors), -1.0, np.round(face_colors, 4))
    unique, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = np.ravel(inverse)
    return [(None if u[0] < 0 else u, np.flatnonzero(inverse == k)) for k, u in enumerate(unique)]


def _rod(a: _FloatArray, b: _FloatArray) -> _FloatArray:
    """The transform taking meshcat's unit cylinder (height 1 along y, centred) to the segment
    from ``a`` to ``b``; a zero-length segment gives a zero scale (nothing drawn)."""
    d = b - a
    length = float(np.linalg.norm(d))
    out = np.eye(4)
    out[:3, 3] = (a + b) / 2
    if length < 1e-12:
        out[:3, :3] = 0.0
        return out
    y = d / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(y[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    x = np.cross(y, helper)
    x /= np.linalg.norm(x)
    z = np.cross(x, y)
    out[:3, :3] = np.column_stack([x, y * length, z])
    return out
