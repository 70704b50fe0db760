"""Configurations to and from Pinocchio, so that mikp's answers drive Pinocchio, Pink or a
controller built on them, and their states start mikp's solves.

mikp's ``q`` holds the independent joints in :attr:`mikp.Robot.joint_names` order, and the
root's world pose is a separate (4, 4) ``base_pose``. A Pinocchio model built from the same
URDF orders its joints its own way, keeps mimic joints as coordinates (Pinocchio 4.1's
``buildModelFromUrdf``), writes continuous joints as ``(cos, sin)`` and, built with a
``JointModelFreeFlyer`` root, starts ``q`` with the base: position ``x y z`` then the
orientation quaternion ``qx qy qz qw`` (scalar last, Pinocchio's ``XYZQUAT``). Joints are
matched by name. Pinocchio is imported only when these functions are called: it is not a
dependency of mikp.

>>> import pinocchio as pin  # doctest: +SKIP
>>> model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())  # doctest: +SKIP
>>> q_pin = mikp.interop.to_pinocchio(robot, model, sol.q, sol.base_pose)  # doctest: +SKIP
>>> q, base_pose = mikp.interop.from_pinocchio(robot, model, q_pin)  # doctest: +SKIP
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

import mikp

_FloatArray = npt.NDArray[np.float64]

__all__ = ["from_pinocchio", "to_pinocchio"]


def _joints(robot: mikp.Robot, pin_model: Any) -> list[tuple[str, Any]]:
    """The Pinocchio model's joints after the universe as ``(name, joint model)``, checked to
    match ``robot``: every mikp joint is there, every other Pinocchio joint is the free-flyer
    root or a mimic follower mikp has."""
    joints = [(str(pin_model.names[j]), pin_model.joints[j]) for j in range(1, pin_model.njoints)]
    names = {n for n, _ in joints}
    missing = [n for n in robot.joint_names if n not in names]
    if missing:
        raise ValueError(f"the Pinocchio model {pin_model.name!r} has no joint {', '.join(map(repr, missing))} of {robot.name}")
    movable = set(robot.joint_values(robot.neutral()))
    for k, (name, joint) in enumerate(joints):
        free_flyer = k == 0 and joint.shortname() == "JointModelFreeFlyer"
        if name not in movable and not free_flyer:
            raise ValueError(f"the Pinocchio joint {name!r} ({joint.shortname()}) is not a joint of {robot.name}")
    return joints


def _has_free_flyer(joints: list[tuple[str, Any]]) -> bool:
    return bool(joints) and joints[0][1].shortname() == "JointModelFreeFlyer"


def to_pinocchio(robot: mikp.Robot, pin_model: Any, q: npt.ArrayLike, base_pose: npt.ArrayLike | None = None) -> _FloatArray:
    """Pinocchio's configuration (``pin_model.nq``,) for mikp's ``q`` with the root at
    ``base_pose`` (default: the identity).

    For a free-flyer model the first 7 values are the base: ``x y z qx qy qz qw`` (Pinocchio's
    ``XYZQUAT``, quaternion scalar last); a fixed-base model takes only the identity base
    pose. Mimic joints get ``multiplier * leader + offset`` (:meth:`mikp.Robot.joint_values`),
    continuous joints ``(cos, sin)``.

    Raises:
        ValueError: the models do not match (a joint of one missing in the other), a
            ``base_pose`` other than the identity for a fixed-base model, a joint type
            mikp does not have; bad ``q`` or ``base_pose`` (as :meth:`mikp.Robot.fk`).
        ImportError: Pinocchio is not installed.
    """
    import pinocchio as pin  # type: ignore[import-untyped]  # optional: only for this call

    joints = _joints(robot, pin_model)
    values = robot.joint_values(q)
    base = np.eye(4) if base_pose is None else np.asarray(base_pose, dtype=float)
    robot.link_pose(robot.neutral(), robot.root_link, base_pose=base)  # checks base_pose
    out = np.asarray(pin.neutral(pin_model), dtype=float).copy()
    for name, joint in joints:
        i, nq, kind = joint.idx_q, joint.nq, joint.shortname()
        if kind == "JointModelFreeFlyer":
            out[i : i + 7] = np.asarray(pin.SE3ToXYZQUAT(pin.SE3(base[:3, :3], base[:3, 3])), dtype=float)
        elif nq == 1:
            out[i] = values[name]
        elif nq == 2:  # a continuous (unbounded revolute) joint
            out[i : i + 2] = np.cos(values[name]), np.sin(values[name])
        elif nq != 0:  # nq == 0: a JointModelMimic, whose value Pinocchio derives itself
            raise ValueError(f"the Pinocchio joint {name!r} is a {kind}, which mikp does not have")
    if not _has_free_flyer(joints) and not np.allclose(base, np.eye(4), atol=1e-12, rtol=0):
        raise ValueError(
            f"the Pinocchio model {pin_model.name!r} has a fixed base: it cannot take a base_pose other than the "
            "identity (build it with pin.JointModelFreeFlyer() as root joint)"
        )
    return out


def from_pinocchio(robot: mikp.Robot, pin_model: Any, q_pin: npt.ArrayLike) -> tuple[_FloatArray, _FloatArray]:
    """mikp's ``(q, base_pose)`` for Pinocchio's configuration ``q_pin`` (``pin_model.nq``,):
    the independent joints by name, the base from a free-flyer model's first 7 values
    (``x y z qx qy qz qw``, the quaternion normalised) or the identity. Mimic followers are
    not read (mikp derives them from their leaders).

    Raises:
        ValueError: the models do not match, ``q_pin`` has another length or is not finite, a
            joint type mikp does not have.
        ImportError: Pinocchio is not installed.
    """
    import pinocchio as pin  # optional: only for this call

    joints = _joints(robot, pin_model)
    qp = np.asarray(q_pin, dtype=float)
    if qp.shape != (pin_model.nq,):
        raise ValueError(f"q_pin must have shape ({pin_model.nq},) for the Pinocchio model {pin_model.name!r}, got {qp.shape}")
    if not np.all(np.isfinite(qp)):
        raise ValueError("q_pin must be finite")
    base = np.eye(4)
    value: dict[str, float] = {}
    for name, joint in joints:
        i, nq, kind = joint.idx_q, joint.nq, joint.shortname()
        if kind == "JointModelFreeFlyer":
            xyzquat = qp[i : i + 7].copy()
            n = np.linalg.norm(xyzquat[3:])
            if n < 1e-9:
                raise ValueError("q_pin's base quaternion (values 3 to 6) is zero")
            xyzquat[3:] /= n
            base = np.asarray(pin.XYZQUATToSE3(xyzquat).homogeneous, dtype=float)
        elif nq == 1:
            value[name] = float(qp[i])
        elif nq == 2:
            value[name] = float(np.arctan2(qp[i + 1], qp[i]))
        elif nq != 0:
            raise ValueError(f"the Pinocchio joint {name!r} is a {kind}, which mikp does not have")
    q = np.array([value[name] for name in robot.joint_names])
    return q, base
