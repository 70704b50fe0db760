"""Conventions a user of other IK libraries expects: link names as supports everywhere supports
are taken, vendor names suggested for unknown links, and labelled error rows."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import urdf_path
from pin_fk import PinFK

import mikp

FEET = ["l_sole", "r_sole"]


def test_link_names_are_supports_in_every_call(nao: mikp.Robot) -> None:
    q0 = nao.postures["stand"]
    objects = [mikp.Support(f) for f in FEET]
    goal = mikp.Target("r_gripper", nao.link_pose(q0, "r_gripper")[:3, 3] + [0.03, 0.0, 0.02])
    stability = [mikp.Stability(0.01)]
    by_name = nao.solve([goal], supports=FEET, q0=q0, constraints=stability)
    by_object = nao.solve([goal], supports=objects, q0=q0, constraints=stability)
    assert by_name.success and np.array_equal(by_name.q, by_object.q)
    batch = nao.solve_batch([[goal], [goal]], supports=FEET, q0=q0)
    assert all(np.array_equal(s.q, nao.solve([goal], supports=objects, q0=q0).q) for s in batch)
    assert np.array_equal(nao.solve([goal], supports="l_sole", q0=q0).q, nao.solve([goal], supports=objects[0], q0=q0).q)
    mixed = [objects[0], "r_sole"]
    assert np.array_equal(nao.support_polygon(q0, mixed), nao.support_polygon(q0, objects))
    assert nao.stability_margin(q0, FEET) == nao.stability_margin(q0, objects)
    assert np.array_equal(nao.gcom(q0, FEET), nao.gcom(q0, objects))
    step = mikp.Step(goal, FEET)
    assert [s.link for s in step.supports] == FEET
    plan = nao.plan(q0, [step], constraints=stability)
    assert plan.success and np.array_equal(plan.waypoints, nao.plan(q0, [mikp.Step(goal, objects)], constraints=stability).waypoints)
    with pytest.raises(TypeError, match="link names, got int"):
        nao.solve([goal], supports=["l_sole", 3])
    with pytest.raises(mikp.UnknownLinkError, match="l_sol"):
        nao.solve([goal], supports=["l_sol"])


@pytest.mark.parametrize(
    ("name", "link"), [("RHand", "r_gripper"), ("LHand", "l_gripper"), ("rhand", "r_gripper"), ("LFoot", "l_sole"), ("RArm", "r_gripper")]
)
def test_unknown_aldebaran_names_suggest_the_nao_link(nao: mikp.Robot, name: str, link: str) -> None:
    with pytest.raises(mikp.UnknownLinkError) as info:
        nao.link_pose(nao.neutral(), name)
    message = str(info.value)
    assert f"did you mean '{link}'" in message, message  # the alias's link comes first
    other = {"r": "l_", "l": "r_"}[link[0]] + link[2:]
    assert other not in message, message  # an alias as written names its link alone
    with pytest.raises(mikp.UnknownLinkError, match=f"did you mean '{link}'"):
        nao.solve([mikp.Target(name, [0.1, 0.0, 0.0])])
    assert name not in nao.link_names  # a hint, not a second name: every link has one name


def test_typos_still_suggest_the_closest_links(nao: mikp.Robot) -> None:
    with pytest.raises(mikp.UnknownLinkError, match="did you mean 'r_gripper'"):
        nao.link_pose(nao.neutral(), "r_griper")


def test_error_rows_are_named_and_match_pinocchio() -> None:
    path = urdf_path("talos")
    robot = mikp.Robot.from_urdf(path)
    fk = PinFK(robot, path)
    q0 = robot.neutral()
    feet = ["left_sole_link", "right_sole_link"]
    reachable = mikp.Target("gripper_left_base_link", robot.link_pose(q0, "gripper_left_base_link")[:3, 3] + [0.05, 0, 0.05])
    far = mikp.Target("gripper_right_base_link", [5.0, 0.0, 1.0])
    sol = robot.solve([reachable, far], supports=feet, q0=q0, max_iter=50)
    assert not sol.success
    assert sol.equations == ["support 1 (right_sole_link)", "target 0 (gripper_left_base_link)", "target 1 (gripper_right_base_link)"]
    assert sol.errors.shape == (len(sol.equations), 2)
    rows = dict(zip(sol.equations, sol.errors))
    for i, t in enumerate([reachable, far]):
        reached = fk.pose(sol.q, t.link, sol.base_pose)[:3, 3]
        assert rows[f"target {i} ({t.link})"][0] == pytest.approx(np.linalg.norm(reached - t.goal[:3, 3]), abs=1e-9)
    anchor = fk.pose(sol.q, "left_sole_link", sol.base_pose)
    right = fk.pose(sol.q, "right_sole_link", sol.base_pose)
    drift = np.linalg.norm(np.linalg.inv(anchor) @ right - np.linalg.inv(fk.pose(q0, "left_sole_link")) @ fk.pose(q0, "right_sole_link"))
    assert rows["support 1 (right_sole_link)"][0] <= 1e-6 and drift < 1e-5
