"""Timed plans (issue 14): one continuous motion through the via points, time-optimal within the
joint velocity and acceleration limits and the ZMP, checked at every sample of a 1 kHz
control rate by oracles that are not the planner: finite differences of the sampled
configurations, the CoM from fresh forward kinematics (Pinocchio for Talos) and our own hull
of the feet."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from conftest import hull, signed_distance, urdf_path
from pin_fk import PinFK
from test_stability import FOOT, PinCom

import mikp
from mikp import demos

G = 9.80665
DT = 0.001
FEET = [mikp.Support("l_sole"), mikp.Support("r_sole")]

Com = Callable[[np.ndarray, np.ndarray], np.ndarray]


def check_timed(
    robot: mikp.Robot,
    plan: mikp.Plan,
    feet: list[mikp.Support],
    sole_points: Callable[[np.ndarray, np.ndarray], np.ndarray],
    com: Com,
    margin: float | None,
) -> None:
    """Every sample of ``plan.at_rate(DT)``: joint, velocity and acceleration limits; the
    velocities and accelerations are those of the sampled positions (finite differences, so
    there is no jump anywhere); with ``margin``, the GCoM and the ZMP of the cart-table model
    (CoM from ``com``, its acceleration by finite differences) at least ``margin`` inside the
    hull of the feet's contact points."""
    t, q, qd, qdd, bases = plan.at_rate(DT)
    assert t[0] == 0.0 and t[-1] == pytest.approx(plan.duration) and np.all(np.diff(t) > 0)
    assert np.all(q >= robot.lower - 1e-12) and np.all(q <= robot.upper + 1e-12)
    vel, acc = plan.velocity_limits, plan.acceleration_limits
    assert np.all(np.abs(qd) <= vel * (1 + 1e-6)), np.max(np.abs(qd) / vel)
    assert np.all(np.abs(qdd) <= acc * (1 + 2e-3)), np.max(np.abs(qdd) / acc)
    # At rest at both ends.
    assert np.abs(qd[[0, -1]]).max() < 1e-9 and np.abs(qdd[[0, -1]]).max() < 1e-6
    # The derivatives are those of the positions: central differences agree everywhere (a jump
    # of the acceleration would show as half its size; the smooth law ramps over >= 10 ms).
    inner = np.diff(t)[:-1] == DT
    fd_v = (q[2:] - q[:-2]) / (2 * DT)
    fd_a = (qd[2:] - qd[:-2]) / (2 * DT)
    assert np.abs(fd_v - qd[1:-1])[inner].max() <= 1e-3 * np.abs(qd).max() + 1e-9
    assert np.abs(fd_a - qdd[1:-1])[inner].max() <= 0.1 * np.abs(qdd).max() + 1e-9
    # Continuity across every via point: left and right limits agree.
    for tv in plan.times[1:-1]:
        _, v0, a0, _ = plan.sample(tv - 1e-7, derivatives=True)
        _, v1, a1, _ = plan.sample(tv + 1e-7, derivatives=True)
        assert np.abs(v1 - v0).max() < 1e-4 * max(1.0, np.abs(qd).max())
        assert np.abs(a1 - a0).max() < 1e-2 * max(1.0, np.abs(qdd).max()), tv
    if margin is None:
        return
    pts = sole_points(q[0], bases[0])
    polygon = hull(pts[:, :2])
    ground = pts[:, 2].mean()
    c = np.array([com(qk, bk) for qk, bk in zip(q, bases)])
    statics = [signed_distance(polygon, ck[:2]) for ck in c]
    assert min(statics) >= margin - 1e-9, min(statics)
    c_dd = (c[2:] - 2 * c[1:-1] + c[:-2]) / DT**2
    h = c[1:-1, 2] - ground
    zmp = c[1:-1, :2] - (h / G)[:, None] * c_dd[:, :2]
    zmps = np.array([signed_distance(polygon, z) for z in zmp])[inner]
    assert zmps.min() >= margin - 2e-4, zmps.min()
    assert plan.metrics["min_zmp_margin"] >= margin - 1e-9
    # The supports stay put.
    for k in range(0, len(q), 50):
        assert np.abs(sole_points(q[k], bases[k]) - pts).max() < 2e-4


def nao_soles(nao: mikp.Robot) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    def points(q: np.ndarray, base: np.ndarray) -> np.ndarray:
        poses = nao.fk(q, base_pose=base)
        return np.vstack([nao.contact_points(s) @ poses[s][:3, :3].T + poses[s][:3, 3] for s in ("l_sole", "r_sole")])

    return points


@pytest.mark.parametrize("name", ["raise-hand", "stand-to-sit", "reach"])
def test_demo_plans_run_within_every_limit_at_1_khz(nao: mikp.Robot, name: str) -> None:
    demo = demos.DEMOS[name](nao)
    plan = nao.plan(demo.q0, [mikp.Step(demo.targets, demo.supports)], constraints=[mikp.Stability(demo.margin)])
    assert plan.success and plan.stable, plan
    # The motion stops only where it says (at both ends, and around a piece of the spline that
    # had to give way to its linear segment: on the reach's CoM-aware path two, where via
    # points hold the right knee, a hip or the ankles on their bounds).
    stops = plan.stops
    assert stops[0] == 0.0 and stops[-1] == pytest.approx(plan.duration)
    assert len(stops) <= 6
    for tv in plan.times:
        speed = np.abs(plan.sample(tv, derivatives=True)[1]).max()
        assert (speed < 1e-9) == bool(np.any(np.abs(stops - tv) < 1e-9)), (tv, speed, stops)
    check_timed(nao, plan, demo.supports, nao_soles(nao), lambda q, b: nao.com(q, base_pose=b), demo.margin)
    goal = demo.targets[0].goal[:3, 3]
    end, base = plan.sample(plan.duration)
    assert np.linalg.norm(nao.link_pose(end, demo.targets[0].link, base_pose=base)[:3, 3] - goal) < 1e-5


def test_optimal_timing_is_faster_than_min_jerk_segments(nao: mikp.Robot) -> None:
    demo = demos.DEMOS["reach"](nao)
    steps = [mikp.Step(demo.targets, demo.supports)]
    fast = nao.plan(demo.q0, steps, constraints=[mikp.Stability(demo.margin)])
    slow = nao.plan(demo.q0, steps, constraints=[mikp.Stability(demo.margin)], timing="min_jerk_segments")
    assert fast.success and slow.success
    assert fast.duration < 0.5 * slow.duration, (fast.duration, slow.duration)


class TalosReach:
    """The Talos reach of the benchmarks (left gripper 30 cm forward, 10 cm left, 10 cm down,
    both feet planted, ``Stability(0.01)``, 8 rad/s^2), with Pinocchio's CoM as the oracle."""

    def __init__(self) -> None:
        path = str(urdf_path("talos"))
        self.robot = mikp.Robot.from_urdf(path)
        self.pin_com = PinCom(self.robot, path)
        self.soles = ("left_sole_link", "right_sole_link")
        self.feet = [mikp.Support(f, contacts=FOOT) for f in self.soles]
        self.q0 = self.robot.neutral()
        hand = "gripper_left_base_link"
        goal = self.robot.link_pose(self.q0, hand)[:3, 3] + np.array([0.3, 0.1, -0.1])
        self.steps = [mikp.Step([mikp.Target(hand, goal)], self.feet)]
        self.plan = self.replan()

    def replan(self, **kw: object) -> mikp.Plan:
        return self.robot.plan(self.q0, self.steps, constraints=[mikp.Stability(0.01)], max_acceleration=8.0, **kw)  # type: ignore[arg-type]

    def points(self, q: np.ndarray, base: np.ndarray) -> np.ndarray:
        return np.vstack([self.pin_com.contacts(q, base, f, FOOT) for f in self.soles])

    def check(self, plan: mikp.Plan) -> None:
        check_timed(self.robot, plan, self.feet, self.points, self.pin_com.com, 0.01)


@pytest.fixture(scope="module")
def talos() -> TalosReach:
    return TalosReach()


def test_talos_reach_with_pinocchio_com(talos: TalosReach) -> None:
    plan = talos.plan
    assert plan.success and plan.stable, plan
    assert np.all(plan.acceleration_limits == 8.0)
    # Every piece of the spline certified (the second foot's drift by the second-order bound,
    # the joint limits by the via points' room from them): no stop but at both ends, so the
    # continuity checks below run across every via point.
    assert len(plan.stops) == 2 and len(plan.waypoints) > 3, (plan.stops, len(plan.waypoints))
    talos.check(plan)


def test_the_zmp_keeps_its_room_on_the_com_aware_path(talos: TalosReach, nao: mikp.Robot) -> None:
    """With the nearest IK answers as via points the GCoM leans on the margin, and the ZMP
    made the Talos reach about 5x and the NAO's stand-to-sit 1.4x as long as the same paths timed
    without it; the planner then searches via points that keep the GCoM near its start and
    keeps the shorter motion: with the ZMP, at most 1.2x the ``zmp=False`` plan (which keeps
    the nearest answers). Every limit and margin of the kept motion is checked at 1 kHz with
    Pinocchio's CoM (Talos) and fresh FK (NAO) by ``check_timed``."""
    free = talos.replan(zmp=False)
    assert talos.plan.success and free.success
    assert talos.plan.duration <= 1.2 * free.duration, (talos.plan.duration, free.duration)
    talos.check(talos.plan)
    demo = demos.DEMOS["stand-to-sit"](nao)
    steps = [mikp.Step(demo.targets, demo.supports)]
    with_zmp = nao.plan(demo.q0, steps, constraints=[mikp.Stability(demo.margin)])
    free = nao.plan(demo.q0, steps, constraints=[mikp.Stability(demo.margin)], zmp=False)
    assert with_zmp.success and free.success
    assert with_zmp.duration <= 1.2 * free.duration, (with_zmp.duration, free.duration)
    check_timed(nao, with_zmp, demo.supports, nao_soles(nao), lambda q, b: nao.com(q, base_pose=b), demo.margin)


def test_talos_speed_and_duration_stretch_the_motion(talos: TalosReach) -> None:
    """``speed=0.5`` takes twice as long on the same path (half the velocities, a quarter of the
    accelerations) and keeps every limit, the GCoM and ZMP margins and the feet at 1 kHz;
    ``duration=`` is honoured."""
    base = talos.plan
    half = talos.replan(speed=0.5)
    assert half.success and half.duration == pytest.approx(2 * base.duration, rel=1e-9)
    for f in (0.3, 0.6):
        q1, v1, a1, _ = base.sample(f * base.duration, derivatives=True)
        q2, v2, a2, _ = half.sample(f * half.duration, derivatives=True)
        np.testing.assert_allclose(q2, q1, atol=1e-12)
        np.testing.assert_allclose(v2, v1 / 2, atol=1e-9)
        np.testing.assert_allclose(a2, a1 / 4, atol=1e-7)
    talos.check(half)
    long = talos.replan(duration=1.5 * base.duration)
    assert long.success and long.duration == pytest.approx(1.5 * base.duration, rel=1e-12)


def test_duration_and_speed_stretch_the_motion(nao: mikp.Robot) -> None:
    demo = demos.DEMOS["raise-hand"](nao)
    steps = [mikp.Step(demo.targets, demo.supports)]
    base = nao.plan(demo.q0, steps, constraints=[mikp.Stability(demo.margin)])
    half = nao.plan(demo.q0, steps, constraints=[mikp.Stability(demo.margin)], speed=0.5)
    assert half.duration == pytest.approx(2 * base.duration, rel=1e-9)
    # The same path: at twice the time, half the velocity and a quarter of the acceleration.
    for f in (0.2, 0.5, 0.7):
        q1, v1, a1, _ = base.sample(f * base.duration, derivatives=True)
        q2, v2, a2, _ = half.sample(f * half.duration, derivatives=True)
        np.testing.assert_allclose(q2, q1, atol=1e-12)
        np.testing.assert_allclose(v2, v1 / 2, atol=1e-9)
        np.testing.assert_allclose(a2, a1 / 4, atol=1e-7)
    long = nao.plan(demo.q0, steps, constraints=[mikp.Stability(demo.margin)], duration=3.0)
    assert long.duration == pytest.approx(3.0, rel=1e-12) and long.success
    check_timed(nao, long, demo.supports, nao_soles(nao), lambda q, b: nao.com(q, base_pose=b), demo.margin)
    with pytest.raises(ValueError, match="duration"):
        nao.plan(demo.q0, steps, duration=0.5 * base.duration)


def test_acceleration_limits_bind(nao: mikp.Robot) -> None:
    demo = demos.DEMOS["raise-hand"](nao)
    steps = [mikp.Step(demo.targets, demo.supports)]
    default = nao.plan(demo.q0, steps)
    assert np.all(default.acceleration_limits == 10.0)  # the documented default
    gentle = nao.plan(demo.q0, steps, max_acceleration=2.0)
    per_joint = nao.plan(demo.q0, steps, max_acceleration=np.full(nao.dof, 2.0))
    assert gentle.duration > 1.5 * default.duration
    assert per_joint.duration == pytest.approx(gentle.duration, rel=1e-12)
    _, _, _, qdd, _ = gentle.at_rate(DT)
    assert np.abs(qdd).max() <= 2.0 * (1 + 2e-3) and np.abs(qdd).max() > 1.5
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="max_acceleration"):
            nao.plan(demo.q0, steps, max_acceleration=bad)
    with pytest.raises(ValueError):
        nao.plan(demo.q0, steps, max_acceleration=[1.0, 2.0])
    for kw in ({"speed": 0.0}, {"speed": 1.5}, {"duration": -1.0}, {"timing": "fast"}):
        with pytest.raises(ValueError):
            nao.plan(demo.q0, steps, **kw)  # type: ignore[arg-type]


def test_steps_run_through_unless_asked_to_stop(nao: mikp.Robot) -> None:
    q0 = nao.postures["stand"]
    hand = nao.link_pose(q0, "r_gripper")[:3, 3]
    steps = [
        mikp.Step([mikp.Target("r_gripper", hand + [0.0, -0.02, 0.04])], FEET),
        mikp.Step([mikp.Target("r_gripper", hand + [0.03, -0.02, 0.06])], FEET),
    ]
    through = nao.plan(q0, steps, constraints=[mikp.Stability(0.01)])
    stops = nao.plan(q0, steps, constraints=[mikp.Stability(0.01)], stop_at_steps=True)
    assert through.success and stops.success
    assert through.duration < stops.duration
    assert len(through.stops) == 2 and len(stops.stops) == 3
    # The first step's goal: the via point whose hand position is the first target.
    def goal_time(p: mikp.Plan) -> float:
        for w, b, t in zip(p.waypoints, p.base_poses, p.times):
            if np.linalg.norm(nao.link_pose(w, "r_gripper", base_pose=b)[:3, 3] - (hand + [0.0, -0.02, 0.04])) < 1e-6:
                return float(t)
        raise AssertionError("no via point at the first goal")

    _, v_through, _, _ = through.sample(goal_time(through), derivatives=True)
    _, v_stop, _, _ = stops.sample(goal_time(stops), derivatives=True)
    assert np.abs(v_through).max() > 1e-2 and np.abs(v_stop).max() < 1e-9
    for p in (through, stops):
        check_timed(nao, p, FEET, nao_soles(nao), lambda q, b: nao.com(q, base_pose=b), 0.01)


def test_exports_hold_the_sampled_motion(nao: mikp.Robot, tmp_path: Path) -> None:
    demo = demos.DEMOS["raise-hand"](nao)
    plan = nao.plan(demo.q0, [mikp.Step(demo.targets, demo.supports)], constraints=[mikp.Stability(demo.margin)])
    t, q, qd, qdd, bases = plan.at_rate(0.01)
    plan.to_npz(tmp_path / "plan.npz", dt=0.01)
    with np.load(tmp_path / "plan.npz") as f:
        for name, value in {"t": t, "q": q, "qd": qd, "qdd": qdd, "base_poses": bases, "waypoints": plan.waypoints}.items():
            np.testing.assert_array_equal(f[name], value)
        assert list(f["joint_names"]) == nao.joint_names
    plan.to_csv(tmp_path / "plan.csv", dt=0.01)
    text = (tmp_path / "plan.csv").read_text().splitlines()
    header = text[0].split(",")
    assert header[0] == "t" and header[1] == f"q:{nao.joint_names[0]}" and header[-7:] == ["base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw"]
    rows = np.array([[float(v) for v in line.split(",")] for line in text[1:]])
    dof = nao.dof
    np.testing.assert_array_equal(rows[:, 0], t)
    np.testing.assert_array_equal(rows[:, 1 : 1 + dof], q)
    np.testing.assert_array_equal(rows[:, 1 + dof : 1 + 2 * dof], qd)
    np.testing.assert_array_equal(rows[:, 1 + 2 * dof : 1 + 3 * dof], qdd)
    np.testing.assert_allclose(rows[:, -7:-4], bases[:, :3, 3], atol=0)
    with pytest.raises(ValueError, match="dt"):
        plan.at_rate(0.0)
    with pytest.raises(OSError):
        plan.to_csv(tmp_path / "missing" / "plan.csv")


SLIDER = """<robot name="slider">
  <link name="base"/>
  <link name="tip"><inertial><mass value="1"/><origin xyz="0 0 0"/>
    <inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="slide" type="prismatic"><parent link="base"/><child link="tip"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" velocity="0.5" effort="1"/></joint>
</robot>"""


def test_jerk_metric_matches_the_minimum_jerk_law() -> None:
    """A slider moved 0.4 m by one minimum-jerk segment: ``int x'''^2 dt = 720 D^2 / T^5``; the
    optimal timing's jerk is that of its sampled motion (third differences of positions)."""
    robot = mikp.Robot.from_urdf_string(SLIDER)
    steps = [mikp.Step([mikp.Target("tip", [0.4, 0.0, 0.0])])]
    law = robot.plan([0.0], steps, timing="min_jerk_segments", interpolation="linear")
    assert law.success and law.duration == pytest.approx(1.875 * 0.4 / 0.5)
    # (The law's jerk jumps at both ends, which the differences smear over a millisecond.)
    assert law.metrics["jerk"] == pytest.approx(720 * 0.4**2 / law.duration**5, rel=5e-3)
    fast = robot.plan([0.0], steps, max_acceleration=2.0)
    t, q, _, _, _ = fast.at_rate(1e-3)
    x = np.concatenate([[q[0, 0]] * 2, q[:, 0], [q[-1, 0]] * 2])
    jerk = (x[4:] - 2 * x[3:-1] + 2 * x[1:-3] - x[:-4]) / (2 * 1e-3**3)
    assert fast.metrics["jerk"] == pytest.approx(np.sum(jerk**2) * 1e-3, rel=0.05)
    assert fast.duration < law.duration


def jerk_step(plan: mikp.Plan) -> float:
    """The sampling period of ``Plan.metrics["jerk"]`` (``mikp.planning`` docs: 1 ms, or 1/2000
    of a shorter motion, fitted to the duration): a law whose accelerations ramp over about a
    millisecond has a jerk integral that sampling at another rate estimates differently."""
    h = min(1e-3, plan.duration / 2000)
    return plan.duration / np.ceil(plan.duration / h)


def jerk_integral(positions: np.ndarray, dt: float) -> float:
    """``int |p'''|^2 dt`` of positions sampled every ``dt`` (at rest before and after), by
    central third differences, independently of the planner's metric."""
    p = np.vstack([positions[:1], positions[:1], positions, positions[-1:], positions[-1:]])
    jerk = (p[4:] - 2 * p[3:-1] + 2 * p[1:-3] - p[:-4]) / (2 * dt**3)
    return float(np.sum(jerk**2) * dt)


def test_min_jerk_lowers_the_arm_jerk_and_keeps_the_lines() -> None:
    """Three steps of a Panda hand: ``smoothing="min_jerk"`` gives a motion of the same
    duration whose hand jerk (Pinocchio FK at 1 kHz, third differences) is lower than the plain
    spline's on the same via points, within every limit, the hand within ``max_deviation`` of
    each step's line at every sample."""
    path = str(urdf_path("panda"))
    arm = mikp.Robot.from_urdf(path).chain("panda_link0", "panda_link8")
    fk = PinFK(arm, path, others_at_zero=True)
    q0 = np.clip(np.full(7, 0.3), arm.lower, arm.upper)
    p0 = arm.link_pose(q0, "panda_link8")[:3, 3]
    goals = [p0 + d for d in ([0.15, 0.0, 0.0], [0.15, 0.2, -0.05], [0.0, 0.25, -0.15])]
    steps = [mikp.Step([mikp.Target("panda_link8", g)]) for g in goals]
    plain = arm.plan(q0, steps, max_deviation=0.01)
    shaped = arm.plan(q0, steps, max_deviation=0.01, smoothing="min_jerk")
    assert plain.success and shaped.success
    assert shaped.duration == pytest.approx(plain.duration, rel=1e-9)
    # The same via points, other knots: at least every IK answer the plain plan went through.
    hand = {}
    for p in (plain, shaped):
        t, q, _, _, _ = p.at_rate(DT)
        hand[id(p)] = np.array([fk.pose(qk, "panda_link8")[:3, 3] for qk in q])
        check_timed(arm, p, [], lambda q, b: np.zeros((0, 3)), lambda q, b: np.zeros(3), None)
    j_plain, j_shaped = (jerk_integral(hand[id(p)], DT) for p in (plain, shaped))
    assert j_shaped < 0.7 * j_plain, (j_shaped, j_plain)
    assert shaped.metrics["jerk"] == pytest.approx(j_shaped, rel=0.05)
    assert plain.metrics["jerk"] == pytest.approx(j_plain, rel=0.05)
    # Each step's line, from the time its goal is reached by the previous step to its own.
    t, _, _, _, _ = shaped.at_rate(DT)
    ends = [0.0]
    for g in goals:
        ends.append(next(float(tv) for w, tv in zip(shaped.waypoints, shaped.times) if np.linalg.norm(fk.pose(w, "panda_link8")[:3, 3] - g) < 1e-5 and tv >= ends[-1]))
    starts = [p0, *goals[:-1]]
    for a, b, t0, t1 in zip(starts, goals, ends[:-1], ends[1:]):
        for p in hand[id(shaped)][(t >= t0) & (t <= t1)]:
            u = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
            assert np.linalg.norm(p - (a + u * (b - a))) <= 0.01 + 1e-9
    with pytest.raises(ValueError, match="smoothing"):
        arm.plan(q0, steps, smoothing="fast")  # type: ignore[arg-type]
    with pytest.raises(mikp.UnknownLinkError):
        arm.plan(q0, steps, jerk_link="nowhere")


def test_min_jerk_keeps_stability_and_the_zmp(nao: mikp.Robot) -> None:
    """The NAO sitting down with ``Stability``: the minimum-jerk shape lowers the torso's jerk
    at the same duration and keeps every limit, the GCoM and ZMP margins at every 1 kHz sample,
    the feet in place and the continuity of ``check_timed``."""
    demo = demos.DEMOS["stand-to-sit"](nao)
    steps = [mikp.Step(demo.targets, demo.supports)]
    plain = nao.plan(demo.q0, steps, constraints=[mikp.Stability(demo.margin)])
    shaped = nao.plan(demo.q0, steps, constraints=[mikp.Stability(demo.margin)], smoothing="min_jerk")
    assert shaped.success and shaped.stable
    assert shaped.duration == pytest.approx(plain.duration, rel=1e-9)
    check_timed(nao, shaped, demo.supports, nao_soles(nao), lambda q, b: nao.com(q, base_pose=b), demo.margin)
    link = demo.targets[0].link
    jerks = []
    for p in (plain, shaped):
        _, q, _, _, bases = p.at_rate(DT)
        jerks.append(jerk_integral(np.array([nao.link_pose(qk, link, base_pose=b)[:3, 3] for qk, b in zip(q, bases)]), DT))
    # Strictly lower: how much depends on the via points (0.97x on the CoM-aware path the
    # planner keeps here, docs/benchmarks.md; below 0.7x on the nearest answers' path).
    assert jerks[1] < jerks[0], jerks
    # The jerk of another point on request: the right hand's.
    hand = nao.plan(demo.q0, steps, constraints=[mikp.Stability(demo.margin)], jerk_link="r_gripper")
    dt = jerk_step(hand)
    _, q, _, _, bases = hand.at_rate(dt)
    hand_jerk = jerk_integral(np.array([nao.link_pose(qk, "r_gripper", base_pose=b)[:3, 3] for qk, b in zip(q, bases)]), dt)
    assert hand.metrics["jerk"] == pytest.approx(hand_jerk, rel=0.05)


def test_talos_min_jerk_never_raises_the_hand_jerk_and_keeps_every_limit(talos: TalosReach) -> None:
    """The Talos reach with ``smoothing="min_jerk"``: at most ``MIN_JERK_SLACK`` (5 %) longer than
    the plain spline (its candidate knots are all a little slower there), a jerk integral of the
    gripper no higher (Pinocchio FK at 1 kHz, third differences, independent of the planner's
    metric, which agrees with it; on the CoM-aware path the planner keeps here no candidate of
    the knot family is lower, so the plain spline stays, docs/benchmarks.md), and every limit,
    the GCoM and ZMP margins with Pinocchio's CoM and the feet in place at every 1 kHz sample
    (``check_timed``). The NAO's stand-to-sit test shows the jerk lowered."""
    plain = talos.plan
    shaped = talos.replan(smoothing="min_jerk")
    assert shaped.success and shaped.stable, shaped
    assert plain.duration * (1 - 1e-9) <= shaped.duration <= plain.duration * 1.05
    talos.check(shaped)
    link = talos.steps[0].targets[0].link
    jerks = []
    for p in (plain, shaped):
        dt = jerk_step(p)
        _, q, _, _, bases = p.at_rate(dt)
        hand = np.array([talos.pin_com.pose(qk, link, base_pose=b)[:3, 3] for qk, b in zip(q, bases)])
        jerks.append(jerk_integral(hand, dt))
        assert p.metrics["jerk"] == pytest.approx(jerks[-1], rel=0.05)
    assert jerks[1] <= jerks[0] * (1 + 1e-9), jerks
