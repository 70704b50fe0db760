"""Pictures of mikp's results: matplotlib figures (:mod:`mikp.viz.plots`).

Needs the ``viz`` extra: ``pip install "mikp[viz]"``.
"""

from __future__ import annotations

try:
    import matplotlib  # noqa: F401
except ImportError as e:  # pragma: no cover - depends on the environment
    raise ImportError('mikp.viz needs matplotlib: pip install "mikp[viz]"') from e

from mikp.viz.plots import convergence, gcom_path, plan_metrics, posture

__all__ = ["convergence", "gcom_path", "plan_metrics", "posture"]
