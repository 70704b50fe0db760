"""Every entry point asks the same question: ``solve_batch`` answers each problem exactly as
``solve`` does alone, bit for bit, with and without constraints, and a plan's step reaches the
posture of the solve it runs (all three build their problem through the core's ``Spec``)."""

from __future__ import annotations

import numpy as np
import pytest

import mikp
from conftest import random_configurations, signed_distance, hull, urdf_path

FEET = [mikp.Support("l_sole"), mikp.Support("r_sole")]


def _fingerprint(s: mikp.Solution) -> tuple[object, ...]:
    margin = None if s.margin is None else float(s.margin).hex()
    return (s.success, s.status, s.iterations, s.repair_iterations, s.q.tobytes(), s.base_pose.tobytes(),
            float(s.residual).hex(), margin, s.stable, s.start_index, s.method)


def _nao_problems(rng: np.random.Generator, n: int) -> list[list[mikp.Target]]:
    nao = mikp.models.nao()
    q0 = nao.postures["stand"]
    out = []
    for _ in range(n):
        link = ["r_gripper", "l_gripper", "torso"][int(rng.integers(3))]
        reach = 0.02 if link == "torso" else 0.12
        goal = nao.link_pose(q0, link)[:3, 3] + rng.uniform(-reach, reach, 3)
        out.append([mikp.Target(link, goal)])
    return out


@pytest.mark.parametrize("stability", [None, 0.01, -0.005])
def test_nao_batch_equals_solve_bit_for_bit(nao: mikp.Robot, stability: float | None) -> None:
    """300 NAO problems on both feet (100 per case), with and without stability."""
    rng = np.random.default_rng(11 + (0 if stability is None else int(1000 * stability)))
    q0 = nao.postures["stand"]
    constraints = [] if stability is None else [mikp.Stability(stability)]
    lists = _nao_problems(rng, 100)
    batch = nao.solve_batch(lists, supports=FEET, q0=q0, constraints=constraints, restarts=2, seed=3)
    assert len(batch) == len(lists)
    for targets, b in zip(lists, batch):
        alone = nao.solve(targets, supports=FEET, q0=q0, constraints=constraints, restarts=2, seed=3)
        assert _fingerprint(b) == _fingerprint(alone)
        if stability is not None:
            assert b.margin is not None, "the batch must apply the constraints"
            if b.success:  # the promise, re-checked independently of mikp's own report
                pts = np.vstack([
                    (nao.link_pose(q0, f.link) @ np.c_[nao.contact_points(f.link), np.ones(len(nao.contact_points(f.link)))].T).T[:, :2]
                    for f in FEET
                ])
                gcom = nao.com(b.q, base_pose=b.base_pose)[:2]
                assert signed_distance(hull(pts), gcom) >= stability - 1e-6


def test_arm_batch_equals_solve_bit_for_bit() -> None:
    """200 Panda problems (full poses, with restarts), batch against solve."""
    panda = mikp.Robot.from_urdf(urdf_path("panda")).chain("panda_link0", "panda_link8")
    rng = np.random.default_rng(5)
    goals = [panda.link_pose(q, "panda_link8") for q in random_configurations(panda, 200, rng, margin=0.05)]
    lists = [[mikp.Target("panda_link8", g)] for g in goals]
    q0 = panda.neutral()
    batch = panda.solve_batch(lists, q0=q0, restarts=3, seed=9, constraints=[mikp.JointChange(1e-4)])
    for targets, b in zip(lists, batch):
        assert _fingerprint(b) == _fingerprint(panda.solve(targets, q0=q0, restarts=3, seed=9, constraints=[mikp.JointChange(1e-4)]))


def test_far_reach_fails_in_batch_as_alone(nao: mikp.Robot) -> None:
    """The defect that started it: the batch used to drop Stability and report success."""
    q0 = nao.postures["stand"]
    hand = nao.link_pose(q0, "r_gripper")[:3, 3]
    far = [mikp.Target("r_gripper", hand + [0.35, 0.0, -0.15])]
    alone = nao.solve(far, supports=FEET, q0=q0, constraints=[mikp.Stability(0.01)])
    (batch,) = nao.solve_batch([far], supports=FEET, q0=q0, constraints=[mikp.Stability(0.01)])
    assert batch.margin is not None and _fingerprint(batch) == _fingerprint(alone)
    assert not batch.success or batch.margin >= 0.01 - 1e-6


@pytest.mark.parametrize("stability", [None, 0.01])
def test_plan_step_reaches_the_solve_it_runs(nao: mikp.Robot, stability: float | None) -> None:
    rng = np.random.default_rng(2)
    q0 = nao.postures["stand"]
    constraints = [] if stability is None else [mikp.Stability(stability)]
    for targets in _nao_problems(rng, 6):
        # The plan's solves take restarts=0 and no minimal motion by default: the same question
        # with the same options.
        sol = nao.solve(targets, supports=FEET, q0=q0, constraints=constraints, max_iter=100, restarts=0, minimal_motion=False)
        plan = nao.plan(q0, [mikp.Step(targets, FEET)], constraints=constraints, max_iter=100, max_deviation=0.05)
        assert plan.success or not sol.success  # the step's goal is that solve
        if plan.success:
            # The plan's goal is the step's solve warm-started at its last via point: the same
            # question, so it meets the same targets and constraints (within tol).
            goal = plan.waypoints[-1]
            for t in targets:
                pos = nao.link_pose(goal, t.link, base_pose=plan.base_poses[-1])[:3, 3]
                np.testing.assert_allclose(pos, t.goal[:3, 3], atol=1e-6)
        if plan.waypoints.shape[0] == 2:  # no via point: the step's goal is that solve itself
            np.testing.assert_array_equal(plan.waypoints[-1], sol.q)


@pytest.mark.parametrize("where", ["target", "base_pose", "offset", "contacts"])
def test_coordinates_beyond_what_the_tolerance_resolves_are_refused(nao: mikp.Robot, where: str) -> None:
    """Issue 12.8: at 1e15 m, rounding alone exceeds the tolerance, so a success could hide a
    support that moved millimetres: every entry point refuses such inputs, naming them."""
    q0 = nao.postures["stand"]
    far = np.eye(4)
    far[0, 3] = 1e15
    hand = nao.link_pose(q0, "r_gripper")[:3, 3]
    targets = [mikp.Target("r_gripper", hand + ([1e15, 0, 0] if where == "target" else 0.0))]
    if where == "offset":
        targets = [mikp.Target("r_gripper", hand, offset=far)]
    supports = [mikp.Support("l_sole", contacts=np.array([[1e15, 0.0, 0.0]])) if where == "contacts" else FEET[0], FEET[1]]
    base = far if where == "base_pose" else None
    calls = [
        lambda: nao.solve(targets, supports=supports, q0=q0, base_pose=base),
        lambda: nao.solve_batch([targets], supports=supports, q0=q0, base_pose=base),
        lambda: nao.plan(q0, [mikp.Step(targets, supports)], base_pose=base),
    ]
    for call in calls:
        with pytest.raises(ValueError, match="double precision") as e:
            call()
        assert getattr(e.value, "argument", None)


def test_errors_carry_their_fields(nao: mikp.Robot) -> None:
    with pytest.raises(mikp.UnknownLinkError) as e:
        nao.solve([mikp.Target("r_griper", np.zeros(3))])
    assert e.value.name == "r_griper" and "r_gripper" in e.value.suggestions  # type: ignore[attr-defined]
    with pytest.raises(ValueError) as v:
        nao.solve([], tol=-1.0)
    assert v.value.argument == "tolerance" and "positive" in v.value.reason  # type: ignore[attr-defined]


def test_a_plan_cannot_start_outside_the_limits(nao: mikp.Robot) -> None:
    q0 = nao.postures["stand"].copy()
    i = nao.joint_names.index("LKneePitch")
    q0[i] = nao.upper[i] + 0.1
    hand = nao.link_pose(q0, "r_gripper")[:3, 3]
    with pytest.raises(ValueError, match="outside its limits") as e:
        nao.plan(q0, [mikp.Step([mikp.Target("r_gripper", hand)], FEET)])
    err = e.value
    assert (err.argument, err.joint, err.value, err.upper) == ("q0", "LKneePitch", q0[i], nao.upper[i])  # type: ignore[attr-defined]


def test_batch_starts_are_each_problems_first_start(nao: mikp.Robot) -> None:
    """``starts=``: problem ``i`` of the batch is the solve from ``starts[i]`` (its restarts
    follow it), bit for bit, while ``q0`` still places the supports: every NAO answer on its
    feet keeps them where they are at ``q0`` (Pinocchio), not where a start puts them."""
    from pin_fk import PinFK
    from test_maps import NAO_URDF

    panda = mikp.Robot.from_urdf(urdf_path("panda")).chain("panda_link0", "panda_link8")
    rng = np.random.default_rng(8)
    goals = [panda.link_pose(q, "panda_link8") for q in random_configurations(panda, 40, rng, margin=0.05)]
    lists = [[mikp.Target("panda_link8", g)] for g in goals]
    starts = random_configurations(panda, 40, rng, margin=0.05)
    batch = panda.solve_batch(lists, starts=starts, restarts=1, seed=4)
    for targets, start, b in zip(lists, starts, batch):
        assert _fingerprint(b) == _fingerprint(panda.solve(targets, q0=start, restarts=1, seed=4))
    # The starts matter: answers from the default q0 differ (not all: a start 0 that gives way
    # leaves the problem to restart 1, the same from either start).
    from_q0 = panda.solve_batch(lists, restarts=1, seed=4)
    assert sum(b.q.tobytes() != s.q.tobytes() for b, s in zip(batch, from_q0)) >= len(lists) // 4

    q0 = nao.postures["stand"]
    fk = PinFK(nao, NAO_URDF, aliases={"RHipYawPitch": "LHipYawPitch"})
    legs = [i for i, name in enumerate(nao.joint_names) if name[1:4] in ("Hip", "Kne", "Ank")]
    nao_starts = np.tile(q0, (len(lists) // 4, 1))
    nao_starts[:, legs] += rng.uniform(-0.15, 0.15, (len(nao_starts), len(legs)))
    nao_starts = np.clip(nao_starts, nao.lower, nao.upper)
    nao_lists = _nao_problems(rng, len(nao_starts))
    sols = nao.solve_batch(nao_lists, supports=FEET, q0=q0, starts=nao_starts, constraints=[mikp.Stability(0.01)], restarts=0)
    assert sum(s.success for s in sols) >= len(sols) // 2
    for s in sols:
        if s.success:
            for foot in ("l_sole", "r_sole"):
                assert np.abs(fk.pose(s.q, foot, s.base_pose) - fk.pose(q0, foot)).max() < 1e-5

    with pytest.raises(ValueError, match="one start per target list"):
        panda.solve_batch(lists, starts=starts[:-1])
    with pytest.raises(ValueError, match="starts"):
        panda.solve_batch(lists, starts=np.zeros((len(lists), panda.dof + 1)))
    with pytest.raises(ValueError, match="finite"):
        panda.solve_batch(lists[:1], starts=np.full((1, panda.dof), np.nan))
