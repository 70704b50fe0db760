"""A 3D view of a robot in the browser: its links, support polygon, GCoM and targets, animating a
plan.

The view is a plotly figure (WebGL, no server): :func:`view` opens it in the browser (or a
notebook), :func:`export_html` writes it as one self-contained HTML file, :func:`figure` returns
it to customise. Links are drawn with their URDF visuals (mesh files and primitive shapes) where
the URDF has them, and as a stick figure (a segment from each link's origin to its parent's, a
marker per link origin) otherwise, e.g. for the built-in NAO. Gravity is taken along ``-z``.
"""

from __future__ import annotations

import pathlib
from collections.abc import Sequence
from dataclasses import dataclass
from os import PathLike
from typing import TYPE_CHECKING, Any, TypedDict

import numpy as np
import numpy.typing as npt

import mikp

try:
    import plotly.graph_objects as go  # type: ignore[import-untyped]

    from mikp.viz._meshes import link_meshes  # needs trimesh
except ImportError as exc:
    raise ImportError(f"mikp.viz needs the optional dependency {exc.name!r}: pip install 'mikp[viz]'") from exc

if TYPE_CHECKING:
    from typing_extensions import Unpack

__all__ = ["ROBOT_COLOR", "FigureOptions", "export_html", "figure", "view"]

#: The robot's default colour (meshes and sticks); nothing else in the figure uses it.
ROBOT_COLOR = "#e8590c"
_POLYGON_COLOR = "#1c7ed6"
_COM_COLOR = "#2f9e44"
_TARGET_COLOR = "#ae3ec9"

_FloatArray = npt.NDArray[np.float64]


class FigureOptions(TypedDict, total=False):
    """The keyword options of :func:`figure`, :func:`export_html` and :func:`view`."""

    #: The root's (4, 4) world pose, or (n, 4, 4) one per configuration (not with a plan, whose
    #: base poses are its own). Default: the identity.
    base_pose: npt.ArrayLike | None
    #: Supports whose polygon, and the GCoM in it, are drawn at the lowest support frame's height.
    supports: Sequence[mikp.Support] | None
    #: Targets whose goals are drawn as markers.
    targets: Sequence[mikp.Target] | None
    #: Samples of a plan, evenly spaced in time (default 60; ignored otherwise).
    frames: int
    #: The robot's colour (default :data:`ROBOT_COLOR`).
    color: str
    #: Triangle budget of the whole robot: meshes are simplified to fit (default 20000).
    max_faces: int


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

    def __init__(self, robot: mikp.Robot, supports: Sequence[mikp.Support], color: str, max_faces: int) -> None:
        self.robot = robot
        self.supports = list(supports)
        self.color = color
        self.meshes = link_meshes(robot, max_faces)
        drawn = {m.link for m in self.meshes}
        parents = dict(zip(robot.link_names, robot.link_parents))
        #: (child, parent or None) of each stick segment: the links without a drawn visual.
        self.sticks = [(link, parents[link]) for link in robot.link_names if link not in drawn]
        self.has_com = bool(self.supports) and robot.total_mass > 0.0

    def styles(self) -> list[dict[str, Any]]:
        """The constant attributes of each moving trace, in the order of :meth:`coordinates`."""
        out: list[dict[str, Any]] = []
        if self.meshes:
            offsets = np.cumsum([0] + [len(m.vertices) for m in self.meshes[:-1]])
            faces = np.concatenate([m.faces + o for m, o in zip(self.meshes, offsets)]).astype(np.int32)
            names = [m.link for m in self.meshes for _ in range(len(m.vertices))]
            out.append(
                dict(
                    type="mesh3d",
                    name="robot",
                    i=faces[:, 0],
                    j=faces[:, 1],
                    k=faces[:, 2],
                    color=self.color,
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
            out.append(dict(type="mesh3d", name="support polygon", color=_POLYGON_COLOR, opacity=0.3, showlegend=True, **polygon))
            out.append(dict(type="scatter3d", name="support polygon edge", mode="lines", line=dict(color=_POLYGON_COLOR, width=4), showlegend=False, **polygon))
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
        return out

    def coordinates(self, q: _FloatArray, base_pose: _FloatArray) -> list[dict[str, Any]]:
        """The attributes of each moving trace that change with the configuration."""
        poses = self.robot.fk(q, base_pose)
        out: list[dict[str, Any]] = []
        if self.meshes:
            out.append(_xyz(np.concatenate([m.vertices @ poses[m.link][:3, :3].T + poses[m.link][:3, 3] for m in self.meshes])))
        if self.sticks:
            gap = np.full(3, np.nan)
            points = [p for link, parent in self.sticks for p in ([poses[parent][:3, 3]] if parent else []) + [poses[link][:3, 3], gap]]
            out.append(_xyz(np.array(points)))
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
        return out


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
            ``frames``, ``color``, ``max_faces``.

    Returns:
        A ``plotly.graph_objects.Figure``; with several configurations it has frames, a play
        button and a slider.

    Raises:
        ValueError: a configuration or base pose of the wrong shape, ``frames < 2``, a base pose
            with a plan.

    A visual whose file cannot be found or read gives one warning and its link a stick.

    Example:
        >>> import mikp, mikp.viz
        >>> nao = mikp.models.nao()
        >>> feet = [mikp.Support("l_sole"), mikp.Support("r_sole")]
        >>> fig = mikp.viz.figure(nao, nao.postures["stand"], supports=feet)
        >>> [trace.name for trace in fig.data]
        ['robot', 'support polygon', 'support polygon edge', 'CoM and GCoM']
    """
    motion = _motion(robot, q_or_plan, options.get("base_pose"), options.get("frames", 60))
    scene = _Scene(robot, options.get("supports") or [], options.get("color", ROBOT_COLOR), options.get("max_faces", 20000))
    styles = scene.styles()
    frames = [scene.coordinates(q, b) for q, b in zip(motion.qs, motion.base_poses)]
    targets = options.get("targets")
    static = [_targets_trace(targets)] if targets else []
    fig = go.Figure(data=[{**style, **coords} for style, coords in zip(styles, frames[0])] + static)
    fig.update_layout(
        template="plotly_white",
        title=robot.name,
        scene=dict(camera=dict(eye=dict(x=1.2, y=1.0, z=0.6)), **_scene_ranges([*frames, static])),
        margin=dict(l=0, r=0, t=40, b=0),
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


def export_html(robot: mikp.Robot, q_or_plan: npt.ArrayLike | mikp.Plan, path: str | PathLike[str], **options: Unpack[FigureOptions]) -> pathlib.Path:
    """Writes :func:`figure` as one self-contained HTML file (plotly.js inlined: it opens offline).

    Returns:
        The absolute path of the file.

    Example:
        >>> import tempfile, pathlib, mikp, mikp.viz
        >>> nao = mikp.models.nao()
        >>> out = mikp.viz.export_html(nao, nao.postures["stand"], pathlib.Path(tempfile.mkdtemp()) / "nao.html")
        >>> out.stat().st_size > 3_000_000  # plotly.js is in it: the file opens offline
        True
    """
    out = pathlib.Path(path).resolve()
    figure(robot, q_or_plan, **options).write_html(out, include_plotlyjs=True, full_html=True, auto_play=False)
    return out


def view(robot: mikp.Robot, q_or_plan: npt.ArrayLike | mikp.Plan, **options: Unpack[FigureOptions]) -> go.Figure:
    """Shows :func:`figure` in the browser (inline in a notebook) and returns it.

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
    fig.show()
    return fig
