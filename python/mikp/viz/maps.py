"""Pictures of a :class:`mikp.maps.ReachabilityMap`: a slice of its reachability index
(matplotlib, :func:`reachability_slice`) and its reached voxels in 3D (plotly,
:func:`reachability_figure`, to show or write as HTML like :mod:`mikp.viz.viewer`'s)."""

from __future__ import annotations

import numpy as np
import plotly.graph_objects as go  # type: ignore[import-untyped]
from matplotlib.figure import Figure

from mikp.maps import ReachabilityMap
from mikp.viz.plots import _finish

_AXES = "xyz"


def reachability_slice(m: ReachabilityMap, axis: str = "z", at: float | None = None, *, title: str | None = None) -> Figure:
    """The reachability index on the layer of voxels across ``axis`` (``"x"``, ``"y"`` or
    ``"z"``) that holds the coordinate ``at`` [m] (default: the middle layer), one square per
    voxel coloured from 0 (no orientation reached) to 1 (all).

    >>> import mikp, mikp.viz
    >>> arm = mikp.models.nao().chain("torso", "r_gripper")
    >>> m = mikp.maps.reachability(arm, "r_gripper", lower=[0, -0.3, -0.1], upper=[0.2, 0, 0.1], voxel=0.05, orientations=4)
    >>> fig = mikp.viz.reachability_slice(m, "z", 0.0)
    >>> fig.axes[0].get_title()
    'Reachability index at z = 0.025 m'

    Raises:
        ValueError: an unknown axis, or ``at`` outside the grid.
    """
    if axis not in _AXES:
        raise ValueError(f"axis must be 'x', 'y' or 'z', got {axis!r}")
    k = _AXES.index(axis)
    n = m.shape[k]
    layer = n // 2 if at is None else int(np.floor((at - m.lower[k]) / m.voxel))
    if not 0 <= layer < n:
        raise ValueError(f"{axis} = {at} is outside the grid ({m.lower[k]} .. {m.lower[k] + n * m.voxel})")
    image = np.take(m.index, layer, axis=k)
    u, v = (i for i in range(3) if i != k)
    extent = (m.lower[u], m.lower[u] + m.shape[u] * m.voxel, m.lower[v], m.lower[v] + m.shape[v] * m.voxel)
    fig = Figure(figsize=(6, 5))
    ax = fig.subplots()
    shown = ax.imshow(image.T, origin="lower", extent=extent, vmin=0.0, vmax=1.0, cmap="viridis", interpolation="nearest")
    fig.colorbar(shown, ax=ax, label="fraction of orientations reached")
    ax.set_xlabel(f"{_AXES[u]} [m]")
    ax.set_ylabel(f"{_AXES[v]} [m]")
    ax.set_title(f"Reachability index at {axis} = {m.lower[k] + (layer + 0.5) * m.voxel:.3g} m")
    return _finish(fig, title)


def reachability_figure(m: ReachabilityMap, *, min_index: float = 0.0, title: str | None = None) -> go.Figure:
    """The voxels whose index exceeds ``min_index``, as markers at their centres coloured by
    the index (hover: the centre and the index).

    >>> import mikp, mikp.viz
    >>> arm = mikp.models.nao().chain("torso", "r_gripper")
    >>> m = mikp.maps.reachability(arm, "r_gripper", lower=[0, -0.3, -0.1], upper=[0.2, 0, 0.1], voxel=0.05, orientations=4)
    >>> fig = mikp.viz.reachability_figure(m)
    >>> len(fig.data[0].x) == int((m.index > 0).sum())
    True
    """
    keep = m.index > min_index
    xyz, index = m.centers[keep], m.index[keep]
    marker = dict(size=4, color=index, cmin=0.0, cmax=1.0, colorscale="Viridis", colorbar=dict(title="index"))
    trace = go.Scatter3d(
        x=xyz[:, 0], y=xyz[:, 1], z=xyz[:, 2], mode="markers", marker=marker, text=[f"{i:.2f}" for i in index], name="reachability"
    )
    fig = go.Figure(trace)
    fig.update_layout(
        title=title or f"Reachability of {m.link} ({len(m.orientations)} orientations per voxel)",
        scene=dict(aspectmode="data", xaxis_title="x [m]", yaxis_title="y [m]", zaxis_title="z [m]"),
    )
    return fig
