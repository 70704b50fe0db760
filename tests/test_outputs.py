"""Result arrays of the kinematics queries (issue 16): new arrays own their memory and outlive
the robot; ``out=`` arrays are filled in place and returned, and any unusable one raises a
typed exception before anything is computed.

Values are checked against Pinocchio (poses, CoM) through ``pin_fk.PinFK``; ``out=`` results
are compared with the plain calls exactly.
"""

from __future__ import annotations

import gc
import sys
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from conftest import urdf_path

import mikp
from pin_fk import PinFK

TIP = "panda_link8"


def panda() -> mikp.Robot:
    return mikp.Robot.from_urdf(urdf_path("panda"))


def configurations(robot: mikp.Robot, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return robot.lower + (robot.upper - robot.lower) * rng.random((n, robot.dof))


#: name -> (call(robot, q or qs, **kw), result shape for dof and n rows, batch?)
CALLS: dict[str, tuple[Callable[..., np.ndarray], Callable[[int, int], tuple[int, ...]], bool]] = {
    "link_pose": (lambda r, q, **kw: r.link_pose(q, TIP, **kw), lambda d, n: (4, 4), False),
    "jacobian": (lambda r, q, **kw: r.jacobian(q, TIP, **kw), lambda d, n: (6, d), False),
    "com": (lambda r, q, **kw: r.com(q, **kw), lambda d, n: (3,), False),
    "com_jacobian": (lambda r, q, **kw: r.com_jacobian(q, **kw), lambda d, n: (3, d), False),
    "link_pose_batch": (lambda r, qs, **kw: r.link_pose_batch(qs, TIP, **kw), lambda d, n: (n, 4, 4), True),
    "jacobian_batch": (lambda r, qs, **kw: r.jacobian_batch(qs, TIP, **kw), lambda d, n: (n, 6, d), True),
    "com_batch": (lambda r, qs, **kw: r.com_batch(qs, **kw), lambda d, n: (n, 3), True),
}


def test_results_own_their_memory_and_outlive_the_robot() -> None:
    robot = panda()
    qs = configurations(robot, 5, seed=1)
    single = {name: call(robot, qs[0]) for name, (call, _, batch) in CALLS.items() if not batch}
    batches = {name: call(robot, qs) for name, (call, _, batch) in CALLS.items() if batch}
    # A second query must not change the first's result (no view of a reused buffer).
    later = {name: call(robot, qs[1]) for name, (call, _, batch) in CALLS.items() if not batch}
    # No result refers to the robot: this frame's name is its only reference (plus the call's).
    assert sys.getrefcount(robot) <= 2
    del robot
    gc.collect()
    for name, arr in {**single, **batches}.items():
        assert arr.dtype == np.float64 and arr.flags.c_contiguous and arr.flags.writeable, name
        # Either numpy owns the memory, or the array keeps its owner alive (a batch's buffer).
        assert arr.flags.owndata or arr.base is not None, name
        assert not np.array_equal(single.get(name, arr), later.get(name, arr + 1)), name
    fresh = panda()
    pin = PinFK(fresh, urdf_path("panda"))
    np.testing.assert_allclose(single["link_pose"], pin.pose(qs[0], TIP), atol=1e-9)
    np.testing.assert_allclose(later["link_pose"], pin.pose(qs[1], TIP), atol=1e-9)
    np.testing.assert_allclose(single["com"], pin.com(qs[0], np.eye(4)), atol=1e-9)
    for i, q in enumerate(qs):
        np.testing.assert_allclose(batches["link_pose_batch"][i], pin.pose(q, TIP), atol=1e-9)
        np.testing.assert_allclose(batches["com_batch"][i], pin.com(q, np.eye(4)), atol=1e-9)
        np.testing.assert_array_equal(batches["jacobian_batch"][i], fresh.jacobian(q, TIP))
    np.testing.assert_array_equal(single["jacobian"], fresh.jacobian(qs[0], TIP))
    np.testing.assert_array_equal(single["com_jacobian"], fresh.com_jacobian(qs[0]))


@pytest.mark.parametrize("name", list(CALLS))
def test_out_is_filled_in_place_and_returned(name: str) -> None:
    robot = panda()
    call, shape, batch = CALLS[name]
    qs = configurations(robot, 7, seed=2)
    for q in qs[:3]:
        x = qs if batch else q
        out = np.full(shape(robot.dof, len(qs)), np.nan)
        got = call(robot, x, out=out)
        assert got is out
        np.testing.assert_array_equal(out, call(robot, x))
        assert call(robot, x, out=None).shape == out.shape


def _bad_outs(shape: tuple[int, ...]) -> list[tuple[str, Any, type[Exception]]]:
    wrong_shape = tuple(d + 1 for d in shape)
    strided = np.zeros(shape[:-1] + (2 * shape[-1],))[..., ::2]
    fortran = np.asfortranarray(np.zeros(shape)) if len(shape) > 1 and min(shape) > 1 else strided
    read_only = np.zeros(shape)
    read_only.flags.writeable = False
    return [
        ("a list", np.zeros(shape).tolist(), TypeError),
        ("float32", np.zeros(shape, dtype=np.float32), TypeError),
        ("int64", np.zeros(shape, dtype=np.int64), TypeError),
        ("wrong shape", np.zeros(wrong_shape), ValueError),
        ("an extra axis", np.zeros((1, *shape)), ValueError),
        ("strided view", strided, ValueError),
        ("Fortran order", fortran, ValueError),
        ("read-only", read_only, ValueError),
    ]


@pytest.mark.parametrize("name", list(CALLS))
def test_unusable_out_raises_a_typed_error(name: str) -> None:
    robot = panda()
    call, shape, batch = CALLS[name]
    qs = configurations(robot, 4, seed=3)
    x = qs if batch else qs[0]
    for what, out, error in _bad_outs(shape(robot.dof, len(qs))):
        before = np.array(out, dtype=float, copy=True)
        with pytest.raises(error, match="out"):
            call(robot, x, out=out)
        np.testing.assert_array_equal(np.asarray(out, dtype=float), before, err_msg=what)


def test_out_of_a_batch_with_bad_rows_is_left_untouched() -> None:
    """A batch that fails on its input (a non-finite row) raises before writing ``out``."""
    robot = panda()
    qs = configurations(robot, 4, seed=4)
    qs[2, 0] = np.nan
    out = np.full((4, 3), 7.0)
    with pytest.raises(ValueError):
        robot.com_batch(qs, out=out)
    assert (out == 7.0).all()
