"""Type stubs of the compiled module ``mikp._mikp`` (re-exported by :mod:`mikp`)."""

from collections.abc import Callable, Mapping, Sequence
from os import PathLike
from typing import Literal, TypeAlias, final

import numpy as np
import numpy.typing as npt

__version__: str
METHODS: list[str]

_Method: TypeAlias = Literal[
    "auto",
    "basic",
    "posture_library",
    "prioritized",
    "hierarchical",
    "single_variable",
    "single_variable_diagonal",
    "single_variable_column_sum",
    "top_k",
    "top_k_seed",
    "per_chain",
    "interval_init",
    "interval_init_seed",
    "mikp_star",
    "mikp_star_seed",
    "damped",
]
_Select: TypeAlias = Literal["first", "min_change", "min_residual"]
_ConstraintSpec: TypeAlias = "Stability | JointChange | Posture | ComCentring | SelfCollision | Collision"
# A support: a Support, or a link name (``"l_sole"`` is ``Support("l_sole")``).
_SupportSpec: TypeAlias = "Support | str"
_MaskSpec: TypeAlias = Literal["position", "orientation", "full", "pose"] | Sequence[bool]

_FloatArray: TypeAlias = npt.NDArray[np.float64]

class MikpError(Exception):
    """Base class of every exception mikp raises on purpose."""

class ModelError(MikpError):
    """The robot description is invalid or unreadable; the message names the element."""

class ModelWarning(UserWarning):
    """Emitted (``warnings.warn``) by :meth:`Robot.from_urdf` and :meth:`Robot.from_urdf_string`
    for a description that loads but looks wrong where mikp does not depend on it (an inertia
    tensor that is not symmetric or not positive semi-definite: kinematics and the CoM use only
    the mass), or that mikp reads more strictly than written (a mimic leader's limits narrowed
    so that its follower stays within its own). The message names the element."""

class UnknownLinkError(MikpError, KeyError):
    """A link name the robot does not have; the message lists close matches (for the built-in
    NAO also the links Aldebaran's names stand for: ``RHand`` suggests ``r_gripper``)."""

class UnknownJointError(MikpError, KeyError):
    """A joint name the robot does not have; the message lists close matches."""

@final
class Target:
    """A point on a link that must reach a world pose (seed section 4.1.2).

    Args:
        link: The link name.
        goal: A (4, 4) world pose (full pose by default) or a (3,) world position
            (position only by default) [m].
        offset: The point (and frame) on the link, a (4, 4) pose in the link frame.
        mask: Which error components count, in world axes: ``"position"``, ``"orientation"``,
            ``"full"`` (also ``"pose"``), or 6 booleans (x, y, z, rx, ry, rz). Default from
            ``goal``'s shape.
        weight: Scale of the target's rows in the least squares (> 0).
        priority: Priority level, 0 the highest (used by ``method="prioritized"``,
            ``"hierarchical"`` and ``"auto"``).
        contact: A contact reached at the goal (the seed's section 8.2: the buttocks on the
            seat at the sitting posture): ``True`` (the link's own contact points, as for a
            :class:`Support`) or (k, 3) contact points in the link frame. The link, placed at
            its goal (in its ``q0`` orientation when the goal leaves the rotation free), is
            then one more support of the :class:`Stability` region, the final posture's: the
            GCoM is kept inside the region of the supports and these contacts together at
            every iterate. It holds nothing itself: the link moves to its goal. When the goal
            leaves the rotation free, each given point off the target's own point must reach
            its place in that region too (one more equation, named ``"target i (link)
            contact k"`` in :attr:`Solution.equations`): two points on a seat keep the pelvis
            level, as sitting does.

    Raises:
        ValueError: a goal of another shape, a non-rigid or non-finite pose, a weight <= 0,
            a negative priority, a mask that constrains nothing, empty or non-finite contacts.
    """

    def __new__(
        cls,
        link: str,
        goal: npt.ArrayLike,
        *,
        offset: npt.ArrayLike | None = None,
        mask: _MaskSpec | None = None,
        weight: float = 1.0,
        priority: int = 0,
        contact: bool | npt.ArrayLike = False,
    ) -> Target: ...
    @property
    def link(self) -> str: ...
    @property
    def goal(self) -> _FloatArray:
        """The goal as a (4, 4) pose."""
    @property
    def offset(self) -> _FloatArray: ...
    @property
    def mask(self) -> list[bool]: ...
    @property
    def weight(self) -> float: ...
    @property
    def priority(self) -> int: ...
    @property
    def contact(self) -> bool:
        """Whether the target is a contact reached at its goal."""
    @property
    def contacts(self) -> _FloatArray | None:
        """The contact points of a goal contact in the link frame, (k, 3), or ``None``."""
    def __reduce__(self) -> tuple[Callable[[tuple[object, ...]], Target], tuple[tuple[object, ...]]]:
        """Pickling, exactly: ``(mikp._pickle.target, (state,))``, the goal and offset as
        translation and unit quaternion (a (4, 4) matrix would not give back the same bits)."""

@final
class Support:
    """A link that stays where it is at ``q0`` (a foot on the floor, a hand on a table).

    With supports the reference frame is free: the solver moves the base so that every support
    keeps its world pose, and the solution reports the implied ``base_pose``.
    """

    def __new__(
        cls,
        link: str,
        offset: npt.ArrayLike | None = None,
        contacts: npt.ArrayLike | None = None,
        normals: npt.ArrayLike | None = None,
        mu: float | None = None,
    ) -> Support:
        """Args:
            link: The link name.
            offset: The support frame, a (4, 4) pose in the link frame.
            contacts: (k, 3) contact points in the link frame for the support polygon; by
                default the model's own (the NAO's sole outline) or the corners and rims of the
                link's collision shapes (a mesh's lowest hull vertices along gravity, within
                5 mm: a sole's outline); a link without shapes, such as a sole frame, takes
                those of the links fixed to it.
            normals: Contact normals in the link frame for ``Stability(model="friction")``,
                pointing from the environment into the robot: one (3,) normal for every contact,
                or (k, 3), one per point of ``contacts``; by default the support frame's z axis.
            mu: Friction coefficient of this support's contacts (>= 0); by default the
                stability constraint's ``mu``.
        """
    @property
    def link(self) -> str: ...
    @property
    def offset(self) -> _FloatArray: ...
    @property
    def contacts(self) -> _FloatArray | None: ...
    @property
    def normals(self) -> _FloatArray | None: ...
    @property
    def mu(self) -> float | None: ...
    def __reduce__(self) -> tuple[Callable[[tuple[object, ...]], Support], tuple[tuple[object, ...]]]:
        """Pickling, exactly: ``(mikp._pickle.support, (state,))``, the offset as translation and
        unit quaternion."""

@final
class Stability:
    """Whole-body static stability (seed section 6.4): the ground-projected centre of mass at
    least ``margin`` [m] inside the support polygon (the convex hull of every support's contact
    points projected on the plane normal to ``gravity``).

    The seed's inside test (Eq. 6.32-6.33) is the verdict (``Solution.stable``); the solver
    uses the smooth form, one half-plane per hull edge. A degenerate polygon (one contact point,
    or all collinear) has no inside: its margin is minus the distance to it, so a margin above
    the tolerance cannot be met and the solve reports ``success=False`` (inequalities hold to
    ``tol``, so ``margin=0`` can succeed on the point or segment itself, with ``stable=False``).

    With ``model="friction"`` (beyond the seed) the region is instead the static-equilibrium
    region of Bretl and Lall: the CoM positions (across gravity) at which contact forces inside
    every contact's friction cone balance gravity, so hands on walls and feet on slopes count.
    The cones are linearised as inscribed pyramids of ``sides`` edges (conservative: every point
    of the region is in equilibrium under the exact cones too); the region is computed once per
    solve, from the supports at ``q0``, and clipped to 10 m about the contacts. Contacts without
    any equilibrium raise ``ValueError`` naming the reason. Coplanar horizontal contacts give
    the support polygon for any ``mu``. ``Solution.margin``/``stable`` are measured on the
    chosen region.

    Args:
        margin: Required signed distance to the region's boundary [m] (negative tolerates the
            GCoM outside by that much).
        model: ``"projected"`` (the seed's support polygon) or ``"friction"``.
        mu: Friction coefficient of the contacts whose :class:`Support` gives none (friction
            model).
        sides: Edges of each linearised friction pyramid, 3 to 256 (friction model).
        gravity: Gravity direction (default ``(0, 0, -1)``); only its direction counts.
        priority: Priority level (default -1: before the targets' default 0).
    """

    def __new__(
        cls,
        margin: float = 0.01,
        *,
        model: Literal["projected", "friction"] = "projected",
        mu: float = 0.7,
        sides: int = 8,
        gravity: npt.ArrayLike | None = None,
        priority: int | None = None,
    ) -> Stability: ...
    @property
    def margin(self) -> float: ...
    @property
    def model(self) -> str: ...
    @property
    def mu(self) -> float: ...
    @property
    def sides(self) -> int: ...
    @property
    def gravity(self) -> list[float]: ...
    @property
    def priority(self) -> int: ...

@final
class JointChange:
    """Optimisation term ``argmin w |q - q0|^2 / 2`` (seed Eq. 6.3): the answer closest to the
    start. Lowest priority by default: with ``"auto"``, ``"hierarchical"`` and
    ``"prioritized"`` it only uses the freedom the targets leave; the other methods weigh its
    rows against the targets' (least squares), which pulls them off by about ``weight``."""

    def __new__(cls, weight: float = 1e-3, *, priority: int = 1000000) -> JointChange: ...
    @property
    def weight(self) -> float: ...
    @property
    def priority(self) -> int: ...

@final
class Posture:
    """Optimisation term ``argmin w |q - q_ref|^2 / 2``: posture regularisation towards ``q``."""

    def __new__(cls, q: npt.ArrayLike, weight: float = 1e-3, *, priority: int = 1000000) -> Posture: ...
    @property
    def q(self) -> _FloatArray: ...
    @property
    def weight(self) -> float: ...
    @property
    def priority(self) -> int: ...

@final
class ComCentring:
    """Optimisation term ``argmin w |GCoM(q) - point|^2 / 2``: the ground-projected centre of
    mass (on the plane normal to ``(0, 0, -1)``) drawn to ``point``, the world ``(x, y)`` of a
    ground point, by default the centroid of the supports' polygon at ``q0`` (a CoM task, as
    in Pink, mink or PlaCo, on the GCoM). Lowest priority by default, like :class:`Posture`:
    it only uses the freedom the targets and supports leave, so that with :class:`Stability`
    the answer keeps its margin and moves the GCoM as far towards ``point`` as it can. A weight
    of 10 pulls the GCoM (in metres) back in a few tens of iterations. With minimal motion (the
    default) only the joints of the stage that answers serve it, and a narrower stage may
    answer before it moved the GCoM at all: pass ``minimal_motion=False`` to let the whole
    body serve it.

    Args:
        point: The world ``(x, y)`` the GCoM is drawn to, or ``None`` (the default) for the
            centroid of the supports' polygon (the problem then needs supports).
        weight: The term's weight ``w > 0``.
        priority: Priority level (default 1000000, after every target).

    Raises:
        ValueError: a non-finite point or a weight that is not positive and finite; at the
            solve, no point and no supports.

    Example:
        >>> import mikp
        >>> nao = mikp.models.nao()
        >>> feet = [mikp.Support("l_sole"), mikp.Support("r_sole")]
        >>> hand = nao.link_pose(nao.postures["stand"], "r_gripper")[:3, 3] + [0.12, 0.0, -0.05]
        >>> q0 = nao.postures["stand"]
        >>> plain = nao.solve(mikp.Target("r_gripper", hand), supports=feet, q0=q0,
        ...                   constraints=[mikp.Stability(0.01)])
        >>> centred = nao.solve(mikp.Target("r_gripper", hand), supports=feet, q0=q0,
        ...                     constraints=[mikp.Stability(0.01), mikp.ComCentring()],
        ...                     minimal_motion=False)
        >>> centred.success and centred.margin > plain.margin
        True
    """

    def __new__(cls, point: npt.ArrayLike | None = None, weight: float = 10.0, *, priority: int = 1000000) -> ComCentring: ...
    @property
    def point(self) -> _FloatArray | None:
        """The world ``(x, y)`` the GCoM is drawn to, or ``None`` for the supports' centroid."""
    @property
    def weight(self) -> float: ...
    @property
    def priority(self) -> int: ...

@final
class Obstacle:
    """A fixed obstacle in the world, for :class:`Collision` and :meth:`Robot.distances`.

    Make one with the static constructors (sizes as in URDF: full box sides, cylinders and
    capsules along their z axis with their full length). ``pose`` is a (4, 4) world transform
    (identity by default); ``name`` appears in distance records (``"obstacle i"`` without one).

    Example:
        >>> import numpy as np, mikp
        >>> table = mikp.Obstacle.box([0.8, 1.2, 0.05], pose=np.eye(4), name="table")
        >>> floor = mikp.Obstacle.half_space([0, 0, 1], 0.0)
        >>> table.kind, floor.name
        ('box', None)

    Raises:
        ValueError: a size, radius or length that is not positive and finite (a capsule's
            length may be 0), vertices without a hull of volume, a zero normal, a pose that is
            not a rigid transform.
    """

    @staticmethod
    def box(size: npt.ArrayLike, pose: npt.ArrayLike | None = None, name: str | None = None) -> Obstacle:
        """A box of full side lengths ``size`` (3,) [m]."""
    @staticmethod
    def sphere(radius: float, pose: npt.ArrayLike | None = None, name: str | None = None) -> Obstacle:
        """A sphere of ``radius`` [m] centred at ``pose``'s origin."""
    @staticmethod
    def capsule(radius: float, length: float, pose: npt.ArrayLike | None = None, name: str | None = None) -> Obstacle:
        """A capsule along z: a cylinder of ``length`` [m] capped by half-spheres of ``radius``."""
    @staticmethod
    def cylinder(radius: float, length: float, pose: npt.ArrayLike | None = None, name: str | None = None) -> Obstacle:
        """A cylinder along z of ``radius`` and full ``length`` [m]."""
    @staticmethod
    def convex(vertices: npt.ArrayLike, pose: npt.ArrayLike | None = None, name: str | None = None) -> Obstacle:
        """The convex hull of ``vertices`` (n, 3) [m] (at least four, not all in a plane)."""
    @staticmethod
    def half_space(normal: npt.ArrayLike, offset: float = 0.0, name: str | None = None) -> Obstacle:
        """The solid ``normal . x <= offset`` (the free side is ``normal . x >= offset``); the
        floor is ``half_space([0, 0, 1], 0.0)``. Never checked against a solve's supports (nor the
        links fixed to them)."""
    @property
    def name(self) -> str | None:
        """The name given, or None."""
    @property
    def kind(self) -> Literal["box", "sphere", "capsule", "cylinder", "convex", "half_space"]:
        """The shape's kind: ``"box"``, ``"sphere"``, ``"capsule"``, ``"cylinder"``, ``"convex"``
        or ``"half_space"``."""
    @property
    def parameters(self) -> dict[str, float | _FloatArray]:
        """The shape's parameters by name, as its constructor took them (in the obstacle frame,
        metres): ``size`` (3,) of a box; ``radius`` of a sphere; ``radius`` and ``length`` of a
        capsule or cylinder; ``vertices`` (n, 3) of a convex; ``normal`` (3,, unit) and
        ``offset`` of a half-space. What a viewer needs to draw it."""
    @property
    def pose(self) -> _FloatArray:
        """The obstacle frame in the world, (4, 4) (a half-space's: on its plane)."""

@final
class SelfCollision:
    """No self-collision: every checked link pair (:attr:`Robot.collision_pairs`) at least
    ``margin`` [m] apart, measured on the convex collision shapes.

    Inequality rows ``d(q) >= margin`` linearised with the witness points' Jacobians; pairs
    farther than ``margin + activation`` are not measured and cost nothing. ``success``
    requires every pair's margin by a fresh check (within ``tol``), and
    :attr:`Solution.min_distance` reports the smallest distance.

    A pair whose links are never ``margin`` apart (its :attr:`Robot.collision_pair_reach` is
    below the margin: a tight fit by design, such as G1's hip pitch links in the pelvis cover)
    keeps margin 0 instead: its links must not touch. Without that, no posture could keep the
    margin; ``min_distance`` may then be below ``margin`` in a successful solution.

    Args:
        margin: Required distance [m].
        activation: Distance beyond the margin within which pairs are measured [m].
        priority: Priority level (default -1: before the targets' default 0).
    """

    def __new__(cls, margin: float = 0.01, *, activation: float = 0.05, priority: int | None = None) -> SelfCollision: ...
    @property
    def margin(self) -> float: ...
    @property
    def activation(self) -> float: ...
    @property
    def priority(self) -> int: ...

@final
class Collision:
    """Every link with a collision shape at least ``margin`` [m] from every obstacle; half-spaces
    (the floor) are not checked against the solve's supports and the links fixed to them (a
    sole frame's foot).

    Args:
        obstacles: One :class:`Obstacle` or a sequence of them.
        margin: Required distance [m].
        activation: Distance beyond the margin within which pairs are measured [m].
        priority: Priority level (default -1: before the targets' default 0).
    """

    def __new__(
        cls, obstacles: Obstacle | Sequence[Obstacle], margin: float = 0.01, *, activation: float = 0.05, priority: int | None = None
    ) -> Collision: ...
    @property
    def obstacles(self) -> list[Obstacle]:
        """The obstacles."""
    @property
    def margin(self) -> float: ...
    @property
    def activation(self) -> float: ...
    @property
    def priority(self) -> int: ...

@final
class PairDistance:
    """One checked pair of :meth:`Robot.distances`: its signed distance and witness points."""

    @property
    def a(self) -> str:
        """The link's name."""
    @property
    def b(self) -> str:
        """The other link's or the obstacle's name."""
    @property
    def distance(self) -> float:
        """Signed distance [m]: negative is the penetration depth."""
    @property
    def point_a(self) -> _FloatArray:
        """Witness point on ``a``, (3,) in the world [m]."""
    @property
    def point_b(self) -> _FloatArray:
        """Witness point on ``b``, (3,) in the world [m]."""

@final
class Solution:
    """The answer of :meth:`Robot.solve`. An unreachable target is ``success=False``, not an
    exception."""

    @property
    def q(self) -> _FloatArray:
        """The configuration (dof,), always within the joint limits."""
    @property
    def base_pose(self) -> _FloatArray:
        """The root's (4, 4) world pose: implied by the supports, or the given base pose."""
    @property
    def success(self) -> bool:
        """True only when a fresh forward-kinematics check finds every target and support within
        ``tol`` (the seed's soundness theorem)."""
    @property
    def status(self) -> str:
        """``converged``, ``max_iterations``, ``stalled``, ``timed_out``, ``interrupted`` (Ctrl-C:
        :meth:`Robot.solve` then raises ``KeyboardInterrupt`` instead) or ``skipped``."""
    @property
    def iterations(self) -> int:
        """Iterations of the returned start (at most ``max_iter``)."""
    @property
    def repair_iterations(self) -> int:
        """Iterations of the repair pass that restored a failed start's supports and constraints
        (a short hierarchical descent on them alone; 0 when it did not run or did not help)."""
    @property
    def residual(self) -> float:
        """Norm of the unweighted errors of all equations [m and rad] (fresh check)."""
    @property
    def errors(self) -> _FloatArray:
        """(equations, 2): position [m] and rotation [rad] error per equation: the supports
        after the first, then the targets (fresh check); :attr:`equations` names the rows."""
    @property
    def equations(self) -> list[str]:
        """The name of each row of :attr:`errors`: ``"support i (link)"`` for the supports after
        the first (which anchors the base), then ``"target i (link)"``, ``i`` the index in the
        ``supports`` or ``targets`` list of the call."""
    @property
    def history(self) -> _FloatArray:
        """(iterations, 2): residual before and RMS step of each iteration (step 0 for a damped trial that raised the cost and was not taken)."""
    @property
    def iterates(self) -> _FloatArray:
        """With ``iterates=True``: the configuration before each iteration of :attr:`history`, (iterations, dof)."""
    @property
    def method(self) -> str:
        """The method that produced the answer (``auto`` resolved)."""
    @property
    def start_index(self) -> int:
        """Which start produced the answer (0 is ``q0``)."""
    @property
    def starts_run(self) -> int: ...
    @property
    def time(self) -> float:
        """Wall-clock time of the solve [s]."""
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def margin(self) -> float | None:
        """With :class:`Stability`: the GCoM's signed distance at ``q`` [m] (positive inside) to
        the boundary of the support polygon of the solve, the supports' contacts where they were
        at ``q0`` (where they must stay; a failed solve restores them when it can); else None."""
    @property
    def stable(self) -> bool | None:
        """With :class:`Stability`: the seed's inside test at ``q``; else None."""
    @property
    def min_distance(self) -> float | None:
        """With :class:`SelfCollision` or :class:`Collision` asked for: the smallest signed
        distance over every pair they check at ``q`` [m] (a fresh check of every pair)."""
    def __bool__(self) -> bool: ...

@final
class Step:
    """One step of a plan: ``targets`` to reach while ``supports`` keep their poses at the
    step's start."""

    def __new__(cls, targets: Target | Sequence[Target], supports: _SupportSpec | Sequence[_SupportSpec] | None = None) -> Step: ...
    @property
    def targets(self) -> list[Target]: ...
    @property
    def supports(self) -> list[Support]: ...

@final
class Plan:
    """A planned, timed motion (:meth:`Robot.plan`)."""

    @property
    def waypoints(self) -> _FloatArray:
        """(k, dof): the start, then every via point the motion passes through (for Bezier
        plans, each step's goal), the last step's goal last."""
    @property
    def base_poses(self) -> _FloatArray:
        """(k, 4, 4): the root's world pose at each via point (it moves with supports)."""
    @property
    def times(self) -> _FloatArray:
        """(k,): the time of each via point [s]."""
    @property
    def duration(self) -> float: ...
    @property
    def success(self) -> bool:
        """Every step's goal was reached, every sample is within the joint limits, when
        stability was asked for the plan is :attr:`stable`, and with ``timing="optimal"`` every
        checked instant keeps the velocity and acceleration limits and the ZMP margin;
        otherwise the plan holds the motion of the steps completed (up to the first one that
        failed)."""
    @property
    def stable(self) -> bool:
        """Stability was asked for and holds at every instant: certified for every interpolation
        (see the docs; a spline or Bezier curve as a whole, by a bound on its joint speeds)."""
    @property
    def steps_reached(self) -> int: ...
    @property
    def metrics(self) -> dict[str, float | bool | None]:
        """``D``, ``L``, ``E`` (seed Eq. 7.1, 7.2-7.6, 7.7), ``min_margin``, ``min_zmp_margin``,
        ``min_sigma``, ``max_deviation``, ``accuracy`` (the aggregated deviation of the
        target point from its straight line, as the seed's Figures 7-8 to 7-10 plot it: the
        position errors ``joint_precision`` propagates to at every via point after the start,
        Eq. 7.10-7.11, summed, plus ``max_deviation``), ``feasible``, and of the
        timed motion ``max_velocity_ratio`` and ``max_acceleration_ratio`` (the largest joint
        speed and acceleration as fractions of their limits, at the dense checks) and ``jerk``:
        the integral of the squared Cartesian jerk of the jerk point (``jerk_link``, by
        default the first step's first target point)
        [m^2/s^5] (the seed's minimum-jerk criterion, Eq. 6.34-6.39), by finite differences
        of its world positions every millisecond; with :class:`SelfCollision` or
        :class:`Collision` in ``constraints``, ``min_distance``: a certified lower bound on the
        smallest distance of their pairs at every instant of the motion (pairs farther than
        0.25 m count as 0.25 m away; None without them). A successful plan keeps at least half
        of each constraint's margin at every instant between via points (the via points keep
        all of it), by conservative advancement on a bound of how fast the links move."""
    @property
    def stops(self) -> _FloatArray:
        """(k,): the times [s] at which the motion is at rest: the start, the end, each step's
        goal with ``stop_at_steps``, where the supports change, and both ends of a piece of the
        smooth path replaced by its linear segment (or, with ``interpolation="linear"``, every
        via point)."""
    @property
    def velocity_limits(self) -> _FloatArray:
        """(dof,): the joint velocity limits the motion was timed with (``inf``: none)."""
    @property
    def acceleration_limits(self) -> _FloatArray:
        """(dof,): the joint acceleration limits the motion was timed with."""
    def sample(self, t: float, derivatives: bool = False) -> tuple[_FloatArray, ...]:
        """``(q, base_pose)`` at time ``t`` [s] (clamped into the plan); with
        ``derivatives=True``, ``(q, qd, qdd, base_pose)``: the joint velocities [rad/s] and
        accelerations [rad/s^2] too."""
    def at_rate(self, dt: float) -> tuple[_FloatArray, _FloatArray, _FloatArray, _FloatArray, _FloatArray]:
        """The motion sampled every ``dt`` seconds from 0, its end included (the last interval
        may be shorter): ``(t (k,), q (k, dof), qd (k, dof), qdd (k, dof), base_poses (k, 4,
        4))``.

        Raises:
            ValueError: ``dt`` is not positive and finite.
            MemoryError: the samples do not fit in memory.
        """
    def to_npz(self, path: str | PathLike[str], dt: float = 0.001) -> None:
        """Writes the motion sampled every ``dt`` seconds (:meth:`at_rate`) to ``path`` as a
        NumPy ``.npz`` archive of ``t``, ``q``, ``qd``, ``qdd``, ``base_poses``,
        ``joint_names``, ``waypoints``, ``times`` (of the via points), ``velocity_limits`` and
        ``acceleration_limits``.

        Raises:
            ValueError: ``dt`` is not positive and finite.
            OSError: the file cannot be written.
        """
    def to_csv(self, path: str | PathLike[str], dt: float = 0.001) -> None:
        """Writes the motion sampled every ``dt`` seconds to ``path`` as CSV: a header
        ``t,q:<joint>...,qd:<joint>...,qdd:<joint>...,base_x,base_y,base_z,base_qx,base_qy,base_qz,base_qw``
        (joints in :attr:`Robot.joint_names` order, the root's world position [m] and its
        orientation as a unit quaternion), then one row per sample.

        Raises:
            ValueError: ``dt`` is not positive and finite.
            OSError: the file cannot be written.
        """
    def dense(self, m: int) -> tuple[_FloatArray, _FloatArray]:
        """``m`` samples evenly spaced in time, the first at the start and the last at the end:
        ``(qs (m, dof), base_poses (m, 4, 4))``.

        Raises:
            ValueError: ``m < 2`` or beyond ``2**63 - 1``.
            TypeError: ``m`` is not an integer (a float, a bool, a string).
            MemoryError: ``m`` samples do not fit in memory (the message gives the bytes).
        """

@final
class Tracker:
    """A tracking loop at a fixed control period, made by :meth:`Robot.tracker`.

    Every :meth:`update` solves the frame's targets from the previous answer, each joint moving
    at most ``velocity_limit * dt`` (the URDF's velocity limits; 3.0 rad/s or m/s where the
    URDF gives none or 0), with the supports at their world poses of the tracker's start and
    every constraint kept. A target out of reach is followed as closely as the limits and
    constraints allow: the solution then has ``success=False`` and the residual, never an
    exception or a jump.
    """

    def update(self, targets: Target | Sequence[Target]) -> Solution:
        """Solves the next frame.

        Args:
            targets: A :class:`Target` or a sequence of them (this frame's goals).

        Returns:
            The frame's solution; ``success`` is checked by fresh forward kinematics, and the
            next frame starts from its ``q``.

        Raises:
            UnknownLinkError: a target names an unknown link (the tracker is unchanged).
            ValueError: a bad target pose, weight or mask (the tracker is unchanged).
        """
    def reset(self, q: npt.ArrayLike, base_pose: npt.ArrayLike | None = None) -> None:
        """Restarts the tracker at ``q`` with the root at ``base_pose`` (the supports are taken
        again there).

        Args:
            q: The configuration, shape (dof,).
            base_pose: The root's (4, 4) world pose at ``q`` (default identity).

        Raises:
            ValueError: a ``q`` of the wrong shape or non-finite, a non-rigid ``base_pose``, a
                start where the tracker's constraints cannot be set up (the tracker is then
                unchanged).
        """
    @property
    def q(self) -> _FloatArray:
        """The last answer (the start of the next frame), shape (dof,)."""
    @property
    def dt(self) -> float:
        """The control period [s]."""
    @property
    def velocity_limits(self) -> _FloatArray:
        """The per-joint speed limits every frame keeps [rad/s or m/s], shape (dof,)."""

@final
class Robot:
    """An immutable robot model: a kinematic tree of links and joints.

    Configurations ``q`` are converted with ``np.asarray(q, dtype=float)`` and must be 1-D of
    length :attr:`dof`, finite, in :attr:`joint_names` order (mimic joints are not in ``q``),
    and give no joint (mimic followers included) a value beyond ±1e100 rad or m;
    otherwise :class:`ValueError` (or :class:`TypeError` for non-numeric input). ``base_pose``
    is a rigid (4, 4) transform placing the root link in the world (default: the identity);
    ``offset`` is a rigid (4, 4) transform in the link frame. Poses are (4, 4) homogeneous
    matrices in metres.

    The kinematics queries (:meth:`link_pose`, :meth:`jacobian`, :meth:`com`,
    :meth:`com_jacobian` and the ``*_batch`` calls) return new arrays that own their memory
    (valid after the robot is gone; never a view of mikp's buffers), written once, in place.
    In a loop, pass ``out=``: a float64, C-contiguous, writeable ndarray of the result's exact
    shape, which is filled and returned instead, so the call allocates nothing. Any other
    ``out`` raises before anything is computed: :class:`TypeError` for a non-array or another
    dtype, :class:`ValueError` for another shape, a non-contiguous view or a read-only array.
    """

    @staticmethod
    def from_urdf(path: str | PathLike[str], srdf: str | PathLike[str] | None = None) -> Robot:
        """Loads a robot from a URDF file, and optionally its SRDF.

        A mimic follower's limits bound its leader: the leader's limits are narrowed so that
        ``multiplier * leader + offset`` stays within the follower's.

        Collision meshes (STL, OBJ) are read and kept as their convex hulls, for the collision
        checks and default support contacts; files are found as the viewer finds visuals
        (``package://pkg/...`` in the URDF's ancestor directories named ``pkg``, then
        ``ROS_PACKAGE_PATH``; ``file://``, absolute, or relative to the URDF).

        With ``srdf``, every ``<group_state>`` becomes a named posture of
        :attr:`postures` (joints the state does not name take their neutral value, values
        beyond the limits are clamped), so Algorithm 2's posture library works on real robots;
        every ``<disable_collisions>`` pair is recorded as exempt from collision checks. Other
        SRDF elements are ignored::

            talos = mikp.Robot.from_urdf(robots / "talos_data/robots/talos_reduced.urdf",
                                         srdf=robots / "talos_data/srdf/talos.srdf")
            q = talos.postures["half_sitting"]

        Warns:
            ModelWarning: for what loads but looks wrong, one warning per finding naming the
                element: a collision mesh that cannot be found or read, an inertia tensor that is not symmetric or not positive semi-definite
                (mikp uses only the mass), a leader's limits narrowed by its mimic follower's,
                SRDF joints or links the model does not have, SRDF values clamped to limits.

        Raises:
            OSError: the file cannot be opened or read (``FileNotFoundError``,
                ``PermissionError``, ``IsADirectoryError``), with its ``filename``.
            ModelError: malformed file (or not UTF-8), unsupported joint type (planar,
                floating), duplicate link or joint names, a joint whose link is missing, a
                cycle, a revolute or prismatic joint without ``<limit>`` (as in urdfdom),
                limits with lower > upper or beyond ±1e100, a negative or NaN velocity or
                effort limit, a negative or non-finite mass, masses that sum beyond the largest
                float, a mimic of a missing, fixed or mimic joint, a mimic follower whose limits
                leave its leader no value; a malformed SRDF, or a ``group_state`` value that
                is not a number.
        """
    @staticmethod
    def from_urdf_string(xml: str) -> Robot:
        """Loads a robot from URDF text (same checks and warnings as :meth:`from_urdf`; with no
        file to resolve them against, collision meshes are not read)."""
    def simplified_collision(self, kind: Literal["capsules", "spheres"]) -> Robot:
        """The robot with every collision shape replaced by one that contains it, for speed.

        ``"capsules"``: each shape's bounding capsule along its principal axis (a cylinder's
        along its own axis); ``"spheres"``: its bounding ball. A simplified distance never
        exceeds the exact one, so a posture clear by the simplified check is clear; the
        checked pairs are computed afresh (an SRDF's disabled pairs stay disabled). What it
        gives away is measured in ``docs/collision.md``.

        Raises:
            ValueError: ``kind`` is neither ``"capsules"`` nor ``"spheres"``.
        """
    def decomposed_collision(self, *, max_parts: int = 8, resolution: int = 64) -> Robot:
        """The robot with every collision mesh split into convex parts (parry's VHACD), which
        follow a concave mesh closer than its convex hull (the default shape).

        Each STL or OBJ mesh is read again from beside the URDF, voxelised with
        ``resolution`` voxels along its longest side and split into at most ``max_parts``
        parts, each the exact convex hull of the mesh triangles it holds, grown until every
        triangle lies in a part (a distance to the parts never exceeds the distance to the
        mesh); a mesh that cannot be read or split (COLLADA, a missing file) keeps its hull,
        which contains it. The checked
        pairs are computed afresh (an SRDF's disabled pairs stay disabled). The distance error
        against the real mesh and the cost of both shapes are measured in
        ``docs/collision.md``.

        Raises:
            ValueError: a robot not loaded from a URDF file (:meth:`from_urdf`), a
                ``max_parts`` of 0, a ``resolution`` outside 8..256.
        """
    def chain(self, base_link: str, tip_link: str) -> Robot:
        """The serial sub-model of the joints from ``base_link`` down to ``tip_link``.

        The chain is rooted at ``base_link``; links branching off the path are left out. A
        mimic joint whose leader is not on the path becomes independent.

        Raises:
            UnknownLinkError: an unknown link name.
            ValueError: ``tip_link`` is not below ``base_link``.
        """
    @property
    def name(self) -> str:
        """The robot's name."""
    @property
    def dof(self) -> int:
        """Number of coordinates of ``q``."""
    @property
    def joint_names(self) -> list[str]:
        """Names of the independent joints, in ``q`` order (``len == dof``)."""
    @property
    def link_names(self) -> list[str]:
        """Names of all links, root first."""
    @property
    def root_link(self) -> str:
        """Name of the root link (the reference frame)."""
    @property
    def total_mass(self) -> float:
        """Sum of the link masses [kg]."""
    @property
    def lower(self) -> _FloatArray:
        """Lower position limits, (dof,) [rad or m]; ``-inf`` for continuous joints."""
    @property
    def upper(self) -> _FloatArray:
        """Upper position limits, (dof,) [rad or m]; ``+inf`` for continuous joints."""
    @property
    def velocity_limits(self) -> _FloatArray:
        """Velocity limits, (dof,) [rad/s or m/s]; ``+inf`` where unknown."""
    def neutral(self) -> _FloatArray:
        """Zeros clipped into the limits, (dof,)."""
    def contact_points(self, link: str) -> _FloatArray:
        """Contact points the model data gives for ``link``, (k, 3) in the link frame."""
    @property
    def source_path(self) -> str | None:
        """The absolute path of the URDF file the robot was loaded from (``None`` otherwise)."""
    @property
    def chains(self) -> list[tuple[str, list[str]]]:
        """The kinematic chains (seed 4.1.2): serial runs of joints from the root or a branching
        link to a leaf or the next branching, each as (last link, its joints in ``q`` order)."""
    @property
    def link_parents(self) -> list[str | None]:
        """The parent link of each link, in ``link_names`` order (``None`` for the root)."""
    def geometries(self, kind: Literal["visual", "collision"] = "visual") -> list[dict[str, object]]:
        """The URDF ``<visual>`` (or ``<collision>``) shapes of every link.

        Each is a dictionary with ``link``, ``origin`` (a (4, 4) pose in the link frame),
        ``type`` (``"box"``, ``"sphere"``, ``"cylinder"``, ``"capsule"`` or ``"mesh"``) and the
        shape's parameters in metres: ``size`` (3 side lengths), ``radius``, ``length`` (along
        z), or ``filename`` (as written in the URDF) and ``scale``. D-H models have none but
        what is given them (the built-in NAO's capsules, see :func:`mikp.models.nao`).

        Raises:
            ValueError: ``kind`` is neither ``"visual"`` nor ``"collision"``.
        """
    def joint_values(self, q: npt.ArrayLike) -> dict[str, float]:
        """The value of every movable joint at ``q``, mimic followers included (``multiplier *
        leader + offset``), by joint name in the URDF's joint order: what Pinocchio, which keeps
        mimic joints as coordinates of their own, needs (see :mod:`mikp.interop`)."""
    def fk(self, q: npt.ArrayLike, base_pose: npt.ArrayLike | None = None) -> dict[str, _FloatArray]:
        """World pose (4, 4) of every link, by link name."""
    @property
    def collision_pairs(self) -> list[tuple[str, str]]:
        """The link pairs checked for self-collision, as ``(a, b)`` link names.

        Every pair of links with a collision shape except adjacent ones (a link and its
        nearest ancestor with a shape) and, with an SRDF, its ``disable_collisions`` pairs;
        without an SRDF, the pairs in collision at the neutral configuration, at every one or
        at none of 2000 random configurations (a fixed seed, as the MoveIt setup assistant
        samples) are skipped. Mesh shapes are their convex hull."""
    @property
    def collision_pair_reach(self) -> list[float]:
        """How far apart each pair of :attr:`collision_pairs` can get [m], in the same order: the
        largest distance of its links over the neutral and 2000 random configurations (the
        sampling's seed), up to 0.1 m (a pair found that far apart stops being measured).

        :class:`SelfCollision` keeps a pair below its margin (a tight fit by design, such as
        G1's hip pitch links turning inside the pelvis cover, never 4 mm from it) from touching
        (margin 0) instead. Found on first use (0.2 s for G1) and kept."""
    def distances(
        self, q: npt.ArrayLike, base_pose: npt.ArrayLike | None = None, obstacles: Obstacle | Sequence[Obstacle] | None = None
    ) -> list[PairDistance]:
        """Signed distances at ``q``, one record per checked pair: every pair of
        :attr:`collision_pairs`, then every link with a collision shape against every
        obstacle (a half-space too: here no link is a support). A link of several shapes
        reports its closest one.

        Example:
            >>> import mikp
            >>> robot = mikp.Robot.from_urdf_string(
            ...     '<robot name="r"><link name="a"><collision><geometry><sphere radius="0.1"/>'
            ...     '</geometry></collision></link></robot>')
            >>> [round(d.distance, 6) for d in robot.distances([], obstacles=mikp.Obstacle.half_space([0, 0, 1], -0.3))]
            [0.2]
        """
    def in_collision(
        self,
        q: npt.ArrayLike,
        base_pose: npt.ArrayLike | None = None,
        obstacles: Obstacle | Sequence[Obstacle] | None = None,
        margin: float = 0.0,
    ) -> bool:
        """Whether some pair of :meth:`distances` is closer than ``margin`` [m] at ``q``."""
    def link_pose(
        self,
        q: npt.ArrayLike,
        link: str,
        offset: npt.ArrayLike | None = None,
        base_pose: npt.ArrayLike | None = None,
        *,
        out: _FloatArray | None = None,
    ) -> _FloatArray:
        """World pose (4, 4) of ``link`` (times ``offset``, a pose in the link frame)."""
    def jacobian(
        self,
        q: npt.ArrayLike,
        link: str,
        offset: npt.ArrayLike | None = None,
        base_pose: npt.ArrayLike | None = None,
        *,
        out: _FloatArray | None = None,
    ) -> _FloatArray:
        """Geometric Jacobian (6, dof) of the point ``offset`` on ``link``: rows 0-2 linear,
        rows 3-5 angular velocity, world-aligned (seed Eq. 4.1-4.2)."""
    def relative_jacobian(
        self,
        q: npt.ArrayLike,
        support: str,
        target: str,
        target_offset: npt.ArrayLike | None = None,
        base_pose: npt.ArrayLike | None = None,
    ) -> _FloatArray:
        """Jacobian (6, dof) of the target point's pose relative to the support link's frame,
        world-aligned: ``J_target(p) - J_support(p)`` at the target point ``p`` (seed
        Eq. 4.3-4.5). Only joints on the tree path between the two links are non-zero."""
    def com(
        self,
        q: npt.ArrayLike,
        base_pose: npt.ArrayLike | None = None,
        subtree: str | None = None,
        *,
        out: _FloatArray | None = None,
    ) -> _FloatArray:
        """Centre of mass (3,) in the world of the whole robot (every link, root included), or
        of the links below and including ``subtree`` (seed Eq. 6.14-6.16).

        Raises:
            MikpError: the robot (or subtree) has no mass.
        """
    def com_jacobian(
        self, q: npt.ArrayLike, base_pose: npt.ArrayLike | None = None, *, out: _FloatArray | None = None
    ) -> _FloatArray:
        """Jacobian (3, dof) of the whole-body centre of mass (zeros for a massless robot)."""
    def link_pose_batch(
        self,
        qs: npt.ArrayLike,
        link: str,
        offset: npt.ArrayLike | None = None,
        base_pose: npt.ArrayLike | None = None,
        *,
        out: _FloatArray | None = None,
    ) -> _FloatArray:
        """:meth:`link_pose` for each row of ``qs`` (n, dof): (n, 4, 4), computed in parallel
        (``MemoryError`` when n rows, or their results, do not fit in memory: a broadcast view
        that costs numpy nothing can stand for more)."""
    def jacobian_batch(
        self,
        qs: npt.ArrayLike,
        link: str,
        offset: npt.ArrayLike | None = None,
        base_pose: npt.ArrayLike | None = None,
        *,
        out: _FloatArray | None = None,
    ) -> _FloatArray:
        """:meth:`jacobian` for each row of ``qs`` (n, dof): (n, 6, dof), computed in parallel
        (``MemoryError`` when n rows, or their results, do not fit in memory)."""
    def support_polygon(
        self,
        q: npt.ArrayLike,
        supports: _SupportSpec | Sequence[_SupportSpec],
        base_pose: npt.ArrayLike | None = None,
        gravity: npt.ArrayLike | None = None,
    ) -> _FloatArray:
        """The support polygon at ``q``: (h, 2) hull vertices, counter-clockwise as seen from
        above, in the plane normal to gravity (for the default ``-z``: world x, y)."""
    def support_region(
        self,
        q: npt.ArrayLike,
        supports: _SupportSpec | Sequence[_SupportSpec],
        base_pose: npt.ArrayLike | None = None,
        model: Literal["projected", "friction"] = "projected",
        mu: float = 0.7,
        sides: int = 8,
        gravity: npt.ArrayLike | None = None,
    ) -> _FloatArray:
        """The region the GCoM must stay in at ``q`` under ``model`` (see :class:`Stability`):
        (k, 2) vertices, counter-clockwise, in the plane coordinates of :meth:`gcom` and
        :meth:`support_polygon`. ``"friction"`` raises ``ValueError`` for contacts without any
        static equilibrium; a region of no area (one contact) has one or two vertices."""
    def stability_margin(
        self,
        q: npt.ArrayLike,
        supports: _SupportSpec | Sequence[_SupportSpec],
        base_pose: npt.ArrayLike | None = None,
        gravity: npt.ArrayLike | None = None,
    ) -> float:
        """Signed distance [m] of the ground-projected CoM to the support polygon's boundary at
        ``q`` (positive inside; a GCoM on the boundary is 0 and unstable)."""
    def gcom(
        self,
        q: npt.ArrayLike,
        supports: _SupportSpec | Sequence[_SupportSpec],
        base_pose: npt.ArrayLike | None = None,
        gravity: npt.ArrayLike | None = None,
    ) -> _FloatArray:
        """The ground-projected CoM (2,) in the support polygon's plane coordinates."""
    def plan(
        self,
        q0: npt.ArrayLike,
        steps: Sequence[Step],
        *,
        base_pose: npt.ArrayLike | None = None,
        constraints: _ConstraintSpec | Sequence[_ConstraintSpec] | None = None,
        interpolation: Literal["smooth", "linear", "spline", "bezier", "bezier3", "cartesian"] = "smooth",
        max_deviation: float = 0.005,
        joint_precision: float = 0.001,
        support_tolerance: float = 1e-4,
        timing: Literal["optimal", "min_jerk_segments"] = "optimal",
        speed: float = 1.0,
        duration: float | None = None,
        max_acceleration: float | npt.ArrayLike | None = None,
        stop_at_steps: bool = False,
        zmp: bool = True,
        smoothing: Literal["min_jerk"] | None = None,
        jerk_link: str | None = None,
        progress: bool | Callable[[int, int], object] | None = None,
        method: _Method = "auto",
        tol: float = 1e-6,
        max_iter: int = 200,
        restarts: int = 0,
        seed: int = 0,
        timeout: float | None = None,
        select: _Select = "first",
        top_k: int = 3,
        line_search: bool = True,
        max_step: float = 0.5,
        postures: Mapping[str, npt.ArrayLike] | None = None,
        minimal_motion: bool = False,
        iterates: bool = False,
    ) -> Plan:
        """Plans a motion through ``steps`` (seed chapter 7).

        Each step's goal posture is solved by IK from the previous one; between them, via points
        along the straight Cartesian line of the step's first target (Algorithm 13) keep the
        robot stable (with :class:`Stability`) and that target point within ``max_deviation``
        [m] of the line; each linear segment is certified at every instant by a bound on how
        fast the CoM and the point can move. One smooth path (a natural cubic spline, continuous
        accelerations) runs through all via points, each of its pieces certified the same way
        (a piece that fails is replaced by its linear segment, with a stop at both ends). The
        motion is timed time-optimally (TOPP-RA reachability analysis) within the joint
        velocity limits, the acceleration limits and, with stability, the ZMP (cart-table
        model) ``margin`` inside the support polygon, then smoothed so that accelerations are
        continuous; see ``docs/planning.md``.

        Args:
            q0: Start configuration.
            steps: The steps, in order.
            base_pose: The root's world pose at ``q0``.
            constraints: :class:`Stability` (kept, and certified, at every instant of the
                motion) and optimisation terms (:class:`JointChange`, :class:`Posture`, :class:`ComCentring`, which
                shape every IK solve of the plan).
            interpolation: ``"smooth"``: the natural cubic spline through every via point;
                ``"linear"`` joint interpolation between via points, stopping at each
                (``"cartesian"`` is the same motion: the straight line of Eq. 7.13 tracked by IK
                at the via points); ``"spline"`` (monotone cubic, no overshoot), ``"bezier"``
                (quadratic, the seed's) or ``"bezier3"``: one curve per step, stopping at each
                step's goal.
            max_deviation: Largest distance of the first target point from its line [m].
            joint_precision: Joint precision for the accuracy metric [rad].
            support_tolerance: Largest drift [m] of a further support between via points
                (linear joint motion between two postures that close a loop opens it slightly).
            timing: ``"optimal"``: time-optimal within the limits, smoothed;
                ``"min_jerk_segments"``: each segment rest to rest by the minimum-jerk law
                within the velocity limits, slowed until the ZMP keeps the margin.
            speed: Fraction of the fastest motion, in ``(0, 1]``: velocities scale with it,
                accelerations with its square (``speed=0.5`` takes twice as long).
            duration: Total duration [s] to stretch the motion to (instead of ``speed``); it
                must not be shorter than the fastest motion.
            max_acceleration: Joint acceleration limit [rad/s^2, m/s^2 for prismatic joints],
                one for all joints or one per joint (URDF has none; default 10 for every joint).
            stop_at_steps: Stop at each step's goal (by default the motion runs through them;
                it always stops where the supports change).
            zmp: With :class:`Stability`, keep the ZMP ``margin`` inside the support polygon
                in the timing; ``False`` times within the joint limits only (the GCoM's margin
                is still certified; ``metrics["min_zmp_margin"]`` is then ``None``), for
                comparisons.
            smoothing: ``None``: the smooth path has chord-length knots (the joint-space
                distance between via points); ``"min_jerk"``: the seed's minimum-jerk criterion
                (Eq. 6.34-6.39), the knots (chord lengths of the via points' joint values to the
                powers 1, 1/2 or 0, or of the jerk point's world positions to the powers 1, 1/2
                or 1/4) whose
                certified, timed path has the smallest integral of the squared Cartesian jerk
                of the jerk point at the plain path's duration (or ``duration``; when no
                candidate is that fast, at the least duration, at most 5 % longer, at which
                one is, the plain path stretched to it competing too); a minimisation over that family of knots, not over every path, see
                ``docs/planning.md``. Only ``interpolation="smooth"`` is shaped.
            jerk_link: The link whose point's jerk ``metrics["jerk"]`` measures and
                ``smoothing="min_jerk"`` lowers: ``None`` for the first step's first target
                point; a link name for its origin (or the first target's point when it is on
                that link).
            method, tol, max_iter, restarts, seed, select, top_k, line_search, max_step, postures, minimal_motion, iterates:
                Options of the IK solves, as in :meth:`solve`, except ``restarts``: 0 by
                default, because each solve is warm-started at the last via point to keep the
                segment short and many are expected to fail before a shorter step is taken,
                and ``minimal_motion``: ``False`` by default, because via points of fewer
                joints sit nearer their limits, where the spline gives way to pieces that stop
                (the NAO's reach demo stopped 6 times, 3.8 s instead of 3.0 s). With ``True``,
                each step's goal is solved stage by stage and its via points hold the joints
                that stage held.
            timeout: Time budget [s] of each IK solve (default none).
            progress: ``True`` for a progress bar on stderr (tqdm, from the ``viz`` extra), or
                a callable called with ``(steps done, steps)`` after each step; an exception
                it raises stops the plan and propagates.

        Returns:
            The plan; an unreachable step gives ``success=False`` and the plan up to there.

        Raises:
            ValueError: a ``q0`` outside the joint limits (a plan keeps them at every instant;
                the exception's ``joint``, ``value``, ``lower`` and ``upper`` say where), bad
                options or constraint parameters, a ``duration`` shorter than the fastest
                motion (the message gives it), a ``max_acceleration`` of neither one nor
                ``dof`` values, an unknown ``smoothing``.
            UnknownLinkError: an unknown ``jerk_link``.
            KeyboardInterrupt: Ctrl-C while planning (the plan stops within about 20 ms).
        """
    def path_metrics(
        self,
        waypoints: npt.ArrayLike,
        link: str,
        *,
        interpolation: Literal["linear", "spline", "bezier", "bezier3", "smooth", "cartesian"] = "linear",
        offset: npt.ArrayLike | None = None,
        base_pose: npt.ArrayLike | None = None,
        samples: int | None = None,
        joint_precision: float = 1e-3,
        support: _SupportSpec | None = None,
    ) -> dict[str, float | bool]:
        """Seed 7.1 metrics of the joint path through ``waypoints`` (k, dof) for the point
        ``offset`` on ``link`` (root fixed at ``base_pose``): ``D`` (Eq. 7.1), ``L`` (7.2-7.6),
        ``E`` (7.7), ``feasible``, ``min_sigma``, ``max_deviation`` (the largest distance of the
        point from its start-end segment), ``propagated`` (the position errors
        ``joint_precision`` propagates to, Eq. 7.10-7.11 ``sigma * sqrt(sum_j |J_j|^2)``, summed
        over the waypoints after the first) and ``accuracy`` (``propagated + max_deviation``:
        the aggregated deviation of the actual path from the planned one, seed Figures 7-8 to
        7-10), from ``samples`` intervals (``None``: 400).

        With ``support`` (a :class:`Support` or a link name), the metrics are those of the
        motion the robot really makes standing on it: the root moves so that the support keeps
        its world pose at the first waypoint (the root at ``base_pose`` there), as in a
        :class:`Plan`; a point on the root then travels too.

        Raises:
            ValueError: ``samples < 1`` or beyond ``2**63 - 1``; bad waypoints.
            TypeError: ``samples`` is not an integer.
            MemoryError: ``samples`` or the rows of ``waypoints`` do not fit in memory.
            UnknownLinkError: an unknown ``link`` or support link.
        """
    @property
    def postures(self) -> dict[str, _FloatArray]:
        """The model's named start postures (seed Algorithm 2's library; the built-in NAO's, or
        an SRDF's ``group_state`` elements, see :meth:`from_urdf`)."""
    @property
    def disabled_collisions(self) -> list[tuple[str, str]]:
        """Link pairs an SRDF exempts from collision checks (``<disable_collisions>``), as
        ``(link1, link2)`` names in link order; empty without an SRDF."""
    def solve(
        self,
        targets: Target | Sequence[Target],
        *,
        supports: _SupportSpec | Sequence[_SupportSpec] | None = None,
        q0: npt.ArrayLike | None = None,
        base_pose: npt.ArrayLike | None = None,
        constraints: _ConstraintSpec | Sequence[_ConstraintSpec] | None = None,
        method: _Method = "auto",
        tol: float = 1e-6,
        max_iter: int = 200,
        restarts: int = 64,
        seed: int = 0,
        timeout: float | None = None,
        select: _Select = "first",
        top_k: int = 3,
        line_search: bool = True,
        max_step: float = 0.5,
        postures: Mapping[str, npt.ArrayLike] | None = None,
        minimal_motion: bool = True,
        iterates: bool = False,
    ) -> Solution:
        """Solves the Multiple IKP: every target reaches its goal while every support stays put.

        Args:
            targets: The targets.
            supports: Links that keep their world pose at ``q0``; with supports the base is free.
                A plain link name is a :class:`Support` with its defaults (``["l_sole", "r_sole"]``).
            q0: Start configuration (default :meth:`neutral`).
            base_pose: The root's world pose at ``q0`` (default identity).
            method: The solver; ``"auto"`` is ``"damped"`` (Levenberg-Marquardt), or
                ``"hierarchical"`` when targets have several priority levels. See :data:`METHODS`.
            tol: Success tolerance on every equation: position [m] and rotation [rad].
            max_iter: Iterations per start (>= 0).
            restarts: Extra starts after ``q0``, run in parallel while none has succeeded
                (>= 0; default 64): restart 1 is the seed's Algorithm 2 start (the library
                posture of least residual), restart 16 its Algorithms 8 and 10 start (interval
                search from ``q0``, on models of at most 64 joints; it costs as much as tens of
                random starts, so it waits for the problems they miss), the others random
                within the limits; with supports they perturb ``q0`` by 10-40% of each
                joint's range. 0 is the single start from ``q0``. A start with more to come
                gives way after 3 iterations without a 5% merit decrease (``q0`` too when there
                are no supports: the random restarts are as good a start). When every start
                fails, the answer is the one that best keeps the supports and constraints, then
                the smallest residual. The default budget reaches at least 99.9% of targets
                reachable within the limits (docs/reliability.md); being a count, not a time,
                it gives the same answer for a seed on any machine and thread count.
            seed: Seed of the random starts (start i draws from its own stream).
            timeout: Wall-clock budget [s] for the whole solve.
            select: Among successes: ``"first"`` (lowest start index, reproducible),
                ``"min_change"`` (smallest change from ``q0``), ``"min_residual"``.
            top_k: Joints per iteration for ``method="top_k"`` and ``"top_k_seed"``.
            line_search: Halve steps that raise the cost (non-damped methods).
            max_step: Largest joint change per step [rad or m] (non-damped methods);
                ``math.inf`` for the seed's unbounded steps.
            postures: Extra named start postures for ``"posture_library"``, ``"mikp_star"`` and ``"mikp_star_seed"``.
            minimal_motion: Move only the chains the problem needs (default): first the
                joints from the root to the targets (a hand's arm), then, if that fails, also
                those between the first support and the targets and the other supports (the
                legs), and only then every joint (for a constraint: stability may need the
                arms). Joints outside the chain that answered stay exactly at ``q0``. Every
                method runs inside it, the literal ``*_seed`` variants too (their steps are
                the seed's); ``False`` runs the method on every joint at once, as the seed's
                whole-body iteration does. ``iterations`` counts the stage that answered.
            iterates: Record the configuration before every iteration in
                :attr:`Solution.iterates` (off by default: ``dof`` values per iteration).
            constraints: :class:`Stability`, :class:`SelfCollision`, :class:`Collision`,
                :class:`JointChange`, :class:`Posture`, :class:`ComCentring` terms. Every method takes them (as extra
                Jacobian rows, seed Eq. 6.2); with them ``"auto"`` uses the strict hierarchy
                (stability, then targets, then objectives). Only the priority-aware methods
                (``"auto"``, ``"hierarchical"``, ``"prioritized"``) keep objectives from trading
                off the targets. With collision constraints each start first descends without
                their rows (a tenth of the cost per iteration) and keeps that answer when the
                fresh check finds every margin kept; otherwise it goes on from there with every
                row. A plan's and a tracker's solves have every row from the start.

        Returns:
            The solution; ``success`` is checked by fresh forward kinematics.

        Raises:
            UnknownLinkError: a target or support names an unknown link.
            ValueError: bad ``q0``/``base_pose``, ``tol <= 0``, negative counts, an unknown
                method; stability without supports, without contact points or on a massless
                robot.
            KeyboardInterrupt: Ctrl-C while solving (the solve stops within about 20 ms).

        An empty target list is a problem like any other: only the supports (and constraints)
        must hold, so it succeeds at once when they do at ``q0``. A target on a support link
        is one more equation: consistent with the support, it is met; otherwise the solve fails
        honestly. ``restarts`` beyond what the time allows are bounded by ``timeout`` (a huge
        count without a timeout runs until a start succeeds).
        """
    def solve_batch(
        self,
        target_lists: Sequence[Target | Sequence[Target]],
        *,
        supports: _SupportSpec | Sequence[_SupportSpec] | None = None,
        q0: npt.ArrayLike | None = None,
        starts: npt.ArrayLike | None = None,
        base_pose: npt.ArrayLike | None = None,
        constraints: _ConstraintSpec | Sequence[_ConstraintSpec] | None = None,
        method: _Method = "auto",
        tol: float = 1e-6,
        max_iter: int = 200,
        restarts: int = 64,
        seed: int = 0,
        timeout: float | None = None,
        select: _Select = "first",
        top_k: int = 3,
        line_search: bool = True,
        max_step: float = 0.5,
        postures: Mapping[str, npt.ArrayLike] | None = None,
        minimal_motion: bool = True,
        iterates: bool = False,
        progress: bool | Callable[[int, int], object] | None = None,
    ) -> list[Solution]:
        """:meth:`solve` for each target list, in parallel (same supports, start and options).

        ``starts``: one start per target list, (n, dof), instead of ``q0`` for every problem
        (warm starts, such as a neighbour's answer); ``q0`` still places the supports, and each
        problem's restarts follow its own start. A start count other than the target lists'
        is a ValueError.

        ``progress``: ``True`` for a progress bar on stderr (tqdm, from the ``viz`` extra), or
        a callable called on the calling thread with ``(problems solved, problems)`` as the
        count grows (about every 20 ms, and once at the end); an exception it raises stops the
        batch and propagates."""
    def tracker(
        self,
        *,
        supports: Support | Sequence[Support] | None = None,
        constraints: _ConstraintSpec | Sequence[_ConstraintSpec] | None = None,
        dt: float = 0.01,
        q0: npt.ArrayLike | None = None,
        base_pose: npt.ArrayLike | None = None,
        method: _Method = "auto",
        tol: float = 1e-6,
        max_iter: int = 10,
        restarts: int = 0,
        seed: int = 0,
        timeout: float | None = None,
        select: _Select = "first",
        top_k: int = 3,
        line_search: bool = True,
        max_step: float = 0.5,
        postures: Mapping[str, npt.ArrayLike] | None = None,
    ) -> Tracker:
        """A tracking loop at control period ``dt`` (see :class:`Tracker`).

        Args:
            supports: Links that keep their world poses at ``q0`` for the whole run.
            constraints: :class:`Stability`, :class:`JointChange`, :class:`Posture`, :class:`ComCentring` terms, kept
                at every frame.
            dt: The control period [s] (> 0): each frame moves each joint at most
                ``velocity_limit * dt``.
            q0: The start (default :meth:`neutral`).
            base_pose: The root's (4, 4) world pose at ``q0`` (default identity).
            method: The solve options of every frame, as in :meth:`solve`, except
                ``max_iter``: 10 by default, which bounds the latency of the frames whose
                target is out of reach (a reachable one converges in a few iterations; one
                out of reach stops once an iteration gains less than 1 %, and the next frame
                goes on from its answer), and
                ``restarts``: 0 by default (a frame starts at the previous answer, and the next
                frame resumes one out of reach). :meth:`solve`'s ``minimal_motion`` and
                ``iterates`` are not taken: a frame is one start of the whole-body step from
                the previous answer (minimal motion's stages would multiply its latency).

        Raises:
            ValueError: ``dt <= 0``, and whatever :meth:`solve` refuses for the supports,
                constraints, start and options.
        """
    def velocity_step(
        self,
        q: npt.ArrayLike,
        targets: Target | Sequence[Target],
        dt: float,
        *,
        supports: Support | Sequence[Support] | None = None,
        constraints: _ConstraintSpec | Sequence[_ConstraintSpec] | None = None,
        base_pose: npt.ArrayLike | None = None,
        method: _Method = "auto",
        tol: float = 1e-6,
        max_iter: int = 10,
        restarts: int = 0,
        seed: int = 0,
        timeout: float | None = None,
        select: _Select = "first",
        top_k: int = 3,
        line_search: bool = True,
        max_step: float = 0.5,
        postures: Mapping[str, npt.ArrayLike] | None = None,
    ) -> tuple[_FloatArray, _FloatArray]:
        """One differential-IK step (as in Pink or mink loops): the :class:`Tracker` frame from
        ``q`` as velocities.

        Args:
            q: The current configuration (dof,).
            targets: The goals to move towards.
            dt: The step's duration [s] (> 0).
            supports: Links that stay at their world poses at ``q`` (the root then moves).
            constraints: Terms kept after the step, as in :meth:`solve`.
            base_pose: The root's (4, 4) world pose at ``q`` (default identity).
            method: The solve options, as in :meth:`solve` (``max_iter`` 10 and ``restarts`` 0
                by default, and no ``minimal_motion`` or ``iterates``, as for a
                :class:`Tracker` frame).

        Returns:
            ``(qd, base_twist)``: joint velocities (dof,) with ``|qd| <= velocity_limit``
            (3.0 where the URDF gives none), and the root's twist (6,) ``[vx, vy, vz, wx, wy,
            wz]`` in world axes (zero without supports). ``q + qd * dt`` is exactly the step's
            configuration.

        Raises:
            ValueError: ``dt <= 0``, and whatever :meth:`solve` refuses.
        """
    def com_batch(
        self, qs: npt.ArrayLike, base_pose: npt.ArrayLike | None = None, *, out: _FloatArray | None = None
    ) -> _FloatArray:
        """:meth:`com` for each row of ``qs`` (n, dof): (n, 3), computed in parallel (NaN rows
        for a massless robot; ``MemoryError`` when n rows do not fit in memory)."""
    def __reduce__(self) -> tuple[Callable[[tuple[object, ...]], Robot], tuple[tuple[object, ...]]]:
        """Pickling: ``(mikp._pickle.robot, (recipe,))``, the recipe being the calls that made
        the robot (a URDF file is read again from its absolute path, so a process on another
        machine needs the same files at the same place)."""

def defaults() -> dict[str, dict[str, object]]:
    """The core's default of every keyword a call leaves out, by call (``"solve"`` for the solve
    options of :meth:`Robot.solve`, :meth:`Robot.solve_batch` and :meth:`Robot.plan`, ``"plan"``,
    ``"tracker"``, ``"frame"`` (the solve options of :meth:`Robot.tracker` and
    :meth:`Robot.velocity_step` that differ), ``"Target"``, ``"Stability"``, ``"JointChange"``, ``"Posture"``, ``"ComCentring"``): keyword -> value. The
    defaults are defined once, in the Rust core; these stubs show the same values."""

def _internal_error_for_tests(in_thread: bool = False) -> None:
    """Panics inside mikp's panic guard (a test hook): raises :class:`MikpError`."""

def nao() -> Robot:
    """The built-in NAO, RHipYawPitch coupled to LHipYawPitch (dof 23)."""

def nao_independent_hips() -> Robot:
    """The built-in NAO with independent hip yaw-pitch joints (dof 24)."""
