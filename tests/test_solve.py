"""The solver family from Python: soundness re-checked by Pinocchio FK, limits, determinism,
supports on humanoids, multi-start, honest failures and argument errors."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
from conftest import rotation_angle, urdf_path, within_limits
from pin_fk import PinFK

import mikp
from mikp import demos

NAO_URDF = Path(__file__).resolve().parents[1] / "crates" / "mikp-core" / "tests" / "data" / "nao_reference.urdf"
# The seed's literal variants (Algorithms 4-6, 9 and 10 as written): they may stall.
LITERAL = {"single_variable_diagonal", "single_variable_column_sum", "top_k_seed", "mikp_star_seed", "interval_init_seed"}
SLOW = {"single_variable", "top_k", "top_k_seed"}  # one or three joints per iteration: linear convergence


def budget(method: str) -> int:
    return 50_000 if method in SLOW else 300


@pytest.fixture(scope="module")
def nao_pin(nao: mikp.Robot) -> PinFK:
    # The published-geometry NAO as URDF; its RHipYawPitch takes the coupled LHipYawPitch value.
    return PinFK(nao, NAO_URDF, aliases={"RHipYawPitch": "LHipYawPitch"})


@pytest.fixture(scope="module")
def panda() -> tuple[mikp.Robot, PinFK]:
    path = urdf_path("panda")
    arm = mikp.Robot.from_urdf(path).chain("panda_link0", "panda_link8")
    return arm, PinFK(arm, path, others_at_zero=True)


def raise_hand_problem(nao: mikp.Robot) -> tuple[np.ndarray, list[mikp.Target], list[mikp.Support]]:
    demo = demos.raise_hand(nao)  # seed 8.1
    return demo.q0, demo.targets, demo.supports


@pytest.mark.parametrize("method", mikp.METHODS)
def test_every_method_raises_the_nao_right_hand_soundly(nao: mikp.Robot, nao_pin: PinFK, method: str) -> None:
    q0, targets, supports = raise_hand_problem(nao)
    sol = nao.solve(targets, supports=supports, q0=q0, method=method, max_iter=budget(method))
    assert sol.method == ("damped" if method == "auto" else method)
    assert within_limits(nao, sol.q)
    if method in LITERAL and not sol.success:
        assert sol.status in ("stalled", "max_iterations") and sol.residual > 1e-6
        return
    assert sol.success, sol
    # Independent re-check with Pinocchio on the published-geometry URDF.
    hand = nao_pin.pose(sol.q, "r_gripper", sol.base_pose)
    assert np.linalg.norm(hand[:3, 3] - targets[0].goal[:3, 3]) <= 1e-6
    for sole in ("l_sole", "r_sole"):
        before = nao_pin.pose(q0, sole)
        after = nao_pin.pose(sol.q, sole, sol.base_pose)
        assert np.abs(after - before).max() < 1e-6, f"{sole} moved"


@pytest.mark.parametrize("method", [m for m in mikp.METHODS if m not in LITERAL])
def test_every_method_reaches_random_reachable_panda_poses(panda: tuple[mikp.Robot, PinFK], method: str) -> None:
    arm, pin_fk = panda
    rng = np.random.default_rng(7)
    goals = [arm.link_pose(rng.uniform(arm.lower, arm.upper), "panda_link8") for _ in range(8)]
    for goal in goals:
        sol = arm.solve([mikp.Target("panda_link8", goal)], method=method, restarts=30, seed=3, max_iter=budget(method))
        assert sol.success, (method, sol)
        assert within_limits(arm, sol.q)
        reached = pin_fk.pose(sol.q, "panda_link8")
        assert np.linalg.norm(reached[:3, 3] - goal[:3, 3]) <= 1e-6
        assert rotation_angle(reached, goal) <= 1.5e-6


@pytest.mark.parametrize("method", ["auto", "basic", "mikp_star", "per_chain"])
def test_solutions_are_deterministic_for_a_seed(panda: tuple[mikp.Robot, PinFK], method: str) -> None:
    arm, _ = panda
    rng = np.random.default_rng(11)
    goal = arm.link_pose(rng.uniform(arm.lower, arm.upper), "panda_link8")
    runs = [arm.solve([mikp.Target("panda_link8", goal)], method=method, restarts=8, seed=5) for _ in range(3)]
    for sol in runs[1:]:
        np.testing.assert_array_equal(sol.q, runs[0].q)
        assert sol.start_index == runs[0].start_index
    other = arm.solve([mikp.Target("panda_link8", goal)], method=method, restarts=8, seed=6, q0=arm.upper - 0.1)
    assert other.success


@pytest.mark.parametrize(("robot_id", "feet", "hand"), [("talos", ("left_sole_link", "right_sole_link"), "gripper_left_base_link"), ("g1", ("left_ankle_roll_link", "right_ankle_roll_link"), "left_rubber_hand")])
def test_two_feet_support_on_humanoids(robot_id: str, feet: tuple[str, str], hand: str) -> None:
    path = urdf_path(robot_id)
    robot = mikp.Robot.from_urdf(path)
    pin_fk = PinFK(robot, path)
    q0 = robot.neutral()
    start = robot.link_pose(q0, hand)[:3, 3]
    goal = start + np.array([0.10, 0.05, 0.10])
    # Minimal motion (the default) reaches with the arm alone; the whole body moves the base.
    for minimal in (True, False):
        sol = robot.solve([mikp.Target(hand, goal)], supports=[mikp.Support(f) for f in feet], q0=q0, restarts=10, minimal_motion=minimal)
        assert sol.success, sol
        assert within_limits(robot, sol.q)
        assert np.linalg.norm(pin_fk.pose(sol.q, hand, sol.base_pose)[:3, 3] - goal) <= 1e-6
        for foot in feet:
            drift = pin_fk.pose(sol.q, foot, sol.base_pose)[:3, 3] - pin_fk.pose(q0, foot)[:3, 3]
            assert np.linalg.norm(drift) <= 1e-6, f"{foot} drifted by {drift}"
        assert np.allclose(sol.base_pose, np.eye(4)) == minimal, "the base moves to keep the feet planted"


def test_unreachable_target_is_an_honest_failure(panda: tuple[mikp.Robot, PinFK]) -> None:
    arm, pin_fk = panda
    far = np.array([3.0, 0.0, 0.5])
    for method in ("auto", "basic", "mikp_star"):
        sol = arm.solve([mikp.Target("panda_link8", far)], method=method, restarts=3)
        assert not sol.success and not sol
        assert within_limits(arm, sol.q)
        gap = np.linalg.norm(pin_fk.pose(sol.q, "panda_link8")[:3, 3] - far)
        assert sol.residual == pytest.approx(gap, rel=1e-6)
        assert gap > 1.5  # the Panda reaches about 0.9 m


def test_conflicting_targets_fail_and_priorities_decide(nao: mikp.Robot) -> None:
    q0, _, supports = raise_hand_problem(nao)
    hand = nao.link_pose(q0, "r_gripper")[:3, 3]
    a = mikp.Target("r_gripper", hand + [0.0, 0.0, 0.05])
    b = mikp.Target("r_gripper", hand + [0.0, 0.0, -0.05], priority=1)
    for method in ("auto", "hierarchical", "prioritized"):
        sol = nao.solve([a, b], supports=supports, q0=q0, method=method)
        assert not sol.success, method
        # The high-priority target is met exactly by the hierarchy and the staged solver.
        reached = nao.link_pose(sol.q, "r_gripper", base_pose=sol.base_pose)[:3, 3]
        assert np.linalg.norm(reached - a.goal[:3, 3]) < 1e-6, method
    assert nao.solve([a, b], supports=supports, q0=q0).method == "hierarchical"
    same = nao.solve([a, mikp.Target("r_gripper", b.goal[:3, 3])], supports=supports, q0=q0, method="damped")
    assert not same.success  # equal weights: a compromise between the two


def test_singular_start_recovers(panda: tuple[mikp.Robot, PinFK]) -> None:
    ur5 = mikp.Robot.from_urdf(urdf_path("ur5"))
    arm = ur5.chain("base_link", "tool0")
    q0 = np.zeros(arm.dof)  # stretched out: the elbow singularity
    goal = arm.link_pose(np.array([0.3, -1.2, 1.4, -0.5, 1.2, 0.2]), "tool0")
    sol = arm.solve([mikp.Target("tool0", goal)], q0=q0)
    assert sol.success, sol


def test_multi_start_select_and_budget(panda: tuple[mikp.Robot, PinFK]) -> None:
    arm, _ = panda
    rng = np.random.default_rng(2)
    goal = arm.link_pose(rng.uniform(arm.lower, arm.upper), "panda_link8")
    target = [mikp.Target("panda_link8", goal)]
    q0 = arm.neutral()
    first = arm.solve(target, q0=q0, restarts=40, seed=1, max_iter=15)
    closest = arm.solve(target, q0=q0, restarts=40, seed=1, max_iter=15, select="min_change")
    assert first.success and closest.success
    assert np.linalg.norm(closest.q - q0) <= np.linalg.norm(first.q - q0) + 1e-12
    assert closest.starts_run == 41
    # A huge restart count is bounded by the timeout: an unreachable goal runs until it.
    t0 = time.perf_counter()
    sol = arm.solve([mikp.Target("panda_link8", [3.0, 0.0, 0.0])], restarts=10**9, timeout=0.05)
    assert not sol.success and time.perf_counter() - t0 < 2.0
    assert sol.starts_run >= 2


def test_batch_equals_single_solves(nao: mikp.Robot) -> None:
    q0, _, supports = raise_hand_problem(nao)
    hand = nao.link_pose(q0, "r_gripper")[:3, 3]
    lists = [[mikp.Target("r_gripper", hand + [dx, 0.0, 0.05])] for dx in (-0.04, -0.02, 0.0, 0.02)]
    batch = nao.solve_batch(lists, supports=supports, q0=q0)
    for targets, sol in zip(lists, batch):
        single = nao.solve(targets, supports=supports, q0=q0)
        np.testing.assert_array_equal(sol.q, single.q)
        assert sol.success


def test_solution_fields(nao: mikp.Robot) -> None:
    q0, targets, supports = raise_hand_problem(nao)
    sol = nao.solve(targets, supports=supports, q0=q0)
    assert sol.q.shape == (nao.dof,) and sol.base_pose.shape == (4, 4)
    assert sol.history.shape == (sol.iterations, 2)
    assert np.all(np.diff(sol.history[:, 0]) <= 0), "damped steps only ever lower the residual"
    assert np.all((np.diff(sol.history[:, 0]) < 0) == (sol.history[:-1, 1] > 0)), "a trial not taken has step 0"
    assert sol.errors.shape == (2, 2)  # the right-sole loop closure, then the hand
    assert sol.status == "converged" and sol.time > 0 and sol.joint_names == nao.joint_names
    assert "success=True" in repr(sol)


def test_full_pose_and_masked_targets(panda: tuple[mikp.Robot, PinFK]) -> None:
    arm, pin_fk = panda
    goal = arm.link_pose(np.array([0.2, -0.3, 0.1, -1.8, 0.2, 1.6, 0.4]), "panda_link8")
    tool = np.eye(4)
    tool[:3, 3] = [0.0, 0.0, 0.1]
    only_z = mikp.Target("panda_link8", goal, offset=tool, mask=[False, False, True, False, False, False])
    sol = arm.solve([only_z])
    assert sol.success
    assert abs((pin_fk.pose(sol.q, "panda_link8") @ tool)[2, 3] - goal[2, 3]) < 1e-6


def test_max_iter_zero_and_timeout_zero_are_failures_not_errors(panda: tuple[mikp.Robot, PinFK]) -> None:
    arm, _ = panda
    goal = arm.link_pose(np.array([0.2, -0.3, 0.1, -1.8, 0.2, 1.6, 0.4]), "panda_link8")
    # A single start (restarts=0) returns its start; a spent budget runs no restart.
    for kwargs in ({"max_iter": 0, "restarts": 0}, {"timeout": 0.0}):
        sol = arm.solve([mikp.Target("panda_link8", goal)], **kwargs)  # type: ignore[arg-type]
        assert not sol.success and sol.iterations == 0
        np.testing.assert_array_equal(sol.q, arm.neutral())
    # With the default restarts every start is returned as it began: the answer is one of them.
    sol = arm.solve([mikp.Target("panda_link8", goal)], max_iter=0)
    assert not sol.success and sol.iterations == 0 and sol.starts_run == mikp._mikp.defaults()["solve"]["restarts"] + 1


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"method": "newton"}, ValueError, "method 'newton' is unknown"),
        ({"tol": 0.0}, ValueError, "tolerance"),
        ({"tol": float("nan")}, ValueError, "tolerance"),
        ({"max_iter": -1}, ValueError, "max_iter"),
        ({"restarts": -2}, ValueError, "restarts"),
        ({"timeout": -1.0}, ValueError, "timeout"),
        ({"select": "best"}, ValueError, "select"),
        ({"q0": np.zeros(3)}, ValueError, "q0"),
        ({"base_pose": np.ones((4, 4))}, ValueError, "base_pose"),
        ({"supports": [mikp.Support("nope")]}, mikp.UnknownLinkError, "nope"),
        ({"supports": [3]}, TypeError, "Support"),  # link names are supports; a number is not
    ],
)
def test_bad_arguments_raise(nao: mikp.Robot, kwargs: dict[str, object], error: type[Exception], match: str) -> None:
    _, targets, _ = raise_hand_problem(nao)
    with pytest.raises(error, match=match):
        nao.solve(targets, **kwargs)  # type: ignore[arg-type]


def test_bad_targets_raise() -> None:
    with pytest.raises(ValueError, match="finite"):
        mikp.Target("r_gripper", [np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="shape"):
        mikp.Target("r_gripper", np.zeros(5))
    with pytest.raises(ValueError, match="rigid|orthonormal"):
        mikp.Target("r_gripper", np.diag([2.0, 1.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match="weight"):
        mikp.Target("r_gripper", np.zeros(3), weight=0.0)
    with pytest.raises(ValueError, match="priority"):
        mikp.Target("r_gripper", np.zeros(3), priority=-1)
    with pytest.raises(ValueError, match="mask"):
        mikp.Target("r_gripper", np.zeros(3), mask=[False] * 6)
    nao = mikp.models.nao()
    with pytest.raises(mikp.UnknownLinkError, match="r_gripper"):
        nao.solve([mikp.Target("r_griper", np.zeros(3))])
    with pytest.raises(TypeError, match="Target"):
        nao.solve([np.zeros(3)])  # type: ignore[list-item]


def test_posture_library_start(nao: mikp.Robot) -> None:
    assert {"stand", "sit", "crouch", "lean_forward", "arms_up"} <= set(nao.postures)
    for q in nao.postures.values():
        assert within_limits(nao, q)
    # A goal near the arms-up posture: the library start needs fewer iterations than q0.
    up = nao.postures["arms_up"]
    goal = nao.link_pose(up, "r_gripper")[:3, 3]
    plain = nao.solve([mikp.Target("r_gripper", goal)], method="basic")
    library = nao.solve([mikp.Target("r_gripper", goal)], method="posture_library")
    assert library.success and library.iterations <= plain.iterations
    custom = nao.solve([mikp.Target("r_gripper", goal)], method="posture_library", postures={"mine": up})
    assert custom.success and custom.iterations == 0


def test_answer_does_not_depend_on_the_thread_count() -> None:
    """Without a timeout the lowest successful start index wins, whatever the pool size."""
    import os
    import subprocess
    import sys

    script = (
        "import mikp, numpy as np, sys;"
        "from conftest import rotation_angle, urdf_path, within_limits;"
        "arm = mikp.Robot.from_urdf(urdf_path('panda')).chain('panda_link0', 'panda_link8');"
        "rng = np.random.default_rng(4);"
        "goals = [arm.link_pose(rng.uniform(arm.lower, arm.upper), 'panda_link8') for _ in range(6)];"
        "sols = [arm.solve([mikp.Target('panda_link8', g)], restarts=64, seed=9, max_iter=12) for g in goals];"
        "print(repr([(s.start_index, s.q.round(12).tolist()) for s in sols]))"
    )
    outputs = set()
    for threads in ("1", "2", "3"):
        env = dict(os.environ, RAYON_NUM_THREADS=threads)
        result = subprocess.run(
            [sys.executable, "-c", script], capture_output=True, text=True, env=env, cwd=str(Path(__file__).parent), timeout=120
        )
        assert result.returncode == 0, result.stderr
        outputs.add(result.stdout)
    assert len(outputs) == 1
    import ast

    starts = [index for index, _ in ast.literal_eval(next(iter(outputs)))]
    assert any(i > 0 for i in starts), "some answers come from a restart, so the pool size could matter"


def test_an_empty_target_list_is_met_with_a_zero_residual(nao: mikp.Robot) -> None:
    # Nothing to meet: exactly zero (not -0.0, the empty sum).
    free = nao.solve([])
    assert free.success and free.iterations == 0 and free.residual == 0.0 and not np.signbit(free.residual)
    # Only the second foot's loop, closed at the start up to rounding.
    feet = nao.solve([], supports=[mikp.Support("l_sole"), mikp.Support("r_sole")])
    assert feet.success and feet.iterations == 0 and 0.0 <= feet.residual < 1e-12
    np.testing.assert_array_equal(feet.q, nao.neutral())
