"""Collision geometry and distances checked against Pinocchio + coal on real robots, and the
collision constraints checked by coal over many random solves."""

from __future__ import annotations

import pickle

import warnings

import numpy as np
import pytest

import mikp
from coal_check import CoalCollision, coal_obstacle
from conftest import robots_dir

#: example-robot-data robots: (URDF, SRDF or None).
ROBOTS = {
    "panda": ("panda_description/urdf/panda.urdf", "panda_description/srdf/panda.srdf"),
    "talos": ("talos_data/robots/talos_reduced.urdf", "talos_data/srdf/talos.srdf"),
    "g1": ("g1_description/urdf/g1_29dof_rev_1_0.urdf", None),
}

#: Agreement of mikp's and coal's distances on the same convex shapes [m]: both run GJK
#: (separated pairs agree to its tolerance) and EPA for penetration depths, whose polytope
#: expansions stop at different points.
SEPARATED_TOL = 1e-5
PENETRATION_TOL = 2e-3


def load(name: str) -> tuple[mikp.Robot, CoalCollision]:
    urdf, srdf = ROBOTS[name]
    d = robots_dir()
    with warnings.catch_warnings():  # talos.srdf's half_sitting names the free flyer mikp does not have
        warnings.simplefilter("ignore", mikp.ModelWarning)
        robot = mikp.Robot.from_urdf(d / urdf, srdf=d / srdf if srdf else None)
    # package://example-robot-data/... resolves under the directory holding example-robot-data.
    return robot, CoalCollision(robot, d / urdf, d.parent.parent)


def random_q(robot: mikp.Robot, rng: np.random.Generator) -> np.ndarray:
    lo, hi = np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi)
    return np.asarray(rng.uniform(lo, hi))


@pytest.mark.parametrize("name", list(ROBOTS))
def test_self_distances_agree_with_coal(name: str) -> None:
    robot, oracle = load(name)
    assert robot.collision_pairs, "every robot here has pairs to check"
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(20):
        q = random_q(robot, rng)
        oracle.place(q)
        records = robot.distances(q)
        assert [(r.a, r.b) for r in records] == robot.collision_pairs
        for r in records:
            ref = oracle.link_distance(r.a, r.b)
            tol = SEPARATED_TOL if ref > 1e-3 else PENETRATION_TOL
            assert r.distance == pytest.approx(ref, abs=tol), (r, ref)
            worst = max(worst, abs(r.distance - ref)) if ref > 1e-3 else worst
            if r.distance > 1e-3:  # the witness points are the closest points
                assert np.linalg.norm(r.point_b - r.point_a) == pytest.approx(r.distance, abs=1e-9)
    assert worst < SEPARATED_TOL


def test_obstacle_distances_agree_with_coal() -> None:
    robot, oracle = load("panda")
    pose = np.eye(4)
    pose[:3, :3] = np.array([[0.0, -1.0, 0.0], [0.6, 0.0, -0.8], [0.8, 0.0, 0.6]])
    pose[:3, 3] = [0.4, 0.1, 0.5]
    specs = [
        ("box", dict(size=[0.3, 0.2, 0.1])),
        ("sphere", dict(radius=0.12)),
        ("capsule", dict(radius=0.05, length=0.3)),
        ("cylinder", dict(radius=0.07, length=0.25)),
    ]
    obstacles = [getattr(mikp.Obstacle, k)(**p, pose=pose, name=k) for k, p in specs]
    obstacles.append(mikp.Obstacle.half_space([0.0, 0.3, 1.0], 0.2, name="floor"))
    refs = [coal_obstacle(k, pose, **p) for k, p in specs]
    refs.append(coal_obstacle("half_space", np.eye(4), normal=np.array([0.0, 0.3, 1.0]) / np.hypot(0.3, 1.0), offset=0.2))
    rng = np.random.default_rng(2)
    checked = 0
    for _ in range(20):
        q = random_q(robot, rng)
        oracle.place(q)
        for r in robot.distances(q, obstacles=obstacles):
            if r.b not in {o.name for o in obstacles}:
                continue
            shape, placement = refs[[o.name for o in obstacles].index(r.b)]
            ref = oracle.obstacle_distance(r.a, shape, placement)
            assert r.distance == pytest.approx(ref, abs=SEPARATED_TOL if ref > 1e-3 else PENETRATION_TOL), (r, ref)
            checked += 1
    assert checked == 20 * len(obstacles) * len(oracle.by_link), "every link with a shape against every obstacle"


def test_in_collision_and_margin() -> None:
    robot, oracle = load("panda")
    q = robot.neutral()
    d = min(r.distance for r in robot.distances(q))
    assert not robot.in_collision(q) if d > 0 else robot.in_collision(q)
    assert robot.in_collision(q, margin=d + 1e-6) and not robot.in_collision(q, margin=d - 1e-6)
    ball = mikp.Obstacle.sphere(0.05, pose=robot.link_pose(q, "panda_hand"))
    assert robot.in_collision(q, obstacles=[ball])


def test_pairs_skip_adjacent_and_srdf_disabled() -> None:
    robot, _ = load("talos")
    disabled = {tuple(sorted(p)) for p in robot.disabled_collisions}
    pairs = {tuple(sorted(p)) for p in robot.collision_pairs}
    assert not pairs & disabled
    assert ("torso_1_link", "torso_2_link") not in pairs  # adjacent


def test_pairs_sampled_without_srdf_are_deterministic() -> None:
    urdf, _ = ROBOTS["g1"]
    a = mikp.Robot.from_urdf(robots_dir() / urdf).collision_pairs
    b = mikp.Robot.from_urdf(robots_dir() / urdf).collision_pairs
    assert a == b and 0 < len(a)


@pytest.mark.parametrize("bad", [dict(size=[0.1, 0.0, 0.1]), dict(size=[0.1, np.nan, 0.1])])
def test_bad_obstacles_are_value_errors(bad: dict[str, list[float]]) -> None:
    with pytest.raises(ValueError, match="size"):
        mikp.Obstacle.box(**bad)
    with pytest.raises(ValueError, match="normal"):
        mikp.Obstacle.half_space([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="vertices"):
        mikp.Obstacle.convex(np.eye(3))
    with pytest.raises(ValueError, match="vertices"):
        mikp.Obstacle.convex([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]])  # flat


def _table_scene() -> tuple[list[mikp.Obstacle], list[tuple[object, object, bool]]]:
    """A table and a shelf post in front of the Panda, and the floor 2 cm below its base (a
    fixed base is no support: a floor through it would be a collision): mikp's and coal's."""
    boxes = [("table", [0.6, 1.2, 0.04], [0.6, 0.0, 0.25]), ("post", [0.1, 0.1, 1.2], [0.45, 0.45, 0.6])]
    obstacles, refs = [], []
    for name, size, centre in boxes:
        pose = np.eye(4)
        pose[:3, 3] = centre
        obstacles.append(mikp.Obstacle.box(size, pose=pose, name=name))
        refs.append((*coal_obstacle("box", pose, size=size), False))
    obstacles.append(mikp.Obstacle.half_space([0.0, 0.0, 1.0], -0.02, name="floor"))
    refs.append((*coal_obstacle("half_space", np.eye(4), normal=[0.0, 0.0, 1.0], offset=-0.02), True))
    return obstacles, refs


def _free_configuration(robot: mikp.Robot, rng: np.random.Generator, obstacles: list[mikp.Obstacle]) -> np.ndarray:
    while True:
        q = random_q(robot, rng)
        if not robot.in_collision(q, obstacles=obstacles, margin=0.015):
            return q


def test_arm_among_obstacles_never_succeeds_in_collision() -> None:
    """1000 random reachable collision-free hand poses around a table and a post: every
    success keeps 1 cm from the obstacles, the floor and itself by coal's check."""
    robot, oracle = load("panda")
    obstacles, refs = _table_scene()
    margin = 0.01
    cons = [mikp.SelfCollision(margin), mikp.Collision(obstacles, margin)]
    rng = np.random.default_rng(3)
    targets = [mikp.Target("panda_hand", robot.link_pose(_free_configuration(robot, rng, obstacles), "panda_hand")) for _ in range(1000)]
    sols = robot.solve_batch(targets, constraints=cons, restarts=10, seed=1)
    successes = [s for s in sols if s.success]
    assert len(successes) >= 900, f"{len(successes)} of 1000"
    for s in successes:
        assert s.min_distance is not None and s.min_distance >= margin - 1e-6
        d = oracle.min_distance(s.q, robot.collision_pairs, refs)
        assert d >= margin - SEPARATED_TOL, (d, s.min_distance)
    # The same problems one at a time give the same answers.
    for t, s in zip(targets[:20], sols[:20]):
        assert robot.solve(t, constraints=cons, restarts=10, seed=1).success == s.success


def test_an_answer_found_without_the_collision_rows_counts_only_when_clear() -> None:
    """A start first descends without its collision rows and keeps that answer only if the
    fresh check finds it clear; otherwise it goes on from there with every row. On goals whose
    answer from the same single start without the constraints passes through the table, the
    post or the arm itself, every success keeps the margin by coal's check, and the second pass
    turns most of them into successes (21 of these 30 when written)."""
    robot, oracle = load("panda")
    obstacles, refs = _table_scene()
    margin = 0.01
    cons = [mikp.SelfCollision(margin), mikp.Collision(obstacles, margin)]
    rng = np.random.default_rng(5)
    goals = []
    while len(goals) < 30:
        goal = mikp.Target("panda_hand", robot.link_pose(_free_configuration(robot, rng, obstacles), "panda_hand"))
        plain = robot.solve(goal, restarts=0)
        if plain.success and robot.in_collision(plain.q, obstacles=obstacles, margin=margin):
            goals.append(goal)
    sols = [robot.solve(goal, constraints=cons, restarts=0) for goal in goals]
    for s in sols:
        if s.success:
            assert oracle.min_distance(s.q, robot.collision_pairs, refs) >= margin - SEPARATED_TOL
    assert sum(s.success for s in sols) >= 15


def test_target_inside_an_obstacle_fails_without_error() -> None:
    robot, _ = load("panda")
    obstacles, _ = _table_scene()
    inside = np.eye(4)
    inside[:3, 3] = [0.6, 0.0, 0.25]  # the table's centre
    sol = robot.solve(mikp.Target("panda_hand", inside, mask="position"), constraints=mikp.Collision(obstacles), restarts=5)
    assert not sol.success
    assert sol.min_distance is not None
    # Without the obstacle the target is reachable: the obstacle is what fails it.
    assert robot.solve(mikp.Target("panda_hand", inside, mask="position"), restarts=5).success


SOLE = [[0.1, 0.05, 0.0], [0.1, -0.05, 0.0], [-0.1, 0.05, 0.0], [-0.1, -0.05, 0.0]]


def test_humanoid_on_both_feet_never_succeeds_in_self_collision() -> None:
    """Talos on both feet from half-sitting, CoM 1 cm inside the polygon, 1 cm self-collision
    margin, 1000 random hand targets (either hand), one start each: no success is closer than
    the margin by coal's check, and every success is stable."""
    robot, oracle = load("talos")
    q0 = robot.postures["half_sitting"]
    supports = [mikp.Support("left_sole_link", contacts=SOLE), mikp.Support("right_sole_link", contacts=SOLE)]
    margin = 0.01
    cons = [mikp.Stability(0.01), mikp.SelfCollision(margin)]
    rng = np.random.default_rng(4)
    targets = []
    for k in range(1000):
        hand = ("arm_left_7_link", "arm_right_7_link")[k % 2]
        p = robot.link_pose(q0, hand)
        p[:3, 3] += rng.uniform(-0.3, 0.3, 3)
        targets.append(mikp.Target(hand, p, mask="position"))
    # One start each: a restart's only use here would be a few more successes, and the failures
    # (out-of-reach targets, a tenth of them) are what cost: with restarts=2 each ran three full
    # starts and their repairs, 2.4x the CPU time of the whole batch (docs/benchmarks.md).
    sols = robot.solve_batch(targets, supports=supports, q0=q0, constraints=cons, seed=2)
    successes = [s for s in sols if s.success]
    assert len(successes) >= 700, f"{len(successes)} of 1000"
    for s in successes:
        assert s.margin is not None and s.margin >= 0.01 - 1e-6
        assert s.min_distance is not None and s.min_distance >= margin - 1e-6
        d = oracle.min_distance(s.q, robot.collision_pairs)
        assert d >= margin - SEPARATED_TOL, (d, s.min_distance)


def test_plan_goes_around_a_ball_its_straight_motion_would_cross() -> None:
    """A ball put on link 5's path halfway through a plain plan: the plan with the ball goes
    around it (more via points), and coal's check of 1000 samples of the motion finds it clear
    of the ball and of itself, as the certificate promised, while the plain motion hits it."""
    robot, oracle = load("panda")
    rng = np.random.default_rng(5)
    for _ in range(40):
        qa, qb = random_q(robot, rng), random_q(robot, rng)
        if robot.in_collision(qa, margin=0.03) or robot.in_collision(qb, margin=0.03):
            continue
        step = [mikp.Step([mikp.Target("panda_hand", robot.link_pose(qb, "panda_hand"), mask="position")])]
        plain = robot.plan(qa, step, constraints=[mikp.SelfCollision(0.01)], max_deviation=0.05)
        if not plain.success:
            continue
        qs, _ = plain.dense(201)
        centre = robot.link_pose(qs[100], "panda_link5")
        ball = mikp.Obstacle.sphere(0.05, pose=centre, name="ball")
        if robot.in_collision(qs[0], obstacles=ball, margin=0.03) or robot.in_collision(qs[-1], obstacles=ball, margin=0.03):
            continue
        plan = robot.plan(qa, step, constraints=[mikp.SelfCollision(0.01), mikp.Collision(ball, 0.02)], max_deviation=0.05)
        if not plan.success:
            continue  # not every scene has a way around within the via point budget
        reference = [(*coal_obstacle("sphere", centre, radius=0.05), False)]
        assert oracle.min_distance(qs[100], obstacles=reference) < 0, "the plain motion crosses the ball"
        dense, _ = plan.dense(1000)
        clear = min(oracle.min_distance(q, robot.collision_pairs, reference) for q in dense)
        assert clear > 0, clear
        assert plan.metrics["min_distance"] is not None and plan.metrics["min_distance"] > 0
        assert len(plan.waypoints) > 2
        return
    pytest.fail("no scene of the 40 was planned around its ball")


def test_sole_contacts_come_from_the_meshes_fixed_to_the_sole_frames() -> None:
    """Talos's sole frames have no shape; their support polygon is the outline of the lowest
    vertices (within 5 mm) of the ankle links' collision meshes, read here with trimesh."""
    import trimesh

    robot, _ = load("talos")
    q = robot.neutral()
    feet = [mikp.Support("left_sole_link"), mikp.Support("right_sole_link")]
    hull = robot.support_polygon(q, feet)
    lowest = []
    for ankle in ("leg_left_6_link", "leg_right_6_link"):
        (geometry,) = [g for g in robot.geometries("collision") if g["link"] == ankle]
        mesh = trimesh.load_mesh(robots_dir().parent.parent / str(geometry["filename"]).removeprefix("package://"))
        pose = robot.link_pose(q, ankle) @ np.asarray(geometry["origin"])
        local = mesh.vertices * np.asarray(geometry["scale"])  # the right foot is the left one mirrored
        world = local @ pose[:3, :3].T + pose[:3, 3]
        lowest.append(world[world[:, 2] <= world[:, 2].min() + 0.005])
    points = np.vstack(lowest)[:, :2]
    assert hull[:, 0].min() == pytest.approx(points[:, 0].min(), abs=1e-9)
    assert hull[:, 0].max() == pytest.approx(points[:, 0].max(), abs=1e-9)
    assert hull[:, 1].min() == pytest.approx(points[:, 1].min(), abs=1e-9)
    assert hull[:, 1].max() == pytest.approx(points[:, 1].max(), abs=1e-9)


def test_decomposed_meshes_lie_between_the_mesh_and_its_hull() -> None:
    """The Panda's meshes split into convex parts (coarse, for speed): every separated pair's
    distance is at most coal's distance between the real meshes (the parts hold the mesh
    surface) and at least the hulls' distance (the parts lie in the hull)."""
    robot, _ = load("panda")
    urdf, _ = ROBOTS["panda"]
    meshes = CoalCollision(robot, robots_dir() / urdf, robots_dir().parent.parent, hulls=False)
    parts = robot.decomposed_collision(max_parts=4, resolution=16)
    assert parts.collision_pairs == robot.collision_pairs  # the SRDF's pairs
    rng = np.random.default_rng(6)
    compared = 0
    for _ in range(5):
        q = random_q(robot, rng)
        meshes.place(q)
        hull = {(r.a, r.b): r.distance for r in robot.distances(q)}
        for r in parts.distances(q):
            mesh = meshes.link_distance(r.a, r.b)
            if mesh > 1e-3:
                assert hull[r.a, r.b] - SEPARATED_TOL <= r.distance <= mesh + SEPARATED_TOL, (r, hull[r.a, r.b], mesh)
                compared += 1
    assert compared > 50
    # a decomposed robot pickles as the calls that made it (Ray workers get the same parts)
    again = pickle.loads(pickle.dumps(parts))
    q = random_q(robot, rng)
    assert [(r.a, r.b, r.distance) for r in again.distances(q)] == [(r.a, r.b, r.distance) for r in parts.distances(q)]


def test_decomposition_needs_a_urdf_file_and_a_sane_grid() -> None:
    with pytest.raises(ValueError, match="URDF file"):
        mikp.Robot.from_urdf_string("<robot name='r'><link name='a'/></robot>").decomposed_collision()
    robot, _ = load("panda")
    with pytest.raises(ValueError, match="resolution"):
        robot.decomposed_collision(resolution=4)
    with pytest.raises(ValueError, match="max_parts"):
        robot.decomposed_collision(max_parts=0)
