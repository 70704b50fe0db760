"""Sizes from the caller (sample counts, the rows of a batch, views that cost numpy nothing) are
checked before anything is allocated: an absurd size is a ``MemoryError`` naming the argument
and the bytes, an out-of-range count a ``ValueError``, never an abort of the process."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.lib.stride_tricks import as_strided

import mikp


@pytest.fixture(scope="module")
def plan(nao: mikp.Robot) -> mikp.Plan:
    return nao.plan(nao.postures["stand"], [])


def huge_views(q0: np.ndarray) -> list[np.ndarray]:
    """(10**11, dof) arrays that take no memory: a broadcast and a zero-stride view, of float64
    and of other dtypes (which numpy itself would have to convert)."""
    views = [np.broadcast_to(q0, (10**11, q0.size)), as_strided(q0, shape=(10**11, q0.size), strides=(0, 8))]
    return views + [np.broadcast_to(q0.astype(t), (10**11, q0.size)) for t in (np.float32, np.int64)]


def test_dense_and_samples_beyond_memory_are_memory_errors(nao: mikp.Robot, plan: mikp.Plan) -> None:
    q0 = nao.postures["stand"]
    with pytest.raises(MemoryError, match=r"m \(samples of the plan\) would need 184000000000000 bytes"):
        plan.dense(10**12)
    with pytest.raises(MemoryError, match="samples would need .* bytes"):
        nao.path_metrics(np.tile(q0, (3, 1)), "r_gripper", samples=10**13)


@pytest.mark.parametrize("call", ["com_batch", "link_pose_batch", "jacobian_batch", "path_metrics"])
def test_huge_views_are_memory_errors(nao: mikp.Robot, call: str) -> None:
    q0 = nao.postures["stand"]
    for qs in huge_views(q0):
        with pytest.raises(MemoryError, match=r"(qs|waypoints) (would need 18400000000000 bytes|cannot be converted)"):
            if call == "com_batch":
                nao.com_batch(qs)
            else:
                getattr(nao, call)(qs, "r_gripper")
    assert nao.com_batch(np.broadcast_to(q0, (5, 23))).shape == (5, 3)  # small views still work


def test_empty_rows_of_a_robot_without_joints_are_sized_too() -> None:
    robot = mikp.Robot.from_urdf_string('<robot name="z"><link name="a"/></robot>')
    with pytest.raises(MemoryError, match="waypoints would need"):
        robot.path_metrics(np.empty((10**12, 0)), "a")


@pytest.mark.parametrize("m", [-1, 0, 1, 2**63, 2**64, 10**30])
def test_out_of_range_counts_are_value_errors(nao: mikp.Robot, plan: mikp.Plan, m: int) -> None:
    with pytest.raises(ValueError, match=r"m must be an integer in \[2, "):
        plan.dense(m)
    if m < 1 or m >= 2**63:
        with pytest.raises(ValueError, match=r"samples must be an integer in \[1, "):
            nao.path_metrics(np.tile(nao.postures["stand"], (3, 1)), "r_gripper", samples=m)


@pytest.mark.parametrize("m", [2.0, "3", True, None])
def test_non_integer_counts_are_type_errors(plan: mikp.Plan, m: object) -> None:
    with pytest.raises(TypeError, match="m must be an integer"):
        plan.dense(m)  # type: ignore[arg-type]


def test_dense_gives_the_start_and_the_end(nao: mikp.Robot, plan: mikp.Plan) -> None:
    qs, bases = plan.dense(np.int64(2))
    assert qs.shape == (2, nao.dof) and bases.shape == (2, 4, 4)
    assert np.array_equal(qs[0], nao.postures["stand"]) and np.array_equal(qs[1], nao.postures["stand"])
    one = nao.path_metrics(np.tile(nao.postures["stand"], (2, 1)), "r_gripper", samples=1)
    assert one["L"] == 0.0
