"""Static equilibrium with friction (Bretl-Lall, beyond the seed): the region of
``Robot.support_region(model="friction")`` and ``Stability(model="friction")`` re-checked by an
independent LP (scipy's HiGHS) over many-sided linearised friction cones.

The oracle's cones bracket mikp's: the pyramid circumscribed about the exact cone (16 sides,
``mu / cos(pi / 16)``) contains every inscribed pyramid, the one inscribed at a quarter-edge phase
and shrunk by ``cos(pi / sides)`` lies inside mikp's ``sides``-edged pyramid whatever its phase.
So a CoM inside mikp's region by more than ``TOL`` must balance under the outer cones, and one
outside it by more than ``TOL`` must not balance under the inner ones.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import hull, signed_distance
from scipy.optimize import linprog

import mikp
from mikp import demos

OUTER = 16  # sides of the oracle's circumscribed pyramid
TOL = 1e-6  # [m] band about the region's boundary where the bracketing cones may disagree
ONE_LINK = '<robot name="one"><link name="body"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>'


def tangents(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a = np.eye(3)[int(np.argmin(np.abs(n)))]
    t1 = a - n * (a @ n)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def balances(points: np.ndarray, normals: np.ndarray, mus: np.ndarray, com: np.ndarray, sides: int, scale: float, phase: float) -> bool:
    """Whether forces in the ``sides``-edged pyramids of friction ``scale * mu`` hold a unit
    weight (gravity -z) at CoM ``com`` (x, y): an LP feasibility problem for HiGHS."""
    cols = []
    c3 = np.array([com[0], com[1], 0.0])
    for p, n, mu in zip(points, normals, mus, strict=True):
        n = n / np.linalg.norm(n)
        t1, t2 = tangents(n)
        for k in range(sides):
            a = 2 * np.pi * (k + phase) / sides
            e = n + scale * mu * (np.cos(a) * t1 + np.sin(a) * t2)
            cols.append(np.concatenate([e, np.cross(p - c3, e)]))
    a_eq = np.array(cols).T
    b_eq = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    res = linprog(np.zeros(a_eq.shape[1]), A_eq=a_eq, b_eq=b_eq, bounds=(0, None), method="highs-ds")
    return bool(res.status == 0)


def random_contacts(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    k = int(rng.integers(2, 5))
    points = rng.uniform([-0.5, -0.5, 0.0], [0.5, 0.5, 1.2], size=(k, 3))
    normals = []
    for _ in range(k):
        if rng.random() < 0.2:  # a vertical wall
            a = rng.uniform(0, 2 * np.pi)
            normals.append([np.cos(a), np.sin(a), 0.0])
        else:  # within 60 degrees of vertical
            tilt, a = np.arccos(rng.uniform(0.5, 1.0)), rng.uniform(0, 2 * np.pi)
            normals.append([np.sin(tilt) * np.cos(a), np.sin(tilt) * np.sin(a), np.cos(tilt)])
    return points, np.array(normals), rng.uniform(0.2, 1.5, size=k)


def region(robot: mikp.Robot, points: np.ndarray, normals: np.ndarray, mus: np.ndarray, sides: int) -> np.ndarray:
    supports = [mikp.Support("body", contacts=[p], normals=n, mu=float(m)) for p, n, m in zip(points, normals, mus, strict=True)]
    return robot.support_region(np.zeros(0), supports, model="friction", sides=sides)


@pytest.fixture(scope="module")
def body() -> mikp.Robot:
    return mikp.Robot.from_urdf_string(ONE_LINK)


def test_membership_agrees_with_an_independent_lp_on_1000_random_contact_sets(body: mikp.Robot) -> None:
    rng = np.random.default_rng(18)
    checked = {"in": 0, "out": 0, "empty": 0}
    for _ in range(1000):
        points, normals, mus = random_contacts(rng)
        sides = int(rng.choice([4, 8, 16]))
        try:
            vs = region(body, points, normals, mus, sides)
        except ValueError as e:
            assert "no static equilibrium" in str(e)
            # Empty: the inner cones hold the weight nowhere (tried over the contacts' spread).
            spread = rng.uniform(points[:, :2].min(axis=0) - 0.5, points[:, :2].max(axis=0) + 0.5, size=(2, 2))
            assert not any(balances(points, normals, mus, c, sides, np.cos(np.pi / sides), 0.25) for c in spread)
            checked["empty"] += 1
            continue
        h = hull(vs)
        clipped = np.abs(vs - points[:, :2].mean(axis=0)).max() > 9.9  # unbounded, clipped at 10 m
        lo, hi = vs.min(axis=0) - 0.2, vs.max(axis=0) + 0.2
        for com in rng.uniform(lo, hi, size=(1, 2)):
            d = signed_distance(h, com) if len(h) >= 3 else -np.min(np.linalg.norm(vs - com, axis=1))
            if d > TOL:
                assert balances(points, normals, mus, com, OUTER, 1 / np.cos(np.pi / OUTER), 0.0), (points, normals, mus, com, d)
                checked["in"] += 1
            elif d < -TOL and not clipped:
                assert not balances(points, normals, mus, com, sides, np.cos(np.pi / sides), 0.25), (points, normals, mus, com, d)
                checked["out"] += 1
    assert min(checked.values()) > 20, checked


@pytest.mark.parametrize("mu", [10.0, 0.3])
def test_coplanar_horizontal_contacts_give_the_projected_hull(body: mikp.Robot, mu: float) -> None:
    pts = np.array([[0.0, 0.0, 0.1], [0.3, 0.05, 0.1], [0.25, 0.2, 0.1], [-0.05, 0.15, 0.1], [0.1, 0.1, 0.1]])
    supports = [mikp.Support("body", contacts=pts, mu=mu)]
    projected = body.support_region(np.zeros(0), supports)
    friction = body.support_region(np.zeros(0), supports, model="friction")
    assert len(friction) == len(projected) == 4
    for v in friction:
        assert np.min(np.linalg.norm(projected - v, axis=1)) < 1e-6


def test_a_hand_on_a_wall_widens_the_region_and_bad_friction_input_is_refused(body: mikp.Robot) -> None:
    feet = np.array([[x, y, 0.0] for x in (-0.1, 0.1) for y in (-0.15, 0.15)])
    floor = mikp.Support("body", contacts=feet)
    wall = mikp.Support("body", contacts=[[0.7, 0.0, 1.0]], normals=[-1.0, 0.0, 0.0])
    alone = body.support_region(np.zeros(0), [floor], model="friction")
    both = body.support_region(np.zeros(0), [floor, wall], model="friction", mu=0.8)
    assert alone[:, 0].max() == pytest.approx(0.1, abs=1e-9)
    assert both[:, 0].max() > 0.2
    with pytest.raises(ValueError, match="mu"):
        mikp.Support("body", contacts=feet, mu=-0.1)
    with pytest.raises(ValueError, match="normals"):
        mikp.Support("body", contacts=feet, normals=np.ones((3, 3)))
    with pytest.raises(ValueError, match="normals"):
        mikp.Support("body", contacts=feet, normals=[0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="must be finite"):
        mikp.Support("body", contacts=feet, normals=[np.nan, 0.0, 1.0])
    with pytest.raises(ValueError, match="model"):
        mikp.Stability(model="zmp")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="sides"):
        mikp.Stability(model="friction", sides=2)
    with pytest.raises(ValueError, match="no static equilibrium"):
        body.support_region(np.zeros(0), [mikp.Support("body", contacts=[[0, 0, 0]], normals=[0, 0, -1])], model="friction")


def test_no_friction_solve_reported_successful_fails_the_independent_lp(nao: mikp.Robot) -> None:
    """The NAO reaches forward and rests its right hand on a table (a third support with an upward
    normal): every success under the friction model balances under the oracle's cones at its CoM."""
    q0 = nao.postures["stand"]
    feet = [mikp.Support("l_sole"), mikp.Support("r_sole")]
    hand = nao.link_pose(q0, "r_gripper")[:3, 3]
    successes = 0
    for dx in (0.05, 0.1, 0.15, 0.2):
        target = [mikp.Target("r_gripper", hand + np.array([dx, 0.0, -0.05]))]
        sol = nao.solve(target, supports=feet, q0=q0, constraints=[mikp.Stability(0.005, model="friction", mu=0.6)])
        if not sol.success:
            continue
        successes += 1
        poses = nao.fk(sol.q, base_pose=sol.base_pose)
        pts = np.vstack([nao.contact_points(s) @ poses[s][:3, :3].T + poses[s][:3, 3] for s in ("l_sole", "r_sole")])
        normals = np.vstack([np.tile(poses[s][:3, 2], (len(nao.contact_points(s)), 1)) for s in ("l_sole", "r_sole")])
        com = nao.com(sol.q, base_pose=sol.base_pose)[:2]
        assert balances(pts, normals, np.full(len(pts), 0.6), com, OUTER, 1 / np.cos(np.pi / OUTER), 0.0)
        assert sol.stable and sol.margin >= 0.005 - 1e-6
    assert successes >= 1


def test_leaning_on_a_wall_reaches_further_and_the_lp_agrees(nao: mikp.Robot) -> None:
    """The lean-on-wall demo: the right hand goes further forward with the left hand pressing on
    a wall. At that answer the oracle finds forces holding the robot with the wall (outer cones)
    and the CoM outside the feet's own region (their hull: flat feet), so the wall is what
    holds it; the feet and the hand on the wall have not moved."""
    lean = demos.lean_on_wall(nao)
    assert lean.wall_reach >= lean.feet_reach + 0.05, (lean.feet_reach, lean.wall_reach)
    sol, mu = lean.wall_solution, lean.stability.mu
    assert sol.success and sol.stable and sol.margin >= lean.stability.margin - 1e-6
    poses = nao.fk(sol.q, base_pose=sol.base_pose)
    stand = nao.fk(nao.postures["stand"])
    for foot in ("l_sole", "r_sole"):
        assert np.allclose(poses[foot], stand[foot], atol=1e-6)
    assert np.allclose(poses["l_gripper"][:3, 3], demos.WALL_POINT, atol=1e-6)
    assert np.allclose(poses["r_gripper"][:3, 3], [lean.wall_reach, -0.10, demos.REACH_HEIGHT], atol=1e-4)
    feet = np.vstack([nao.contact_points(s) @ poses[s][:3, :3].T + poses[s][:3, 3] for s in ("l_sole", "r_sole")])
    points = np.vstack([feet, demos.WALL_POINT])
    normals = np.vstack([np.tile([0.0, 0.0, 1.0], (len(feet), 1)), demos.WALL_NORMAL])
    com = nao.com(sol.q, base_pose=sol.base_pose)[:2]
    assert balances(points, normals, np.full(len(points), mu), com, OUTER, 1 / np.cos(np.pi / OUTER), 0.0)
    assert signed_distance(hull(feet[:, :2]), com) < -0.01, "the feet alone would not hold it"


def _holds(nao: mikp.Robot, q: np.ndarray, base: np.ndarray, mu: float) -> bool:
    """The LP oracle at the CoM of ``(q, base)`` with the lean-on-wall contacts where they are
    at that posture (the soles' outlines, normal their z; the left hand's origin, normal -x)."""
    poses = nao.fk(q, base_pose=base)
    feet = [nao.contact_points(s) @ poses[s][:3, :3].T + poses[s][:3, 3] for s in ("l_sole", "r_sole")]
    normals = [np.tile(poses[s][:3, 2], (len(f), 1)) for s, f in zip(("l_sole", "r_sole"), feet)]
    points = np.vstack([*feet, poses["l_gripper"][:3, 3]])
    normals_all = np.vstack([*normals, demos.WALL_NORMAL])
    return balances(points, normals_all, np.full(len(points), mu), nao.com(q, base_pose=base)[:2], OUTER, 1 / np.cos(np.pi / OUTER), 0.0)


def test_every_entry_point_keeps_the_friction_model(nao: mikp.Robot) -> None:
    """solve_batch, plan (dense samples of the whole motion) and the tracker, leaning on the wall
    under the friction model: every answer they call successful, and every instant of the plan,
    holds by the LP oracle, and the hand on the wall stays there."""
    lean = demos.lean_on_wall(nao)
    supports, mu, q0, base = lean.feet + [lean.wall], lean.stability.mu, lean.q_wall, lean.base_wall
    goals = [[mikp.Target("r_gripper", [x, -0.10, demos.REACH_HEIGHT])] for x in np.linspace(0.30, lean.wall_reach, 4)]
    batch = nao.solve_batch(goals, supports=supports, q0=q0, base_pose=base, constraints=[lean.stability])
    assert all(s.success for s in batch)
    for s in batch:
        assert s.stable and _holds(nao, s.q, s.base_pose, mu)
    # the plan stops short of the furthest goal, which is solved at its margin's edge (0.0055 m
    # for 0.005 asked) and leaves no room to certify the motion into it
    nearer = [mikp.Target("r_gripper", [lean.wall_reach - 0.02, -0.10, demos.REACH_HEIGHT])]
    plan = nao.plan(q0, [mikp.Step(nearer, supports)], base_pose=base, constraints=[lean.stability])
    assert plan.success
    qs, bases = plan.dense(60)
    for q, b in zip(qs, bases):
        assert _holds(nao, q, b, mu)
        assert np.allclose(nao.link_pose(q, "l_gripper", base_pose=b)[:3, 3], demos.WALL_POINT, atol=1e-3)
    tracker = nao.tracker(supports=supports, constraints=[lean.stability], q0=q0, base_pose=base, dt=0.01)
    reached = False
    for _ in range(100):
        sol = tracker.update(goals[0])
        assert sol.stable and _holds(nao, sol.q, sol.base_pose, mu)
        reached |= sol.success
    assert reached, "the tracker got to the goal within a second"
