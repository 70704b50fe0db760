"""The built-in NAO's collision model (capsules on Aldebaran's link lengths, B-Human's
sections): its shapes span the published links, its self-collision distances agree with coal
on the same shapes and with a hand computation, the zero posture is clear and an arm through
the torso is caught."""

from __future__ import annotations

import coal  # type: ignore[import-untyped]
import numpy as np
import pytest

import mikp

#: coal and mikp (parry) on the same shapes: separated pairs agree to GJK's tolerance (parry's
#: GJK stops up to 1.4e-5 m beyond the exact distance of two capsules: 180 pairs at 10 random
#: configurations against the hand computation below), penetration depths (EPA) to a looser one.
SEPARATED_TOL = 2e-5
PENETRATION_TOL = 2e-3


def coal_shapes(robot: mikp.Robot) -> dict[str, list[tuple[object, np.ndarray]]]:
    """coal's shape and pose in the link frame of every collision shape, by link."""
    out: dict[str, list[tuple[object, np.ndarray]]] = {}
    for g in robot.geometries("collision"):
        kind = g["type"]
        if kind == "box":
            shape = coal.Box(*np.asarray(g["size"], dtype=float))
        elif kind == "sphere":
            shape = coal.Sphere(float(g["radius"]))  # type: ignore[arg-type]
        elif kind == "capsule":
            shape = coal.Capsule(float(g["radius"]), float(g["length"]))  # type: ignore[arg-type]
        else:
            raise AssertionError(f"the NAO has no {kind}")
        out.setdefault(str(g["link"]), []).append((shape, np.asarray(g["origin"])))
    return out


def coal_distance(robot: mikp.Robot, shapes: dict[str, list[tuple[object, np.ndarray]]], q: np.ndarray, a: str, b: str) -> float:
    """coal's signed distance of links ``a`` and ``b`` at ``q`` (closest pair of shapes)."""
    fk = robot.fk(q)

    def placed(link: str) -> list[tuple[object, coal.Transform3s]]:
        out = []
        for shape, origin in shapes[link]:
            m = fk[link] @ origin
            out.append((shape, coal.Transform3s(m[:3, :3], m[:3, 3])))
        return out

    best = np.inf
    for s1, m1 in placed(a):
        for s2, m2 in placed(b):
            best = min(best, coal.distance(s1, m1, s2, m2, coal.DistanceRequest(), coal.DistanceResult()))
    return float(best)


def named(robot: mikp.Robot, **values: float) -> np.ndarray:
    q = np.zeros(robot.dof)
    for joint, v in values.items():
        q[robot.joint_names.index(joint)] = v
    return q


def segment_distance(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> float:
    """Distance of two segments by sampling one (ever finer around the best sample) and
    projecting on the other: a hand computation, independent of GJK."""
    d = q1 - q0
    lo, hi, best = 0.0, 1.0, np.inf
    for _ in range(4):
        t = np.linspace(lo, hi, 2001)
        p = p0 + t[:, None] * (p1 - p0)
        u = np.clip((p - q0) @ d / np.dot(d, d), 0.0, 1.0)
        dist = np.linalg.norm(p - (q0 + u[:, None] * d), axis=1)
        k = int(np.argmin(dist))
        best = min(best, float(dist[k]))
        step = (hi - lo) / 2000
        lo, hi = max(0.0, t[k] - step), min(1.0, t[k] + step)
    return best


def capsule_axis(robot: mikp.Robot, q: np.ndarray, link: str) -> tuple[np.ndarray, np.ndarray, float]:
    (g,) = [g for g in robot.geometries("collision") if g["link"] == link]
    assert g["type"] == "capsule"
    m = robot.fk(q)[link] @ np.asarray(g["origin"])
    half = m[:3, 2] * float(g["length"]) / 2  # type: ignore[arg-type]
    return m[:3, 3] - half, m[:3, 3] + half, float(g["radius"])  # type: ignore[arg-type]


def test_capsules_span_the_published_links() -> None:
    """At the zero posture each limb capsule runs between the joints Aldebaran's link lengths
    place (shoulder to elbow, elbow to wrist, wrist to hand point, hip to knee, knee to ankle),
    with the radius of half B-Human's box section."""
    nao = mikp.models.nao()
    q = np.zeros(nao.dof)
    fk = nao.fk(q)
    at = lambda link: fk[link][:3, 3]  # noqa: E731
    hand = lambda side: fk[f"{side}_wrist"][:3, :3] @ [0.05775, 0.0, -0.01231] + at(f"{side}_wrist")  # noqa: E731
    expected = {
        "LBicep": (at("LBicep"), at("LForeArm"), 0.025),
        "LForeArm": (at("LForeArm"), at("l_wrist"), 0.0235),
        "l_wrist": (at("l_wrist"), hand("l"), 0.025),
        "RThigh": (at("RThigh"), at("RTibia"), 0.035),
        "RTibia": (at("RTibia"), at("RAnklePitch"), 0.035),
    }
    # The published lengths themselves: upper arm 105 mm with the 15 mm elbow offset, thigh 100 mm.
    assert np.linalg.norm(at("LForeArm") - at("LBicep")) == pytest.approx(np.hypot(0.105, 0.015), abs=1e-12)
    assert np.linalg.norm(at("RTibia") - at("RThigh")) == pytest.approx(0.100, abs=1e-12)
    for link, (a, b, radius) in expected.items():
        p0, p1, r = capsule_axis(nao, q, link)
        assert r == radius
        assert {tuple(np.round(p0, 9)), tuple(np.round(p1, 9))} == {tuple(np.round(a, 9)), tuple(np.round(b, 9))}, link
    kinds = {g["link"]: g["type"] for g in nao.geometries("collision")}
    assert kinds["torso"] == "box" and kinds["Head"] == "sphere" and kinds["l_ankle"] == "box"


def test_zero_and_library_postures_are_collision_free() -> None:
    nao = mikp.models.nao()
    shapes = coal_shapes(nao)
    assert nao.collision_pairs, "the NAO has pairs to check"
    for name in ("zero", "stand", "stand_straight", "crouch", "arms_up", "arms_forward"):
        q = nao.postures[name]
        assert not nao.in_collision(q), name
        d = min(coal_distance(nao, shapes, q, a, b) for a, b in nao.collision_pairs)
        assert d > 0.0, (name, d)


def test_an_arm_through_the_torso_is_caught() -> None:
    """The right arm down, its forearm folded inwards (within the joint limits), puts the
    hand's capsule into the torso box: mikp and coal agree on the penetration."""
    nao = mikp.models.nao()
    q = named(nao, RShoulderPitch=2.0, RShoulderRoll=0.2, RElbowYaw=0.7, RElbowRoll=1.4)
    assert ("torso", "r_wrist") in nao.collision_pairs
    assert nao.in_collision(q)
    assert not nao.in_collision(named(nao, RShoulderPitch=2.0, RShoulderRoll=0.2, RElbowYaw=0.7))
    (record,) = [r for r in nao.distances(q) if (r.a, r.b) == ("torso", "r_wrist")]
    ref = coal_distance(nao, coal_shapes(nao), q, "torso", "r_wrist")
    assert ref < -0.05
    assert record.distance == pytest.approx(ref, abs=PENETRATION_TOL)


def test_capsule_pairs_agree_with_a_hand_computation() -> None:
    """Two capsules' distance is their axes' distance less the radii: every checked pair of
    capsules (limbs against limbs) at random configurations, against dense sampling of the
    two axes."""
    nao = mikp.models.nao()
    capsules = {g["link"] for g in nao.geometries("collision") if g["type"] == "capsule"}
    rng = np.random.default_rng(2)
    checked = 0
    for _ in range(10):
        q = rng.uniform(nao.lower, nao.upper)
        for r in nao.distances(q):
            if r.a in capsules and r.b in capsules:
                a0, a1, ra = capsule_axis(nao, q, r.a)
                b0, b1, rb = capsule_axis(nao, q, r.b)
                hand = segment_distance(a0, a1, b0, b1) - ra - rb
                assert r.distance == pytest.approx(hand, abs=SEPARATED_TOL), (r, hand)
                checked += 1
    assert checked > 100


def test_self_distances_agree_with_coal_over_random_configurations() -> None:
    nao = mikp.models.nao()
    shapes = coal_shapes(nao)
    rng = np.random.default_rng(3)
    hits = 0
    for _ in range(60):
        q = rng.uniform(nao.lower, nao.upper)
        records = nao.distances(q)
        assert [(r.a, r.b) for r in records] == nao.collision_pairs
        for r in records:
            ref = coal_distance(nao, shapes, q, r.a, r.b)
            hits += ref < 0
            assert r.distance == pytest.approx(ref, abs=SEPARATED_TOL if ref > 1e-3 else PENETRATION_TOL), (r, ref)
    assert hits > 0, "random configurations of the NAO collide now and then"


def test_solves_with_self_collision_are_clear_by_coal() -> None:
    """Hand targets pulled towards the chest and across it, solved with SelfCollision: every
    success keeps the margin by coal's check, and some targets need the constraint (their
    plain solution collides)."""
    nao = mikp.models.nao()
    shapes = coal_shapes(nao)
    rng = np.random.default_rng(4)
    q0 = nao.postures["arms_forward"]
    fk = nao.fk(q0)
    targets = []
    for k in range(40):
        hand, side = (("l_gripper", -1.0), ("r_gripper", 1.0))[k % 2]
        p = fk[hand][:3, 3] + [-0.14, 0.1 * side, -0.05] + rng.uniform(-0.03, 0.03, 3)
        targets.append(mikp.Target(hand, p))
    margin = 0.005
    sols = nao.solve_batch(targets, q0=q0, constraints=[mikp.SelfCollision(margin)], seed=1)
    plain = nao.solve_batch(targets, q0=q0, seed=1)
    successes = [s for s in sols if s.success]
    assert len(successes) >= 8, len(successes)
    for s in successes:
        d = min(coal_distance(nao, shapes, s.q, a, b) for a, b in nao.collision_pairs)
        assert d >= margin - SEPARATED_TOL, d
    assert any(nao.in_collision(s.q) for s in plain if s.success), "some plain solutions collide"


@pytest.mark.parametrize("kind", ["capsules", "spheres"])
def test_simplified_shapes_never_report_more_clearance(kind: str) -> None:
    """Bounding capsules or spheres hold the exact shapes: every pair both models check is
    no farther apart with them (to GJK's tolerance), and the exact collisions are all caught."""
    nao = mikp.models.nao()
    simple = nao.simplified_collision(kind)
    assert {g["type"] for g in simple.geometries("collision")} <= {"capsule", "sphere"}
    rng = np.random.default_rng(6)
    looser = 0
    for _ in range(40):
        q = rng.uniform(nao.lower, nao.upper)
        exact = {(r.a, r.b): r.distance for r in nao.distances(q)}
        for r in simple.distances(q):
            if (r.a, r.b) in exact:
                assert r.distance <= exact[(r.a, r.b)] + PENETRATION_TOL * (exact[(r.a, r.b)] < 0) + SEPARATED_TOL
                looser += r.distance < exact[(r.a, r.b)] - 1e-3
    assert looser > 0, "the torso box and the feet are not capsules: some pairs lose clearance"


def test_simplified_collision_rejects_unknown_kinds() -> None:
    with pytest.raises(ValueError, match="capsules"):
        mikp.models.nao().simplified_collision("boxes")  # type: ignore[arg-type]


def test_standing_on_the_floor_exempts_the_feet_fixed_to_the_soles() -> None:
    """The soles are shapeless frames fixed to the feet, whose boxes touch the floor: with both
    soles as supports the feet are not checked against the floor, the rest of the body is (a
    target at the floor is out of reach with a 5 cm floor margin, reachable without)."""
    nao = mikp.models.nao()
    q0 = nao.postures["stand"]
    feet = [mikp.Support("l_sole"), mikp.Support("r_sole")]
    floor_z = nao.link_pose(q0, "l_sole")[2, 3]
    floor = mikp.Obstacle.half_space([0.0, 0.0, 1.0], floor_z, name="floor")
    hand = nao.link_pose(q0, "r_gripper")[:3, 3]
    reachable = mikp.Target("r_gripper", hand + [0.02, 0.0, 0.02])
    sol = nao.solve([reachable], supports=feet, q0=q0, constraints=[mikp.Collision(floor, 0.01)])
    assert sol.success and sol.min_distance is not None and sol.min_distance >= 0.01 - 1e-9
    low = mikp.Target("r_gripper", [hand[0] + 0.05, hand[1], floor_z + 0.02])
    assert not nao.solve([low], supports=feet, q0=q0, constraints=[mikp.Collision(floor, 0.05)]).success
