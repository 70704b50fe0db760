"""Self-collision pairs that are a tight fit by design: G1's hip pitch links turn inside the
pelvis cover, never 4 mm from it, and Talos's gripper fingers are never 3 mm apart, so no
posture keeps them 1 cm apart and ``SelfCollision(0.01)`` would fail every problem. Such a
pair keeps its links from touching (margin 0) instead, every other pair the whole margin:
through ``solve``, ``solve_batch``, ``plan``, the tracker and the CLI, each answer checked by
Pinocchio + coal on the convex shapes."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings

import numpy as np
import pytest

import mikp
from coal_check import CoalCollision
from conftest import robots_dir

MARGIN = 0.01
#: mikp's and coal's distances of separated convex shapes agree to GJK's tolerance
#: (tests/test_collision.py).
TOL = 1e-5
G1 = "g1_description/urdf/g1_29dof_rev_1_0.urdf"
FEET = [mikp.Support("left_ankle_roll_link"), mikp.Support("right_ankle_roll_link")]


def load(urdf: str, srdf: str | None = None) -> tuple[mikp.Robot, CoalCollision]:
    d = robots_dir()
    with warnings.catch_warnings():  # talos.srdf names the free flyer mikp does not have
        warnings.simplefilter("ignore", mikp.ModelWarning)
        robot = mikp.Robot.from_urdf(d / urdf, srdf=d / srdf if srdf else None)
    return robot, CoalCollision(robot, d / urdf, d.parent.parent)


def tight(robot: mikp.Robot, margin: float) -> set[tuple[str, str]]:
    """The pairs mikp finds never ``margin`` apart."""
    return {p for p, r in zip(robot.collision_pairs, robot.collision_pair_reach) if r < margin}


def assert_clear(robot: mikp.Robot, oracle: CoalCollision, q: np.ndarray, fraction: float = 1.0) -> None:
    """coal finds every pair at least ``fraction`` of its margin apart at ``q``: the tight pairs
    not touching, the others ``fraction * MARGIN`` apart."""
    oracle.place(q)
    loose = tight(robot, MARGIN)
    for a, b in robot.collision_pairs:
        floor = 0.0 if (a, b) in loose else fraction * MARGIN
        d = oracle.link_distance(a, b)
        assert d >= floor - TOL, (a, b, d, floor)


@pytest.fixture(scope="module")
def g1() -> tuple[mikp.Robot, CoalCollision, np.ndarray]:
    """G1, its coal check, and a standing start with the arms out 0.3 rad, where every pair but
    the tight ones is the margin apart."""
    robot, oracle = load(G1)
    q0 = np.zeros(robot.dof)
    for joint, roll in [("left_shoulder_roll_joint", 0.3), ("right_shoulder_roll_joint", -0.3)]:
        q0[robot.joint_names.index(joint)] = roll
    return robot, oracle, q0


def hand_goals(robot: mikp.Robot, q0: np.ndarray, n: int, seed: int) -> list[mikp.Target]:
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        hand = ("left_rubber_hand", "right_rubber_hand")[k % 2]
        out.append(mikp.Target(hand, robot.link_pose(q0, hand)[:3, 3] + rng.uniform(-0.1, 0.1, 3)))
    return out


CONSTRAINTS = [mikp.Stability(0.01), mikp.SelfCollision(MARGIN)]


@pytest.mark.parametrize(
    "urdf, srdf",
    [(G1, None), ("talos_data/robots/talos_full_v2.urdf", "talos_data/srdf/talos.srdf")],
    ids=["g1", "talos_full"],
)
def test_the_tight_pairs_are_those_coal_never_finds_the_margin_apart(urdf: str, srdf: str | None) -> None:
    """Over the neutral and 500 random configurations of its own, coal finds every pair but
    mikp's tight ones 1 cm apart somewhere and the tight ones never; mikp's reach of a tight
    pair is at least its distance at the neutral configuration (one of mikp's samples)."""
    robot, oracle = load(urdf, srdf)
    rng = np.random.default_rng(8)
    lo, hi = np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi)
    configurations = [robot.neutral()] + [rng.uniform(lo, hi) for _ in range(500)]
    never = set(robot.collision_pairs)
    for q in configurations:
        oracle.place(q)
        never = {p for p in never if oracle.link_distance(*p) < MARGIN}
    assert never and never == tight(robot, MARGIN)
    oracle.place(robot.neutral())
    reach = dict(zip(robot.collision_pairs, robot.collision_pair_reach))
    for p in never:
        assert oracle.link_distance(*p) - TOL <= reach[p] < MARGIN, p


def test_solve_and_solve_batch_keep_the_tight_pairs_from_touching(g1: tuple[mikp.Robot, CoalCollision, np.ndarray]) -> None:
    """Both feet, CoM 1 cm inside, 1 cm self-collision margin: hand goals succeed (with every
    pair at 1 cm none could), each answer clear by coal, the pairs closer than the margin all
    tight ones, and the batch answers as the single solves do."""
    robot, oracle, q0 = g1
    goals = hand_goals(robot, q0, 8, seed=1)
    alone = [robot.solve(g, supports=FEET, q0=q0, constraints=CONSTRAINTS, seed=2) for g in goals]
    batch = robot.solve_batch(goals, supports=FEET, q0=q0, constraints=CONSTRAINTS, seed=2)
    assert [s.q.tobytes() for s in batch] == [s.q.tobytes() for s in alone]
    successes = [s for s in alone if s.success]
    assert len(successes) >= 6, f"{len(successes)} of {len(goals)}"
    loose = tight(robot, MARGIN)
    for s in successes:
        assert s.margin is not None and s.margin >= 0.01 - 1e-6
        assert_clear(robot, oracle, s.q)
        assert {(r.a, r.b) for r in robot.distances(s.q) if r.distance < MARGIN} <= loose


def test_a_plan_keeps_the_tight_pairs_from_touching_at_every_instant(g1: tuple[mikp.Robot, CoalCollision, np.ndarray]) -> None:
    """A plan to a hand goal: its certificate keeps half of each pair's margin between via
    points (the tight pairs: apart), and coal agrees at 300 instants of the motion."""
    robot, oracle, q0 = g1
    (goal,) = hand_goals(robot, q0, 1, seed=3)
    plan = robot.plan(q0, [mikp.Step([goal], supports=FEET)], constraints=CONSTRAINTS)
    assert plan.success
    qs, _ = plan.dense(300)
    for q in qs:
        assert_clear(robot, oracle, q, fraction=0.5)


def test_the_tracker_keeps_the_tight_pairs_from_touching(g1: tuple[mikp.Robot, CoalCollision, np.ndarray]) -> None:
    """A left-hand goal moving 3 cm forward over 30 frames: every frame succeeds and is clear."""
    robot, oracle, q0 = g1
    tracker = robot.tracker(supports=FEET, constraints=CONSTRAINTS, dt=0.01, q0=q0)
    hand = robot.link_pose(q0, "left_rubber_hand")[:3, 3]
    for i in range(30):
        sol = tracker.update([mikp.Target("left_rubber_hand", hand + [0.001 * i, 0.0, 0.0])])
        assert sol.success, i
        assert_clear(robot, oracle, sol.q)


def test_the_cli_keeps_the_tight_pairs_from_touching(g1: tuple[mikp.Robot, CoalCollision, np.ndarray], tmp_path) -> None:  # type: ignore[no-untyped-def]
    robot, oracle, q0 = g1
    (goal,) = hand_goals(robot, q0, 1, seed=4)
    (tmp_path / "q0.json").write_text(json.dumps(q0.tolist()))
    run = subprocess.run(
        [sys.executable, "-m", "mikp", "solve", "--urdf", str(robots_dir() / G1), "--q0", str(tmp_path / "q0.json"),
         "--support", "left_ankle_roll_link", "--support", "right_ankle_roll_link", "--stability", "0.01",
         "--self-collision", str(MARGIN), "--target", goal.link, *map(str, goal.goal[:3, 3])],
        capture_output=True, text=True, timeout=300,
    )
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout)
    assert out["success"]
    assert_clear(robot, oracle, np.array(out["q"]))
