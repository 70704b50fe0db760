"""Reachability maps: where a link (or a point on it) reaches, and in how many orientations.

A voxel grid over a box, a set of orientations per voxel, and every pose (voxel centre,
orientation) solved with the supports and constraints given (both feet and
:class:`mikp.Stability` for a humanoid's hand): the reachability index of a voxel is the
fraction of its orientations reached, and each reached pose keeps its solution, so the map
also seeds later solves.

Each pose is solved once from ``q0``, then the map is flood-filled as Reuleaux does: by waves,
each unreached pose next to a reached one (a face-adjacent voxel at the same orientation, or a
nearby orientation in the same voxel) is solved from that neighbour's solution, until a wave
reaches nothing new. Neighbours' warm starts find nearly every pose that random restarts find,
and a pose out of reach costs a few starts instead of the solve's 65 (``flood=False`` for
restarts instead).

The poses are solved in chunks by :meth:`mikp.Robot.solve_batch` (rayon across the cores),
here (``backend="local"``) or on a Ray cluster (``backend="ray"``, ``pip install
'mikp[ray]'``); with a ``path``, each chunk is written to a Parquet file as it finishes, and
the same call resumes an interrupted run. Every pose is solved with the same options and
``seed``, so the map does not depend on the backend, the chunking or the thread count: the
same call gives the same map, bit for bit.

Example:
    >>> import numpy as np, mikp
    >>> nao = mikp.models.nao()
    >>> arm = nao.chain("torso", "r_gripper")
    >>> m = mikp.maps.reachability(arm, "r_gripper", lower=[0.0, -0.25, -0.05], upper=[0.2, 0.05, 0.15],
    ...                            voxel=0.1, orientations=(6, 1))
    >>> m.index.shape, len(m.orientations)
    ((2, 3, 2), 6)
    >>> 0.0 <= m.query([0.15, -0.1, 0.1]) <= 1.0
    True
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from mikp import _chunks, _mikp
from mikp._chunks import ChunkError, Job

__all__ = ["FLOOD_ORIENTATION_NEIGHBOURS", "FLOOD_RESTARTS", "PREFILTER_RESTARTS", "ChunkError", "ReachabilityMap", "Solutions", "load", "orientation_set", "reachability"]

_FORMAT = "mikp.maps.reachability/1"
_WAVE_FORMAT = "mikp.maps.flood-wave/1"

#: The fewest restarts of the prefilter's position solves (one per voxel, so they are cheap
#: beside its orientations), which otherwise take the orientations' budget (the solve's
#: default unless ``restarts=`` is given): on the Kinova's workspace box
#: (bench/reachability.py), a single start per position missed 14 of the 198 voxels where a
#: pose was reached with no restarts; with 4 restarts it missed none. With the default budget
#: of 64 restarts for the orientations, 8 for the positions missed 43 poses.
PREFILTER_RESTARTS = 8

#: The restarts of a flood-filled map's first pass (unless ``restarts=`` is given): the flood
#: fill, not restarts, finds the poses one start misses. On the Kinova's workspace box
#: (bench/reachability.py, 0.125 m voxels) the first pass with no restarts and the flood fill
#: reached 38,124 poses of the 38,158 that 64 restarts per pose reach (99.9 %), with 18x less
#: CPU time: a pose out of reach costs a few starts (one per reached neighbour) instead of 65.
FLOOD_RESTARTS = 0

#: The flood fill's neighbours of an orientation: the rotations of the set nearest to it
#: (largest ``trace(R_a^T R_b)``), taken both ways (two orientations are neighbours when either
#: is among the other's nearest).
FLOOD_ORIENTATION_NEIGHBOURS = 4


def orientation_set(directions: int, rolls: int = 1) -> np.ndarray:
    """Rotations spread evenly over SO(3)'s approach directions: ``(directions * rolls, 3, 3)``.

    Direction ``i`` (the rotation's z axis, the link's approach axis) is the ``i``-th point of
    the Fibonacci lattice on the unit sphere (``z = 1 - (2 i + 1) / directions``, azimuth ``i``
    times the golden angle), whose points are spread within a few percent of the best
    spherical codes; each direction is turned about itself by ``rolls`` angles
    ``2 pi j / rolls``. The rotation's x axis at roll 0 is the world x (or y, when the
    direction is within 25 degrees of x) made orthogonal to the direction. Ordered
    direction-major.

    Raises:
        ValueError: ``directions`` or ``rolls`` below 1.
    """
    directions, rolls = _chunks.count(directions, "directions"), _chunks.count(rolls, "rolls")
    i = np.arange(directions)
    z = 1.0 - (2.0 * i + 1.0) / directions
    azimuth = i * np.pi * (3.0 - np.sqrt(5.0))
    r = np.sqrt(np.clip(1.0 - z * z, 0.0, None))
    axis = np.stack([r * np.cos(azimuth), r * np.sin(azimuth), z], axis=1)
    out = np.empty((directions, rolls, 3, 3))
    for d, a in enumerate(axis):
        ref = np.array([0.0, 1.0, 0.0]) if abs(a[0]) > 0.9 else np.array([1.0, 0.0, 0.0])
        x = ref - ref.dot(a) * a
        x /= np.linalg.norm(x)
        y = np.cross(a, x)
        for j in range(rolls):
            t = 2.0 * np.pi * j / rolls
            xr, yr = np.cos(t) * x + np.sin(t) * y, -np.sin(t) * x + np.cos(t) * y
            out[d, j] = np.stack([xr, yr, a], axis=1)
    return out.reshape(directions * rolls, 3, 3)


class Solutions(NamedTuple):
    """The reached poses of a map, one row each, in pose order."""

    voxel: np.ndarray
    """(m, 3) int: the voxel index ``(ix, iy, iz)``."""
    orientation: np.ndarray
    """(m,) int: the row of :attr:`ReachabilityMap.orientations`."""
    q: np.ndarray
    """(m, dof): the solution."""
    base_pose: np.ndarray
    """(m, 4, 4): the base pose it implies (the identity without supports)."""
    margin: np.ndarray
    """(m,): the stability margin [m], NaN without :class:`mikp.Stability`."""


class _MapJob(Job):
    """The map's poses as a job: pose ``p`` is voxel ``p // k`` (C order) at orientation
    ``p % k``."""

    def __init__(self, link: str, offset: Any, grid: _Grid, rotations: np.ndarray, prefilter: bool, **kw: Any) -> None:
        super().__init__(size=grid.voxels * len(rotations), **kw)
        self.link, self.offset, self.grid, self.rotations, self.prefilter = link, offset, grid, rotations, prefilter

    def problems(self, c: int) -> list[list[_mikp.Target]]:
        span = self.span(c)
        return self._poses(np.arange(span.start, span.stop))

    def _poses(self, p: np.ndarray) -> list[list[_mikp.Target]]:
        centers = self.grid.centers_flat(p // len(self.rotations))
        goals = np.zeros((len(p), 4, 4))
        goals[:, :3, :3] = self.rotations[p % len(self.rotations)]
        goals[:, :3, 3] = centers
        goals[:, 3, 3] = 1.0
        return [[_mikp.Target(self.link, g, offset=self.offset)] for g in goals]

    def solve(self, robot: _mikp.Robot, c: int) -> dict[str, np.ndarray]:
        """With ``prefilter``, each voxel's centre is first solved as a position target (one
        solve per voxel, with the same supports, constraints and options, the same restarts
        and at least :data:`PREFILTER_RESTARTS`): the orientations of a voxel whose position is
        not reached are not tried (a full pose asks more than its position, so they are
        reported unreached, their residual that of the position)."""
        if not self.prefilter:
            return super().solve(robot, c)
        span = self.span(c)
        p = np.arange(span.start, span.stop, dtype=np.int64)
        voxels, of_pose = np.unique(p // len(self.rotations), return_inverse=True)
        centers = self.grid.centers_flat(voxels)
        budget = self.options.get("restarts", _mikp.defaults()["solve"]["restarts"])
        restarts = max(int(budget), PREFILTER_RESTARTS)
        positions = self.solve_batch(robot, [[_mikp.Target(self.link, x, offset=self.offset)] for x in centers], restarts=restarts)
        tried = np.array([s.success for s in positions], dtype=bool)[of_pose]
        out = {
            "index": p,
            "success": np.zeros(len(p), dtype=bool),
            "q": np.full((len(p), robot.dof), np.nan),
            "base_pose": np.full((len(p), 4, 4), np.nan),
            "residual": np.array([s.residual for s in positions], dtype=float)[of_pose],
            "margin": np.full(len(p), np.nan),
        }
        solved = self.answers(robot, p[tried], self._poses(p[tried]))
        for name, values in solved.items():
            out[name][tried] = values
        return out


class _WaveJob(_MapJob):
    """A wave of the flood fill: pose ``poses[i]`` solved from ``starts[i]``, the solution of
    a neighbour reached in the wave before, one start each (no restarts)."""

    def __init__(self, parent: _MapJob, poses: np.ndarray, starts: np.ndarray) -> None:
        options = parent.options | {"restarts": 0}
        kw = dict(chunk=parent.chunk, supports=parent.supports, constraints=parent.constraints, q0=parent.q0, options=options)
        super().__init__(parent.link, parent.offset, parent.grid, parent.rotations, False, **kw)
        self.size, self.poses, self.starts = len(poses), poses, starts

    def problems(self, c: int) -> list[list[_mikp.Target]]:
        span = self.span(c)
        return self._poses(self.poses[span.start : span.stop])

    def solve(self, robot: _mikp.Robot, c: int) -> dict[str, np.ndarray]:
        span = self.span(c)
        return self.answers(robot, self.poses[span.start : span.stop], self.problems(c), starts=self.starts[span.start : span.stop])

    def meta_of(self, wave: int) -> dict[str, Any]:
        """The wave's ``meta.json``: its number, size, and a digest of its poses and starts
        (which the waves before determine), so that a resumed run finds its own chunks."""
        digest = hashlib.sha256(self.poses.astype("<i8").tobytes() + self.starts.astype("<f8").tobytes()).hexdigest()
        return {"format": _WAVE_FORMAT, "wave": wave, "size": self.size, "chunk": self.chunk, "digest": digest}


def _flood(runner: _chunks.Runner, job: _MapJob, first: dict[str, np.ndarray], root: Path | None, progress: object) -> dict[str, np.ndarray]:
    """The flood fill (Reuleaux's, by waves) after the first pass, whose reached rows are
    ``first``: each wave solves every unreached pose next to a pose the wave before reached
    (the six face-adjacent voxels at the same orientation, and the orientation's
    :data:`FLOOD_ORIENTATION_NEIGHBOURS` nearest in the same voxel) from that neighbour's
    solution, the neighbour of lowest pose number when there are several; the waves end when
    one reaches nothing new. A pose is tried at most once from each neighbour. Returns the
    reached rows of the first pass and every wave, in pose order. With ``root``, wave ``w`` is
    kept under ``root/flood/w`` and ``root/flood/done.json`` marks the end."""
    shape = (*job.grid.shape, len(job.rotations))
    reached = np.zeros(shape, dtype=bool)
    parts = [first]
    reached.flat[first["index"]] = True
    frontier = reached.copy()
    pairs = _orientation_neighbours(job.rotations)
    wave = 0
    while True:
        seeds = _seeds(frontier, reached, pairs)
        poses = np.flatnonzero(seeds >= 0)
        if len(poses) == 0:
            break
        wave += 1
        # Every seed is a frontier pose: a row of the last pass, whose rows are in pose order.
        latest = parts[-1]
        starts = latest["q"][np.searchsorted(latest["index"], seeds.flat[poses])]
        wave_job = _WaveJob(job, poses, starts)
        where = None if root is None else root / "flood" / f"{wave:04d}"
        store = _chunks.Store(where, wave_job.meta_of(wave), only_success=True)
        found = runner.run(wave_job, store, progress=progress, desc=f"reachability, flood wave {wave}")
        parts.append(found)
        frontier[:] = False
        frontier.flat[found["index"]] = True
        reached |= frontier
    if root is not None:
        _chunks._atomic_write(root / "flood" / "done.json", json.dumps({"waves": wave}).encode())
    return _in_pose_order(parts)


def _flood_answers(root: Path, meta: dict[str, Any]) -> dict[str, np.ndarray]:
    """The reached rows of the finished flood-filled run at ``root``, in pose order.

    Raises:
        ValueError: the run is unfinished (its flood fill did not end).
    """
    parts = [_chunks.finished_answers(root, meta, only_success=True)]
    done = root / "flood" / "done.json"
    if not done.exists():
        raise ValueError(f"the run at {root} is unfinished (its flood fill did not end): run the same call to finish it")
    for wave in range(1, int(json.loads(done.read_text())["waves"]) + 1):
        wave_meta, wave_root = _chunks.open_finished(root / "flood" / f"{wave:04d}", _WAVE_FORMAT, "flood wave")
        parts.append(_chunks.finished_answers(wave_root, wave_meta, only_success=True))
    return _in_pose_order(parts)


def _in_pose_order(parts: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """The reached rows of the first pass and the waves (disjoint poses), in pose order."""
    answers = {name: np.concatenate([p[name] for p in parts]) for name in _chunks.FIELDS}
    order = np.argsort(answers["index"], kind="stable")
    return {name: values[order] for name, values in answers.items()}


def _orientation_neighbours(rotations: np.ndarray) -> np.ndarray:
    """(m, 2) pairs ``(a, b)`` of orientation rows that are neighbours (both ways: see
    :data:`FLOOD_ORIENTATION_NEIGHBOURS`), sorted."""
    k = len(rotations)
    n = min(FLOOD_ORIENTATION_NEIGHBOURS, k - 1)
    if n <= 0:
        return np.zeros((0, 2), dtype=np.int64)
    closeness = np.einsum("aij,bij->ab", rotations, rotations)
    np.fill_diagonal(closeness, -np.inf)
    nearest = np.argsort(-closeness, axis=1, kind="stable")[:, :n]
    a = np.repeat(np.arange(k), n)
    pairs = np.unique(np.concatenate([np.stack([a, nearest.ravel()], 1), np.stack([nearest.ravel(), a], 1)]), axis=0)
    return pairs


def _seeds(frontier: np.ndarray, reached: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """For each pose of the (nx, ny, nz, k) grid, the lowest pose number of a ``frontier``
    neighbour (see :func:`_flood`), or -1: for the reached poses, and those with no frontier
    neighbour."""
    none = np.iinfo(np.int64).max
    number = np.arange(frontier.size, dtype=np.int64).reshape(frontier.shape)
    best = np.full(frontier.shape, none, dtype=np.int64)
    for axis in range(3):
        low, high = [slice(None)] * 4, [slice(None)] * 4
        low[axis], high[axis] = slice(0, -1), slice(1, None)
        for dst, src in ((tuple(low), tuple(high)), (tuple(high), tuple(low))):
            view = best[dst]
            np.minimum(view, np.where(frontier[src], number[src], none), out=view)
    for a, b in pairs:
        view = best[..., a]
        np.minimum(view, np.where(frontier[..., b], number[..., b], none), out=view)
    best[reached | (best == none)] = -1
    return best


class _Grid:
    """The voxel grid: ``shape`` voxels of side ``voxel`` from ``lower``."""

    def __init__(self, lower: npt.ArrayLike, upper: npt.ArrayLike, voxel: float) -> None:
        self.lower = _point(lower, "lower")
        upper = _point(upper, "upper")
        if not (np.isfinite(voxel) and voxel > 0):
            raise ValueError(f"voxel must be positive and finite, got {voxel}")
        if np.any(upper <= self.lower):
            raise ValueError(f"upper {upper.tolist()} must exceed lower {self.lower.tolist()} on every axis")
        self.voxel = float(voxel)
        self.shape = tuple(int(n) for n in np.maximum(1, np.ceil((upper - self.lower) / self.voxel - 1e-9)))
        if np.prod(self.shape, dtype=float) > 2**40:
            raise ValueError(f"a grid of {self.shape} voxels is too large")
        self.voxels = int(np.prod(self.shape))

    def centers_flat(self, flat: np.ndarray) -> np.ndarray:
        """The centres of voxels given by their C-order flat indices, (n, 3)."""
        ijk = np.stack(np.unravel_index(flat, self.shape), axis=1)
        centers: np.ndarray = self.lower + (ijk + 0.5) * self.voxel
        return centers


class ReachabilityMap:
    """A reachability map (made by :func:`reachability` or :func:`load`).

    Attributes:
        link: The link mapped; ``offset``: the point on it, a (4, 4) pose in the link frame.
        lower, voxel: The grid's corner (3,) and voxel side [m]; ``shape``: ``(nx, ny, nz)``.
        orientations: (k, 3, 3) the rotations tried in every voxel.
        reached: (nx, ny, nz, k) bool: which poses were reached.
        index: (nx, ny, nz) the fraction of orientations reached per voxel.
        centers: (nx, ny, nz, 3) the voxel centres [m].
        solutions: :class:`Solutions` of the reached poses.
        meta: The description of the run (what ``meta.json`` holds).
    """

    def __init__(self, meta: dict[str, Any], reached: np.ndarray, solutions: Solutions) -> None:
        self.meta = meta
        self.link: str = meta["link"]
        self.offset = np.asarray(meta["offset"], dtype=float)
        self.lower = np.asarray(meta["lower"], dtype=float)
        self.voxel = float(meta["voxel"])
        nx, ny, nz = (int(n) for n in meta["shape"])
        self.shape = (nx, ny, nz)
        self.orientations = np.asarray(meta["orientations"], dtype=float).reshape(-1, 3, 3)
        self.reached = reached.reshape(*self.shape, len(self.orientations))
        self.index = self.reached.mean(axis=-1)
        ijk = np.stack(np.meshgrid(*(np.arange(n) for n in self.shape), indexing="ij"), axis=-1)
        self.centers = self.lower + (ijk + 0.5) * self.voxel
        self.solutions = solutions
        self._pose = np.ravel_multi_index((*solutions.voxel.T, solutions.orientation), self.reached.shape)
        self._flat_rot = self.orientations.reshape(len(self.orientations), 9)

    def query(self, point_or_pose: npt.ArrayLike) -> float | np.ndarray | None:
        """A point (3,): the reachability index of its voxel (0.0 outside the grid).

        A pose (4, 4): the stored solution ``q`` of the map's nearest sample of it (the
        voxel holding its position, the orientation of the largest ``trace(R_k^T R)``), or
        None when that sample was not reached (or it is outside the grid). A start for a solve
        of that pose; use :meth:`sample` for the sample's row in :attr:`solutions`.

        Raises:
            ValueError: neither a (3,) point nor a (4, 4) pose, or not finite.
        """
        x = np.asarray(point_or_pose, dtype=float)
        if x.shape == (3,) and np.all(np.isfinite(x)):
            cell = self._cell(x)
            return 0.0 if cell is None else float(self.index[cell])
        row = self.sample(x)
        return None if row is None else self.solutions.q[row]

    def sample(self, pose: npt.ArrayLike) -> int | None:
        """The row of :attr:`solutions` of the map's nearest sample of a (4, 4) ``pose`` (see
        :meth:`query`), or None when it was not reached or is outside the grid."""
        x = np.asarray(pose, dtype=float)
        if x.shape != (4, 4) or not np.all(np.isfinite(x)):
            raise ValueError(f"expected a (3,) point or a (4, 4) pose of finite numbers, got shape {x.shape}")
        cell = self._cell(x[:3, 3])
        if cell is None:
            return None
        k = int(np.argmax(self._flat_rot @ x[:3, :3].ravel()))
        if not self.reached[(*cell, k)]:
            return None
        p = np.ravel_multi_index((*cell, k), self.reached.shape)
        return int(np.searchsorted(self._pose, p))

    def _cell(self, point: np.ndarray) -> tuple[int, int, int] | None:
        ijk = np.floor((point - self.lower) / self.voxel).astype(int)
        if np.any(ijk < 0) or np.any(ijk >= self.shape):
            return None
        return (int(ijk[0]), int(ijk[1]), int(ijk[2]))

    def save(self, path: str | os.PathLike[str]) -> None:
        """Writes the map to the directory ``path``: ``meta.json`` and ``map.parquet`` (one row
        per reached pose: ``pose``, ``q``, ``base_pose``, ``margin``), for :func:`load` (or
        pyarrow, pandas, polars, DuckDB elsewhere). Needs pyarrow (``mikp[maps]``)."""
        pa, pq = _chunks._parquet()
        out = Path(path)
        out.mkdir(parents=True, exist_ok=True)
        s = self.solutions
        n = len(s.q)
        dof = s.q.shape[1] if s.q.ndim == 2 else 0
        table = pa.table(
            {
                "pose": pa.array(self._pose.astype(np.int64)),
                "q": pa.FixedSizeListArray.from_arrays(pa.array(s.q.ravel()), dof),
                "base_pose": pa.FixedSizeListArray.from_arrays(pa.array(s.base_pose.reshape(n * 16)), 16),
                "margin": pa.array(s.margin),
            }
        )
        tmp = out / f".map.parquet.{os.getpid()}.tmp"
        pq.write_table(table, tmp)
        os.replace(tmp, out / "map.parquet")
        _chunks._atomic_write(out / "meta.json", json.dumps(self.meta, indent=1, sort_keys=True).encode())

    def __repr__(self) -> str:
        return (
            f"ReachabilityMap(link={self.link!r}, shape={self.shape}, orientations={len(self.orientations)}, "
            f"reached={int(self.reached.sum())}/{self.reached.size})"
        )


def reachability(
    robot: _mikp.Robot,
    link: str,
    *,
    lower: npt.ArrayLike,
    upper: npt.ArrayLike,
    voxel: float,
    orientations: int | tuple[int, int] | npt.ArrayLike,
    offset: npt.ArrayLike | None = None,
    supports: Any = None,
    constraints: Any = None,
    q0: npt.ArrayLike | None = None,
    backend: str = "local",
    path: str | os.PathLike[str] | None = None,
    seed: int = 0,
    progress: object = False,
    chunk: int = 2048,
    retries: int = 3,
    prefilter: bool = True,
    flood: bool = True,
    **options: Any,
) -> ReachabilityMap:
    """The reachability map of ``link`` (or the point ``offset`` on it) over a voxel grid.

    Every voxel of the box ``lower``..``upper`` (world frame, metres; ``ceil(size / voxel)``
    voxels per axis from ``lower``) is tried at every orientation, as the target
    ``Target(link, pose, offset=offset)``, solved by :meth:`mikp.Robot.solve_batch` with
    ``supports``, ``constraints``, ``q0``, ``seed`` and the solve ``options`` (``method``,
    ``tol``, ``max_iter``, ``restarts``...). A pose is reached when its solution's ``success``
    is true (mikp's fresh FK check, and the constraints' own checks).

    Args:
        orientations: An int ``n`` (``n`` directions of :func:`orientation_set`, no roll), a
            pair ``(directions, rolls)``, or a (k, 3, 3) array of rotations.
        backend: ``"local"`` (this process, rayon across the cores) or ``"ray"`` (a Ray
            cluster: ``ray.init()`` first to join one; without, a local one is started).
        path: A directory for the run: ``meta.json`` and a Parquet file per chunk, written as
            each finishes; the same call with the same path resumes an interrupted run (a
            different call on that path is a ValueError). Needs pyarrow (``mikp[maps]``).
        seed: The solves' seed (restarts); the map depends on nothing else that varies.
        progress: ``True`` for a progress bar, or a ``(poses solved, poses)`` callable.
        chunk: Poses per chunk (the unit of work, of writing and of retry).
        retries: How many times a chunk lost with its Ray worker is sent again.
        prefilter: Solve each voxel's centre as a position target first (with at least
            :data:`PREFILTER_RESTARTS` restarts), and try the orientations only of the voxels
            whose position is reached (default). A pose reached is reached either way;
            without the prefilter a pose of a voxel whose position solve failed may still be
            reached, which the prefilter reports unreached (none was on the benchmark's map,
            docs/benchmarks.md), at the cost of every orientation of every voxel out of reach.
        flood: After a first pass that solves every pose once (with :data:`FLOOD_RESTARTS`
            restarts unless ``restarts=`` is given), flood-fill the map as Reuleaux does: by
            waves, each unreached pose next to a pose reached in the wave before (the six
            face-adjacent voxels at its orientation, and its orientation's
            :data:`FLOOD_ORIENTATION_NEIGHBOURS` nearest in its voxel) is solved from that
            neighbour's solution, until a wave reaches nothing new (default). A warm start from
            a neighbour finds nearly every pose that restarts find, and a pose out of reach
            costs a start per reached neighbour instead of every restart: on the Kinova's
            workspace (docs/benchmarks.md) 99.9 % of the poses that 64 restarts per pose
            reach, with 15-18x less CPU time. Without it, each pose is solved once with the
            solve's options (64 restarts by default). The map is the same on every backend,
            chunking and thread count either way.

    Raises:
        ValueError: a bad grid, orientation set, chunk, backend, or a ``path`` holding another
            run; what :meth:`mikp.Robot.solve_batch` raises for its arguments.
        ImportError: ``backend="ray"`` without Ray, or a ``path`` without pyarrow.
        ChunkError: chunks that failed on every attempt (Ray), after the others were written.
    """
    grid = _Grid(lower, upper, voxel)
    rotations = _rotations(orientations)
    chunk = _chunks.count(chunk, "chunk")
    offset_pose = np.eye(4) if offset is None else _offset(offset)
    opts = _chunks.as_options(options) | {"seed": seed}
    if flood:
        opts.setdefault("restarts", FLOOD_RESTARTS)
    robot.link_pose(robot.neutral(), link)  # an unknown link fails here, before any chunk
    job = _MapJob(link, offset_pose, grid, rotations, bool(prefilter), chunk=chunk, supports=supports, constraints=constraints, q0=q0, options=opts)
    meta = job.meta(
        robot,
        _FORMAT,
        link=link,
        offset=offset_pose.tolist(),
        lower=grid.lower.tolist(),
        voxel=grid.voxel,
        shape=list(grid.shape),
        orientations=rotations.reshape(-1, 9).tolist(),
        prefilter=job.prefilter,
        flood=bool(flood),
    )
    store = _chunks.Store(path, meta, only_success=True)
    with _chunks.Runner(robot, backend, retries=retries) as runner:
        answers = runner.run(job, store, progress=progress, desc="reachability")
        if flood:
            answers = _flood(runner, job, answers, store.path, progress)
    return _map_of(meta, answers)


def load(path: str | os.PathLike[str]) -> ReachabilityMap:
    """The map saved at ``path`` by :meth:`ReachabilityMap.save`, or written there by a
    finished :func:`reachability` run.

    Raises:
        FileNotFoundError: no map there.
        ValueError: a run whose chunks are not all written (run the same call to finish it).
    """
    meta, root = _chunks.open_finished(path, _FORMAT, "reachability map")
    dof = int(meta["dof"])
    if (root / "map.parquet").exists():
        _, pq = _chunks._parquet()
        table = pq.read_table(root / "map.parquet")
        n = len(table)
        answers = {
            "index": table.column("pose").to_numpy(),
            "q": _flat(table, "q").reshape(n, dof),
            "base_pose": _flat(table, "base_pose").reshape(n, 4, 4),
            "margin": table.column("margin").to_numpy(),
        }
        return _map_of(meta, answers)
    if meta.get("flood"):
        return _map_of(meta, _flood_answers(root, meta))
    return _map_of(meta, _chunks.finished_answers(root, meta, only_success=True))


def _map_of(meta: dict[str, Any], reached_rows: dict[str, np.ndarray]) -> ReachabilityMap:
    """The map of the answers of its reached poses (``index``: their pose numbers)."""
    k = len(meta["orientations"])
    pose = reached_rows["index"]
    reached = np.zeros(int(meta["size"]), dtype=bool)
    reached[pose] = True
    voxel = np.stack(np.unravel_index(pose // k, tuple(meta["shape"])), axis=1)
    solutions = Solutions(voxel, pose % k, reached_rows["q"], reached_rows["base_pose"], reached_rows["margin"])
    return ReachabilityMap(meta, reached, solutions)


def _flat(table: Any, name: str) -> np.ndarray:
    values: np.ndarray = table.column(name).combine_chunks().flatten().to_numpy(zero_copy_only=False)
    return values


def _rotations(orientations: Any) -> np.ndarray:
    if isinstance(orientations, (int, np.integer)):
        return orientation_set(int(orientations))
    if isinstance(orientations, tuple) and len(orientations) == 2 and all(isinstance(v, (int, np.integer)) for v in orientations):
        return orientation_set(int(orientations[0]), int(orientations[1]))
    r = np.asarray(orientations, dtype=float)
    if r.ndim != 3 or r.shape[1:] != (3, 3) or len(r) == 0 or not np.all(np.isfinite(r)):
        raise ValueError(f"orientations must be an int, a pair (directions, rolls) or a (k, 3, 3) array, got shape {r.shape}")
    if not np.allclose(r @ r.transpose(0, 2, 1), np.eye(3), atol=1e-9) or not np.allclose(np.linalg.det(r), 1.0, atol=1e-9):
        raise ValueError("orientations must be rotation matrices")
    return r.copy()


def _point(x: npt.ArrayLike, what: str) -> np.ndarray:
    p = np.asarray(x, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ValueError(f"{what} must be a (3,) point of finite numbers, got {x!r}")
    return p


def _offset(offset: npt.ArrayLike) -> np.ndarray:
    x = np.asarray(offset, dtype=float)
    if x.shape == (3,):
        out = np.eye(4)
        out[:3, 3] = x
        return out
    if x.shape != (4, 4):
        raise ValueError(f"offset must be a (3,) point or a (4, 4) pose in the link frame, got shape {x.shape}")
    return x.copy()
