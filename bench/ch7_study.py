"""The seed's chapter 7 study (Figures 7-2 to 7-10) with mikp: how the number of via points
changes the end-effector path length L, the aggregated joint distance E and the accuracy m, for
linear, cubic spline and Bezier interpolation, on the NAO with the left foot as support and the
right palm (``r_gripper``) as target.

Run: ``pip install "mikp[viz]"`` then ``python bench/ch7_study.py --out out/ch7``; it prints the
table and writes ``via-points.png`` (the three metrics against the via-point count).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import mikp
from mikp import demos


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--out", default="out/ch7", help="folder for the PNG file")
    parser.add_argument("--max-via", type=int, default=12)
    args = parser.parse_args()
    nao = mikp.models.nao()
    q0 = nao.postures["stand"]
    goal = nao.link_pose(q0, "r_gripper")[:3, 3] + np.array([0.05, -0.05, 0.12])
    study = demos.Demo("ch7", "seed chapter 7: palm path, left foot support", q0, [mikp.Target("r_gripper", goal)], [mikp.Support("l_sole")])
    counts = list(range(0, args.max_via + 1))
    rows = demos.via_point_study(nao, study, counts)
    keys = ("L", "E", "accuracy")
    print(f"{'via':>4} " + " ".join(f"{kind + ' ' + k:>18}" for kind in rows for k in keys))
    for i, n in enumerate(counts):
        print(f"{n:>4} " + " ".join(f"{float(rows[kind][i][k]):>18.5f}" for kind in rows for k in keys))
    try:
        from mikp import viz
    except ImportError as e:
        print(f"{e}: no plot")
        return
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    viz.plan_metrics(counts, rows, title=study.title).savefig(out / "via-points.png", dpi=120)
    print(f"plot written to {out / 'via-points.png'}")


if __name__ == "__main__":
    main()
