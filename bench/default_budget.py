"""The default restart budget (issue 15): how often ``solve`` with default arguments reaches
random reachable targets (poses of random in-limit configurations), from which start, at what
cost, and what an unreachable target costs.

Cases: the Panda (panda_link0 -> panda_link8, 6-D pose) and the built-in NAO's right hand
(``r_gripper``, position), each from its neutral posture; the unreachable ones are 3 m from
the Panda's base and 5 m from the NAO's shoulder, plus that NAO target standing on both feet
(the hierarchical solver, restarts perturbing ``q0``). Per case: the success share with
``restarts=0`` and with the default, the share of successes per start index, and the time
per solve (``solve_batch`` wall time over the count, all threads) and per lone ``solve``.

    python bench/default_budget.py [--n 10000]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchenv import cpu_model, nproc, robots_dir  # noqa: E402

import mikp  # noqa: E402
import mikp._mikp  # noqa: E402


def _targets(robot: mikp.Robot, link: str, n: int, seed: int, position: bool) -> list[list[mikp.Target]]:
    rng = np.random.default_rng(seed)
    qs = rng.uniform(robot.lower, robot.upper, size=(n, robot.dof))
    if position:
        return [[mikp.Target(link, robot.link_pose(q, link)[:3, 3], mask="position")] for q in qs]
    return [[mikp.Target(link, robot.link_pose(q, link))] for q in qs]


def _reachable(name: str, robot: mikp.Robot, lists: list[list[mikp.Target]]) -> None:
    for label, kwargs in [("restarts=0", {"restarts": 0}), ("default", {})]:
        t0 = time.perf_counter()
        sols = robot.solve_batch(lists, **kwargs)  # type: ignore[arg-type]
        wall = time.perf_counter() - t0
        ok = sum(s.success for s in sols)
        starts = Counter(s.start_index for s in sols if s.success)
        print(f"{name:<10} {label:<11} success {ok}/{len(lists)} = {ok / len(lists):.4%}  batch {1e3 * wall / len(lists):.3f} ms/solve")
        if label == "default":
            shown = ", ".join(f"{k}: {v}" for k, v in sorted(starts.items())[:8])
            print(f"{'':<10} successes by start index: {shown}; largest {max(starts)}")
            slowest = sorted(s.time for s in sols)
            print(f"{'':<10} solve time p50 {1e3 * slowest[len(sols) // 2]:.2f} ms, p99.9 {1e3 * slowest[int(0.999 * len(sols))]:.2f} ms, max {1e3 * slowest[-1]:.2f} ms")


def _unreachable(name: str, robot: mikp.Robot, targets: list[mikp.Target], **kwargs: object) -> None:
    for label, extra in [("restarts=0", {"restarts": 0}), ("default", {})]:
        times = []
        for _ in range(5):
            t0 = time.perf_counter()
            sol = robot.solve(targets, **{**kwargs, **extra})  # type: ignore[arg-type]
            times.append(time.perf_counter() - t0)
            assert not sol.success
        print(f"{name:<22} unreachable {label:<11} starts {sol.starts_run:>3}  {1e3 * min(times):8.2f} ms (best of 5)  residual {sol.residual:.3f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--n", type=int, default=10_000)
    args = parser.parse_args()
    print(f"{cpu_model()}, {nproc()} CPUs, load average {os.getloadavg()[0]:.2f}, default restarts {mikp._mikp.defaults()['solve']['restarts']}")
    robots = robots_dir(None)
    assert robots is not None, "needs example-robot-data (pip install example-robot-data)"
    panda = mikp.Robot.from_urdf(robots / "panda_description" / "urdf" / "panda.urdf").chain("panda_link0", "panda_link8")
    nao = mikp.models.nao()
    _reachable("panda", panda, _targets(panda, "panda_link8", args.n, 15, position=False))
    _reachable("nao hand", nao, _targets(nao, "r_gripper", args.n, 16, position=True))
    _unreachable("panda", panda, [mikp.Target("panda_link8", [3.0, 0.0, 0.0], mask="position")])
    _unreachable("nao hand", nao, [mikp.Target("r_gripper", [0.0, -5.0, 0.0])])
    _unreachable("nao hand, on both feet", nao, [mikp.Target("r_gripper", [0.0, -5.0, 0.3])], supports=["l_sole", "r_sole"], q0=nao.postures["stand"])
    print(f"load average after {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
