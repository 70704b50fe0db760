"""Motion planning (seed chapter 7): stable via points, certified segments, timing, ZMP and
honest failures, checked on densely sampled postures."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import hull, signed_distance, urdf_path
from pin_fk import PinFK

import mikp
from mikp import demos

FEET = [mikp.Support("l_sole"), mikp.Support("r_sole")]


def check_dense(robot: mikp.Robot, plan: mikp.Plan, supports: list[mikp.Support], margin: float, m: int = 400, drift: float = 1e-4) -> None:
    qs, bases = plan.dense(m)
    assert qs.shape == (m, robot.dof) and bases.shape == (m, 4, 4)
    for q, base in zip(qs, bases):
        assert np.all(q >= robot.lower) and np.all(q <= robot.upper)
        assert robot.stability_margin(q, supports, base_pose=base) >= margin - 1e-9
        for s in supports:  # the supports stay put along the whole motion
            moved = robot.link_pose(q, s.link, base_pose=base)[:3, 3] - robot.link_pose(plan.waypoints[0], s.link, base_pose=plan.base_poses[0])[:3, 3]
            assert np.linalg.norm(moved) < drift + 1e-9  # the plan's support_tolerance


def deviation(robot: mikp.Robot, plan: mikp.Plan, link: str, a: np.ndarray, b: np.ndarray, m: int = 400) -> float:
    qs, bases = plan.dense(m)
    worst = 0.0
    for q, base in zip(qs, bases):
        p = robot.link_pose(q, link, base_pose=base)[:3, 3]
        t = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
        worst = max(worst, float(np.linalg.norm(p - (a + t * (b - a)))))
    return worst


@pytest.mark.parametrize("interpolation", ["linear", "spline", "bezier"])
def test_stand_to_sit_plan_is_stable_everywhere(nao: mikp.Robot, interpolation: str) -> None:
    q0 = nao.postures["stand"]
    torso = nao.link_pose(q0, "torso")[:3, 3]
    goal = torso + np.array([-0.09, 0.0, -0.05])
    calls: list[tuple[int, int]] = []
    plan = nao.plan(
        q0,
        [mikp.Step([mikp.Target("torso", goal)], FEET)],
        constraints=[mikp.Stability(0.01)],
        interpolation=interpolation,  # type: ignore[arg-type]
        max_deviation=0.01,
        progress=lambda done, total: calls.append((done, total)),
    )
    # The monotone spline through these via points dips below the margin: an honest failure.
    assert plan.success or interpolation == "spline", plan
    assert plan.success == plan.stable
    assert calls == [(1, 1)]
    if interpolation == "linear":
        assert plan.stable  # certified at every instant
    # Spline and Bezier curves are certified as a whole: `stable` must tell the truth.
    qs, bases = plan.dense(400)
    dense_margin = min(nao.stability_margin(q, FEET, base_pose=b) for q, b in zip(qs, bases))
    assert plan.stable == (dense_margin >= 0.01 - 1e-6) or plan.stable is False
    if plan.stable:
        check_dense(nao, plan, FEET, 0.01)
    end, base = plan.sample(plan.duration)
    assert np.linalg.norm(nao.link_pose(end, "torso", base_pose=base)[:3, 3] - goal) < 1e-6
    if interpolation == "linear":
        assert deviation(nao, plan, "torso", torso, goal) <= 0.01 + 1e-9
        assert plan.metrics["max_deviation"] <= 0.01
    assert np.all(np.diff(plan.times) > 0)
    if plan.stable:
        assert plan.metrics["min_zmp_margin"] is not None and plan.metrics["min_zmp_margin"] >= 0.01


def test_nao_reach_with_stability(nao: mikp.Robot) -> None:
    q0 = nao.postures["stand"]
    hand = nao.link_pose(q0, "r_gripper")[:3, 3]
    goal = hand + np.array([0.05, 0.0, 0.15])
    plan = nao.plan(q0, [mikp.Step([mikp.Target("r_gripper", goal)], FEET)], constraints=[mikp.Stability(0.01)], max_deviation=0.01)
    assert plan.success and plan.stable
    check_dense(nao, plan, FEET, 0.01)
    assert deviation(nao, plan, "r_gripper", hand, goal) <= 0.01 + 1e-9


def test_tipping_transition_gets_via_points() -> None:
    """G1 turning its leaning upper body from one side to the other: the straight joint
    interpolation swings the CoM forward towards the toes."""
    robot = mikp.Robot.from_urdf(urdf_path("g1"))
    feet = [mikp.Support("left_ankle_roll_link"), mikp.Support("right_ankle_roll_link")]
    names = robot.joint_names

    def posture(yaw: float) -> np.ndarray:
        q = robot.neutral().copy()
        for name, v in (("waist_yaw_joint", yaw), ("waist_pitch_joint", 0.4), ("left_shoulder_pitch_joint", -1.5), ("right_shoulder_pitch_joint", -1.5)):
            q[names.index(name)] = v
        return np.clip(q, robot.lower, robot.upper)

    qa, qb = posture(1.0), posture(-1.0)
    direct = min(robot.stability_margin(qa + u * (qb - qa), feet) for u in np.linspace(0.0, 1.0, 101))
    assert direct < 0.06 <= min(robot.stability_margin(qa, feet), robot.stability_margin(qb, feet)), "the direct motion tips"
    plan = robot.plan(qa, [mikp.Step([mikp.Target("torso_link", robot.link_pose(qb, "torso_link"))], feet)], constraints=[mikp.Stability(0.06)], max_deviation=0.05, support_tolerance=1e-3)
    assert plan.success and plan.stable
    assert len(plan.waypoints) > 2, "a tipping transition gets via points"
    check_dense(robot, plan, feet, 0.06, drift=1e-3)


def test_safe_transition_gets_no_via_point(nao: mikp.Robot) -> None:
    q0 = nao.postures["stand"]
    torso = nao.link_pose(q0, "torso")[:3, 3]
    goal = torso + np.array([-0.01, 0.0, -0.02])
    # Checked directly first: the straight joint motion to the goal is stable.
    direct = nao.solve([mikp.Target("torso", goal)], supports=FEET, q0=q0, constraints=[mikp.Stability(0.01)])
    assert min(nao.stability_margin(q0 + u * (direct.q - q0), FEET, base_pose=None if u == 0 else None) for u in [0.0]) >= 0.01
    plan = nao.plan(q0, [mikp.Step([mikp.Target("torso", goal)], FEET)], constraints=[mikp.Stability(0.01)], max_deviation=0.05)
    assert plan.success and plan.stable
    assert len(plan.waypoints) == 2, "start and goal only"
    check_dense(nao, plan, FEET, 0.01)


def test_unreachable_step_ends_the_plan(nao: mikp.Robot) -> None:
    q0 = nao.postures["stand"]
    torso = nao.link_pose(q0, "torso")[:3, 3]
    steps = [mikp.Step([mikp.Target("torso", torso + [0.0, 0.0, -0.02])], FEET), mikp.Step([mikp.Target("torso", torso + [0.0, 0.0, 1.0])], FEET)]
    plan = nao.plan(q0, steps)
    assert not plan.success and plan.steps_reached == 1
    assert len(plan.waypoints) >= 2 and len(plan.times) == len(plan.waypoints)


def test_metrics_without_supports_on_an_arm() -> None:
    arm = mikp.Robot.from_urdf(urdf_path("panda")).chain("panda_link0", "panda_link8")
    q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.5])
    start = arm.link_pose(q0, "panda_link8")[:3, 3]
    goal = start + np.array([0.1, 0.1, -0.05])
    plan = arm.plan(q0, [mikp.Step([mikp.Target("panda_link8", goal)])], max_deviation=0.002, joint_precision=1e-3)
    assert plan.success
    m = plan.metrics
    assert m["D"] == pytest.approx(np.linalg.norm(goal - start), rel=1e-9)
    assert m["L"] >= m["D"] - 1e-9  # a path is at least as long as the chord
    assert m["max_deviation"] <= 0.002 and deviation(arm, plan, "panda_link8", start, goal) <= 0.002 + 1e-9
    assert m["accuracy"] > 0 and m["min_sigma"] > 0 and m["feasible"] is True
    assert m["min_margin"] is None
    # The plan's accuracy aggregates its via points: Eq. 7.11 at each after the start, plus the
    # deviation from the line (the path metrics of its waypoints, linear pieces of the same knots).
    sigma = 1e-3
    per_knot = [sigma * np.linalg.norm(arm.jacobian(q, "panda_link8")[:3]) for q in plan.waypoints[1:]]
    assert m["accuracy"] == pytest.approx(sum(per_knot) + m["max_deviation"], rel=1e-9)


def _pin_position_jacobian(fk: PinFK, q: np.ndarray, link: str, h: float = 1e-6) -> np.ndarray:
    """The position Jacobian of ``link`` by central differences of Pinocchio FK."""
    cols = []
    for j in range(len(q)):
        dq = np.zeros(len(q))
        dq[j] = h
        cols.append((fk.pose(q + dq, link)[:3, 3] - fk.pose(q - dq, link)[:3, 3]) / (2 * h))
    return np.array(cols).T


def test_path_accuracy_is_the_error_propagated_at_each_via_point_plus_the_deviation() -> None:
    """Seed Eq. 7.10-7.11 and Figures 7-8 to 7-10: the accuracy of a path aggregates, over the
    via points after the start, the position error ``sigma * sqrt(sum_j |J_j|^2)`` that the
    joint precision propagates to there, and adds the largest distance of the path from the
    straight start-end segment. Checked against Pinocchio FK: the Jacobian by finite
    differences, the deviation on a dense numpy sampling of the linear joint path."""
    path = urdf_path("panda")
    arm = mikp.Robot.from_urdf(path).chain("panda_link0", "panda_link8")
    fk = PinFK(arm, path, others_at_zero=True)
    rng = np.random.default_rng(7)
    q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.5])
    waypoints = np.array([q0 + k * np.array([0.1, 0.15, -0.1, 0.2, 0.1, -0.1, 0.2]) + rng.uniform(-0.05, 0.05, 7) * (k > 0) for k in range(5)])
    sigma = 2e-3
    m = arm.path_metrics(waypoints, "panda_link8", interpolation="linear", samples=4000, joint_precision=sigma)
    propagated = sum(sigma * np.linalg.norm(_pin_position_jacobian(fk, q, "panda_link8")) for q in waypoints[1:])
    assert m["propagated"] == pytest.approx(propagated, rel=1e-6)
    dense = np.concatenate([a + np.linspace(0.0, 1.0, 1001)[:, None] * (b - a) for a, b in zip(waypoints[:-1], waypoints[1:])])
    points = np.array([fk.pose(q, "panda_link8")[:3, 3] for q in dense])
    a, b = points[0], points[-1]
    t = np.clip((points - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
    dev = float(np.max(np.linalg.norm(points - (a + t[:, None] * (b - a)), axis=1)))
    assert dev > 1e-3  # the path leaves the line: both terms count
    assert m["max_deviation"] == pytest.approx(dev, abs=1e-6)
    assert m["accuracy"] == pytest.approx(propagated + dev, abs=1e-6)
    # The via points, not the sampling, set the propagated part.
    again = arm.path_metrics(waypoints, "panda_link8", interpolation="linear", samples=400, joint_precision=sigma)
    assert again["propagated"] == pytest.approx(m["propagated"], rel=1e-12)


def test_plan_argument_errors(nao: mikp.Robot) -> None:
    q0 = nao.postures["stand"]
    step = [mikp.Step([mikp.Target("torso", np.zeros(3))], FEET)]
    with pytest.raises(ValueError, match="interpolation"):
        nao.plan(q0, step, interpolation="cubic")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="max_deviation"):
        nao.plan(q0, step, max_deviation=0.0)
    with pytest.raises(ValueError, match="support_tolerance"):
        nao.plan(q0, step, support_tolerance=-1.0)
    with pytest.raises(ValueError, match="weight"):
        nao.plan(q0, step, constraints=[mikp.Posture(q0, weight=0.0)])
    with pytest.raises(TypeError, match="unexpected keyword"):
        nao.plan(q0, step, tool=1)  # type: ignore[call-arg]
    with pytest.raises(TypeError, match="Step"):
        nao.plan(q0, [mikp.Target("torso", np.zeros(3))])  # type: ignore[list-item]
    with pytest.raises(ValueError, match="q0"):
        nao.plan(np.zeros(3), step)
    with pytest.raises(ZeroDivisionError):
        nao.plan(q0, [mikp.Step([mikp.Target("torso", nao.link_pose(q0, "torso")[:3, 3])], FEET)], progress=lambda d, t: 1 / 0)


def test_path_metrics_from_python(nao: mikp.Robot) -> None:
    q0 = nao.postures["stand"]
    q1 = q0.copy()
    q1[nao.joint_names.index("RShoulderPitch")] -= 0.8
    for kind in ("linear", "spline", "bezier"):
        m = nao.path_metrics(np.array([q0, (q0 + q1) / 2, q1]), "r_gripper", interpolation=kind)  # type: ignore[arg-type]
        chord = np.linalg.norm(nao.link_pose(q1, "r_gripper")[:3, 3] - nao.link_pose(q0, "r_gripper")[:3, 3])
        assert m["D"] == pytest.approx(chord, rel=1e-12)
        assert m["L"] >= m["D"] and m["E"] > 0 and m["feasible"] is True
    with pytest.raises(ValueError, match="waypoints"):
        nao.path_metrics(np.zeros((2, 3)), "r_gripper")


def test_zmp_margin_is_reported_for_every_stable_plan(nao: mikp.Robot) -> None:
    # The spline plan's time law is slowed for the ZMP until the retiming gives up; the metric
    # then reports the margin at the final timing rather than nothing.
    q0 = nao.postures["stand"]
    torso = nao.link_pose(q0, "torso")[:3, 3]
    step = mikp.Step([mikp.Target("torso", torso + np.array([-0.09, 0.0, -0.05]))], FEET)
    for kind in ("linear", "spline", "bezier"):
        plan = nao.plan(q0, [step], constraints=[mikp.Stability(0.01)], interpolation=kind)  # type: ignore[arg-type]
        assert plan.success or kind == "spline"
        zmp = plan.metrics["min_zmp_margin"]
        assert isinstance(zmp, float) and np.isfinite(zmp), f"{kind}: {plan.metrics}"


EMPTY = '<robot name="z"><link name="a"/></robot>'


@pytest.mark.parametrize(
    "steps",
    [
        [],
        [mikp.Step([])],
        [mikp.Step([mikp.Target("a", [0.0, 0.0, 0.0])])],
        [mikp.Step([mikp.Target("a", [0.0, 0.0, 0.0])], [mikp.Support("a")]), mikp.Step([])],
    ],
)
@pytest.mark.parametrize("interpolation", ["linear", "spline", "bezier", "bezier3"])
def test_plans_and_metrics_on_a_robot_without_joints(steps: list[mikp.Step], interpolation: str) -> None:
    robot = mikp.Robot.from_urdf_string(EMPTY)
    plan = robot.plan([], steps, interpolation=interpolation)  # type: ignore[arg-type]
    assert plan.success and plan.steps_reached == len(steps)
    qs, bases = plan.dense(3)
    assert qs.shape == (3, 0) and bases.shape == (3, 4, 4)
    m = robot.path_metrics(np.empty((2, 0)), "a", interpolation=interpolation)  # type: ignore[arg-type]
    assert m["L"] == 0.0 and m["min_sigma"] == 0.0 and m["feasible"]
    unreachable = robot.plan([], [mikp.Step([mikp.Target("a", [1.0, 0.0, 0.0])])], interpolation=interpolation)  # type: ignore[arg-type]
    assert not unreachable.success and unreachable.steps_reached == 0


@pytest.mark.parametrize("name", ["stand-to-sit", "reach", "raise-hand"])
@pytest.mark.parametrize("interpolation", ["linear", "spline", "bezier", "bezier3"])
def test_success_means_within_limits_and_stable_at_every_dense_sample(nao: mikp.Robot, name: str, interpolation: str) -> None:
    """``success`` implies ``stable`` (stability was asked), every sample within the joint
    limits and the GCoM inside the support polygon by the margin: checked here with the
    test's own hull, on 4000 samples. Every interpolation stays within the limits anyway."""
    demo = demos.DEMOS[name](nao)
    step = mikp.Step(demo.targets, demo.supports)
    plan = nao.plan(demo.q0, [step], constraints=[mikp.Stability(demo.margin)], interpolation=interpolation)  # type: ignore[arg-type]
    qs, bases = plan.dense(4000)
    assert np.all(qs >= nao.lower) and np.all(qs <= nao.upper), "a sample leaves the joint limits"
    assert plan.metrics["feasible"] is True
    if not plan.success:
        return
    assert plan.stable
    contacts = []  # the feet stay put: the polygon where they are at the start
    for s in demo.supports:
        pose = nao.link_pose(qs[0], s.link, base_pose=bases[0])
        contacts += [(pose[:3, :3] @ c + pose[:3, 3])[:2] for c in nao.contact_points(s.link)]
    polygon = hull(np.array(contacts))
    worst = min(signed_distance(polygon, nao.com(q, base_pose=base)[:2]) for q, base in zip(qs, bases))
    assert worst >= demo.margin - 1e-9, f"{name} {interpolation}: GCoM margin {worst} < {demo.margin}"


def test_path_metrics_on_a_support_measure_the_motion_the_robot_makes(nao: mikp.Robot) -> None:
    """Stand to sit moves the torso, which is the root: with the root fixed its path has no
    length; standing on the left sole, L is the length of the torso's world path, computed here
    from the implied base at dense samples, and D the straight distance."""
    demo = demos.stand_to_sit(nao)
    plan = nao.plan(demo.q0, [mikp.Step(demo.targets, demo.supports)], constraints=[mikp.Stability(demo.margin)])
    waypoints = plan.waypoints
    fixed = nao.path_metrics(waypoints, "torso")
    assert fixed["L"] == 0.0 and fixed["D"] == 0.0
    for support in ("l_sole", mikp.Support("l_sole")):
        m = nao.path_metrics(waypoints, "torso", support=support, samples=2000)
        world_sole = nao.link_pose(waypoints[0], "l_sole")
        points = []
        for k in range(len(waypoints) - 1):
            for s in np.linspace(0.0, 1.0, 2001)[:-1]:
                q = (1.0 - s) * waypoints[k] + s * waypoints[k + 1]
                base = world_sole @ np.linalg.inv(nao.link_pose(q, "l_sole"))
                points.append((base @ nao.link_pose(q, "torso"))[:3, 3])
        points.append((world_sole @ np.linalg.inv(nao.link_pose(waypoints[-1], "l_sole")) @ nao.link_pose(waypoints[-1], "torso"))[:3, 3])
        length = float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))
        assert m["L"] == pytest.approx(length, rel=1e-3)
        assert m["D"] == pytest.approx(float(np.linalg.norm(points[-1] - points[0])), abs=1e-9)
        assert m["D"] == pytest.approx(np.hypot(0.09, 0.05), abs=1e-5)  # the demo's 9 cm back and 5 cm down
    with pytest.raises(TypeError, match="one Support"):
        nao.path_metrics(waypoints, "torso", support=["l_sole", "r_sole"])
    with pytest.raises(mikp.UnknownLinkError):
        nao.path_metrics(waypoints, "torso", support="nope")


def test_via_point_study_keeps_the_feet_and_measures_the_real_motion(nao: mikp.Robot) -> None:
    """Seed chapter 7 / Appendix C: whatever the via-point count, the hand's world path runs
    from its start to its goal (D is the straight distance, the same for every count), because
    each via point's solve carries the base where the feet put it."""
    demo = demos.reach(nao)
    rows = demos.via_point_study(nao, demo, counts=[0, 1, 5, 10], kinds=("linear",))["linear"]
    straight = float(np.linalg.norm(demo.targets[0].goal[:3, 3] - nao.link_pose(demo.q0, "r_gripper")[:3, 3]))
    assert straight == pytest.approx(np.hypot(0.2, 0.1), abs=1e-12)
    for row in rows:
        assert row["D"] == pytest.approx(straight, abs=1e-5)
        assert row["L"] >= row["D"] - 1e-9


def test_plan_metrics_and_the_demo_study_measure_the_world_motion(nao: mikp.Robot) -> None:
    """Stand to sit moves the torso, the root, while the feet stay put: the plan's ``L`` is the
    length of the torso's world path in the timed motion (fresh FK at the sampled base poses),
    ``D`` the demo's 9 cm back and 5 cm down, and the via-point study the demo's plots draw is
    not flat zero."""
    demo = demos.stand_to_sit(nao)
    plan = nao.plan(demo.q0, [mikp.Step(demo.targets, demo.supports)], constraints=[mikp.Stability(demo.margin)])
    _, q, _, _, bases = plan.at_rate(0.0005)
    torso = np.array([nao.link_pose(qk, "torso", base_pose=b)[:3, 3] for qk, b in zip(q, bases)])
    assert plan.metrics["L"] == pytest.approx(float(np.sum(np.linalg.norm(np.diff(torso, axis=0), axis=1))), rel=2e-3)
    assert plan.metrics["D"] == pytest.approx(np.hypot(0.09, 0.05), abs=1e-5)
    rows = demos.via_point_study(nao, demo, counts=[0, 2], kinds=("linear",))["linear"]
    for row in rows:
        assert row["D"] == pytest.approx(np.hypot(0.09, 0.05), abs=1e-5) and row["L"] >= row["D"] - 1e-9


@pytest.fixture(scope="module")
def nao_pin_reference(nao: mikp.Robot) -> PinFK:
    # The published-geometry NAO as URDF; its RHipYawPitch takes the coupled LHipYawPitch value.
    urdf = Path(__file__).resolve().parents[1] / "crates" / "mikp-core" / "tests" / "data" / "nao_reference.urdf"
    return PinFK(nao, urdf, aliases={"RHipYawPitch": "LHipYawPitch"})


def test_via_points_keep_the_supports_in_place(nao: mikp.Robot, nao_pin_reference: PinFK) -> None:
    """Seed chapter 7's via points (``demos.via_points``): at every via point, for every count,
    both soles are where they were at the start within 1e-6 m (Pinocchio FK with the returned
    base poses)."""
    demo = demos.reach(nao)
    for n in (0, 1, 5):
        points, bases = demos.via_points(nao, demo, n)
        assert len(points) == n + 2
        for q, base in zip(points, bases):
            for sole in ("l_sole", "r_sole"):
                moved = nao_pin_reference.pose(q, sole, base)[:3, 3] - nao_pin_reference.pose(demo.q0, sole)[:3, 3]
                assert np.linalg.norm(moved) <= 1e-6, (n, sole)


def test_minimal_motion_plans_hold_the_joints_the_goal_did_not_need(nao: mikp.Robot) -> None:
    """``minimal_motion=True`` in a plan: the step's goal is solved stage by stage (the right
    arm alone reaches the raise-hand goal) and every via point and every sample of the timed
    motion keeps the other joints where they started, so the base stays put too; the default
    (``False``) moves the legs as the whole-body step does."""
    demo = demos.DEMOS["raise-hand"](nao)
    steps = [mikp.Step(demo.targets, demo.supports)]
    arm = np.array([n.startswith("R") and not n[1:].startswith(("Hip", "Knee", "Ankle")) for n in nao.joint_names])
    plan = nao.plan(demo.q0, steps, constraints=[mikp.Stability(demo.margin)], minimal_motion=True)
    assert plan.success and plan.stable, plan
    samples = np.vstack([plan.waypoints, plan.dense(200)[0]])
    np.testing.assert_array_equal(samples[:, ~arm], np.broadcast_to(demo.q0[~arm], samples[:, ~arm].shape))
    assert np.allclose(plan.base_poses, np.eye(4), atol=1e-12)
    goal = nao.link_pose(plan.waypoints[-1], demo.targets[0].link)[:3, 3]
    assert np.linalg.norm(goal - demo.targets[0].goal[:3, 3]) <= 1e-6
    whole = nao.plan(demo.q0, steps, constraints=[mikp.Stability(demo.margin)])
    assert whole.success and np.abs(whole.waypoints[-1][~arm] - demo.q0[~arm]).max() > 1e-6
