"""Batches that outgrow one call: a user's own list of problems (dataset generation), solved in
chunks here or on a Ray cluster, with checkpoints and resume (the machinery of
:mod:`mikp.maps`).

Example:
    >>> import numpy as np, mikp
    >>> arm = mikp.models.nao().chain("torso", "r_gripper")
    >>> hand = arm.link_pose(arm.neutral(), "r_gripper")[:3, 3]
    >>> problems = [[mikp.Target("r_gripper", hand + [0.0, 0.0, dz])] for dz in (0.0, 0.01, 0.02)]
    >>> out = mikp.batch.solve(arm, problems, chunk=2)
    >>> out.success.tolist(), out.q.shape
    ([True, True, True], (3, 5))
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from mikp import _chunks, _mikp
from mikp._chunks import ChunkError, Job

__all__ = ["BatchResult", "ChunkError", "load", "solve"]

_FORMAT = "mikp.batch/1"


class BatchResult(NamedTuple):
    """The answers of :func:`solve`, one row per problem, in the order given."""

    success: np.ndarray
    """(n,) bool: each solution's ``success``."""
    q: np.ndarray
    """(n, dof): the solutions (the best found where not successful)."""
    base_pose: np.ndarray
    """(n, 4, 4): the base poses they imply."""
    residual: np.ndarray
    """(n,): the residuals."""
    margin: np.ndarray
    """(n,): the stability margins [m], NaN without :class:`mikp.Stability`."""


class _ListJob(Job):
    """The user's target lists (and their starts, when given) as a job (sent once to each Ray
    worker)."""

    def __init__(self, target_lists: list[list[_mikp.Target]], starts: np.ndarray | None, **kw: Any) -> None:
        super().__init__(size=len(target_lists), **kw)
        self.target_lists, self.starts = target_lists, starts

    def problems(self, c: int) -> list[list[_mikp.Target]]:
        span = self.span(c)
        return self.target_lists[span.start : span.stop]

    def solve(self, robot: _mikp.Robot, c: int) -> dict[str, np.ndarray]:
        if self.starts is None:
            return super().solve(robot, c)
        span = self.span(c)
        index = np.arange(span.start, span.stop, dtype=np.int64)
        return self.answers(robot, index, self.problems(c), starts=self.starts[span.start : span.stop])


def solve(
    robot: _mikp.Robot,
    target_lists: Sequence[_mikp.Target | Sequence[_mikp.Target]],
    supports: Any = None,
    constraints: Any = None,
    q0: npt.ArrayLike | None = None,
    *,
    starts: npt.ArrayLike | None = None,
    backend: str = "local",
    path: str | os.PathLike[str] | None = None,
    progress: object = False,
    chunk: int = 1024,
    retries: int = 3,
    **options: Any,
) -> BatchResult:
    """:meth:`mikp.Robot.solve_batch` for a list too long for one call: solved ``chunk``
    problems at a time, here or on Ray, each chunk written to ``path`` as it finishes.

    The answers are those of ``robot.solve_batch(target_lists, supports=..., constraints=...,
    q0=..., starts=..., **options)`` bit for bit, on any backend and after any resume.

    Args:
        starts: One start per problem, (n, dof), as in :meth:`mikp.Robot.solve_batch`
            (``q0`` still places the supports).
        backend: ``"local"`` or ``"ray"``, as in :func:`mikp.maps.reachability`.
        path: A directory (``meta.json`` and a Parquet file per chunk); the same call resumes
            an interrupted run, another call on it is a ValueError. Needs ``mikp[maps]``.
        progress: ``True`` for a progress bar, or a ``(problems solved, problems)`` callable.
        chunk: Problems per chunk (the unit of work, of writing and of retry).
        retries: How many times a chunk lost with its Ray worker is sent again.
        options: The solve options of :meth:`mikp.Robot.solve_batch` (``method``, ``seed``...).

    Raises:
        ValueError, TypeError: bad arguments (as :meth:`mikp.Robot.solve_batch` raises them).
        ImportError: ``backend="ray"`` without Ray, or a ``path`` without pyarrow.
        ChunkError: chunks that failed on every attempt (Ray), after the others were written.
    """
    lists = [[t] if isinstance(t, _mikp.Target) else list(t) for t in target_lists]
    if not lists:
        raise ValueError("target_lists is empty")
    chunk = _chunks.count(chunk, "chunk")
    opts = _chunks.as_options(options)
    first = None if starts is None else np.array(starts, dtype=float)
    if first is not None and (first.ndim != 2 or first.shape != (len(lists), robot.dof)):
        raise ValueError(f"starts must have shape ({len(lists)}, {robot.dof}): one start per problem, got {first.shape}")
    if first is not None and not np.all(np.isfinite(first)):
        raise ValueError("starts must be finite")  # before any chunk is solved or written
    job = _ListJob(lists, first, chunk=chunk, supports=supports, constraints=constraints, q0=q0, options=opts)
    meta = job.meta(robot, _FORMAT, problems=_chunks.describe(lists), starts=_chunks.describe(first))
    store = _chunks.Store(path, meta)
    answers = _chunks.run(robot, job, store, backend=backend, progress=progress, desc="batch", retries=retries)
    return _result(answers)


def load(path: str | os.PathLike[str]) -> BatchResult:
    """The answers of a finished :func:`solve` run written at ``path``.

    Raises:
        FileNotFoundError: no run there.
        ValueError: a run whose chunks are not all written (run the same call to finish it).
    """
    meta, root = _chunks.open_finished(path, _FORMAT, "batch")
    return _result(_chunks.finished_answers(root, meta))


def _result(answers: dict[str, np.ndarray]) -> BatchResult:
    return BatchResult(**{name: answers[name] for name in BatchResult._fields})
