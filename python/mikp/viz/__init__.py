"""Drawing robots: a 3D view in the browser (:func:`view`, :func:`export_html`, :func:`figure`).

Needs the ``viz`` extra: ``pip install 'mikp[viz]'``.
"""

from mikp.viz.viewer import export_html, figure, view

__all__ = ["export_html", "figure", "view"]
