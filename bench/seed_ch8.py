"""The seed's chapter 8 as the seed ran it (docs/seed-reproduction.md): 8.1 raising the right
hand and 8.2 standing to sitting on the built-in NAO, every method, 25 iterations, with and
without stability; the analogues of Figures 8-1..8-22 as PNGs in docs/img and the table of
results on stdout (markdown).

    python bench/seed_ch8.py [--out docs/img]

Runs in well under a minute (single thread)."""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from benchenv import cpu_model, version

import mikp
from mikp import demos
from mikp.viz import plots

ITERATIONS = 25  # "terminated in all algorithms after 25 iterations or as soon as converged"
LITERAL = {"single_variable_diagonal", "single_variable_column_sum"}


def iterates(robot: mikp.Robot, demo: demos.Demo, method: str, stable: bool) -> list[np.ndarray]:
    """The iterates 0..k of a solve (``Solution.iterates``, then the answer), for the
    joint-change and GCoM figures."""
    cons = [mikp.Stability(demo.margin)] if stable else None
    sol = robot.solve(demo.targets, supports=demo.supports, q0=demo.q0, method=method, max_iter=ITERATIONS, constraints=cons, iterates=True)  # type: ignore[arg-type]
    return [*sol.iterates, sol.q]


def moved(robot: mikp.Robot, q0: np.ndarray, q: np.ndarray, tol: float = 1e-9) -> list[str]:
    return [n for n, a, b in zip(robot.joint_names, q0, q) if abs(a - b) > tol]


def run(robot: mikp.Robot, demo: demos.Demo) -> dict[tuple[str, bool], mikp.Solution]:
    out = {}
    for method in demos.method_order():
        for stable in (False, True):
            cons = [mikp.Stability(demo.margin)] if stable else None
            out[method, stable] = robot.solve(
                demo.targets, supports=demo.supports, q0=demo.q0, method=method, max_iter=ITERATIONS, constraints=cons  # type: ignore[arg-type]
            )
    return out


def table(robot: mikp.Robot, demo: demos.Demo, sols: dict[tuple[str, bool], mikp.Solution]) -> str:
    lines = ["| method | stability | success | iterations | residual [m] | margin [m] | joints moved |", "|---|---|---|---|---|---|---|"]
    for (method, stable), s in sols.items():
        # The problem's region with stability (8.2: the feet and the seat), else the feet's.
        margin = s.margin if s.margin is not None else robot.stability_margin(s.q, demo.supports, base_pose=s.base_pose)
        names = moved(robot, demo.q0, s.q)
        shown = ", ".join(names) if len(names) <= 6 else f"{len(names)} joints"
        lines.append(f"| `{method}` | {'yes' if stable else 'no'} | {s.success} | {s.iterations} | {s.residual:.1e} | {margin:+.3f} | {shown} |")
    return "\n".join(lines)


def joint_changes(robot: mikp.Robot, qs: list[np.ndarray], title: str) -> plt.Figure:
    """Figures 8-14/8-18/8-21: each joint's change per iteration (joints that never move left out)."""
    steps = np.diff(np.array(qs), axis=0)
    fig, ax = plt.subplots(figsize=(7, 4))
    for j, name in enumerate(robot.joint_names):
        if np.abs(steps[:, j]).max() > 1e-9:
            ax.plot(range(1, len(steps) + 1), steps[:, j], marker="o", ms=3, label=name)
    ax.set_xlabel("iteration")
    ax.set_ylabel("joint change [rad]")
    ax.set_title(title)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1, 0.5))
    fig.tight_layout()
    return fig


def figures(robot: mikp.Robot, demo: demos.Demo, sols: dict[tuple[str, bool], mikp.Solution], out: Path, tag: str, methods: list[str]) -> None:
    def save(fig: plt.Figure, name: str) -> None:
        fig.savefig(out / f"seed-{tag}-{name}.png", dpi=90)
        plt.close(fig)

    save(plots.posture(robot, demo.q0, supports=demo.supports, targets=demo.targets, title=f"{demo.title}: start"), "start")
    for method in methods:
        for stable in (False, True):
            s = sols[method, stable]
            label = f"{method}{' + stability' if stable else ''}"
            save(plots.posture(robot, s.q, base_pose=s.base_pose, supports=demo.supports, targets=demo.targets, title=label),
                 f"posture-{method}{'-stable' if stable else ''}")
    save(plots.convergence({m: sols[m, False] for m in methods}, title=f"{tag}: convergence, no stability"), "convergence")
    save(plots.convergence({m: sols[m, True] for m in methods}, title=f"{tag}: convergence, with stability"), "convergence-stable")
    for stable in (False, True):
        qs = iterates(robot, demo, "basic", stable)
        save(joint_changes(robot, qs, f"{tag}: basic{' + stability' if stable else ''}, joint changes"), f"joints-basic{'-stable' if stable else ''}")
    qs = iterates(robot, demo, "auto", True)
    foot = robot.link_pose(demo.q0, demo.supports[0].link)  # the first support keeps its pose
    bases = np.array([foot @ np.linalg.inv(robot.link_pose(q, demo.supports[0].link)) for q in qs])
    save(plots.gcom_path(robot, np.array(qs), demo.supports, base_poses=bases, title=f"{tag}: GCoM along the iterations (auto + stability)"), "gcom")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[1] / "docs" / "img")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    nao = mikp.models.nao()
    print(f"mikp {version('mikp')} on {cpu_model()}, {ITERATIONS} iterations per solve\n")
    for tag, demo, shown in (
        ("8.1", demos.seed_raise_hand(nao), ["basic", "posture_library", "prioritized", "top_k_seed", "per_chain", "mikp_star_seed"]),
        ("8.2", demos.seed_stand_to_sit(nao), ["basic", "posture_library", "hierarchical", "auto"]),
    ):
        sols = run(nao, demo)
        print(f"### {tag}: {demo.title}\n")
        print(table(nao, demo, sols), "\n")
        figures(nao, demo, sols, args.out, tag, shown)


if __name__ == "__main__":
    main()
