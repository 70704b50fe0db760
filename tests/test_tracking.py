"""The tracker and the velocity step on the G1, checked by Pinocchio: every frame within the
velocity limits, the feet fixed, stable (Pinocchio's CoM in our own hull of the feet's
polygon), and the hands on their targets whenever these are reachable within the per-frame
motion."""

from __future__ import annotations

import numpy as np
import pytest

import mikp
import mikp._mikp
from conftest import hull, signed_distance, urdf_path
from pin_fk import PinFK

FEET = ("left_ankle_roll_link", "right_ankle_roll_link")
HANDS = ("left_rubber_hand", "right_rubber_hand")
DT = 0.01
MARGIN = 0.01


def hand_goal(start: np.ndarray, side: float, k: int) -> tuple[np.ndarray, bool]:
    """Frame ``k`` of a synthetic hand trajectory: a 4 cm circle at 0.5 Hz around the start,
    plus, from frame 150 to 350, a reach 1.2 m forward (out of the workspace) and back. Returns
    the goal and whether the frame is in the excursion (or its 60-frame settling after it)."""
    t = k * DT
    circle = 0.04 * np.array([0.0, side * np.sin(np.pi * t), np.cos(np.pi * t) - 1.0])
    ramp = np.clip((k - 150) / 50.0, 0.0, 1.0) - np.clip((k - 300) / 50.0, 0.0, 1.0)
    return start + circle + np.array([1.2 * ramp, 0.0, 0.0]), 150 <= k < 410


@pytest.fixture(scope="module")
def g1() -> tuple[mikp.Robot, PinFK]:
    path = urdf_path("g1")
    robot = mikp.Robot.from_urdf(path)
    return robot, PinFK(robot, path)


def test_g1_tracker_keeps_limits_feet_stability_and_tracks_when_reachable(g1: tuple[mikp.Robot, PinFK]) -> None:
    robot, fk = g1
    supports = [mikp.Support(f) for f in FEET]
    q0 = robot.neutral()
    tracker = robot.tracker(supports=supports, constraints=[mikp.Stability(MARGIN)], dt=DT, q0=q0)
    speed = tracker.velocity_limits
    urdf = robot.velocity_limits
    np.testing.assert_array_equal(speed, np.where(np.isfinite(urdf) & (urdf > 0), urdf, 3.0))
    feet0 = {f: fk.pose(q0, f) for f in FEET}
    polygon = hull(robot.support_polygon(q0, supports))
    starts = {h: fk.pose(q0, h)[:3, 3] for h in HANDS}
    prev = q0
    tracked = failed = 0
    for k in range(460):
        goals = {h: hand_goal(starts[h], side, k) for h, side in zip(HANDS, (1.0, -1.0))}
        sol = tracker.update([mikp.Target(h, g) for h, (g, _) in goals.items()])
        # Within the velocity limits (and the joint limits), from the previous frame.
        assert np.all(np.abs(sol.q - prev) <= speed * DT * (1 + 1e-12) + 1e-15), k
        lower, upper = robot.lower, robot.upper
        assert np.all(sol.q >= lower) and np.all(sol.q <= upper), k
        for f in FEET:
            pose = fk.pose(sol.q, f, sol.base_pose)
            assert np.abs(pose - feet0[f]).max() < 1e-6, (k, f)
        com = fk.com(sol.q, sol.base_pose)
        assert signed_distance(polygon, com[:2]) >= MARGIN - 1e-6, k
        errors = [np.linalg.norm(fk.pose(sol.q, h, sol.base_pose)[:3, 3] - g) for h, (g, _) in goals.items()]
        if not any(out for _, out in goals.values()):
            assert sol.success and max(errors) <= 1e-4, (k, errors, sol)
            tracked += 1
        if sol.success:
            assert max(errors) <= 1e-4, (k, errors)
        else:
            failed += 1
            assert sol.residual > 1e-6
        np.testing.assert_array_equal(tracker.q, sol.q)
        prev = sol.q
    assert tracked == 200 and failed >= 100, (tracked, failed)


def test_tracker_reset_and_errors(g1: tuple[mikp.Robot, PinFK]) -> None:
    robot, fk = g1
    supports = [mikp.Support(f) for f in FEET]
    tracker = robot.tracker(supports=supports, constraints=[mikp.Stability(MARGIN)])
    assert tracker.dt == mikp._mikp.defaults()["tracker"]["dt"]
    with pytest.raises(mikp.UnknownLinkError):
        tracker.update([mikp.Target("nope", np.zeros(3))])
    with pytest.raises(ValueError):
        robot.tracker(supports=supports, dt=0.0)
    with pytest.raises(ValueError):
        tracker.reset(np.zeros(robot.dof + 1))
    q = robot.neutral()
    base = np.eye(4)
    base[:3, 3] = (1.0, 2.0, 0.0)
    tracker.reset(q, base_pose=base)
    hand = fk.pose(q, HANDS[0], base)[:3, 3] + np.array([0.0, 0.0, 0.001])
    sol = tracker.update(mikp.Target(HANDS[0], hand))
    assert sol.success
    for f in FEET:
        assert np.abs(fk.pose(sol.q, f, sol.base_pose) - fk.pose(q, f, base)).max() < 1e-6


def test_velocity_step_integrates_within_limits(g1: tuple[mikp.Robot, PinFK]) -> None:
    robot, fk = g1
    supports = [mikp.Support(f) for f in FEET]
    q = robot.neutral()
    goal = fk.pose(q, HANDS[1])[:3, 3] + np.array([0.3, 0.0, 0.2])
    speed = robot.tracker(dt=DT).velocity_limits
    qd, twist = robot.velocity_step(q, [mikp.Target(HANDS[1], goal)], DT, supports=supports, constraints=[mikp.Stability(MARGIN)])
    assert qd.shape == (robot.dof,) and twist.shape == (6,)
    assert np.all(np.abs(qd) <= speed * (1 + 1e-9))
    assert np.abs(qd).max() > 0.1
    q1 = q + qd * DT
    # Integrated: the feet stay, and the hand moved towards the goal.
    for f in FEET:
        foot1 = fk.pose(q1, f)
        base1 = fk.pose(q, f) @ np.linalg.inv(foot1)  # the base that keeps the foot
        assert np.abs(base1[:3, 3] - twist[:3] * DT).max() < 1e-6
    before = np.linalg.norm(fk.pose(q, HANDS[1])[:3, 3] - goal)
    base1 = fk.pose(q, FEET[0]) @ np.linalg.inv(fk.pose(q1, FEET[0]))
    after = np.linalg.norm(fk.pose(q1, HANDS[1], base1)[:3, 3] - goal)
    assert after < before - 1e-3
    free_qd, free_twist = robot.velocity_step(q, [mikp.Target(HANDS[1], goal)], DT)
    assert np.all(free_twist == 0.0) and np.all(np.abs(free_qd) <= speed * (1 + 1e-9))
    with pytest.raises(ValueError):
        robot.velocity_step(q, [], -1.0)


def test_a_far_reachable_goal_with_stability_is_reached_not_frozen(nao: mikp.Robot) -> None:
    """The NAO's right hand 34 cm forward and low, feet planted, stable: frames end with the feet
    a little off and the legs at the frame's speed bounds; if the repair cannot restore the feet,
    every later frame is held at the same posture (the tracker froze 0.17 m from the goal)."""
    feet = [mikp.Support("l_sole"), mikp.Support("r_sole")]
    q0 = nao.postures["stand"]
    tracker = nao.tracker(supports=feet, constraints=[mikp.Stability(0.005)], q0=q0, dt=DT)
    soles = {f.link: nao.link_pose(q0, f.link) for f in feet}
    polygon = hull(np.vstack([(nao.contact_points(f) @ p[:3, :3].T + p[:3, 3])[:, :2] for f, p in soles.items()]))
    goal = np.array([0.34, -0.10, -0.20])
    prev, frames = q0, []
    for k in range(200):
        sol = tracker.update(mikp.Target("r_gripper", goal))
        assert np.all(np.abs(sol.q - prev) <= tracker.velocity_limits * DT * (1 + 1e-12) + 1e-15), k
        for link, pose in soles.items():
            assert np.abs(nao.link_pose(sol.q, link, base_pose=sol.base_pose) - pose).max() < 1e-6, (k, link)
        assert signed_distance(polygon, nao.com(sol.q, base_pose=sol.base_pose)[:2]) >= 0.005 - 1e-6, k
        frames.append(sol.residual)
        prev = sol.q
        if sol.success:
            break
    assert sol.success, f"stuck at {frames[-1]:.3f} m after {len(frames)} frames"
    assert np.linalg.norm(nao.link_pose(sol.q, "r_gripper", base_pose=sol.base_pose)[:3, 3] - goal) <= 1e-4
