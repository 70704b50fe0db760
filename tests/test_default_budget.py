"""The default budget finds reachable answers (issue 15, docs/reliability.md): with default
arguments, ``solve`` reaches at least 99.9% of random targets reachable within the limits
(poses of random in-limit configurations), every success re-checked by Pinocchio FK; the
answer for a seed is the same on one thread and on two; an unreachable target is still an
honest failure after every start of the budget."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import mikp
import mikp._mikp
from conftest import random_configurations, rotation_angle, urdf_path
from pin_fk import PinFK

N = 10_000
NAO_URDF = Path(__file__).resolve().parents[1] / "crates" / "mikp-core" / "tests" / "data" / "nao_reference.urdf"


def _panda() -> mikp.Robot:
    return mikp.Robot.from_urdf(urdf_path("panda")).chain("panda_link0", "panda_link8")


def _panda_targets(arm: mikp.Robot, n: int, seed: int) -> list[list[mikp.Target]]:
    qs = random_configurations(arm, n, np.random.default_rng(seed))
    return [[mikp.Target("panda_link8", arm.link_pose(q, "panda_link8"))] for q in qs]


def _nao_targets(nao: mikp.Robot, n: int, seed: int) -> list[list[mikp.Target]]:
    qs = random_configurations(nao, n, np.random.default_rng(seed))
    return [[mikp.Target("r_gripper", nao.link_pose(q, "r_gripper")[:3, 3], mask="position")] for q in qs]


def _share(sols: list[mikp.Solution]) -> float:
    return sum(s.success for s in sols) / len(sols)


def _reached_with_the_budget(robot: mikp.Robot, lists: list[list[mikp.Target]]) -> list[tuple[list[mikp.Target], mikp.Solution]]:
    """Solves ``lists`` with default arguments, asserts >= 99.9% succeed (and that a single
    start does not: the test can fail), and returns the successes, each within the limits."""
    sols = robot.solve_batch(lists)
    assert _share(sols) >= 0.999, f"{N - sum(s.success for s in sols)} of {N} failed"
    # Without the budget (the single start from the neutral posture) many fail.
    assert _share(robot.solve_batch(lists[:500], restarts=0)) < 0.99
    reached = [(targets, s) for targets, s in zip(lists, sols) if s.success]
    for _, s in reached:
        assert np.all(s.q >= robot.lower) and np.all(s.q <= robot.upper)
    return reached


def test_defaults_reach_999_permille_of_reachable_panda_poses() -> None:
    arm = _panda()
    fk = PinFK(arm, urdf_path("panda"), others_at_zero=True)
    for targets, s in _reached_with_the_budget(arm, _panda_targets(arm, N, seed=15)):
        got, want = fk.pose(s.q, "panda_link8"), targets[0].goal
        assert np.linalg.norm(got[:3, 3] - want[:3, 3]) <= 1e-6 + 1e-9
        assert rotation_angle(got[:3, :3], want[:3, :3]) <= 1e-6 + 1e-9


def test_defaults_reach_999_permille_of_reachable_nao_hand_positions(nao: mikp.Robot) -> None:
    fk = PinFK(nao, NAO_URDF, aliases={"RHipYawPitch": "LHipYawPitch"})
    for targets, s in _reached_with_the_budget(nao, _nao_targets(nao, N, seed=16)):
        got = fk.pose(s.q, "r_gripper")[:3, 3]
        assert np.linalg.norm(got - targets[0].goal[:3, 3]) <= 1e-6 + 1e-9


CHILD = textwrap.dedent(
    """
    import hashlib, sys, numpy as np, mikp
    sys.path.insert(0, %r)
    from test_default_budget import _nao_targets, _panda, _panda_targets
    which, n = sys.argv[1], int(sys.argv[2])
    robot = _panda() if which == "panda" else mikp.models.nao()
    lists = (_panda_targets if which == "panda" else _nao_targets)(robot, n, seed=17)
    sols = robot.solve_batch(lists) + [robot.solve(t) for t in lists[:20]]
    h = hashlib.sha256()
    for s in sols:
        h.update(np.ascontiguousarray(s.q).tobytes() + bytes([s.success]) + s.start_index.to_bytes(8, "little"))
    print(h.hexdigest(), sum(s.start_index > 0 for s in sols))
    """
    % (str(Path(__file__).resolve().parent),)
)


@pytest.mark.parametrize("which", ["panda", "nao"])
def test_default_answers_are_the_same_on_one_and_two_threads(which: str) -> None:
    outs = []
    for threads in ("1", "2"):
        env = {**os.environ, "RAYON_NUM_THREADS": threads}
        run = subprocess.run([sys.executable, "-c", CHILD, which, "400"], env=env, capture_output=True, text=True, timeout=600)
        assert run.returncode == 0, run.stderr
        outs.append(run.stdout.split())
    assert outs[0][0] == outs[1][0]
    # Some of the answers came from restarts, so the budget's order was exercised.
    assert int(outs[0][1]) > 0


def test_the_default_budget_is_the_cores_and_a_count() -> None:
    solve = mikp._mikp.defaults()["solve"]
    assert solve["restarts"] > 0 and solve["timeout"] is None
    # The tracker's frames and the plan's via points keep a single start.
    assert mikp._mikp.defaults()["frame"]["restarts"] == 0
    assert mikp._mikp.defaults()["plan"]["restarts"] == 0


def test_an_unreachable_target_fails_honestly_after_every_default_start(nao: mikp.Robot) -> None:
    arm = _panda()
    budget = mikp._mikp.defaults()["solve"]["restarts"] + 1
    for robot, target in [
        (arm, mikp.Target("panda_link8", [3.0, 0.0, 0.0], mask="position")),
        (nao, mikp.Target("r_gripper", [0.0, -5.0, 0.0])),
    ]:
        sol = robot.solve([target])
        assert not sol.success and sol.status != "converged"
        assert sol.starts_run == budget
        assert sol.residual > 1.0
        assert np.all(sol.q >= robot.lower) and np.all(sol.q <= robot.upper)
    # With supports the restarts perturb q0, and the failure still keeps the feet where they
    # were relative to each other (the loop the two supports close).
    q0 = nao.postures["stand"]
    sol = nao.solve([mikp.Target("r_gripper", [0.0, -5.0, 0.3])], supports=["l_sole", "r_sole"], q0=q0)
    assert not sol.success and sol.starts_run == budget

    def between(q: np.ndarray) -> np.ndarray:
        return np.linalg.inv(nao.link_pose(q, "l_sole")) @ nao.link_pose(q, "r_sole")

    np.testing.assert_allclose(between(sol.q), between(q0), atol=1e-6)


def test_restart_1_is_algorithm_2s_library_posture() -> None:
    # The Panda chain has no named postures; the caller's one is the goal's configuration. A
    # target out of reach of three iterations from the neutral posture is then met by restart
    # 1 (Algorithm 2 picks that posture), whatever the seed of the random restarts.
    arm = _panda()
    goal_q = (arm.lower + arm.upper) / 2 + 0.7 * (arm.upper - arm.lower) / 2
    target = [mikp.Target("panda_link8", arm.link_pose(goal_q, "panda_link8"))]
    far = arm.neutral()
    answers = set()
    for seed in range(3):
        sol = arm.solve(target, q0=far, max_iter=3, seed=seed, postures={"near": goal_q})
        assert sol.success and sol.start_index == 1
        answers.add(hashlib.sha256(sol.q.tobytes()).hexdigest())
    assert len(answers) == 1
