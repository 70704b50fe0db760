"""Whole-body static stability (seed 6.4): support polygons, margins and stable solves, re-checked
with an independent hull and CoM (Pinocchio)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import hull, signed_distance, urdf_path
from pin_fk import PinFK

import mikp

FOOT = np.array([[x, y, 0.0] for x in (-0.1, 0.1) for y in (-0.05, 0.05)])  # Talos sole rectangle [m]


class PinCom(PinFK):
    """Whole-body CoM (:meth:`PinFK.com`) and contact points in the world by Pinocchio."""

    def contacts(self, q: np.ndarray, base: np.ndarray, link: str, local: np.ndarray) -> np.ndarray:
        m = self.pose(q, link, base)
        return np.asarray(local @ m[:3, :3].T + m[:3, 3])


FEET = [mikp.Support("l_sole"), mikp.Support("r_sole")]


def nao_margin_independent(nao: mikp.Robot, q: np.ndarray, base: np.ndarray) -> float:
    poses = nao.fk(q, base_pose=base)
    pts = np.vstack([nao.contact_points(s) @ poses[s][:3, :3].T + poses[s][:3, 3] for s in ("l_sole", "r_sole")])
    return signed_distance(hull(pts[:, :2]), nao.com(q, base_pose=base)[:2])


def test_nao_polygon_is_both_soles_counter_clockwise(nao: mikp.Robot) -> None:
    q = nao.postures["stand"]
    poly = nao.support_polygon(q, FEET)
    poses = nao.fk(q)
    pts = np.vstack([nao.contact_points(s) @ poses[s][:3, :3].T + poses[s][:3, 3] for s in ("l_sole", "r_sole")])
    expected = hull(pts[:, :2])
    assert len(poly) == len(expected)
    area = 0.5 * np.sum(poly[:, 0] * np.roll(poly[:, 1], -1) - np.roll(poly[:, 0], -1) * poly[:, 1])
    assert area > 0, "counter-clockwise"
    assert area == pytest.approx(0.5 * np.sum(expected[:, 0] * np.roll(expected[:, 1], -1) - np.roll(expected[:, 0], -1) * expected[:, 1]))
    assert nao.stability_margin(q, FEET) == pytest.approx(nao_margin_independent(nao, q, np.eye(4)), abs=1e-12)
    np.testing.assert_allclose(nao.gcom(q, FEET), nao.com(q)[:2], atol=1e-15)


def test_stand_to_sit_tips_without_and_stands_with_stability(nao: mikp.Robot) -> None:
    """Seed 8.2: both feet planted, the hips lowered and drawn back towards a seat."""
    q0 = nao.postures["stand"]
    torso = nao.link_pose(q0, "torso")[:3, 3]
    target = [mikp.Target("torso", torso + np.array([-0.09, 0.0, -0.05]))]
    free = nao.solve(target, supports=FEET, q0=q0)
    assert free.success and free.margin is None
    assert nao_margin_independent(nao, free.q, free.base_pose) < 0, "the unconstrained answer tips over"
    for margin in (0.005, 0.01, 0.02):
        stable = nao.solve(target, supports=FEET, q0=q0, constraints=[mikp.Stability(margin)])
        assert stable.success, (margin, stable)
        independent = nao_margin_independent(nao, stable.q, stable.base_pose)
        assert independent >= margin - 1e-6
        assert stable.margin == pytest.approx(independent, abs=1e-9)
        assert stable.stable is True
        reached = nao.link_pose(stable.q, "torso", base_pose=stable.base_pose)[:3, 3]
        assert np.linalg.norm(reached - target[0].goal[:3, 3]) <= 1e-6


def test_raise_hand_with_stability(nao: mikp.Robot) -> None:
    """Seed 8.1 with stability: the target is reached and the margin holds."""
    q0 = nao.postures["stand"]
    hand = nao.link_pose(q0, "r_gripper")[:3, 3]
    for offset in ([0.05, 0.0, 0.15], [0.15, 0.0, 0.0], [-0.05, 0.0, 0.08]):
        target = [mikp.Target("r_gripper", hand + np.array(offset))]
        sol = nao.solve(target, supports=FEET, q0=q0, constraints=[mikp.Stability(0.01)])
        assert sol.success, (offset, sol)
        assert nao_margin_independent(nao, sol.q, sol.base_pose) >= 0.01 - 1e-6
        for sole in ("l_sole", "r_sole"):
            drift = nao.link_pose(sol.q, sole, base_pose=sol.base_pose) - nao.link_pose(q0, sole)
            assert np.abs(drift).max() < 1e-6


@pytest.mark.parametrize(
    ("robot_id", "feet", "hand", "contacts"),
    [
        ("g1", ("left_ankle_roll_link", "right_ankle_roll_link"), "left_rubber_hand", None),
        ("talos", ("left_sole_link", "right_sole_link"), "gripper_left_base_link", FOOT),
    ],
)
def test_humanoid_far_reaches_keep_the_margin_or_fail_honestly(robot_id: str, feet: tuple[str, str], hand: str, contacts: np.ndarray | None) -> None:
    path = str(urdf_path(robot_id))
    robot = mikp.Robot.from_urdf(path)
    pin_com = PinCom(robot, path)
    supports = [mikp.Support(f, contacts=contacts) for f in feet]
    q0 = robot.neutral()
    start = robot.link_pose(q0, hand)[:3, 3]
    tipping = reached = 0
    for offset in ([0.5, 0.0, 0.0], [0.4, 0.3, -0.3], [0.3, 0.3, 0.2], [0.6, 0.1, -0.2], [0.7, 0.0, -0.1]):
        goal = start + np.array(offset)
        free = robot.solve([mikp.Target(hand, goal)], supports=supports, q0=q0, restarts=4)
        assert free.success
        tips = robot.stability_margin(free.q, supports, base_pose=free.base_pose) < 0
        tipping += tips
        sol = robot.solve([mikp.Target(hand, goal)], supports=supports, q0=q0, constraints=[mikp.Stability(0.01)], restarts=8)
        # The CoM by Pinocchio, projected on the polygon of the feet, checked by our own hull.
        com = pin_com.com(sol.q, sol.base_pose)
        if contacts is not None:
            pts = np.vstack([pin_com.contacts(q0, np.eye(4), f, contacts) for f in feet])[:, :2]
        else:
            pts = robot.support_polygon(q0, supports)  # G1: the collision-shape contacts
        margin = signed_distance(hull(pts), com[:2])
        assert sol.margin == pytest.approx(margin, abs=1e-6)
        if sol.success:
            reached += tips
            assert margin >= 0.01 - 1e-6
            assert np.linalg.norm(robot.link_pose(sol.q, hand, base_pose=sol.base_pose)[:3, 3] - goal) <= 1e-6
            for f in feet:
                drift = robot.link_pose(sol.q, f, base_pose=sol.base_pose) - robot.link_pose(q0, f)
                assert np.abs(drift).max() < 1e-6
        else:
            assert sol.status in ("stalled", "max_iterations") and sol.residual > 1e-6
    assert tipping >= 2, f"{robot_id}: the unconstrained IK should tip on these reaches"
    assert reached >= 1, f"{robot_id}: none of the {tipping} tipping reaches was made stable"


def test_three_supports_on_different_heights(nao: mikp.Robot) -> None:
    """Two feet on the floor and the right hand on a table: a polygon over three supports."""
    q_stand = nao.postures["stand"]
    hand = nao.link_pose(q_stand, "r_gripper")[:3, 3]
    on_table = nao.solve([mikp.Target("r_gripper", hand + np.array([0.12, 0.0, -0.05]))], supports=FEET, q0=q_stand, constraints=[mikp.Stability(0.005)])
    assert on_table.success
    q0, base0 = on_table.q, on_table.base_pose
    supports = FEET + [mikp.Support("r_gripper", contacts=np.zeros((1, 3)))]
    poly3 = nao.support_polygon(q0, supports, base_pose=base0)
    poly2 = nao.support_polygon(q0, FEET, base_pose=base0)
    assert poly3[:, 0].max() > poly2[:, 0].max() + 0.05, "the hand extends the polygon forward"
    left = nao.link_pose(q0, "l_gripper", base_pose=base0)[:3, 3]
    goal = left + np.array([0.10, 0.0, -0.02])
    sol = nao.solve([mikp.Target("l_gripper", goal)], supports=supports, q0=q0, base_pose=base0, constraints=[mikp.Stability(0.01)])
    assert sol.success, sol
    for s in ("l_sole", "r_sole", "r_gripper"):
        drift = nao.link_pose(sol.q, s, base_pose=sol.base_pose)[:3, 3] - nao.link_pose(q0, s, base_pose=base0)[:3, 3]
        assert np.linalg.norm(drift) < 1e-6, s
    assert nao.stability_margin(sol.q, supports, base_pose=sol.base_pose) >= 0.01 - 1e-6


def test_degenerate_polygons(nao: mikp.Robot) -> None:
    q = nao.postures["stand"]
    point = [mikp.Support("l_sole", contacts=np.zeros((1, 3)))]
    assert nao.support_polygon(q, point).shape == (1, 2)
    assert nao.stability_margin(q, point) < 0, "a point has no inside"
    line = [mikp.Support("l_sole", contacts=np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.05, 0.0, 0.0]]))]
    assert nao.support_polygon(q, line).shape == (2, 2)
    assert nao.stability_margin(q, line) <= 0
    hand = nao.link_pose(q, "r_gripper")[:3, 3]
    # Margin 0 on a point is met only with the GCoM on the point, which the seed calls unstable;
    # any positive margin cannot be met.
    sol = nao.solve([mikp.Target("r_gripper", hand)], supports=point, q0=q, constraints=[mikp.Stability(0.001)])
    assert not sol.success and sol.stable is False and sol.margin is not None and sol.margin < 0.001


@pytest.mark.parametrize("far", [1e101, 1e154, 1e300])
def test_contacts_beyond_the_largest_coordinate_are_value_errors_everywhere(nao: mikp.Robot, far: float) -> None:
    q = nao.postures["stand"]
    sole = np.array([[0.05, 0.02, 0.0], [-0.03, 0.02, 0.0], [-0.03, -0.02, 0.0], [far, -0.02, 0.0]])
    feet = [mikp.Support("l_sole", contacts=sole), mikp.Support("r_sole")]
    target = [mikp.Target("r_gripper", nao.link_pose(q, "r_gripper")[:3, 3])]
    calls = {
        "support_polygon": lambda: nao.support_polygon(q, feet),
        "stability_margin": lambda: nao.stability_margin(q, feet),
        "solve": lambda: nao.solve(target, supports=feet, q0=q, constraints=[mikp.Stability(0.01)]),
        "solve_batch": lambda: nao.solve_batch([target], supports=feet, q0=q, constraints=[mikp.Stability(0.01)]),
        "plan": lambda: nao.plan(q, [mikp.Step(target, feet)], constraints=[mikp.Stability(0.01)]),
    }
    # Queries meet the polygon's bound; solves refuse such contacts earlier, as beyond what the
    # tolerance resolves.
    for name, call in calls.items():
        with pytest.raises(ValueError, match="contacts") as info:
            call()
        assert ("1e100" if name in ("support_polygon", "stability_margin") else "resolves") in str(info.value), name
    # Just inside the bound, a point is a point like any other.
    sole[3, 0] = 1e99
    assert np.isfinite(nao.stability_margin(q, [mikp.Support("l_sole", contacts=sole), mikp.Support("r_sole")]))


def test_gravity_direction_and_errors(nao: mikp.Robot) -> None:
    q = nao.postures["stand"]
    tilted = nao.support_polygon(q, FEET, gravity=[0.0, 0.0, -9.81])
    np.testing.assert_allclose(tilted, nao.support_polygon(q, FEET))
    side = nao.stability_margin(q, FEET, gravity=[0.0, -1.0, 0.0])
    assert np.isfinite(side)
    # Huge and tiny gravity vectors are directions like any other (no overflow to zero).
    reference = nao.stability_margin(q, FEET)
    for g in ([0.0, 0.0, -1e155], [0.0, 0.0, -1e300], [1e-200, 0.0, -1e-11]):
        assert nao.stability_margin(q, FEET, gravity=g) == pytest.approx(reference, abs=1e-12)
        sol = nao.solve([], supports=FEET, q0=q, constraints=[mikp.Stability(0.01, gravity=g)])
        assert sol.success and sol.margin == pytest.approx(reference, abs=1e-12)
    with pytest.raises(ValueError, match="zero length"):
        nao.stability_margin(q, FEET, gravity=[0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="zero length"):
        mikp.Stability(0.01, gravity=[0, 0, 0])
    with pytest.raises(ValueError, match="no contact points"):
        nao.stability_margin(q, [mikp.Support("Neck")])
    with pytest.raises(ValueError, match="supports are needed"):
        nao.solve([mikp.Target("r_gripper", np.zeros(3))], constraints=[mikp.Stability(0.01)])
    with pytest.raises(ValueError, match="contacts"):
        mikp.Support("l_sole", contacts=np.zeros((2, 2)))
    massless = mikp.Robot.from_urdf_string(
        '<robot name="m"><link name="a"><collision><geometry><box size="1 1 0.1"/></geometry></collision></link>'
        '<link name="b"/><joint name="j" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 1"/>'
        '<axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
    )
    assert massless.support_polygon(np.zeros(1), [mikp.Support("a")]).shape == (4, 2), "box corners"
    with pytest.raises(ValueError, match="mass"):
        massless.solve([mikp.Target("b", [0.1, 0.0, 1.0])], supports=[mikp.Support("a")], constraints=[mikp.Stability(0.01)])


def test_every_method_accepts_constraints(nao: mikp.Robot) -> None:
    q0 = nao.postures["stand"]
    torso = nao.link_pose(q0, "torso")[:3, 3]
    target = [mikp.Target("torso", torso + np.array([-0.09, 0.0, -0.05]))]
    for method in mikp.METHODS:
        sol = nao.solve(target, supports=FEET, q0=q0, method=method, constraints=[mikp.Stability(0.01)], max_iter=2000)  # type: ignore[arg-type]
        assert sol.margin is not None
        if sol.success:
            assert nao_margin_independent(nao, sol.q, sol.base_pose) >= 0.01 - 1e-6, method


def test_joint_change_objective_prefers_the_closest_answer(nao: mikp.Robot) -> None:
    q0 = nao.postures["stand"]
    hand = nao.link_pose(q0, "r_gripper")[:3, 3]
    target = [mikp.Target("r_gripper", hand + np.array([0.0, -0.03, 0.05]))]
    plain = nao.solve(target, supports=FEET, q0=q0, method="hierarchical")
    close = nao.solve(target, supports=FEET, q0=q0, constraints=[mikp.JointChange(1e-2)])
    assert plain.success and close.success
    assert np.linalg.norm(close.q - q0) < np.linalg.norm(plain.q - q0)
    posture = nao.postures["arms_up"]
    toward = nao.solve(target, supports=FEET, q0=q0, constraints=[mikp.Posture(posture, 1e-2)])
    assert toward.success
    assert np.linalg.norm(toward.q - posture) < np.linalg.norm(plain.q - posture)


@pytest.mark.parametrize("method", mikp.METHODS)
def test_a_failed_stable_solve_still_keeps_the_feet_and_the_margin(nao: mikp.Robot, method: str) -> None:
    # Half a metre out to the side: out of reach, so every method fails; the answer must still
    # leave both feet where they were and the GCoM inside by the margin (checked independently).
    q0 = nao.postures["stand"]
    sol = nao.solve([mikp.Target("r_gripper", [0.5, -0.3, 0.2])], supports=FEET, q0=q0, method=method, constraints=[mikp.Stability(0.01)])  # type: ignore[arg-type]
    assert not sol.success and sol.residual > 0.1
    before, after = nao.fk(q0), nao.fk(sol.q, base_pose=sol.base_pose)
    for foot in ("l_sole", "r_sole"):
        np.testing.assert_allclose(after[foot], before[foot], atol=1e-6)
    assert nao_margin_independent(nao, sol.q, sol.base_pose) >= 0.01 - 1e-6


def polygon_centroid(points: np.ndarray) -> np.ndarray:
    """The area centroid of the convex hull of ``points`` (x, y), by the shoelace formula."""
    p = hull(points)
    q = np.roll(p, -1, axis=0)
    cross = p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]
    return np.sum((p + q) * cross[:, None], axis=0) / (3.0 * np.sum(cross))


def test_com_centring_draws_the_gcom_to_the_centroid_or_a_point_through_every_entry_point(nao: mikp.Robot) -> None:
    """``ComCentring`` keeps the target, the feet and the margin (checked with fresh FK) and
    moves the GCoM towards the soles' centroid (computed here from the contact points), or
    towards a given point; ``solve_batch``, ``plan``, the tracker and ``velocity_step`` take it."""
    q0 = nao.postures["stand"]
    hand = nao.link_pose(q0, "r_gripper")[:3, 3] + np.array([0.12, 0.0, -0.05])
    target = [mikp.Target("r_gripper", hand)]
    poses = nao.fk(q0)
    soles = np.vstack([nao.contact_points(s) @ poses[s][:3, :3].T + poses[s][:3, 3] for s in ("l_sole", "r_sole")])
    centroid = polygon_centroid(soles[:, :2])
    stable = mikp.Stability(0.01)
    plain = nao.solve(target, supports=FEET, q0=q0, constraints=[stable])
    for point, term in ((centroid, mikp.ComCentring()), (centroid + [0.02, 0.03], mikp.ComCentring(centroid + [0.02, 0.03]))):
        sol = nao.solve(target, supports=FEET, q0=q0, constraints=[stable, term], minimal_motion=False)
        assert sol.success
        after = nao.fk(sol.q, base_pose=sol.base_pose)
        assert np.linalg.norm(after["r_gripper"][:3, 3] - hand) < 1e-5
        for foot in ("l_sole", "r_sole"):
            np.testing.assert_allclose(after[foot], poses[foot], atol=1e-6)
        assert nao_margin_independent(nao, sol.q, sol.base_pose) >= 0.01 - 1e-6
        gcom = lambda s: nao.com(s.q, base_pose=s.base_pose)[:2]  # noqa: E731
        assert np.linalg.norm(gcom(sol) - point) < 0.5 * np.linalg.norm(gcom(plain) - point), (gcom(sol), gcom(plain), point)
        [batch] = nao.solve_batch([target], supports=FEET, q0=q0, constraints=[stable, term], minimal_motion=False)
        np.testing.assert_array_equal(batch.q, sol.q)
    term = mikp.ComCentring()
    plan = nao.plan(q0, [mikp.Step(target, FEET)], constraints=[stable, term])
    assert plan.success and plan.stable
    tracker = nao.tracker(supports=FEET, constraints=[stable, term], q0=q0)
    frame = tracker.update([mikp.Target("r_gripper", nao.link_pose(q0, "r_gripper")[:3, 3] + [0.005, 0.0, 0.0])])
    assert frame.success
    qd, twist = nao.velocity_step(q0, target, 0.01, supports=FEET, constraints=[stable, term])
    assert np.all(np.isfinite(qd)) and np.all(np.isfinite(twist))


def test_com_centring_errors_and_pickling(nao: mikp.Robot) -> None:
    import pickle

    with pytest.raises(ValueError, match="needs supports"):
        nao.solve([mikp.Target("r_gripper", [0.1, -0.1, 0.1])], constraints=mikp.ComCentring())
    # With a point it needs no supports: the CoM's x, y are drawn to it.
    q0 = nao.postures["stand"]
    reach = [mikp.Target("r_gripper", nao.link_pose(q0, "r_gripper")[:3, 3] + [0.03, 0.0, 0.02])]
    sol = nao.solve(reach, q0=q0, constraints=[mikp.ComCentring([0.0, 0.0])], minimal_motion=False)
    assert sol.success
    for bad in ([np.nan, 0.0], [1.0, 2.0, 3.0], "far"):
        with pytest.raises((ValueError, TypeError)):
            mikp.ComCentring(bad)  # type: ignore[arg-type]
    for weight in (0.0, -1.0, np.inf, np.nan):
        with pytest.raises(ValueError, match="weight"):
            mikp.ComCentring(weight=weight)
    for term in (mikp.ComCentring(), mikp.ComCentring([0.01, -0.02], 3.0, priority=7)):
        back = pickle.loads(pickle.dumps(term))
        assert repr(back) == repr(term) and back.priority == term.priority and back.weight == term.weight
    assert mikp.ComCentring().point is None and mikp._mikp.defaults()["ComCentring"]["weight"] == mikp.ComCentring().weight
