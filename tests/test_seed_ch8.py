"""The seed's chapter 8 setups as the seed ran them (``demos.seed_raise_hand``,
``demos.seed_stand_to_sit``; docs/seed-reproduction.md): what mikp reproduces, re-checked with
Pinocchio."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import hull, signed_distance
from pin_fk import PinFK

import mikp
from mikp import demos

NAO_URDF = Path(__file__).resolve().parents[1] / "crates" / "mikp-core" / "tests" / "data" / "nao_reference.urdf"
ITERATIONS = 25  # the seed's budget in chapter 8


@pytest.fixture(scope="module")
def nao_pin(nao: mikp.Robot) -> PinFK:
    return PinFK(nao, NAO_URDF, aliases={"RHipYawPitch": "LHipYawPitch"})


@pytest.mark.parametrize("method", ["top_k_seed", "single_variable", "interval_init"])
def test_raise_hand_moves_the_right_shoulder_pitch_alone(nao: mikp.Robot, nao_pin: PinFK, method: str) -> None:
    """Seed 8.1: "the transition can be done by moving only one joint (rsp)": these methods
    find that answer within the seed's 25 iterations; the hand checked with Pinocchio."""
    demo = demos.seed_raise_hand(nao)
    sol = nao.solve(demo.targets, supports=demo.supports, q0=demo.q0, method=method, max_iter=ITERATIONS)  # type: ignore[arg-type]
    assert sol.success, sol
    changed = [n for n, a, b in zip(nao.joint_names, demo.q0, sol.q) if abs(a - b) > 1e-9]
    assert changed == ["RShoulderPitch"]
    hand = nao_pin.pose(sol.q, "r_gripper", sol.base_pose)
    assert np.linalg.norm(hand[:3, 3] - demo.targets[0].goal[:3, 3]) <= 1e-6


def test_the_seed_variants_solve_raise_hand_soundly(nao: mikp.Robot, nao_pin: PinFK) -> None:
    """Seed 8.1 without stability: the literal Algorithms 9 and 10 converge within 25
    iterations; the hand and the soles checked with Pinocchio."""
    demo = demos.seed_raise_hand(nao)
    for method in ("mikp_star_seed", "interval_init_seed"):
        sol = nao.solve(demo.targets, supports=demo.supports, q0=demo.q0, method=method, max_iter=ITERATIONS)  # type: ignore[arg-type]
        assert sol.success and sol.iterations <= ITERATIONS, (method, sol)
        hand = nao_pin.pose(sol.q, "r_gripper", sol.base_pose)
        assert np.linalg.norm(hand[:3, 3] - demo.targets[0].goal[:3, 3]) <= 1e-6
        for sole in ("l_sole", "r_sole"):
            assert np.abs(nao_pin.pose(sol.q, sole, sol.base_pose) - nao_pin.pose(demo.q0, sole)).max() < 1e-6



@pytest.mark.parametrize("method", ["auto", "hierarchical", "damped"])
def test_raise_hand_with_stability_converges_within_the_seeds_budget(nao: mikp.Robot, nao_pin: PinFK, method: str) -> None:
    """Seed 8.1 with ``Stability(0.01)``: ``auto`` (the strict hierarchy) stalled at 0.11 m while
    ``damped`` converged, because a stability row the active set activated brought back a joint
    left out of the step at its limit (docs/seed-reproduction.md). The hand and the soles by
    Pinocchio, the margin by Pinocchio's CoM in an independent hull of the contact points."""
    demo = demos.seed_raise_hand(nao)
    sol = nao.solve(
        demo.targets, supports=demo.supports, q0=demo.q0, method=method, max_iter=ITERATIONS, constraints=[mikp.Stability(0.01)]  # type: ignore[arg-type]
    )
    assert sol.success and sol.iterations <= ITERATIONS, sol
    hand = nao_pin.pose(sol.q, "r_gripper", sol.base_pose)
    assert np.linalg.norm(hand[:3, 3] - demo.targets[0].goal[:3, 3]) <= 1e-6
    for sole in ("l_sole", "r_sole"):
        assert np.abs(nao_pin.pose(sol.q, sole, sol.base_pose) - nao_pin.pose(demo.q0, sole)).max() < 1e-6
    feet = np.vstack([nao.contact_points(s) @ nao_pin.pose(demo.q0, s)[:3, :3].T + nao_pin.pose(demo.q0, s)[:3, 3] for s in ("l_sole", "r_sole")])
    assert signed_distance(hull(feet[:, :2]), nao_pin.com(sol.q, sol.base_pose)[:2]) >= 0.01 - 1e-6


RIGHT_ARM = {"RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll", "RWristYaw", "RHand"}


def _moved(robot: mikp.Robot, q0: np.ndarray, q: np.ndarray, tol: float = 1e-9) -> set[str]:
    return {n for n, a, b in zip(robot.joint_names, q0, q) if abs(a - b) > tol}


def _feet_hull(nao: mikp.Robot, nao_pin: PinFK, q0: np.ndarray, extra: np.ndarray | None = None) -> np.ndarray:
    """The support polygon, independently: the soles' contact points placed by Pinocchio at
    ``q0`` (and ``extra`` world points), their hull in the ground plane."""
    feet = [nao.contact_points(s) @ nao_pin.pose(q0, s)[:3, :3].T + nao_pin.pose(q0, s)[:3, 3] for s in ("l_sole", "r_sole")]
    if extra is not None:
        feet.append(extra)
    return hull(np.vstack(feet)[:, :2])


@pytest.mark.parametrize("stability", [False, True])
@pytest.mark.parametrize("method", mikp.METHODS)
def test_raise_hand_moves_the_right_arm_alone(nao: mikp.Robot, nao_pin: PinFK, method: str, stability: bool) -> None:
    """Seed 8.1 with the default minimal motion: every method (the literal Algorithms 4 and 6
    included: on the right arm's chain alone they pick the shoulder pitch) converges within
    the seed's 25 iterations, with and without ``Stability(0.01)`` ("this
    transition does not affect the robot stability"), and moves right-arm joints only (every
    other joint within 1e-9 rad of the start); the hand and the soles by Pinocchio, the margin
    by Pinocchio's CoM in an independent hull."""
    demo = demos.seed_raise_hand(nao)
    constraints = [mikp.Stability(0.01)] if stability else []
    sol = nao.solve(demo.targets, supports=demo.supports, q0=demo.q0, method=method, max_iter=ITERATIONS, constraints=constraints)  # type: ignore[arg-type]
    assert sol.success and sol.iterations <= ITERATIONS, sol
    assert _moved(nao, demo.q0, sol.q) <= RIGHT_ARM, _moved(nao, demo.q0, sol.q)
    hand = nao_pin.pose(sol.q, "r_gripper", sol.base_pose)
    assert np.linalg.norm(hand[:3, 3] - demo.targets[0].goal[:3, 3]) <= 1e-6
    for sole in ("l_sole", "r_sole"):
        assert np.abs(nao_pin.pose(sol.q, sole, sol.base_pose) - nao_pin.pose(demo.q0, sole)).max() < 1e-6
    if stability:
        margin = signed_distance(_feet_hull(nao, nao_pin, demo.q0), nao_pin.com(sol.q, sol.base_pose)[:2])
        assert margin >= 0.01 - 1e-6


def test_minimal_motion_off_moves_the_legs_as_the_seed_iteration_does(nao: mikp.Robot) -> None:
    """The opt-out: ``minimal_motion=False`` runs the full-Jacobian step on every joint, whose
    minimum-norm correction also moves the legs (what the default keeps still)."""
    demo = demos.seed_raise_hand(nao)
    sol = nao.solve(demo.targets, supports=demo.supports, q0=demo.q0, method="basic", max_iter=ITERATIONS, minimal_motion=False)
    assert sol.success
    assert _moved(nao, demo.q0, sol.q) - RIGHT_ARM, "the whole-body step moved the arm alone"


def _implied_base(nao_pin: PinFK, q0: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The root's pose at ``q`` that keeps the left sole where it is at ``q0`` (by Pinocchio)."""
    return nao_pin.pose(q0, "l_sole") @ np.linalg.inv(nao_pin.pose(q, "l_sole"))


LEGS = [("LHipRoll", "RHipRoll", -1.0), ("LHipPitch", "RHipPitch", 1.0), ("LKneePitch", "RKneePitch", 1.0),
        ("LAnklePitch", "RAnklePitch", 1.0), ("LAnkleRoll", "RAnkleRoll", -1.0)]


def test_stand_to_sit_on_the_seat_is_stable_symmetric_and_moves_the_legs_alone(nao: mikp.Robot, nao_pin: PinFK) -> None:
    """Seed 8.2: the left hip to its seated place with the buttocks a contact reached at the
    goal, ``Stability(0.01)``: the answer's legs mirror (roll joints with opposite signs)
    within 0.02 rad, the head and arms do not move, and the GCoM is inside the hull of the
    feet and the seat (Pinocchio's CoM, an independent hull) at every iterate of the
    process (the seed's Figure 8-22)."""
    demo = demos.seed_stand_to_sit(nao)
    sol = nao.solve(demo.targets, supports=demo.supports, q0=demo.q0, max_iter=ITERATIONS, constraints=[mikp.Stability(0.01)], iterates=True)
    assert sol.success and sol.iterations <= ITERATIONS, sol
    hip = nao_pin.pose(sol.q, "LHip", sol.base_pose)
    assert np.linalg.norm(hip[:3, 3] - demo.targets[0].goal[:3, 3]) <= 1e-6
    assert np.abs(nao_pin.pose(sol.q, "r_sole", sol.base_pose) - nao_pin.pose(demo.q0, "r_sole")).max() < 1e-6
    q = dict(zip(nao.joint_names, sol.q))
    for left, right, sign in LEGS:
        assert abs(q[left] - sign * q[right]) <= 0.02, (left, q[left], right, q[right])
    legs = {n for n in nao.joint_names if n[1:].startswith(("Hip", "Knee", "Ankle"))}
    assert _moved(nao, demo.q0, sol.q) <= legs, _moved(nao, demo.q0, sol.q)
    # The seat: the target's contact points (torso frame) placed with the target's point at
    # its goal, in the torso's orientation at q0.
    seat, contacts = demo.targets[0], demo.targets[0].contacts
    assert contacts is not None
    rotation = nao_pin.pose(demo.q0, "torso")[:3, :3]
    region_points = seat.goal[:3, 3] + (contacts - seat.offset[:3, 3]) @ rotation.T
    region = _feet_hull(nao, nao_pin, demo.q0, region_points)
    iterates = list(sol.iterates) + [sol.q]
    assert len(iterates) == sol.iterations + 1
    right_hip = nao_pin.pose(sol.q, "RHip", sol.base_pose)[:3, 3]
    assert np.linalg.norm(right_hip - region_points[1]) <= 1e-6, "the right seat point is not on the seat"
    for k, qk in enumerate(iterates):
        com = nao_pin.com(qk, _implied_base(nao_pin, demo.q0, qk))
        assert signed_distance(region, com[:2]) >= 0.01 - 1e-6, (k, signed_distance(region, com[:2]))
