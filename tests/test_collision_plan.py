"""Plans certified collision-free with their margin at every instant, re-checked densely by
Pinocchio + coal."""

from __future__ import annotations

import numpy as np

import mikp
from coal_check import coal_obstacle
from test_collision import load

#: The fraction of each collision constraint's margin a certified plan keeps between via
#: points (mikp's ``MARGIN_FRACTION``; the via points keep all of it).
MARGIN_FRACTION = 0.5

#: coal's and parry's GJK agree on separated convex shapes to this [m].
GJK_TOL = 2e-5


def test_plan_goes_around_a_box_its_straight_motion_would_cross() -> None:
    """The Panda's hand moves along a straight line across its workspace; a box put where its
    elbow (link 4) passes halfway makes the plain motion cross it by centimetres. With
    ``Collision(box, 2 cm)`` the plan goes around (its via points solved with the box), and coal's check of 1000
    instants of the whole motion finds it clear of the box by half the margin and of itself by
    half of the self-collision margin, and never below the certified bound the plan reports."""
    robot, oracle = load("panda")
    qa = np.array([-0.9, 0.3, 0.0, -2.0, 0.0, 2.3, 0.8, 0.02])
    qb = qa.copy()
    qb[0] = 0.9
    step = [mikp.Step([mikp.Target("panda_hand", robot.link_pose(qb, "panda_hand"), mask="position")])]
    self_margin, box_margin = 0.01, 0.02
    plain = robot.plan(qa, step, constraints=[mikp.SelfCollision(self_margin)], max_deviation=0.05)
    assert plain.success
    qs, _ = plain.dense(201)
    pose = np.eye(4)
    pose[:3, 3] = robot.link_pose(qs[100], "panda_link4")[:3, 3]
    size = [0.08, 0.08, 0.08]
    box = mikp.Obstacle.box(size, pose=pose, name="box")
    reference = [(*coal_obstacle("box", pose, size=size), False)]
    assert min(oracle.min_distance(q, obstacles=reference) for q in qs) < -0.05, "the plain motion crosses the box"

    plan = robot.plan(
        qa, step, constraints=[mikp.SelfCollision(self_margin), mikp.Collision(box, box_margin)], max_deviation=0.05
    )
    assert plan.success
    bound = plan.metrics["min_distance"]
    assert isinstance(bound, float) and bound >= MARGIN_FRACTION * self_margin
    dense, _ = plan.dense(1000)
    to_box = min(oracle.min_distance(q, obstacles=reference) for q in dense)
    to_self = min(oracle.min_distance(q, robot.collision_pairs) for q in dense)
    assert to_box >= MARGIN_FRACTION * box_margin - GJK_TOL, to_box
    assert to_self >= MARGIN_FRACTION * self_margin - GJK_TOL, to_self
    assert min(to_box, to_self) >= bound - GJK_TOL, (to_box, to_self, bound)


def test_humanoid_plan_takes_the_arm_around_the_torso() -> None:
    """Talos (with its SRDF, 887 checked pairs) lowers its left hand from above its shoulder to
    its hip along a straight line; the plain plan passes the wrist (arm_left_7_link) 5 cm into
    the torso's hull halfway, though both ends are clear. With ``SelfCollision(1 cm)`` the plan
    goes around (its via points solved with the constraint, its pieces certified), and coal's check of every checked pair at 1000
    instants of the whole motion finds half the margin kept, never below the reported bound."""
    robot, oracle = load("talos")
    arm = [i for i, n in enumerate(robot.joint_names) if n.startswith("arm_left")]
    qa, qb = robot.postures["half_sitting"].copy(), robot.postures["half_sitting"].copy()
    qa[arm] = [-0.11151393, 2.86020852, 0.8068683, -0.63700925, -1.09476559, 0.98008882, -0.1815875]
    qb[arm] = [-0.09215196, 0.17605825, -0.35325941, -0.65031365, -1.3591161, 0.11860039, 0.11716716]
    step = [mikp.Step([mikp.Target("arm_left_7_link", robot.link_pose(qb, "arm_left_7_link"), mask="position")])]
    margin = 0.01
    plain = robot.plan(qa, step, max_deviation=0.05)
    assert plain.success
    qs, _ = plain.dense(201)
    assert min(oracle.min_distance(q, robot.collision_pairs) for q in (qs[0], qs[-1])) >= margin
    crossing = min(oracle.min_distance(q, [("torso_2_link", "arm_left_7_link")]) for q in qs)
    assert crossing < -0.04, "the plain motion passes the wrist through the torso"

    plan = robot.plan(qa, step, constraints=[mikp.SelfCollision(margin)], max_deviation=0.05)
    assert plan.success
    bound = plan.metrics["min_distance"]
    assert isinstance(bound, float) and bound >= MARGIN_FRACTION * margin
    dense, _ = plan.dense(1000)
    clear = min(oracle.min_distance(q, robot.collision_pairs) for q in dense)
    assert clear >= MARGIN_FRACTION * margin - GJK_TOL, clear
    assert clear >= bound - GJK_TOL, (clear, bound)
