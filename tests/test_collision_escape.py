"""Starts in collision: a solve whose start has the NAO's arm through its torso, or the Panda's
forearm inside a box, climbs out of the collision before it reaches the target, or answers
``success=False``; never a success that coal finds in collision. Through ``solve``,
``solve_batch`` and ``plan``."""

from __future__ import annotations

import numpy as np
import pytest

import mikp
from coal_check import coal_obstacle
from test_collision import SEPARATED_TOL, load
from test_collision_nao import coal_distance, coal_shapes, named

MARGIN = 0.005


def arm_through_torso(nao: mikp.Robot) -> np.ndarray:
    """The right arm down, the forearm folded into the torso box (test_collision_nao), the
    other joints at zero clipped into their limits."""
    q = named(nao, RShoulderPitch=2.0, RShoulderRoll=0.2, RElbowYaw=0.7, RElbowRoll=1.4)
    return np.asarray(np.clip(q, nao.lower, nao.upper))


def nao_clearance(nao: mikp.Robot, q: np.ndarray) -> float:
    shapes = coal_shapes(nao)
    return min(coal_distance(nao, shapes, q, a, b) for a, b in nao.collision_pairs)


@pytest.mark.parametrize("restarts", [0, 3])
def test_a_start_in_self_collision_climbs_out_or_fails(restarts: int) -> None:
    """From the arm through the torso: right-hand targets in front of the chest (each reached
    from ``arms_forward``) are answered clear of the torso by coal or with ``success=False``;
    the hand's own pose inside the torso is refused. Start 0 alone pushes the forearm out of
    the torso but can end behind it, short of the target (a local minimum); with restarts
    (drawn clear of collision) every target is reached."""
    nao = mikp.models.nao()
    q0 = arm_through_torso(nao)
    assert nao_clearance(nao, q0) < -0.05, "the start is deep in collision"
    inside = nao.link_pose(q0, "r_gripper")
    forward = nao.link_pose(nao.postures["arms_forward"], "r_gripper")
    rng = np.random.default_rng(6)
    clear = []
    for _ in range(12):
        p = forward.copy()
        p[:3, 3] += rng.uniform([-0.05, -0.02, -0.02], [-0.01, 0.02, 0.02])
        clear.append(mikp.Target("r_gripper", p, mask="position"))
    cons = mikp.SelfCollision(MARGIN)
    assert all(nao.solve(t, q0=nao.postures["arms_forward"], constraints=cons).success for t in clear)
    targets = [*clear, mikp.Target("r_gripper", inside, mask="position")]
    batch = nao.solve_batch(targets, q0=q0, constraints=cons, restarts=restarts, seed=1)
    alone = [nao.solve(t, q0=q0, constraints=cons, restarts=restarts, seed=1) for t in targets]
    for s in [*batch, *alone]:
        assert s.min_distance is not None
        if s.success:
            assert s.min_distance >= MARGIN - 1e-6
            assert nao_clearance(nao, s.q) >= MARGIN - SEPARATED_TOL
    assert [s.success for s in alone] == [s.success for s in batch]
    assert not batch[-1].success, "the hand's pose inside the torso cannot be reached clear of it"
    if restarts:
        assert all(s.success for s in batch[:-1]), [s.status for s in batch]


def test_a_plan_from_a_start_in_self_collision_is_never_certified_clear() -> None:
    """A plan cannot leave a colliding start without passing through the collision: it is not
    a success; a plan onwards from the clear answer the solve found is, certified clear."""
    nao = mikp.models.nao()
    q0 = arm_through_torso(nao)
    forward = nao.link_pose(nao.postures["arms_forward"], "r_gripper")
    goal = mikp.Target("r_gripper", forward, mask="position")
    cons = mikp.SelfCollision(MARGIN)
    plan = nao.plan(q0, [mikp.Step(goal)], constraints=cons)
    assert not plan.success
    escaped = nao.solve(goal, q0=q0, constraints=cons)
    assert escaped.success
    nearer = forward.copy()
    nearer[:3, 3] += [-0.04, 0.0, 0.02]
    onward = nao.plan(escaped.q, [mikp.Step(mikp.Target("r_gripper", nearer, mask="position"))], constraints=cons)
    assert onward.success
    bound = onward.metrics["min_distance"]
    assert isinstance(bound, float) and bound >= MARGIN / 2 - 1e-9


@pytest.mark.parametrize("restarts", [0, 20])
def test_a_start_inside_an_obstacle_climbs_out_or_fails(restarts: int) -> None:
    """The Panda's forearm starts inside a box; hand targets away from the box are reached
    clear of it by coal, or the answer is success=False."""
    robot, oracle = load("panda")
    q0 = np.clip(np.array([0.0, 0.3, 0.0, -1.8, 0.0, 2.0, 0.8, 0.02]), robot.lower, robot.upper)
    elbow = robot.link_pose(q0, "panda_link4")
    pose = np.eye(4)
    pose[:3, 3] = elbow[:3, 3]
    box = mikp.Obstacle.box([0.2, 0.2, 0.2], pose=pose, name="box")
    refs = [(*coal_obstacle("box", pose, size=[0.2, 0.2, 0.2]), False)]
    assert robot.in_collision(q0, obstacles=[box])
    rng = np.random.default_rng(7)
    targets = []
    while len(targets) < 20:
        q = rng.uniform(robot.lower, robot.upper)
        if not robot.in_collision(q, obstacles=[box], margin=0.015):
            targets.append(mikp.Target("panda_hand", robot.link_pose(q, "panda_hand")))
    cons = [mikp.SelfCollision(MARGIN), mikp.Collision([box], MARGIN)]
    sols = robot.solve_batch(targets, q0=q0, constraints=cons, restarts=restarts, seed=3)
    for s in sols:
        if s.success:
            assert s.min_distance is not None and s.min_distance >= MARGIN - 1e-6
            assert oracle.min_distance(s.q, robot.collision_pairs, refs) >= MARGIN - SEPARATED_TOL
        else:
            assert s.min_distance is not None
    assert sum(s.success for s in sols) >= (5 if restarts == 0 else 18), [s.status for s in sols]
