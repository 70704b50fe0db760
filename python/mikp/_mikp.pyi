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
    "per_chain",
    "interval_init",
    "mikp_star",
    "damped",
]
_Select: TypeAlias = Literal["first", "min_change", "min_residual"]
_ConstraintSpec: TypeAlias = "Stability | JointChange | Posture"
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
    """A link name the robot does not have; the message lists close matches."""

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

    Raises:
        ValueError: a goal of another shape, a non-rigid or non-finite pose, a weight <= 0,
            a negative priority, a mask that constrains nothing.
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

@final
class Support:
    """A link that stays where it is at ``q0`` (a foot on the floor, a hand on a table).

    With supports the reference frame is free: the solver moves the base so that every support
    keeps its world pose, and the solution reports the implied ``base_pose``.
    """

    def __new__(cls, link: str, offset: npt.ArrayLike | None = None, contacts: npt.ArrayLike | None = None) -> Support:
        """Args:
            link: The link name.
            offset: The support frame, a (4, 4) pose in the link frame.
            contacts: (k, 3) contact points in the link frame for the support polygon; by
                default the model's own (the NAO's sole outline) or the corners and rims of the
                link's primitive collision shapes.
        """
    @property
    def link(self) -> str: ...
    @property
    def offset(self) -> _FloatArray: ...
    @property
    def contacts(self) -> _FloatArray | None: ...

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

    Args:
        margin: Required signed distance to the hull boundary [m] (negative tolerates the GCoM
            outside by that much).
        gravity: Gravity direction (default ``(0, 0, -1)``); only its direction counts.
        priority: Priority level (default -1: before the targets' default 0).
    """

    def __new__(cls, margin: float = 0.01, *, gravity: npt.ArrayLike | None = None, priority: int | None = None) -> Stability: ...
    @property
    def margin(self) -> float: ...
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
        after the first, then the targets (fresh check)."""
    @property
    def history(self) -> _FloatArray:
        """(iterations, 2): residual before and RMS step of each iteration."""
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
    def __bool__(self) -> bool: ...

@final
class Step:
    """One step of a plan: ``targets`` to reach while ``supports`` keep their poses at the
    step's start."""

    def __new__(cls, targets: Target | Sequence[Target], supports: Support | Sequence[Support] | None = None) -> Step: ...
    @property
    def targets(self) -> list[Target]: ...
    @property
    def supports(self) -> list[Support]: ...

@final
class Plan:
    """A planned, timed motion (:meth:`Robot.plan`)."""

    @property
    def waypoints(self) -> _FloatArray:
        """(k, dof): the start, then per step its via points (linear plans) or the knots of
        its curve (spline and Bezier plans: the start and goal of each step), its goal last."""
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
        """Every step's goal was reached, every sample is within the joint limits and, when
        stability was asked for, the plan is :attr:`stable`; otherwise the plan holds the
        motion of the steps completed (up to the first one that failed)."""
    @property
    def stable(self) -> bool:
        """Stability was asked for and holds at every instant: certified for every interpolation
        (see the docs; a spline or Bezier curve as a whole, by a bound on its joint speeds)."""
    @property
    def steps_reached(self) -> int: ...
    @property
    def metrics(self) -> dict[str, float | bool | None]:
        """``D``, ``L``, ``E`` (seed Eq. 7.1, 7.2-7.6, 7.7), ``min_margin``, ``min_zmp_margin``,
        ``min_sigma``, ``max_deviation``, ``accuracy`` (Eq. 7.10-7.11), ``feasible``."""
    def sample(self, t: float) -> tuple[_FloatArray, _FloatArray]:
        """``(q, base_pose)`` at time ``t`` [s] (clamped into the plan)."""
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
    """

    @staticmethod
    def from_urdf(path: str | PathLike[str], srdf: str | PathLike[str] | None = None) -> Robot:
        """Loads a robot from a URDF file, and optionally its SRDF.

        A mimic follower's limits bound its leader: the leader's limits are narrowed so that
        ``multiplier * leader + offset`` stays within the follower's.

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
                element: an inertia tensor that is not symmetric or not positive semi-definite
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
        """Loads a robot from URDF text (same checks and warnings as :meth:`from_urdf`)."""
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
        z), or ``filename`` (as written in the URDF) and ``scale``. D-H models have none.

        Raises:
            ValueError: ``kind`` is neither ``"visual"`` nor ``"collision"``.
        """
    def fk(self, q: npt.ArrayLike, base_pose: npt.ArrayLike | None = None) -> dict[str, _FloatArray]:
        """World pose (4, 4) of every link, by link name."""
    def link_pose(
        self, q: npt.ArrayLike, link: str, offset: npt.ArrayLike | None = None, base_pose: npt.ArrayLike | None = None
    ) -> _FloatArray:
        """World pose (4, 4) of ``link`` (times ``offset``, a pose in the link frame)."""
    def jacobian(
        self, q: npt.ArrayLike, link: str, offset: npt.ArrayLike | None = None, base_pose: npt.ArrayLike | None = None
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
    def com(self, q: npt.ArrayLike, base_pose: npt.ArrayLike | None = None, subtree: str | None = None) -> _FloatArray:
        """Centre of mass (3,) in the world of the whole robot (every link, root included), or
        of the links below and including ``subtree`` (seed Eq. 6.14-6.16).

        Raises:
            MikpError: the robot (or subtree) has no mass.
        """
    def com_jacobian(self, q: npt.ArrayLike, base_pose: npt.ArrayLike | None = None) -> _FloatArray:
        """Jacobian (3, dof) of the whole-body centre of mass (zeros for a massless robot)."""
    def link_pose_batch(
        self, qs: npt.ArrayLike, link: str, offset: npt.ArrayLike | None = None, base_pose: npt.ArrayLike | None = None
    ) -> _FloatArray:
        """:meth:`link_pose` for each row of ``qs`` (n, dof): (n, 4, 4), computed in parallel
        (``MemoryError`` when n rows, or their results, do not fit in memory: a broadcast view
        that costs numpy nothing can stand for more)."""
    def jacobian_batch(
        self, qs: npt.ArrayLike, link: str, offset: npt.ArrayLike | None = None, base_pose: npt.ArrayLike | None = None
    ) -> _FloatArray:
        """:meth:`jacobian` for each row of ``qs`` (n, dof): (n, 6, dof), computed in parallel
        (``MemoryError`` when n rows, or their results, do not fit in memory)."""
    def support_polygon(
        self,
        q: npt.ArrayLike,
        supports: Support | Sequence[Support],
        base_pose: npt.ArrayLike | None = None,
        gravity: npt.ArrayLike | None = None,
    ) -> _FloatArray:
        """The support polygon at ``q``: (h, 2) hull vertices, counter-clockwise as seen from
        above, in the plane normal to gravity (for the default ``-z``: world x, y)."""
    def stability_margin(
        self,
        q: npt.ArrayLike,
        supports: Support | Sequence[Support],
        base_pose: npt.ArrayLike | None = None,
        gravity: npt.ArrayLike | None = None,
    ) -> float:
        """Signed distance [m] of the ground-projected CoM to the support polygon's boundary at
        ``q`` (positive inside; a GCoM on the boundary is 0 and unstable)."""
    def gcom(
        self,
        q: npt.ArrayLike,
        supports: Support | Sequence[Support],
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
        interpolation: Literal["linear", "spline", "bezier", "bezier3", "cartesian"] = "linear",
        max_deviation: float = 0.005,
        joint_precision: float = 0.001,
        support_tolerance: float = 1e-4,
        progress: Callable[[int, int], object] | None = None,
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
    ) -> Plan:
        """Plans a motion through ``steps`` (seed chapter 7).

        Each step's goal posture is solved by IK from the previous one; between them, via points
        along the straight Cartesian line of the step's first target (Algorithm 13) keep the
        robot stable (with :class:`Stability`) and that target point within ``max_deviation``
        [m] of the line; each linear segment is certified at every instant by a bound on how
        fast the CoM and the point can move. The motion is timed by a minimum-jerk law within
        the joints' velocity limits and slowed where the ZMP (cart-table model) would leave the
        support polygon's margin.

        Args:
            q0: Start configuration.
            steps: The steps, in order.
            base_pose: The root's world pose at ``q0``.
            constraints: :class:`Stability` (kept, and certified, at every instant of the
                motion) and optimisation terms (:class:`JointChange`, :class:`Posture`, which
                shape every IK solve of the plan).
            interpolation: ``"linear"`` joint interpolation between via points (``"cartesian"``
                is the same motion: the straight line of Eq. 7.13 tracked by IK at the via
                points), ``"spline"`` (monotone cubic, no overshoot), ``"bezier"`` (quadratic,
                the seed's) or ``"bezier3"``.
            max_deviation: Largest distance of the first target point from its line [m].
            joint_precision: Joint precision for the accuracy metric [rad].
            support_tolerance: Largest drift [m] of a further support between via points
                (linear joint motion between two postures that close a loop opens it slightly).
            method, tol, max_iter, restarts, seed, select, top_k, line_search, max_step, postures:
                Options of the IK solves, as in :meth:`solve`.
            timeout: Time budget [s] of each IK solve (default none).
            progress: Called with ``(steps done, steps)`` after each step; an exception it
                raises stops the plan and propagates.

        Returns:
            The plan; an unreachable step gives ``success=False`` and the plan up to there.

        Raises:
            ValueError: a ``q0`` outside the joint limits (a plan keeps them at every instant;
                the exception's ``joint``, ``value``, ``lower`` and ``upper`` say where), bad
                options or constraint parameters.
            KeyboardInterrupt: Ctrl-C while planning (the plan stops within about 20 ms).
        """
    def path_metrics(
        self,
        waypoints: npt.ArrayLike,
        link: str,
        *,
        interpolation: Literal["linear", "spline", "bezier", "bezier3", "cartesian"] = "linear",
        offset: npt.ArrayLike | None = None,
        base_pose: npt.ArrayLike | None = None,
        samples: int | None = None,
        joint_precision: float = 1e-3,
    ) -> dict[str, float | bool]:
        """Seed 7.1 metrics of the joint path through ``waypoints`` (k, dof) for the point
        ``offset`` on ``link`` (root fixed at ``base_pose``): ``D`` (Eq. 7.1), ``L`` (7.2-7.6),
        ``E`` (7.7), ``feasible``, ``min_sigma``, ``accuracy`` (7.10-7.11), ``max_deviation``,
        from ``samples`` intervals (``None``: 400).

        Raises:
            ValueError: ``samples < 1`` or beyond ``2**63 - 1``; bad waypoints.
            TypeError: ``samples`` is not an integer.
            MemoryError: ``samples`` or the rows of ``waypoints`` do not fit in memory.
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
        supports: Support | Sequence[Support] | None = None,
        q0: npt.ArrayLike | None = None,
        base_pose: npt.ArrayLike | None = None,
        constraints: _ConstraintSpec | Sequence[_ConstraintSpec] | None = None,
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
    ) -> Solution:
        """Solves the Multiple IKP: every target reaches its goal while every support stays put.

        Args:
            targets: The targets.
            supports: Links that keep their world pose at ``q0``; with supports the base is free.
            q0: Start configuration (default :meth:`neutral`).
            base_pose: The root's world pose at ``q0`` (default identity).
            method: The solver; ``"auto"`` is ``"damped"`` (Levenberg-Marquardt), or
                ``"hierarchical"`` when targets have several priority levels. See :data:`METHODS`.
            tol: Success tolerance on every equation: position [m] and rotation [rad].
            max_iter: Iterations per start (>= 0).
            restarts: Extra random starts within the limits, run in parallel (>= 0); with
                supports they perturb ``q0`` by 10-40% of each joint's range. When every
                start fails, the answer is the one that best keeps the supports and constraints,
                then the smallest residual.
            seed: Seed of the random starts (start i draws from its own stream).
            timeout: Wall-clock budget [s] for the whole solve.
            select: Among successes: ``"first"`` (lowest start index, reproducible),
                ``"min_change"`` (smallest change from ``q0``), ``"min_residual"``.
            top_k: Joints per iteration for ``method="top_k"``.
            line_search: Halve steps that raise the cost (non-damped methods).
            max_step: Largest joint change per step [rad or m] (non-damped methods);
                ``math.inf`` for the seed's unbounded steps.
            postures: Extra named start postures for ``"posture_library"`` and ``"mikp_star"``.
            constraints: :class:`Stability`, :class:`JointChange`, :class:`Posture` terms.
                Every method takes them (as extra Jacobian rows, seed Eq. 6.2); with them
                ``"auto"`` uses the strict hierarchy (stability, then targets, then
                objectives). Only the priority-aware methods (``"auto"``, ``"hierarchical"``,
                ``"prioritized"``) keep objectives from trading off the targets.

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
        supports: Support | Sequence[Support] | None = None,
        q0: npt.ArrayLike | None = None,
        base_pose: npt.ArrayLike | None = None,
        constraints: _ConstraintSpec | Sequence[_ConstraintSpec] | None = None,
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
    ) -> list[Solution]:
        """:meth:`solve` for each target list, in parallel (same supports, start and options)."""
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
        max_iter: int = 40,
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
            constraints: :class:`Stability`, :class:`JointChange`, :class:`Posture` terms, kept
                at every frame.
            dt: The control period [s] (> 0): each frame moves each joint at most
                ``velocity_limit * dt``.
            q0: The start (default :meth:`neutral`).
            base_pose: The root's (4, 4) world pose at ``q0`` (default identity).
            method: The solve options of every frame, as in :meth:`solve`, except
                ``max_iter``: 40 by default, which bounds the latency of the frames whose
                target is out of reach (a reachable one converges in a few iterations).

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
        max_iter: int = 40,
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
            method: The solve options, as in :meth:`solve` (``max_iter`` 40 by default, as
                for a :class:`Tracker` frame).

        Returns:
            ``(qd, base_twist)``: joint velocities (dof,) with ``|qd| <= velocity_limit``
            (3.0 where the URDF gives none), and the root's twist (6,) ``[vx, vy, vz, wx, wy,
            wz]`` in world axes (zero without supports). ``q + qd * dt`` is exactly the step's
            configuration.

        Raises:
            ValueError: ``dt <= 0``, and whatever :meth:`solve` refuses.
        """
    def com_batch(self, qs: npt.ArrayLike, base_pose: npt.ArrayLike | None = None) -> _FloatArray:
        """:meth:`com` for each row of ``qs`` (n, dof): (n, 3), computed in parallel (NaN rows
        for a massless robot; ``MemoryError`` when n rows do not fit in memory)."""

def defaults() -> dict[str, dict[str, object]]:
    """The core's default of every keyword a call leaves out, by call (``"solve"`` for the solve
    options of :meth:`Robot.solve`, :meth:`Robot.solve_batch` and :meth:`Robot.plan`, ``"plan"``,
    ``"tracker"``, ``"frame"`` (the solve options of :meth:`Robot.tracker` and
    :meth:`Robot.velocity_step` that differ), ``"Target"``, ``"Stability"``, ``"JointChange"``, ``"Posture"``): keyword -> value. The
    defaults are defined once, in the Rust core; these stubs show the same values."""

def _internal_error_for_tests(in_thread: bool = False) -> None:
    """Panics inside mikp's panic guard (a test hook): raises :class:`MikpError`."""

def nao() -> Robot:
    """The built-in NAO, RHipYawPitch coupled to LHipYawPitch (dof 23)."""

def nao_independent_hips() -> Robot:
    """The built-in NAO with independent hip yaw-pitch joints (dof 24)."""
