"""Properties of the Python API over random robots, configurations and targets (hypothesis), each
checked independently: a successful solve is sound by Pinocchio or fresh forward kinematics
(targets, supports, limits, the stability margin over a hull computed here), every answer is
within the limits, a seed gives the same answer twice, the support polygon and margin agree with
the monotone-chain hull, and Jacobians match finite differences of forward kinematics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from conftest import hull, random_rigid, rotation_angle, signed_distance, urdf_path, within_limits
from hypothesis import example, given, settings
from hypothesis import strategies as st
from pin_fk import PinFK

import mikp

#: Entries of a drawn configuration: enough for the NAO.
MAX_DOF = 24
FEET = ("l_sole", "r_sole")


def floats(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def vec(lo: float, hi: float, n: int = 3) -> st.SearchStrategy[np.ndarray]:
    return st.lists(floats(lo, hi), min_size=n, max_size=n).map(np.array)


fractions = vec(0.0, 1.0, MAX_DOF)


def configuration(robot: mikp.Robot, f: np.ndarray) -> np.ndarray:
    """The configuration at fractions ``f`` of each joint's range ([-pi, pi] where a limit is
    infinite)."""
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    return np.asarray(lo + f[: robot.dof] * (hi - lo))


@pytest.fixture(scope="module")
def panda() -> tuple[mikp.Robot, PinFK]:
    path = urdf_path("panda")
    arm = mikp.Robot.from_urdf(path).chain("panda_link0", "panda_link8")
    return arm, PinFK(arm, path, others_at_zero=True)


@pytest.fixture(scope="module")
def nao() -> mikp.Robot:
    return mikp.models.nao()


@settings(max_examples=40, deadline=None)
@given(
    goal=fractions,
    start=fractions,
    full=st.booleans(),
    method=st.sampled_from(mikp.METHODS),
    restarts=st.integers(0, 3),
    seed=st.integers(0, 2**32),
    tol=st.sampled_from([1e-8, 1e-6, 1e-4]),
)
def test_panda_success_is_sound_by_pinocchio(
    panda: tuple[mikp.Robot, PinFK], goal: np.ndarray, start: np.ndarray, full: bool, method: str, restarts: int, seed: int, tol: float
) -> None:
    """Success means Pinocchio finds the flange at the goal; failure that it is not; the answer
    is within the limits either way."""
    arm, pin_fk = panda
    target = arm.link_pose(configuration(arm, goal), "panda_link8")
    mask = "full" if full else "position"
    q0 = configuration(arm, start)
    sol = arm.solve([mikp.Target("panda_link8", target, mask=mask)], q0=q0, method=method, restarts=restarts, seed=seed, tol=tol)  # type: ignore[arg-type]
    assert within_limits(arm, sol.q)
    reached = pin_fk.pose(sol.q, "panda_link8")
    position = float(np.linalg.norm(reached[:3, 3] - target[:3, 3]))
    rotation = rotation_angle(reached, target) if full else 0.0
    slack = 1e-9 * tol + 1e-12  # rounding between two FK implementations
    if sol.success:
        assert max(position, rotation) <= tol + slack, (method, position, rotation)
    else:
        assert max(position, rotation) > tol - slack, (method, position, rotation)
    assert sol.residual == pytest.approx(np.hypot(position, rotation), rel=1e-6, abs=1e-12)


def pose_error(a: np.ndarray, b: np.ndarray) -> float:
    """The larger of the position [m] and rotation [rad] distances of two (4, 4) poses."""
    return max(float(np.linalg.norm(a[:3, 3] - b[:3, 3])), rotation_angle(a, b))


def sole_contacts(nao: mikp.Robot, q: np.ndarray, base: np.ndarray, contacts: np.ndarray | None) -> np.ndarray:
    """World contact points of both soles at ``q`` (root at ``base``): ``contacts`` in each sole's
    frame, or the model's sole outlines."""
    poses = nao.fk(q, base_pose=base)
    local = [nao.contact_points(s) if contacts is None else contacts for s in FEET]
    return np.vstack([c @ poses[s][:3, :3].T + poses[s][:3, 3] for s, c in zip(FEET, local)])


#: A 10 cm x 4 cm rectangular sole, corners only: its vertices have 90 degree turns.
RECTANGLE = np.array([[x, y, 0.0] for x in (-0.04, 0.06) for y in (-0.02, 0.02)])


@settings(max_examples=30, deadline=None)
@given(
    hand=st.sampled_from(["r_gripper", "l_gripper"]),
    reach=vec(-0.12, 0.12),
    margin=floats(-0.03, 0.03),
    rectangle=st.booleans(),
    method=st.sampled_from(["auto", "hierarchical", "damped", "basic", "prioritized", "mikp_star"]),
)
# Regression: with rectangular soles and a negative margin the half-plane rows held near a
# corner of the mitred offset polygon while the GCoM was 4.9 mm outside (more than the 4 mm
# allowed), and this was reported a success.
@example(hand="r_gripper", reach=np.array([0.1, -0.03, -0.08]), margin=-0.004, rectangle=True, method="auto")
def test_nao_stable_success_keeps_feet_hand_and_margin(
    nao: mikp.Robot, hand: str, reach: np.ndarray, margin: float, rectangle: bool, method: str
) -> None:
    """Success means the hand is at its goal, the soles did not move and the margin, from a fresh
    CoM and the hull of the soles' contacts computed here, is at least the one asked for."""
    q0 = nao.postures["stand"]
    contacts = RECTANGLE if rectangle else None
    supports = [mikp.Support(s, contacts=contacts) for s in FEET]
    goal = nao.link_pose(q0, hand)[:3, 3] + reach
    sol = nao.solve([mikp.Target(hand, goal)], supports=supports, q0=q0, method=method, constraints=[mikp.Stability(margin)])  # type: ignore[arg-type]
    assert within_limits(nao, sol.q)
    polygon = hull(sole_contacts(nao, q0, np.eye(4), contacts)[:, :2])
    independent = signed_distance(polygon, nao.com(sol.q, base_pose=sol.base_pose)[:2])
    assert sol.margin == pytest.approx(independent, abs=1e-9)
    if abs(independent) > 1e-9:
        assert sol.stable is (independent > 0)
    hand_error = float(np.linalg.norm(nao.link_pose(sol.q, hand, base_pose=sol.base_pose)[:3, 3] - goal))
    sole_error = max(pose_error(nao.link_pose(sol.q, s, base_pose=sol.base_pose), nao.link_pose(q0, s)) for s in FEET)
    if sol.success:
        assert hand_error <= 1e-6 + 1e-12 and sole_error <= 1e-6 + 1e-12
        assert independent >= margin - 1e-6
    else:
        assert max(hand_error, sole_error, margin - independent) > 1e-6 - 1e-12, "a failure with everything met"


@settings(max_examples=15, deadline=None)
@given(goal=fractions, start=fractions, method=st.sampled_from(mikp.METHODS), restarts=st.integers(1, 12), seed=st.integers(0, 2**32))
def test_a_seed_gives_the_same_answer_twice(
    panda: tuple[mikp.Robot, PinFK], goal: np.ndarray, start: np.ndarray, method: str, restarts: int, seed: int
) -> None:
    arm, _ = panda
    target = [mikp.Target("panda_link8", arm.link_pose(configuration(arm, goal), "panda_link8"))]
    kwargs = {"q0": configuration(arm, start), "method": method, "restarts": restarts, "seed": seed, "max_iter": 25}
    a, b = (arm.solve(target, **kwargs) for _ in range(2))  # type: ignore[arg-type]
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.errors, b.errors)
    np.testing.assert_array_equal(a.history, b.history)
    assert (a.success, a.status, a.start_index, a.residual, a.iterations) == (b.success, b.status, b.start_index, b.residual, b.iterations)


#: A contact point: continuous, or on a coarse grid (duplicates and collinear points).
contact = st.one_of(vec(-0.2, 0.2), st.tuples(*[st.integers(-4, 4)] * 3).map(lambda t: np.array(t) / 20.0))


@settings(max_examples=80, deadline=None)
@given(points=st.lists(contact, min_size=1, max_size=10), at=fractions)
# A sliver 1.2e-7 m wide, where parry's polygon distance was 2.6e-9 m off.
@example(
    points=[np.array([0.0, 0.0, 0.0]), np.array([0.0, 0.0, -0.125]), np.array([0.0, 1.192092896e-07, 0.0])],
    at=np.array([0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0.375, 0.25, 0.75, 1, 0.5, 1, 0, 0.25, 0, 0, 0, 0.0]),
)
def test_margin_sign_and_polygon_agree_with_the_monotone_chain(nao: mikp.Robot, points: list[np.ndarray], at: np.ndarray) -> None:
    """Random contact points under the left sole at a random posture: the polygon is the
    monotone-chain hull of the projected points, counter-clockwise and strictly convex, and the
    margin of the CoM has the sign and size of the distance to it computed here."""
    q = configuration(nao, at)
    local = np.array(points)
    supports = [mikp.Support("l_sole", contacts=local)]
    pose = nao.link_pose(q, "l_sole")
    expected = hull((local @ pose[:3, :3].T + pose[:3, 3])[:, :2])
    polygon = nao.support_polygon(q, supports)
    assert len(polygon) == len(expected), (polygon, expected)
    for v in polygon:
        assert np.min(np.linalg.norm(expected - v, axis=1)) < 1e-9
    if len(polygon) >= 3:
        edges = np.roll(polygon, -1, axis=0) - polygon
        turns = edges[:, 0] * np.roll(edges, -1, axis=0)[:, 1] - edges[:, 1] * np.roll(edges, -1, axis=0)[:, 0]
        assert np.all(turns > 0), "counter-clockwise and strictly convex"
    gcom = nao.com(q)[:2]
    np.testing.assert_allclose(nao.gcom(q, supports), gcom, atol=1e-15)
    independent = signed_distance(expected, gcom)
    margin = nao.stability_margin(q, supports)
    assert margin == pytest.approx(independent, abs=1e-9)
    if abs(independent) > 1e-9:
        assert (margin > 0) == (independent > 0)


@dataclass(frozen=True)
class JointDraw:
    kind: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float]
    limits: tuple[float, float]


joint_draw = st.builds(
    JointDraw,
    kind=st.sampled_from(["revolute", "revolute", "prismatic", "continuous", "fixed"]),
    xyz=st.tuples(*[floats(-0.3, 0.3)] * 3),
    rpy=st.tuples(*[floats(-np.pi, np.pi)] * 3),
    axis=st.tuples(*[floats(-1.0, 1.0)] * 3).filter(lambda a: float(np.linalg.norm(a)) > 0.1),
    limits=st.tuples(floats(0.05, 3.0), floats(0.05, 3.0)),
)


def chain_urdf(joints: list[JointDraw]) -> str:
    """A serial chain of the drawn joints as URDF: joint ``j{i}`` carries link ``l{i}`` (1 kg
    each, at its origin)."""
    links = "".join(
        f'<link name="l{i}"><inertial><mass value="1"/><origin xyz="0.01 0 0"/>'
        '<inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        for i in range(len(joints) + 1)
    )
    body = ""
    for i, j in enumerate(joints, start=1):
        scale = 0.1 if j.kind == "prismatic" else 1.0
        body += (
            f'<joint name="j{i}" type="{j.kind}"><parent link="l{i - 1}"/><child link="l{i}"/>'
            f'<origin xyz="{" ".join(map(repr, j.xyz))}" rpy="{" ".join(map(repr, j.rpy))}"/>'
            f'<axis xyz="{" ".join(map(repr, j.axis))}"/>'
            f'<limit lower="{-j.limits[0] * scale!r}" upper="{j.limits[1] * scale!r}" effort="1" velocity="1"/></joint>'
        )
    return f'<robot name="random">{links}{body}</robot>'


def assert_jacobian_matches_finite_differences(robot: mikp.Robot, q: np.ndarray, link: str, offset: np.ndarray) -> None:
    """The (6, dof) Jacobian against central differences of the link pose: the position's
    derivative, and the angular velocity from ``R(+h) R(-h)^T``."""
    h = 1e-6
    jac = robot.jacobian(q, link, offset=offset)
    assert jac.shape == (6, robot.dof)
    for c in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[c] = h
        plus, minus = robot.link_pose(q + dq, link, offset=offset), robot.link_pose(q - dq, link, offset=offset)
        v = (plus[:3, 3] - minus[:3, 3]) / (2 * h)
        m = plus[:3, :3] @ minus[:3, :3].T
        w = np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]]) / (4 * h)
        np.testing.assert_allclose(jac[:, c], np.concatenate([v, w]), atol=1e-6 * max(1.0, np.abs(jac).max()), err_msg=f"{link}, column {c}")


#: A random rigid offset within 0.2 m of the link origin.
offsets = st.integers(0, 2**32).map(lambda seed: random_rigid(np.random.default_rng(seed), scale=0.2))


@settings(max_examples=40, deadline=None)
@given(joints=st.lists(joint_draw, min_size=1, max_size=7), at=fractions, offset=offsets)
def test_random_chain_jacobian_matches_finite_differences(joints: list[JointDraw], at: np.ndarray, offset: np.ndarray) -> None:
    robot = mikp.Robot.from_urdf_string(chain_urdf(joints))
    q = configuration(robot, at)
    for link in robot.link_names:
        assert_jacobian_matches_finite_differences(robot, q, link, offset)


@settings(max_examples=20, deadline=None)
@given(at=fractions, link=st.sampled_from(["r_gripper", "l_sole", "Head", "LBicep", "r_sole"]), offset=offsets)
def test_nao_jacobian_matches_finite_differences(nao: mikp.Robot, at: np.ndarray, link: str, offset: np.ndarray) -> None:
    assert_jacobian_matches_finite_differences(nao, configuration(nao, at), link, offset)
