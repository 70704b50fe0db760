"""Matplotlib figures of postures, convergence, GCoM paths, plan metrics (seed chapter 8),
the support regions with and without friction, and the joint trajectories of timed plans.

Every function returns a :class:`matplotlib.figure.Figure` built without pyplot (no global
state, no display needed); save it with ``fig.savefig("name.png")``.
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, MaxNLocator

import mikp

_FloatArray = npt.NDArray[np.float64]

#: The three projection planes of :func:`posture`: (name, horizontal axis, vertical axis).
PLANES = (("XY (top)", 0, 1), ("XZ (side)", 0, 2), ("YZ (front)", 1, 2))
_AXIS = "xyz"


def _bones(robot: mikp.Robot, poses: Mapping[str, _FloatArray]) -> list[tuple[_FloatArray, _FloatArray]]:
    """Segments from each link's parent origin to its own origin (zero-length ones left out)."""
    out = []
    for link, parent in zip(robot.link_names, robot.link_parents):
        if parent is not None:
            a, b = poses[parent][:3, 3], poses[link][:3, 3]
            if np.linalg.norm(b - a) > 1e-9:
                out.append((a, b))
    return out


def _as_supports(supports: Sequence[mikp.Support | str]) -> list[mikp.Support]:
    """Supports as :class:`mikp.Support` objects (a link name is ``Support(name)``)."""
    return [mikp.Support(s) if isinstance(s, str) else s for s in supports]


def palette(n: int) -> list[tuple[float, float, float, float]]:
    """``n`` colours whose neighbours are easy to tell apart: matplotlib's ``tab20`` with its
    ten dark hues first and their light partners after (``tab20`` itself pairs a dark and a
    light shade of one hue side by side), repeated beyond 20."""
    cmap = colormaps["tab20"]
    order = list(range(0, 20, 2)) + list(range(1, 20, 2))
    return [cmap(order[k % 20] / 19) for k in range(n)]


#: Markers cycled with :func:`palette` so that curves of similar colours differ in shape too.
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*", "<", ">", "h")


def _closed(hull: _FloatArray) -> _FloatArray:
    return np.vstack([hull, hull[:1]])


def posture(
    robot: mikp.Robot,
    q: npt.ArrayLike,
    *,
    base_pose: npt.ArrayLike | None = None,
    supports: Sequence[mikp.Support | str] = (),
    targets: Sequence[mikp.Target] = (),
    title: str | None = None,
) -> Figure:
    """A posture projected on the XY, XZ and YZ planes (like the seed's Figure 8-1): the links as
    a stick figure, the CoM, and with ``supports`` the support polygon's hull and the ground-
    projected CoM (gravity along -z); ``targets`` are drawn as crosses at their goals.

    >>> import mikp, mikp.viz
    >>> nao = mikp.models.nao()
    >>> fig = mikp.viz.posture(nao, nao.postures["stand"], supports=[mikp.Support("l_sole"), mikp.Support("r_sole")])
    >>> len(fig.axes)
    3
    """
    q = np.asarray(q, dtype=float)
    supports = _as_supports(supports)
    poses = robot.fk(q, base_pose=base_pose)
    bones = _bones(robot, poses)
    com = robot.com(q, base_pose=base_pose) if robot.total_mass > 0 else None
    hull = robot.support_polygon(q, list(supports), base_pose=base_pose) if supports else None
    ground = min(float(poses[s.link][2, 3]) for s in supports) if supports else 0.0
    fig = Figure(figsize=(12, 4.2))
    for ax, (name, i, j) in zip(fig.subplots(1, 3), PLANES):
        for a, b in bones:
            ax.plot([a[i], b[i]], [a[j], b[j]], color="tab:blue", lw=2, solid_capstyle="round")
        origins = np.array([p[:3, 3] for p in poses.values()])
        ax.plot(origins[:, i], origins[:, j], ".", color="tab:blue", ms=3)
        if hull is not None:
            ground_pts = np.column_stack([hull, np.full(len(hull), ground)])
            if (i, j) == (0, 1):
                closed = _closed(hull)
                ax.fill(closed[:, 0], closed[:, 1], color="tab:green", alpha=0.25, label="support polygon")
            else:
                ax.plot(ground_pts[:, i], ground_pts[:, j], color="tab:green", lw=4, alpha=0.6, label="support polygon")
        if com is not None:
            ax.plot(com[i], com[j], "o", color="tab:red", ms=7, label="CoM")
            if supports:
                g = np.array([com[0], com[1], ground])
                ax.plot(g[i], g[j], "x", color="tab:red", ms=9, mew=2, label="GCoM")
        for t in targets:
            goal = t.goal[:3, 3]
            ax.plot(goal[i], goal[j], "+", color="tab:orange", ms=12, mew=2, label=f"target {t.link}")
        ax.set_xlabel(f"{_AXIS[i]} [m]")
        ax.set_ylabel(f"{_AXIS[j]} [m]")
        ax.set_title(name)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
    _legend_once(fig.axes[0])
    return _finish(fig, title)


def _finish(fig: Figure, title: str | None) -> Figure:
    """Adds the title and lays the figure out now, unless it was made with a layout engine of
    its own (the constrained layout a legend outside the axes needs runs at drawing time)."""
    if title:
        fig.suptitle(textwrap.fill(title, width=int(fig.get_figwidth() * 11)), fontsize="medium")
    if fig.get_layout_engine() is None:
        fig.tight_layout()
    return fig


def _legend_once(ax: Axes) -> None:
    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles))
    if unique:
        ax.legend(unique.values(), unique.keys(), fontsize="small", loc="best")


def convergence(solutions: Mapping[str, mikp.Solution], *, title: str | None = None) -> Figure:
    """Residual and step size per iteration for each solve (the seed's Figures 8-8 to 8-14),
    from :attr:`mikp.Solution.history`, on log scales (iterations too: runs of 5 and of 20,000
    iterations share the axis); keys label the curves, in the legend right of the panels, each
    curve in a colour (:func:`palette`) and marker of its own.

    >>> import mikp, mikp.viz
    >>> nao = mikp.models.nao()
    >>> goal = nao.link_pose(nao.postures["stand"], "r_gripper")[:3, 3] + [0.0, 0.0, 0.05]
    >>> sols = {m: nao.solve([mikp.Target("r_gripper", goal)], method=m) for m in ("basic", "damped")}
    >>> [ax.get_ylabel() for ax in mikp.viz.convergence(sols).axes]
    ['residual [m, rad]', 'RMS step [rad, m]']
    """
    fig = Figure(figsize=(12, 4.2), layout="constrained")
    res_ax, step_ax = fig.subplots(1, 2)
    colors = palette(len(solutions))
    for k, (name, sol) in enumerate(solutions.items()):
        h = sol.history
        if len(h) == 0:
            continue
        it = np.arange(1, len(h) + 1)
        # markers at about 12 points per decade of iterations, so long runs stay readable
        every = np.unique(np.geomspace(1, len(h), num=max(2, int(12 * np.log10(len(h) + 1)))).astype(int) - 1)
        style = {"color": colors[k], "marker": MARKERS[k % len(MARKERS)], "markevery": list(every), "ms": 4, "lw": 1.4}
        res_ax.loglog(it, np.maximum(h[:, 0], 1e-17), label=name, **style)
        step_ax.loglog(it, np.maximum(h[:, 1], 1e-17), label=name, **style)
    for ax, label in ((res_ax, "residual [m, rad]"), (step_ax, "RMS step [rad, m]")):
        ax.set_xlabel("iteration")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
    if solutions:
        fig.legend(*res_ax.get_legend_handles_labels(), loc="outside right center", fontsize="small")
    return _finish(fig, title)


def gcom_path(
    robot: mikp.Robot,
    path: mikp.Plan | npt.ArrayLike,
    supports: Sequence[mikp.Support | str],
    *,
    base_poses: npt.ArrayLike | None = None,
    samples: int = 200,
    title: str | None = None,
) -> Figure:
    """The ground-projected CoM along a motion against the support polygon's hull (the seed's
    Figure 8-22), seen from above. ``path`` is a :class:`mikp.Plan` (sampled ``samples`` times,
    with its base poses) or a (k, dof) array of configurations (with ``base_poses`` (k, 4, 4)
    when the root moves). The hull is the supports' at the first configuration.

    >>> import mikp, mikp.viz, numpy as np
    >>> nao = mikp.models.nao()
    >>> feet = [mikp.Support("l_sole"), mikp.Support("r_sole")]
    >>> qs = np.linspace(nao.postures["stand"], nao.neutral(), 5)
    >>> mikp.viz.gcom_path(nao, qs, feet).axes[0].get_title()
    'GCoM path and support polygon'
    """
    supports = _as_supports(supports)
    if isinstance(path, mikp.Plan):
        qs, bases = path.dense(samples)
    else:
        qs = np.atleast_2d(np.asarray(path, dtype=float))
        bases = np.broadcast_to(np.eye(4), (len(qs), 4, 4)) if base_poses is None else np.asarray(base_poses, float)
    if len(bases) != len(qs):
        raise ValueError(f"base_poses must hold one pose per configuration ({len(qs)}), got {len(bases)}")
    hull = _closed(robot.support_polygon(qs[0], list(supports), base_pose=bases[0]))
    track = np.array([robot.gcom(q, list(supports), base_pose=b) for q, b in zip(qs, bases)])
    fig = Figure(figsize=(6, 5))
    ax = fig.subplots()
    ax.fill(hull[:, 0], hull[:, 1], color="tab:green", alpha=0.25, label="support polygon")
    ax.plot(track[:, 0], track[:, 1], color="tab:red", lw=2, label="GCoM")
    ax.plot(*track[0], "o", color="tab:red", label="start")
    ax.plot(*track[-1], "s", color="tab:red", label="end")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title("GCoM path and support polygon")
    return _finish(fig, title)


def support_regions(
    robot: mikp.Robot,
    q: npt.ArrayLike,
    supports: Sequence[mikp.Support | str],
    *,
    base_pose: npt.ArrayLike | None = None,
    mu: float | None = None,
    sides: int | None = None,
    title: str | None = None,
) -> Figure:
    """The two regions the GCoM may be in at ``q``, seen from above: the seed's projected hull
    of the contacts and the static-equilibrium region with friction
    (:meth:`mikp.Robot.support_region` with ``model="projected"`` and ``"friction"``), with the
    GCoM. ``mu`` and ``sides`` default to :class:`mikp.Stability`'s.

    >>> import mikp, mikp.viz
    >>> nao = mikp.models.nao()
    >>> fig = mikp.viz.support_regions(nao, nao.postures["stand"], ["l_sole", "r_sole"])
    >>> [p.get_label() for p in fig.axes[0].patches]
    ['projected hull', 'friction region']
    """
    supports = _as_supports(supports)
    default = mikp.Stability()
    mu = default.mu if mu is None else mu
    sides = default.sides if sides is None else sides
    regions = (
        ("projected hull", "tab:green", robot.support_region(q, supports, base_pose=base_pose)),
        ("friction region", "tab:blue", robot.support_region(q, supports, base_pose=base_pose, model="friction", mu=mu, sides=sides)),
    )
    gcom = robot.gcom(q, supports, base_pose=base_pose)
    fig = Figure(figsize=(6, 5))
    ax = fig.subplots()
    for label, color, region in regions:
        ax.fill(*_closed(region).T, color=color, alpha=0.2, ec=color, lw=1.5, label=label)
    ax.plot(*gcom, "o", color="tab:red", label="GCoM")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title("Support regions: projected and with friction")
    return _finish(fig, title)


def _at_least_visible_span(ax: Axes) -> None:
    """Widens the y range of a metric that hardly changes (say 1e-13 over 0.116) to 1% of its
    size, so that the tick labels show its value rather than an offset or rounding noise."""
    lo, hi = ax.get_ylim()
    middle, span = (lo + hi) / 2, hi - lo
    least = max(abs(middle) * 0.01, 1e-9)
    if span < least:
        ax.set_ylim(middle - least / 2, middle + least / 2)


#: The metrics :func:`plan_metrics` draws: (key of :meth:`mikp.Robot.path_metrics`, label).
METRICS = (("L", "end-effector path length L [m]"), ("E", "aggregated joint distance E"), ("accuracy", "accuracy: aggregated deviation [m]"))


def plan_metrics(
    counts: Sequence[int], metrics: Mapping[str, Sequence[Mapping[str, float | bool]]], *, title: str | None = None
) -> Figure:
    """Path metrics against the number of via points (seed chapter 7, Figures 7-2 to 7-10):
    ``metrics[kind][i]`` is :meth:`mikp.Robot.path_metrics`' answer for ``counts[i]`` via points
    with interpolation ``kind``; one panel per entry of :data:`METRICS`.

    >>> import mikp.viz
    >>> m = {"linear": [{"L": 0.2, "E": 1.0, "accuracy": 0.0}, {"L": 0.18, "E": 0.9, "accuracy": 0.0}]}
    >>> len(mikp.viz.plan_metrics([1, 2], m).axes)
    3
    """
    fig = Figure(figsize=(13, 4))
    for ax, (key, label) in zip(fig.subplots(1, len(METRICS)), METRICS):
        for kind, rows in metrics.items():
            if len(rows) != len(counts):
                raise ValueError(f"metrics[{kind!r}] has {len(rows)} entries for {len(counts)} via-point counts")
            ax.plot(list(counts), [float(r[key]) for r in rows], marker="o", label=kind)
        ax.set_xlabel("number of via points")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:.6g}"))  # no offset, no multiplier
        _at_least_visible_span(ax)
    if metrics:
        fig.axes[0].legend(fontsize="small")
    return _finish(fig, title)


def joint_trajectory(
    robot: mikp.Robot,
    plan: mikp.Plan,
    *,
    joints: Sequence[str] | None = None,
    dt: float = 0.001,
    title: str | None = None,
) -> Figure:
    """Joint positions, velocities and accelerations of a timed plan against time, sampled every
    ``dt`` seconds (:meth:`mikp.Plan.at_rate`), with their limits as dashed lines (positions:
    the joint limits, velocities: :attr:`mikp.Plan.velocity_limits`, accelerations:
    :attr:`mikp.Plan.acceleration_limits`; infinite limits are not drawn) and the plan's via
    points as dotted vertical lines. ``joints`` (default: those that move) selects the joints
    drawn; a joint's three curves share one colour.

    >>> import mikp, mikp.viz
    >>> arm = mikp.Robot.from_urdf_string(
    ...     '<robot name="a"><link name="b"/><link name="t"/><joint name="j" type="revolute">'
    ...     '<parent link="b"/><child link="t"/><axis xyz="0 0 1"/>'
    ...     '<limit lower="-2" upper="2" velocity="1" effort="1"/></joint></robot>')
    >>> plan = arm.plan([0.0], [mikp.Step([mikp.Target("t", [0.0, 0.0, 0.0])])])
    >>> [ax.get_ylabel() for ax in mikp.viz.joint_trajectory(arm, plan).axes]
    ['position [rad, m]', 'velocity [rad/s, m/s]', 'acceleration [rad/s², m/s²]']
    """
    t, q, qd, qdd, _ = plan.at_rate(dt)
    names = list(robot.joint_names)
    if joints is None:
        chosen = [j for j in range(robot.dof) if np.ptp(q[:, j]) > 1e-9] or list(range(robot.dof))
    else:
        unknown = [j for j in joints if j not in names]
        if unknown:
            raise ValueError(f"unknown joints {unknown}; the robot's are {names}")
        chosen = [names.index(j) for j in joints]
    fig = Figure(figsize=(10, 9))
    axes = fig.subplots(3, 1, sharex=True)
    colours = colormaps["tab10"]
    rows = (
        (q, robot.lower, robot.upper, "position [rad, m]"),
        (qd, -plan.velocity_limits, plan.velocity_limits, "velocity [rad/s, m/s]"),
        (qdd, -plan.acceleration_limits, plan.acceleration_limits, "acceleration [rad/s², m/s²]"),
    )
    for ax, (values, lower, upper, label) in zip(axes, rows):
        for i, j in enumerate(chosen):
            colour = colours(i % 10)
            ax.plot(t, values[:, j], color=colour, lw=1.5, label=names[j])
            for bound in (lower[j], upper[j]):
                if np.isfinite(bound):
                    ax.axhline(bound, color=colour, lw=0.8, ls="--")
        for tv in plan.times[1:-1]:
            ax.axvline(tv, color="grey", lw=0.5, ls=":")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    axes[0].legend(fontsize="x-small", ncol=4, loc="best")
    return _finish(fig, title)
