"""Pictures of mikp's results: matplotlib figures (:mod:`mikp.viz.plots`: :func:`posture`,
:func:`convergence`, :func:`gcom_path`, :func:`plan_metrics`, :func:`joint_trajectory`, :func:`support_regions`) and a 3D
view in the browser (:mod:`mikp.viz.viewer`: :func:`view`, :func:`export_html`, :func:`figure`),
a live meshcat view for loops (:mod:`mikp.viz.live`: :class:`LiveViewer`), and reachability
maps (:mod:`mikp.viz.maps`: :func:`reachability_slice`, :func:`reachability_figure`).

Needs the ``viz`` extra: ``pip install "mikp[viz]"``.
"""

from __future__ import annotations

try:
    import matplotlib  # noqa: F401
except ImportError as e:  # pragma: no cover - depends on the environment
    raise ImportError('mikp.viz needs matplotlib: pip install "mikp[viz]"') from e

from mikp.viz.live import LiveViewer
from mikp.viz.maps import reachability_figure, reachability_slice
from mikp.viz.plots import convergence, gcom_path, joint_trajectory, plan_metrics, posture, support_regions
from mikp.viz.viewer import export_html, figure, view

__all__ = [
    "LiveViewer",
    "convergence",
    "export_html",
    "figure",
    "gcom_path",
    "joint_trajectory",
    "plan_metrics",
    "posture",
    "reachability_figure",
    "reachability_slice",
    "support_regions",
    "view",
]
