"""A 3D view of a robot in the browser: its links, support polygon, GCoM and targets, animating a
plan.

The view is a plotly figure (WebGL, no server): :func:`view` opens it in the browser (or a
notebook), :func:`export_html` writes it as one self-contained HTML file, :func:`figure` returns
it to customise. Links are drawn with their URDF visuals (mesh files and primitive shapes) where
the URDF has them, and as a stick figure (a segment from each link's origin to its parent's, a
marker per link origin) otherwise, e.g. for the built-in NAO. Gravity is taken along ``-z``.

Obstacles (:class:`mikp.Obstacle`) are drawn as grey solids; with ``near=`` the links of every
checked pair (:meth:`mikp.Robot.distances`) closer than that are highlighted, in crimson when
they collide and in yellow when they are only near, with the pair's witness segment.
"""

from __future__ import annotations

import os
import pathlib
import sys
import tempfile
import warnings
import webbrowser
from collections.abc import Sequence
from dataclasses import dataclass
from os import PathLike
from typing import TYPE_CHECKING, Any, TypedDict

import numpy as np
import numpy.typing as npt

import mikp

try:
    import plotly.graph_objects as go  # type: ignore[import-untyped]

    from mikp.viz._meshes import link_meshes, obstacle_mesh  # needs trimesh
except ImportError as exc:
    raise ImportError(f"mikp.viz needs the optional dependency {exc.name!r}: pip install 'mikp[viz]'") from exc

if TYPE_CHECKING:
    from typing_extensions import Unpack

__all__ = ["COLLIDING_COLOR", "NEAR_COLOR", "OBSTACLE_COLOR", "ROBOT_COLOR", "FigureOptions", "export_html", "figure", "view"]

#: The robot's default colour (meshes and sticks); nothing else in the figure uses it.
ROBOT_COLOR = "#e8590c"
_POLYGON_COLOR = "#1c7ed6"
_COM_COLOR = "#2f9e44"
_TARGET_COLOR = "#ae3ec9"
_GROUND_COLOR = "#ced4da"
#: Obstacles' colour (drawn translucent).
OBSTACLE_COLOR = "#5c677d"
#: Links in a colliding pair (distance < 0) and that pair's witness segment.
COLLIDING_COLOR = "#e6004c"
#: Links in a pair closer than ``near`` but not colliding, and the pair's witness segment.
NEAR_COLOR = "#fcc419"
#: The colours of the x, y and z axes of :attr:`FigureOptions.link_frames`.
AXIS_COLORS = ("#e03131", "#2f9e44", "#1971c2")

_FloatArray = npt.NDArray[np.float64]


class FigureOptions(TypedDict, total=False):
    """The keyword options of :func:`figure`, :func:`export_html` and :func:`view`."""

    #: The root's (4, 4) world pose, or (n, 4, 4) one per configuration (not with a plan, whose
    #: base poses are its own). Default: the identity.
    base_pose: npt.ArrayLike | None
    #: Supports (or link names) whose polygon, and the GCoM in it, are drawn at the lowest
    #: support frame's height.
    supports: Sequence[mikp.Support | str] | None
    #: Targets whose goals are drawn as markers.
    targets: Sequence[mikp.Target] | None
    #: Samples of a plan, evenly spaced in time (default 60; ignored otherwise).
    frames: int
    #: One colour for the whole robot. Default (``None``): each visual's URDF material colour,
    #: else its mesh file's own, else :data:`ROBOT_COLOR`.
    color: str | None
    #: Triangle budget of the whole robot: meshes are simplified to fit (default 20000).
    max_faces: int
    #: A ground plane under the robot: at the lowest support frame, or without supports at the
    #: robot's lowest point over the motion (default True).
    ground: bool
    #: Each link's frame as red, green and blue x, y, z axes (default False).
    link_frames: bool
    #: Obstacles to draw (one or a sequence of :class:`mikp.Obstacle`); a half-space as a square
    #: of the scene's size on its plane. They also count in :attr:`near`'s distances.
    obstacles: mikp.Obstacle | Sequence[mikp.Obstacle] | None
    #: Highlight the pairs of :meth:`mikp.Robot.distances` (self-collision pairs and every
    #: link against every obstacle) closer than this [m] at each configuration: their links in
    #: :data:`COLLIDING_COLOR` (distance < 0) or :data:`NEAR_COLOR`, their witness points
    #: joined ("colliding pairs", "near pairs" traces). ``0.0`` highlights collisions only;
    #: default ``None``: no distances are computed.
    near: float | None


@dataclass(frozen=True)
class _Motion:
    """What to show: configurations, their base poses, a slider label each and the time between
    two [ms]."""

    qs: _FloatArray
    base_poses: _FloatArray
    labels: list[str]
    frame_ms: float


def _motion(robot: mikp.Robot, q_or_plan: npt.ArrayLike | mikp.Plan, base_pose: npt.ArrayLike | None, frames: int) -> _Motion:
    """The configurations to draw: a plan sampled ``frames`` times, or the rows of ``q_or_plan``."""
    if isinstance(q_or_plan, mikp.Plan):
        if base_pose is not None:
            raise ValueError("a plan has its own base poses: do not pass base_pose with a plan")
        if frames < 2:
            raise ValueError(f"frames must be at least 2, got {frames}")
        qs, bases = q_or_plan.dense(frames)
        times = np.linspace(0.0, q_or_plan.duration, frames)
        return _Motion(qs, bases, [f"t = {t:.2f} s" for t in times], 1000.0 * q_or_plan.duration / (frames - 1))
    qs = np.atleast_2d(np.asarray(q_or_plan, dtype=float))
    if qs.ndim != 2 or qs.shape[1] != robot.dof:
        raise ValueError(f"expected a plan, a configuration ({robot.dof},) or configurations (n, {robot.dof}); got shape {np.shape(q_or_plan)}")
    base = np.eye(4) if base_pose is None else np.asarray(base_pose, dtype=float)
    bases = np.broadcast_to(base, (len(qs), 4, 4)) if base.shape == (4, 4) else base
    if bases.shape != (len(qs), 4, 4):
        raise ValueError(f"base_pose must be (4, 4) or ({len(qs)}, 4, 4), got {base.shape}")
    return _Motion(qs, bases, [f"frame {i}" for i in range(len(qs))], 100.0)


class _Scene:
    """The figure's moving traces (robot, support polygon, CoM) for one robot, and their style."""

    def __init__(
        self,
        robot: mikp.Robot,
        supports: Sequence[mikp.Support | str],
        color: str | None,
        max_faces: int,
        link_frames: bool,
        near: float | None = None,
        obstacles: Sequence[mikp.Obstacle] = (),
    ) -> None:
        if near is not None and not (np.isfinite(near) and near >= 0.0):
            raise ValueError(f"near must be a distance >= 0 [m] or None, got {near}")
        self.robot = robot
        self.near = near
        self.obstacles = list(obstacles)
        self.supports = [mikp.Support(s) if isinstance(s, str) else s for s in supports]
        self.own_colors = color is None
        self.color = ROBOT_COLOR if color is None else color
        self.link_frames = link_frames
        self.meshes = link_meshes(robot, max_faces)
        drawn = {m.link for m in self.meshes}
        parents = dict(zip(robot.link_names, robot.link_parents))
        #: (child, parent or None) of each stick segment: the links without a drawn visual.
        self.sticks = [(link, parents[link]) for link in robot.link_names if link not in drawn]
        self.has_com = bool(self.supports) and robot.total_mass > 0.0
        #: The link of each mesh face, and its colour before any highlight.
        self.face_links = np.array([m.link for m in self.meshes for _ in range(len(m.faces))])
        self.face_colors = self._face_colors()

    def _face_colors(self) -> list[str]:
        """Each mesh face's colour: its URDF or file colour (unless ``color`` was given), else
        the robot colour."""
        if not self.meshes:
            return []
        rgb = np.concatenate([m.face_colors for m in self.meshes])
        if not self.own_colors:
            rgb = np.full_like(rgb, np.nan)
        rgb = np.where(np.isnan(rgb), np.array(_rgb(self.color)), rgb)
        return [f"rgb({r:.0f},{g:.0f},{b:.0f})" for r, g, b in np.round(rgb * 255)]

    def highlights(self, q: _FloatArray, base_pose: _FloatArray) -> tuple[dict[str, int], list[list[mikp.PairDistance]]]:
        """Each highlighted link's state (1 near, 2 colliding) and the (colliding, near) pairs
        of :meth:`mikp.Robot.distances` closer than :attr:`near`."""
        assert self.near is not None
        pairs: list[list[mikp.PairDistance]] = [[], []]
        state: dict[str, int] = {}
        links = set(self.robot.link_names)
        for d in self.robot.distances(q, base_pose, self.obstacles):
            if d.distance >= self.near and not d.distance < 0.0:
                continue
            level = 2 if d.distance < 0.0 else 1
            pairs[2 - level].append(d)
            for link in (d.a, d.b):
                if link in links:
                    state[link] = max(state.get(link, 0), level)
        return state, pairs

    def styles(self) -> list[dict[str, Any]]:
        """The constant attributes of each moving trace, in the order of :meth:`coordinates`."""
        out: list[dict[str, Any]] = []
        if self.meshes:
            offsets = np.cumsum([0] + [len(m.vertices) for m in self.meshes[:-1]])
            faces = np.concatenate([m.faces + o for m, o in zip(self.meshes, offsets)]).astype(np.int32)
            names = [m.link for m in self.meshes for _ in range(len(m.vertices))]
            colored: dict[str, Any] = dict(color=self.color)
            own = np.concatenate([m.face_colors for m in self.meshes])
            if self.own_colors and not np.isnan(own).all():
                colored["facecolor"] = self.face_colors
            out.append(
                dict(
                    type="mesh3d",
                    name="robot",
                    i=faces[:, 0],
                    j=faces[:, 1],
                    k=faces[:, 2],
                    **colored,
                    hovertext=names,
                    hoverinfo="text",
                    lighting=dict(ambient=0.55, diffuse=0.7, specular=0.15, roughness=0.6),
                    showlegend=True,
                )
            )
        if self.sticks:
            names = [name for link, parent in self.sticks for name in ([parent, link, ""] if parent else [link, ""])]
            out.append(
                dict(
                    type="scatter3d",
                    name="links without visuals" if self.meshes else "robot",
                    mode="lines+markers",
                    line=dict(color=self.color, width=7),
                    marker=dict(color=self.color, size=4),
                    hovertext=names,
                    hoverinfo="text",
                    connectgaps=False,
                )
            )
        if self.supports:
            polygon = dict(legendgroup="polygon", hoverinfo="skip")
            out.append(dict(type="mesh3d", name="support polygon", color=_POLYGON_COLOR, opacity=0.55, showlegend=True, **polygon))
            out.append(dict(type="scatter3d", name="support polygon edge", mode="lines", line=dict(color=_POLYGON_COLOR, width=6), showlegend=False, **polygon))
        if self.has_com:
            out.append(
                dict(
                    type="scatter3d",
                    name="CoM and GCoM",
                    mode="lines+markers",
                    line=dict(color=_COM_COLOR, width=3, dash="dash"),
                    marker=dict(color=_COM_COLOR, size=[5, 7], symbol=["circle", "diamond"]),
                    hovertext=["CoM", "GCoM"],
                    hoverinfo="text",
                )
            )
        if self.link_frames:
            for axis, color in zip("xyz", AXIS_COLORS):
                out.append(dict(type="scatter3d", name=f"link {axis} axes", mode="lines", line=dict(color=color, width=4),
                                legendgroup="frames", hoverinfo="skip", connectgaps=False))
        if self.near is not None:
            for name, color in (("colliding pairs", COLLIDING_COLOR), ("near pairs", NEAR_COLOR)):
                out.append(dict(type="scatter3d", name=name, mode="lines+markers", line=dict(color=color, width=6),
                                marker=dict(color=color, size=4), hoverinfo="text", connectgaps=False, showlegend=True))
        return out

    def axis_length(self) -> float:
        """The length of a link frame's axes: 4% of the robot's extent at its neutral posture."""
        origins = np.array([p[:3, 3] for p in self.robot.fk(self.robot.neutral()).values()])
        return max(0.04 * float(np.max(np.ptp(origins, axis=0))), 0.01)

    def coordinates(self, q: _FloatArray, base_pose: _FloatArray) -> list[dict[str, Any]]:
        """The attributes of each moving trace that change with the configuration."""
        poses = self.robot.fk(q, base_pose)
        state, pairs = self.highlights(q, base_pose) if self.near is not None else ({}, [[], []])
        out: list[dict[str, Any]] = []
        if self.meshes:
            out.append(_xyz(np.concatenate([m.vertices @ poses[m.link][:3, :3].T + poses[m.link][:3, 3] for m in self.meshes])))
            if self.near is not None:
                out[-1]["facecolor"] = [_HIGHLIGHT[state[link]] if link in state else c for link, c in zip(self.face_links, self.face_colors)]
        if self.sticks:
            gap = np.full(3, np.nan)
            points = [p for link, parent in self.sticks for p in ([poses[parent][:3, 3]] if parent else []) + [poses[link][:3, 3], gap]]
            out.append(_xyz(np.array(points)))
            if self.near is not None:  # each segment in its link's colour
                levels = [state.get(link, 0) for link, parent in self.sticks for _ in range(3 if parent else 2)]
                out[-1]["line"] = dict(color=levels, colorscale=self._scale(), cmin=0, cmax=2, width=7)
                out[-1]["marker"] = dict(color=[_HIGHLIGHT.get(level, self.color) for level in levels], size=4)
        if self.supports:
            ground = min(self.robot.link_pose(q, s.link, s.offset, base_pose)[2, 3] for s in self.supports)
            hull = self.robot.support_polygon(q, self.supports, base_pose)
            corners = np.column_stack([hull, np.full(len(hull), ground)])
            fan = np.arange(1, max(len(hull) - 1, 1), dtype=np.int32)
            out.append(dict(**_xyz(corners), i=np.zeros_like(fan), j=fan, k=fan + 1))
            out.append(_xyz(np.vstack([corners, corners[:1]])))
            if self.has_com:
                gcom = self.robot.gcom(q, self.supports, base_pose)
                out.append(_xyz(np.array([self.robot.com(q, base_pose), [gcom[0], gcom[1], ground]])))
        if self.link_frames:
            length, gap = self.axis_length(), np.full(3, np.nan)
            for axis in range(3):
                ends = [p for pose in poses.values() for p in (pose[:3, 3], pose[:3, 3] + length * pose[:3, axis], gap)]
                out.append(_xyz(np.array(ends)))
        if self.near is not None:
            for group in pairs:
                gap = np.full(3, np.nan)
                ends = [p for d in group for p in (d.point_a, d.point_b, gap)] or [gap]
                text = [t for d in group for t in 2 * [f"{d.a} - {d.b}: {1000 * d.distance:+.1f} mm"] + [""]] or [""]
                out.append(dict(**_xyz(np.array(ends)), hovertext=text))
        return out

    def _scale(self) -> list[list[Any]]:
        """The stick figure's discrete colour scale: 0 the robot, 1 near, 2 colliding."""
        return [[0.0, self.color], [0.25, self.color], [0.25, NEAR_COLOR], [0.75, NEAR_COLOR], [0.75, COLLIDING_COLOR], [1.0, COLLIDING_COLOR]]

    def ground_height(self, q: _FloatArray, base_pose: _FloatArray) -> float:
        """The height of the floor at one configuration: the lowest support frame's, or the
        robot's lowest point (mesh vertex or link origin)."""
        if self.supports:
            return float(min(self.robot.link_pose(q, s.link, s.offset, base_pose)[2, 3] for s in self.supports))
        poses = self.robot.fk(q, base_pose)
        low = min(float(p[2, 3]) for p in poses.values())
        for m in self.meshes:
            low = min(low, float(np.min(m.vertices @ poses[m.link][2, :3] + poses[m.link][2, 3])))
        return low


#: A highlighted link's colour by state (its value on :meth:`_Scene._scale`).
_HIGHLIGHT = {1: NEAR_COLOR, 2: COLLIDING_COLOR}


def _obstacle_traces(obstacles: Sequence[mikp.Obstacle], ranges: dict[str, Any] | None) -> list[dict[str, Any]]:
    """The obstacles as translucent meshes named as :meth:`mikp.Robot.distances` names them:
    the bounded ones (``ranges`` None), or the half-spaces as squares spanning ``ranges``."""
    out = []
    for i, obstacle in enumerate(obstacles):
        if (obstacle.kind == "half_space") != (ranges is not None):
            continue
        if ranges is None:
            centre, half = np.zeros(3), 0.0
        else:
            bounds = np.array([ranges[f"{a}axis"]["range"] for a in "xyz"])
            centre, half = bounds.mean(axis=1), float(bounds[0, 1] - bounds[0, 0]) / 2.0
        vertices, faces = obstacle_mesh(obstacle, centre, half)
        out.append(dict(type="mesh3d", name=obstacle.name or f"obstacle {i}", **_xyz(vertices), i=faces[:, 0], j=faces[:, 1], k=faces[:, 2],
                        color=OBSTACLE_COLOR, opacity=0.45, flatshading=True, hoverinfo="name", showlegend=True, legendgroup="obstacles"))
    return out


def _rgb(color: str) -> tuple[float, float, float]:
    """A ``#rrggbb`` colour as RGB in [0, 1]."""
    h = color.lstrip("#")
    if len(h) != 6:
        raise ValueError(f"color must be '#rrggbb', got {color!r}")
    return (int(h[0:2], 16) / 255.0, int(h[2:4], 16) / 255.0, int(h[4:6], 16) / 255.0)


def _ground_trace(height: float, ranges: dict[str, Any]) -> dict[str, Any]:
    """A floor square at ``height`` spanning the scene's x and y ranges."""
    (x0, x1), (y0, y1) = ranges["xaxis"]["range"], ranges["yaxis"]["range"]
    return dict(
        type="mesh3d",
        name="ground",
        x=[x0, x1, x1, x0],
        y=[y0, y0, y1, y1],
        z=[height] * 4,
        i=[0, 0],
        j=[1, 2],
        k=[2, 3],
        color=_GROUND_COLOR,
        opacity=0.5,
        hoverinfo="skip",
        showlegend=True,
    )


def _xyz(points: _FloatArray) -> dict[str, Any]:
    """(n, 3) points as plotly's ``x``, ``y``, ``z`` (float32: half the bytes of float64 in the page)."""
    p = np.asarray(points, dtype=np.float32)
    return dict(x=p[:, 0], y=p[:, 1], z=p[:, 2])


def _targets_trace(targets: Sequence[mikp.Target]) -> dict[str, Any]:
    """The targets' goal positions as labelled markers."""
    goals = np.array([t.goal[:3, 3] for t in targets])
    return dict(
        type="scatter3d",
        name="targets",
        mode="markers+text",
        marker=dict(color=_TARGET_COLOR, size=6, symbol="cross"),
        text=[t.link for t in targets],
        textfont=dict(color=_TARGET_COLOR),
        **_xyz(goals),
    )


def _scene_ranges(traces: Sequence[Sequence[dict[str, Any]]]) -> dict[str, Any]:
    """Equal axis ranges holding every point of every frame, so the view does not jump."""
    points = np.vstack([np.column_stack([t["x"], t["y"], t["z"]]) for frame in traces for t in frame])
    lo, hi = np.nanmin(points, axis=0), np.nanmax(points, axis=0)
    centre, half = (lo + hi) / 2.0, max(float(np.max(hi - lo)) / 2.0 * 1.1, 0.05)
    axes = {f"{a}axis": dict(range=[centre[n] - half, centre[n] + half], title=f"{a} [m]") for n, a in enumerate("xyz")}
    return dict(aspectmode="cube", **axes)


def _animation(motion: _Motion) -> dict[str, Any]:
    """Layout entries of a play/pause button and a time slider over the frames."""

    def go_to(names: list[str | None] | None, duration: float) -> list[Any]:
        return [names, dict(frame=dict(duration=duration, redraw=True), transition=dict(duration=0), mode="immediate", fromcurrent=True)]

    steps = [dict(method="animate", label=label, args=go_to([str(n)], 0.0)) for n, label in enumerate(motion.labels)]
    buttons = [dict(label="Play", method="animate", args=go_to(None, motion.frame_ms)), dict(label="Pause", method="animate", args=go_to([None], 0.0))]
    return dict(
        updatemenus=[dict(type="buttons", buttons=buttons, direction="left", x=0.0, y=0.0, xanchor="left", yanchor="top")],
        sliders=[dict(steps=steps, x=0.15, len=0.85, y=0.0, yanchor="top", currentvalue=dict(prefix=""))],
    )


def figure(robot: mikp.Robot, q_or_plan: npt.ArrayLike | mikp.Plan, **options: Unpack[FigureOptions]) -> go.Figure:
    """A plotly figure of the robot at a configuration, or animating a plan or configurations.

    Args:
        robot: The robot.
        q_or_plan: A configuration (dof,), configurations (n, dof) shown as n animation frames,
            or a :class:`mikp.Plan` (sampled ``frames`` times, played at its own pace).
        **options: See :class:`FigureOptions`: ``base_pose``, ``supports``, ``targets``,
            ``frames``, ``color``, ``max_faces``, ``ground``, ``link_frames``, ``obstacles``,
            ``near``.

    Returns:
        A ``plotly.graph_objects.Figure``; with several configurations it has frames, a play
        button and a slider.

    Raises:
        ValueError: a configuration or base pose of the wrong shape, ``frames < 2``, a base pose
            with a plan, a negative ``near``.

    A visual whose file cannot be found or read gives one warning and its link a stick.

    Example:
        >>> import mikp, mikp.viz
        >>> nao = mikp.models.nao()
        >>> feet = [mikp.Support("l_sole"), mikp.Support("r_sole")]
        >>> fig = mikp.viz.figure(nao, nao.postures["stand"], supports=feet)
        >>> [trace.name for trace in fig.data]
        ['robot', 'support polygon', 'support polygon edge', 'CoM and GCoM', 'ground']
    """
    motion = _motion(robot, q_or_plan, options.get("base_pose"), options.get("frames", 60))
    given = options.get("obstacles")
    obstacles: list[mikp.Obstacle] = [] if given is None else [given] if isinstance(given, mikp.Obstacle) else list(given)
    scene = _Scene(
        robot,
        options.get("supports") or [],
        options.get("color"),
        options.get("max_faces", 20000),
        options.get("link_frames", False),
        options.get("near"),
        obstacles,
    )
    styles = scene.styles()
    frames = [scene.coordinates(q, b) for q, b in zip(motion.qs, motion.base_poses)]
    targets = options.get("targets")
    static = [_targets_trace(targets)] if targets else []
    static += _obstacle_traces(obstacles, None)
    ranges = _scene_ranges([*frames, static])
    static += _obstacle_traces(obstacles, ranges)
    if options.get("ground", True):
        height = min(scene.ground_height(q, b) for q, b in zip(motion.qs, motion.base_poses))
        static.append(_ground_trace(height - 0.002, ranges))  # just below the polygon, which stays visible
    fig = go.Figure(data=[{**style, **coords} for style, coords in zip(styles, frames[0])] + static)
    fig.update_layout(
        template="plotly_white",
        title=robot.name,
        # the camera far enough and a margin round the scene, so that no axis title is cut off
        scene=dict(camera=dict(eye=dict(x=1.55, y=1.3, z=0.8)), **ranges),
        margin=dict(l=10, r=10, t=40, b=10),
        legend=dict(x=0.0, y=1.0),
    )
    if len(frames) > 1:
        moving = list(range(len(styles)))
        fig.frames = [
            go.Frame(name=str(n), traces=moving, data=[dict(type=s["type"], **c) for s, c in zip(styles, coords)])
            for n, coords in enumerate(frames)
        ]
        fig.update_layout(**_animation(motion))
    return fig


def export_html(
    robot: mikp.Robot,
    q_or_plan: npt.ArrayLike | mikp.Plan,
    path: str | PathLike[str],
    *,
    plotlyjs: str = "inline",
    **options: Unpack[FigureOptions],
) -> pathlib.Path:
    """Writes :func:`figure` as one HTML file.

    Args:
        plotlyjs: ``"inline"`` (default): plotly.js is in the file (several MB), which opens
            offline; ``"cdn"``: the page loads plotly.js from plotly's CDN (a page of a few
            hundred kB, needs the network); or the URL (or relative path) of a ``plotly.js``
            file to load it from.

    Returns:
        The absolute path of the file.

    Example:
        >>> import tempfile, pathlib, mikp, mikp.viz
        >>> nao = mikp.models.nao()
        >>> out = mikp.viz.export_html(nao, nao.postures["stand"], pathlib.Path(tempfile.mkdtemp()) / "nao.html")
        >>> out.stat().st_size > 3_000_000  # plotly.js is in it: the file opens offline
        True
    """
    return _write(figure(robot, q_or_plan, **options), path, plotlyjs)


def _write(fig: go.Figure, path: str | PathLike[str], plotlyjs: str) -> pathlib.Path:
    if plotlyjs == "inline":
        include: bool | str = True
    elif plotlyjs == "cdn" or plotlyjs.endswith(".js"):
        include = plotlyjs
    else:
        raise ValueError(f"plotlyjs must be 'inline', 'cdn' or the URL of a .js file, got {plotlyjs!r}")
    out = pathlib.Path(path).resolve()
    fig.write_html(out, include_plotlyjs=include, full_html=True, auto_play=False)
    return out


def _in_notebook() -> bool:
    """Whether plotly renders inline (a Jupyter kernel sets its default renderer)."""
    import plotly.io as pio  # type: ignore[import-untyped]

    return bool(pio.renderers.default) and "browser" not in str(pio.renderers.default)


def view(
    robot: mikp.Robot,
    q_or_plan: npt.ArrayLike | mikp.Plan,
    *,
    path: str | PathLike[str] | None = None,
    plotlyjs: str = "inline",
    **options: Unpack[FigureOptions],
) -> go.Figure:
    """Shows :func:`figure` inline in a notebook, or else writes it as a page
    (:func:`export_html` to ``path``, by default a file in the temporary directory) and opens
    that in the browser; returns the figure.

    Where no browser can be opened (an SSH session, a headless machine) it warns with the
    page's path (``UserWarning``), so that it can be copied and opened elsewhere; otherwise it
    prints the path on stderr.

    Example:
        >>> import mikp, mikp.viz
        >>> nao = mikp.models.nao()
        >>> feet = [mikp.Support("l_sole"), mikp.Support("r_sole")]
        >>> q0 = nao.postures["stand"]
        >>> torso = nao.link_pose(q0, "torso")[:3, 3]
        >>> plan = nao.plan(q0, [mikp.Step([mikp.Target("torso", torso + [-0.09, 0.0, -0.05])], feet)],
        ...                 constraints=[mikp.Stability(0.01)])
        >>> fig = mikp.viz.view(nao, plan, supports=feet)  # doctest: +SKIP
    """
    fig = figure(robot, q_or_plan, **options)
    if path is None and _in_notebook():
        fig.show()
        return fig
    if path is None:
        safe = "".join(c if c.isalnum() else "-" for c in robot.name)
        handle, name = tempfile.mkstemp(prefix=f"mikp-{safe}-", suffix=".html")
        os.close(handle)
        path = name
    page = _write(fig, path, plotlyjs)
    try:
        opened = webbrowser.open(page.as_uri())
    except webbrowser.Error:
        opened = False
    if opened:
        print(f"mikp.viz.view: opened {page}", file=sys.stderr)
    else:
        warnings.warn(f"mikp.viz.view: no browser could be opened; the page is {page}", stacklevel=2)
    return fig
