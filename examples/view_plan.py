"""The NAO lowering its hips (seed experiment 8.2) as an animated 3D page: the stick figure, the
support polygon of both feet, the CoM and its ground projection, the torso's target.

`mikp.viz.view(...)` with the same arguments opens it in the browser instead."""

import sys
import tempfile
from pathlib import Path

import numpy as np

import mikp
import mikp.viz

nao = mikp.models.nao()
feet = [mikp.Support("l_sole"), mikp.Support("r_sole")]
q0 = nao.postures["stand"]
targets = [mikp.Target("torso", nao.link_pose(q0, "torso")[:3, 3] + np.array([-0.09, 0.0, -0.05]))]
plan = nao.plan(q0, [mikp.Step(targets, feet)], constraints=[mikp.Stability(0.01)])

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp()) / "nao_sit.html"
page = mikp.viz.export_html(nao, plan, out, supports=feet, targets=targets, frames=40)
print(f"{plan.duration:.1f} s plan, 40 frames: {page} ({page.stat().st_size / 1e6:.1f} MB, opens offline)")
assert plan.success and plan.stable
