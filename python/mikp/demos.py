"""The seed's chapter 8 experiments on the built-in NAO, as data the CLI, the docs and the tests
share: each demo is a problem (start posture, targets, supports) solved by every method with
and without the stability constraint.

>>> import mikp
>>> from mikp import demos
>>> nao = mikp.models.nao()
>>> demo = demos.DEMOS["stand-to-sit"](nao)
>>> rows = demos.run(nao, demo, methods=["auto"])
>>> [(r.method, r.stability, r.success) for r in rows]
[('auto', False, True), ('auto', True, True)]
>>> rows[1].margin >= demo.margin - 1e-6
True
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

import mikp

_FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Demo:
    """A posture problem of the seed's chapter 8: reach ``targets`` from ``q0`` while
    ``supports`` stay put; with stability, keep the GCoM ``margin`` [m] inside the polygon."""

    name: str
    title: str
    q0: _FloatArray
    targets: list[mikp.Target]
    supports: list[mikp.Support]
    margin: float = 0.01


def _moved(robot: mikp.Robot, name: str, title: str, q0: _FloatArray, link: str, shift: list[float]) -> Demo:
    """Both feet planted, the origin of ``link`` moved by ``shift`` [m] from where it is at
    ``q0`` (a position target)."""
    start = robot.link_pose(q0, link)[:3, 3]
    feet = [mikp.Support("l_sole"), mikp.Support("r_sole")]
    return Demo(name, title, q0, [mikp.Target(link, start + np.array(shift))], feet)


def raise_hand(robot: mikp.Robot) -> Demo:
    """Seed 8.1: both feet planted, the right hand raised 8 cm and drawn back 5 cm from the
    neutral posture (a position target on ``r_gripper``)."""
    title = "seed 8.1: both feet planted, right hand raised 8 cm and drawn back 5 cm"
    return _moved(robot, "raise-hand", title, robot.neutral(), "r_gripper", [-0.05, 0.0, 0.08])


def stand_to_sit(robot: mikp.Robot) -> Demo:
    """Seed 8.2: from standing, the torso lowered 5 cm and moved back 9 cm towards a seat, feet
    planted (without stability the robot tips backwards)."""
    title = "seed 8.2: torso lowered 5 cm and moved back 9 cm, feet planted"
    return _moved(robot, "stand-to-sit", title, robot.postures["stand"], "torso", [-0.09, 0.0, -0.05])


def reach(robot: mikp.Robot) -> Demo:
    """A far reach: from standing, the right hand 20 cm forward and 10 cm down, feet planted
    (without stability the GCoM leaves the polygon)."""
    title = "far reach: right hand 20 cm forward and 10 cm down, feet planted"
    return _moved(robot, "reach", title, robot.postures["stand"], "r_gripper", [0.20, 0.0, -0.10])


def _joints(robot: mikp.Robot, q: _FloatArray, **values: float) -> _FloatArray:
    """``q`` with the named joints set."""
    q = np.array(q, dtype=float)
    for name, v in values.items():
        q[robot.joint_names.index(name)] = v
    return q


def seed_raise_hand(robot: mikp.Robot) -> Demo:
    """Seed 8.1 as the seed ran it: from both hands along the body (the neutral posture, all
    joints zero but the elbow rolls at their nearest limit, with the shoulder pitches at pi/2), the right hand's position with the right arm pointing forward
    (``RShoulderPitch`` = 0), both feet planted. One joint of one chain reaches it."""
    q0 = _joints(robot, robot.neutral(), LShoulderPitch=np.pi / 2, RShoulderPitch=np.pi / 2)
    goal = robot.link_pose(_joints(robot, q0, RShoulderPitch=0.0), "r_gripper")[:3, 3]
    title = "seed 8.1: hands along the body, right arm pointing forward"
    return Demo("seed-raise-hand", title, q0, [mikp.Target("r_gripper", goal)], [mikp.Support("l_sole"), mikp.Support("r_sole")])


#: The seated posture of :func:`seed_stand_to_sit`: thighs 1.2 rad forward, shins vertical, feet flat.
SEATED = {"LHipPitch": -1.2, "RHipPitch": -1.2, "LKneePitch": 1.2, "RKneePitch": 1.2}


def seed_stand_to_sit(robot: mikp.Robot) -> Demo:
    """Seed 8.2 as the seed ran it: from all joints zero (standing), both feet planted, one
    target on the left hip (the left hip joints' centre, a point of the torso: the pelvis the
    buttocks belong to) at its place in the seated posture :data:`SEATED` (the feet where
    they stand), and "an additional support on the buttocks at the sitting posture": the
    target is a contact reached at its goal (``Target(contact=...)``), the seat under both hip
    joints' centres, so the stability region is the hull of the feet and the seat. The points
    are on the torso, not on the ``LHip`` link, which turns with the left hip roll and would
    swing the right seat point with it. Without stability the torso leans back and the GCoM
    falls behind the feet."""
    q0 = robot.neutral()  # all joints zero, the elbow rolls at the nearest limit (zero is outside)
    seated = _joints(robot, q0, **SEATED)
    # The root where the left sole keeps its pose of q0 (the feet do not move).
    base = robot.link_pose(q0, "l_sole") @ np.linalg.inv(robot.link_pose(seated, "l_sole"))
    goal = (base @ robot.link_pose(seated, "LHip"))[:3, 3]
    # The hip joints' centres (the LHip and RHip origins) in the torso frame.
    hips = [(np.linalg.inv(robot.link_pose(q0, "torso")) @ robot.link_pose(q0, hip))[:3, 3] for hip in ("LHip", "RHip")]
    offset = np.eye(4)
    offset[:3, 3] = hips[0]
    seat = mikp.Target("torso", goal, offset=offset, contact=np.array(hips))
    title = "seed 8.2: from zero posture, left hip to its seated place on a seat, feet planted"
    return Demo("seed-stand-to-sit", title, q0, [seat], [mikp.Support("l_sole"), mikp.Support("r_sole")])


#: The demos by CLI name.
DEMOS: dict[str, Callable[[mikp.Robot], Demo]] = {
    "raise-hand": raise_hand,
    "stand-to-sit": stand_to_sit,
    "reach": reach,
    "seed-raise-hand": seed_raise_hand,
    "seed-stand-to-sit": seed_stand_to_sit,
}


@dataclass(frozen=True)
class DemoRow:
    """One solve of a demo: which method, with or without stability, and how it went;
    ``margin`` is the GCoM's signed distance to the polygon's boundary at the answer [m],
    recomputed by :meth:`mikp.Robot.stability_margin` (negative: it would tip)."""

    method: str
    stability: bool
    success: bool
    iterations: int
    residual: float
    margin: float
    time: float
    solution: mikp.Solution


def iterations_for(method: str) -> int:
    """The iteration budget a method needs on the demos: the one-joint-at-a-time methods
    (Algorithms 4-6) move little per iteration."""
    return 50_000 if method.startswith(("single_variable", "top_k")) else 300


def method_order() -> list[str]:
    """Every method in the order the demo tables show them: ``auto`` and the methods it resolves
    to (``damped``, ``hierarchical``) first, then the other full-Jacobian methods, those that
    choose their start, and last the one-joint-at-a-time ones (Algorithms 4-6, the slowest)."""
    first = [
        "auto",
        "damped",
        "hierarchical",
        "prioritized",
        "basic",
        "posture_library",
        "mikp_star",
        "mikp_star_seed",
        "interval_init",
        "interval_init_seed",
        "per_chain",
    ]
    last = ["top_k", "top_k_seed"] + [m for m in mikp.METHODS if m.startswith("single_variable")]
    return [m for m in first if m in mikp.METHODS] + [m for m in mikp.METHODS if m not in first and m not in last] + last


def run(
    robot: mikp.Robot, demo: Demo, methods: Sequence[str] | None = None, progress: Callable[[int, int], object] | None = None
) -> list[DemoRow]:
    """Solves ``demo`` with each method (all by default, in :func:`method_order`), without then
    with ``mikp.Stability(demo.margin)``; ``progress`` is called with ``(solves done, solves)``
    after each."""
    rows = []
    chosen = list(methods) if methods is not None else method_order()
    for method in chosen:
        for stable in (False, True):
            sol = robot.solve(
                demo.targets,
                supports=demo.supports,
                q0=demo.q0,
                method=method,  # type: ignore[arg-type]
                max_iter=iterations_for(method),
                constraints=[mikp.Stability(demo.margin)] if stable else None,
            )
            margin = robot.stability_margin(sol.q, demo.supports, base_pose=sol.base_pose)
            rows.append(DemoRow(method, stable, sol.success, sol.iterations, sol.residual, margin, sol.time, sol))
            if progress is not None:
                progress(len(rows), 2 * len(chosen))
    return rows


#: The marker of a row that succeeded without the stability constraint at a posture whose GCoM
#: is outside the support polygon (negative margin): solved, but the robot would tip over.
TIPS_OVER = "<- tips over"


def table(rows: Sequence[DemoRow]) -> str:
    """The rows as a fixed-width text table, columns separated by at least two spaces: ``auto``
    shows the method it resolved to (``auto (damped)``), ``status`` is the solver's, and a row
    solved at a posture that would tip over (negative margin) ends in :data:`TIPS_OVER`, which
    a last line explains."""
    cells = [("method", "stability", "success", "status", "iterations", "residual", "margin [m]", "time [ms]", "")]
    for r in rows:
        method = r.method if r.method == r.solution.method else f"{r.method} ({r.solution.method})"
        marker = TIPS_OVER if r.success and r.margin < 0 else ""
        cells.append((method, "yes" if r.stability else "no", str(r.success), r.solution.status, str(r.iterations),
                      f"{r.residual:.2e}", f"{r.margin:+.4f}", f"{r.time * 1e3:.3f}", marker))
    widths = [max(len(c[i]) for c in cells) for i in range(len(cells[0]))]
    lines = ["  ".join(c.ljust(w) if i in (0, 3, 8) else c.rjust(w) for i, (c, w) in enumerate(zip(row, widths))).rstrip()
             for row in cells]
    if any(TIPS_OVER in line for line in lines[1:]):
        lines.append(f"{TIPS_OVER}: solved, but the centre of mass projects outside the support polygon "
                     "(negative margin): the robot would fall; solve with stability to keep it standing")
    return "\n".join(lines)


@dataclass(frozen=True)
class Lean:
    """The result of :func:`lean_on_wall`: how far forward the right hand reaches, stable under
    the friction model, with the feet alone and with the left hand also pressing on a wall.

    ``wall`` is the left hand's support (its contact normal the wall's, in the hand's frame),
    ``q_wall``/``base_wall`` the posture that puts the hand there (stable on the feet alone),
    ``feet_reach``/``wall_reach`` the furthest forward ``x`` [m] of the right hand's goal that
    was solved, and ``feet_solution``/``wall_solution`` those solves."""

    feet: list[mikp.Support]
    wall: mikp.Support
    stability: mikp.Stability
    q_wall: _FloatArray
    base_wall: _FloatArray
    feet_reach: float
    wall_reach: float
    feet_solution: mikp.Solution
    wall_solution: mikp.Solution


#: The CLI name of :func:`lean_on_wall` (a demo of its own kind, not a :class:`Demo`).
LEAN = "lean-on-wall"

#: Where :func:`lean_on_wall` puts the left hand: a point of a wall in front of the NAO [m]
#: (world frame of the standing posture; the floor is at z = -0.321), the wall's normal
#: pointing back at the robot, and the height of the right hand's goals.
WALL_POINT, WALL_NORMAL, REACH_HEIGHT = (0.30, 0.10, -0.15), (-1.0, 0.0, 0.0), -0.20


def _furthest(
    robot: mikp.Robot, supports: list[mikp.Support], q0: _FloatArray, base: _FloatArray, stability: mikp.Stability, xs: _FloatArray
) -> tuple[float, mikp.Solution]:
    """The largest ``x`` of ``xs`` (increasing) up to which the right hand reaches
    ``(x, -0.10, REACH_HEIGHT)``, each goal solved from ``q0``, and that solve."""
    best: tuple[float, mikp.Solution] | None = None
    for x in xs:
        sol = robot.solve([mikp.Target("r_gripper", [x, -0.10, REACH_HEIGHT])], supports=supports, q0=q0, base_pose=base, constraints=[stability])
        if not sol.success:
            break
        best = (float(x), sol)
    if best is None:
        raise RuntimeError(f"the first reach, x = {xs[0]} m, was not solved")
    return best


def lean_on_wall(robot: mikp.Robot, mu: float = 0.7, margin: float = 0.005) -> Lean:
    """Beyond the seed (static equilibrium with friction, issue 18): the built-in NAO puts its
    left hand on a wall in front (:data:`WALL_POINT`), stable on its feet alone, then reaches
    forward and down with its right hand, first on its feet alone, then leaning on the wall
    (the hand a third support whose contact normal is the wall's), both under
    ``mikp.Stability(margin, model="friction", mu=mu)``. The wall holds the robot back, so the
    hand goes further.

    >>> import mikp
    >>> from mikp import demos
    >>> lean = demos.lean_on_wall(mikp.models.nao())
    >>> lean.wall_reach > lean.feet_reach + 0.05
    True
    """
    feet = [mikp.Support("l_sole"), mikp.Support("r_sole")]
    q0 = robot.postures["stand"]
    placed = robot.solve([mikp.Target("l_gripper", WALL_POINT)], supports=feet, q0=q0, constraints=[mikp.Stability(0.01)])
    if not placed.success:
        raise RuntimeError(f"the left hand cannot be put on the wall: {placed}")
    hand = robot.link_pose(placed.q, "l_gripper", base_pose=placed.base_pose)
    wall = mikp.Support("l_gripper", contacts=[[0.0, 0.0, 0.0]], normals=[hand[:3, :3].T @ np.array(WALL_NORMAL)])
    stability = mikp.Stability(margin, model="friction", mu=mu)
    xs = np.round(np.arange(0.26, 0.70, 0.02), 6)
    feet_reach, feet_sol = _furthest(robot, feet, q0, np.eye(4), stability, xs)
    wall_reach, wall_sol = _furthest(robot, feet + [wall], placed.q, placed.base_pose, stability, xs)
    return Lean(feet, wall, stability, placed.q, placed.base_pose, feet_reach, wall_reach, feet_sol, wall_sol)


def via_points(robot: mikp.Robot, demo: Demo, n: int) -> tuple[list[_FloatArray], list[_FloatArray]]:
    """Seed Eq. 7.13 on a demo's first target: the start, ``n`` via points on the straight line
    from the target point's start to its goal, and the goal, each solved by IK from the previous
    one with the base where the supports put it (or, failing that, from the start with
    restarts), so the supports keep their world poses of the start all along. Returns the
    configurations and their base poses. Raises :class:`RuntimeError` if one cannot be reached."""
    target = demo.targets[0]
    start = robot.link_pose(demo.q0, target.link)[:3, 3]
    goal = target.goal[:3, 3]
    points, bases, q, base = [demo.q0], [np.eye(4)], demo.q0, np.eye(4)
    for k in range(1, n + 2):
        step = mikp.Target(target.link, start + (goal - start) * k / (n + 1))
        sol = robot.solve([step], supports=demo.supports, q0=q, base_pose=base)
        if not sol.success:  # the warm start can lead astray: from the start, with restarts
            sol = robot.solve([step], supports=demo.supports, q0=demo.q0, restarts=50)
        if not sol.success:
            raise RuntimeError(f"via point {k} of {n} is unreachable: {sol}")
        q, base = sol.q, sol.base_pose
        points.append(q)
        bases.append(base)
    return points, bases


def via_point_study(
    robot: mikp.Robot, demo: Demo, counts: Sequence[int] = range(0, 9), kinds: Sequence[str] = ("linear", "spline", "bezier")
) -> dict[str, list[dict[str, float | bool]]]:
    """Seed chapter 7 on a demo's first target: for each via-point count ``n``, the motion
    through :func:`via_points` and :meth:`mikp.Robot.path_metrics` of it for each
    interpolation kind, standing on the first support. Raises :class:`RuntimeError` if a via
    point cannot be reached."""
    target = demo.targets[0]
    out: dict[str, list[dict[str, float | bool]]] = {k: [] for k in kinds}
    for n in counts:
        points, _ = via_points(robot, demo, n)
        # The metrics of the motion the robot makes, standing on the first support.
        support = demo.supports[0] if demo.supports else None
        for kind in kinds:
            out[kind].append(robot.path_metrics(np.array(points), target.link, interpolation=kind, samples=400, support=support))  # type: ignore[arg-type]
    return out
