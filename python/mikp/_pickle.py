"""Pickling for mikp's objects, so that they can be sent to other processes (the Ray backend
of :mod:`mikp.maps` and :mod:`mikp.batch`, multiprocessing).

A :class:`mikp.Robot` pickles as the calls that made it (its ``__reduce__`` gives the recipe
to :func:`robot`); a target or a support as its exact state (:func:`target`, :func:`support`:
poses as stored quaternions, so an unpickled one is the same bits); the constraints and
obstacles as their constructors' arguments, read back from their properties
(:func:`register`; an obstacle's pose as its stored quaternion, :func:`obstacle`)."""

from __future__ import annotations

import copyreg
import warnings
from typing import Any

from mikp import _mikp


def robot(recipe: tuple[Any, ...]) -> _mikp.Robot:
    """Makes the robot of a recipe ``(kind, *arguments)`` again, without repeating the load
    warnings the first load gave."""
    kind, *args = recipe
    if kind == "urdf":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", _mikp.ModelWarning)
            return _mikp.Robot.from_urdf(args[0], srdf=args[1])
    if kind == "urdf_string":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", _mikp.ModelWarning)
            return _mikp.Robot.from_urdf_string(args[0])
    if kind == "nao":
        return _mikp.nao() if args[0] else _mikp.nao_independent_hips()
    if kind == "chain":
        return robot(args[0]).chain(args[1], args[2])
    if kind == "simplified":
        return robot(args[0]).simplified_collision(args[1])
    if kind == "decomposed":
        return robot(args[0]).decomposed_collision(max_parts=args[1], resolution=args[2])
    raise ValueError(f"unknown robot recipe {kind!r}")


def target(state: tuple[Any, ...]) -> _mikp.Target:
    """The target of the state its ``__reduce__`` gave (its poses as exact quaternions)."""
    return _mikp.Target._from_state(*state)  # type: ignore[attr-defined, no-any-return]


def support(state: tuple[Any, ...]) -> _mikp.Support:
    """The support of the state its ``__reduce__`` gave (its offset as an exact quaternion)."""
    return _mikp.Support._from_state(*state)  # type: ignore[attr-defined, no-any-return]


def _stability(s: _mikp.Stability) -> tuple[Any, ...]:
    keywords = dict(model=s.model, mu=s.mu, sides=s.sides, gravity=s.gravity, priority=s.priority)
    return _call, (_mikp.Stability, (s.margin,), keywords)


def _joint_change(c: _mikp.JointChange) -> tuple[Any, ...]:
    return _call, (_mikp.JointChange, (c.weight,), dict(priority=c.priority))


def _posture(c: _mikp.Posture) -> tuple[Any, ...]:
    return _call, (_mikp.Posture, (c.q, c.weight), dict(priority=c.priority))


def _com_centring(c: _mikp.ComCentring) -> tuple[Any, ...]:
    return _call, (_mikp.ComCentring, (c.point, c.weight), dict(priority=c.priority))


def _self_collision(c: _mikp.SelfCollision) -> tuple[Any, ...]:
    return _call, (_mikp.SelfCollision, (c.margin,), dict(activation=c.activation, priority=c.priority))


def _collision(c: _mikp.Collision) -> tuple[Any, ...]:
    return _call, (_mikp.Collision, (c.obstacles, c.margin), dict(activation=c.activation, priority=c.priority))


def _obstacle(o: _mikp.Obstacle) -> tuple[Any, ...]:
    p = o.parameters
    if o.kind == "half_space":
        return _mikp.Obstacle.half_space, (p["normal"], p["offset"], o.name)
    shape = {"box": ("size",), "sphere": ("radius",), "capsule": ("radius", "length"), "cylinder": ("radius", "length")}
    args = tuple(p[k] for k in shape.get(o.kind, ("vertices",)))
    return obstacle, (o.kind, (*args, None, o.name), o._pose_state())  # type: ignore[attr-defined]


def obstacle(kind: str, args: tuple[Any, ...], pose: list[float]) -> _mikp.Obstacle:
    """The obstacle ``Obstacle.<kind>(*args)`` at the stored pose ``pose`` (exact)."""
    return getattr(_mikp.Obstacle, kind)(*args)._placed(pose)  # type: ignore[no-any-return]


def _call(cls: Any, args: tuple[Any, ...], keywords: dict[str, Any]) -> Any:
    """``cls(*args, **keywords)``: a constructor with keyword-only arguments, unpickled."""
    return cls(*args, **keywords)


def register() -> None:
    """Registers the problem parts' reducers with :mod:`copyreg` (done on ``import mikp``)."""
    reducers: dict[type, Any] = {
        _mikp.Stability: _stability,
        _mikp.JointChange: _joint_change,
        _mikp.Posture: _posture,
        _mikp.ComCentring: _com_centring,
        _mikp.SelfCollision: _self_collision,
        _mikp.Collision: _collision,
        _mikp.Obstacle: _obstacle,
    }
    for cls, reducer in reducers.items():
        copyreg.pickle(cls, reducer)
