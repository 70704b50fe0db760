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
