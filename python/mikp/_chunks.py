"""The chunk machinery shared by :mod:`mikp.maps` and :mod:`mikp.batch`: a long list of solves
cut into chunks, each solved by :meth:`mikp.Robot.solve_batch` (rayon across the cores), here
(``backend="local"``) or on Ray workers (``backend="ray"``), each finished chunk kept in a
:class:`Store` (in memory, or a Parquet file on disk, so that a run resumes where it stopped).

A chunk's answers depend only on its problems and the solve options, never on which process or
how many threads solved it, so every backend, chunk order and resume gives the same bits
(a ``timeout`` option is the exception: it makes any solve depend on the clock)."""

from __future__ import annotations

import copyreg
import json
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mikp import _mikp, _progress
from mikp.exceptions import MikpError

#: The answer fields a chunk keeps per problem: its index in the job, ``success``, ``q``
#: (dof,), ``base_pose`` (4, 4), ``residual``, ``margin`` (NaN when no stability was asked).
FIELDS = ("index", "success", "q", "base_pose", "residual", "margin")
BACKENDS = ("local", "ray")


class ChunkError(MikpError):
    """Chunks that failed on every attempt (a Ray worker lost each time, say). The chunks that
    finished are kept: with a ``path``, running the same call again resumes and retries only
    the failed ones.

    Attributes:
        failed: ``{chunk index: the last error's text}``.
    """

    def __init__(self, failed: dict[int, str], path: Path | None) -> None:
        self.failed = dict(sorted(failed.items()))
        where = f"; the finished chunks are in {path}, run again to retry" if path else ""
        lines = "\n".join(f"  chunk {c}: {e}" for c, e in self.failed.items())
        super().__init__(f"{len(failed)} chunk(s) failed on every attempt{where}:\n{lines}")


@dataclass
class Job:
    """What every chunk shares: the problems (by chunk), their supports, start, constraints and
    solve options. Sent once to each Ray worker; :meth:`problems` makes a chunk's target lists
    where it is solved."""

    size: int
    chunk: int
    supports: Any = None
    constraints: Any = None
    q0: Any = None
    options: dict[str, Any] = field(default_factory=dict)

    @property
    def chunks(self) -> int:
        """The number of chunks."""
        return -(-self.size // self.chunk)

    def span(self, c: int) -> range:
        """The problem indices of chunk ``c``."""
        return range(c * self.chunk, min(self.size, (c + 1) * self.chunk))

    def problems(self, c: int) -> Sequence[Sequence[_mikp.Target]]:
        """The target lists of chunk ``c``."""
        raise NotImplementedError

    def meta(self, robot: _mikp.Robot, fmt: str, **specific: Any) -> dict[str, Any]:
        """The job's ``meta.json`` (see :class:`Store`): the format, the robot, the job's own
        ``specific`` entries, then what every job shares (supports, constraints, start,
        options, chunk size, problem count)."""
        return {
            "format": fmt,
            "robot": describe(robot.__reduce__()[1]),
            "dof": robot.dof,
            **specific,
            "supports": describe(self.supports),
            "constraints": describe(self.constraints),
            "q0": describe(None if self.q0 is None else np.asarray(self.q0, dtype=float)),
            "options": describe(self.options),
            "chunk": self.chunk,
            "size": self.size,
        }

    def solve(self, robot: _mikp.Robot, c: int) -> dict[str, np.ndarray]:
        """Solves chunk ``c``: its answers as arrays, one row per problem (:data:`FIELDS`)."""
        span = self.span(c)
        return self.answers(robot, np.arange(span.start, span.stop, dtype=np.int64), self.problems(c))

    def answers(self, robot: _mikp.Robot, index: np.ndarray, problems: Sequence[Sequence[_mikp.Target]], **override: Any) -> dict[str, np.ndarray]:
        """The answers (:data:`FIELDS`) of the job's problems numbered ``index``, whose target
        lists are ``problems``, solved as one :meth:`mikp.Robot.solve_batch` (the options in
        ``override`` replaced)."""
        sols = self.solve_batch(robot, problems, **override)
        margin = [np.nan if s.margin is None else s.margin for s in sols]
        return {
            "index": index,
            "success": np.array([s.success for s in sols], dtype=bool),
            "q": np.array([s.q for s in sols], dtype=float).reshape(len(sols), robot.dof),
            "base_pose": np.array([s.base_pose for s in sols], dtype=float).reshape(len(sols), 4, 4),
            "residual": np.array([s.residual for s in sols], dtype=float),
            "margin": np.array(margin, dtype=float),
        }

    def solve_batch(self, robot: _mikp.Robot, problems: Sequence[Sequence[_mikp.Target]], **override: Any) -> list[_mikp.Solution]:
        """``problems`` solved with the job's supports, start, constraints and options (those
        in ``override`` replaced)."""
        options = self.options | override
        return robot.solve_batch(problems, supports=self.supports, constraints=self.constraints, q0=self.q0, **options)


class Store:
    """Finished chunks, in memory or under ``path`` (``meta.json`` and one Parquet file per
    chunk, ``chunks/000012.parquet``, written to a temporary name and renamed, so a chunk file
    is whole or absent). Opening a path that holds another job's chunks is a ValueError.

    With ``only_success`` (a map), a chunk keeps the rows of its successful problems only (their
    ``index`` says which), so that a map of millions of poses holds the solutions it reached,
    not every failed attempt."""

    def __init__(self, path: str | os.PathLike[str] | None, meta: dict[str, Any], *, only_success: bool = False) -> None:
        self.path = None if path is None else Path(path)
        self.meta = meta
        self.only_success = only_success
        self._memory: dict[int, dict[str, np.ndarray]] = {}
        if self.path is None:
            return
        _parquet()  # fail before any work without pyarrow
        (self.path / "chunks").mkdir(parents=True, exist_ok=True)
        meta_file = self.path / "meta.json"
        text = json.dumps(meta, indent=1, sort_keys=True)
        if meta_file.exists():
            if meta_file.read_text() != text:
                raise ValueError(f"{self.path} holds the chunks of a different job (meta.json differs); give another path")
        else:
            _atomic_write(meta_file, text.encode())

    def done(self) -> set[int]:
        """The indices of the chunks already finished."""
        if self.path is None:
            return set(self._memory)
        return {int(p.stem) for p in (self.path / "chunks").glob("*.parquet")}

    def write(self, c: int, result: dict[str, np.ndarray]) -> None:
        """Keeps chunk ``c``'s answers (an atomic file write on disk)."""
        if self.only_success:
            result = {name: result[name][result["success"]] for name in FIELDS}
        if self.path is None:
            self._memory[c] = result
            return
        pa, pq = _parquet()
        n = len(result["index"])
        columns = {}
        for name in FIELDS:
            values = result[name]
            if values.ndim == 1:
                columns[name] = pa.array(values)
            else:
                width = int(np.prod(values.shape[1:]))
                columns[name] = pa.FixedSizeListArray.from_arrays(pa.array(values.reshape(n * width)), width)
        target = self.path / "chunks" / f"{c:06d}.parquet"
        tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
        pq.write_table(pa.table(columns), tmp)
        os.replace(tmp, target)

    def read(self, c: int) -> dict[str, np.ndarray]:
        """Chunk ``c``'s answers."""
        if self.path is None:
            return self._memory[c]
        _, pq = _parquet()
        table = pq.read_table(self.path / "chunks" / f"{c:06d}.parquet")
        out = {}
        for name in FIELDS:
            column = table.column(name).combine_chunks()
            if hasattr(column, "flatten"):
                out[name] = column.flatten().to_numpy(zero_copy_only=False).reshape(len(table), column.type.list_size)
            else:
                out[name] = column.to_numpy(zero_copy_only=False)
        out["base_pose"] = out["base_pose"].reshape(-1, 4, 4)
        return out

    def assemble(self, chunks: int) -> dict[str, np.ndarray]:
        """Every chunk's answers (the rows it kept), concatenated in problem order."""
        parts = [self.read(c) for c in range(chunks)]
        return {name: np.concatenate([p[name] for p in parts]) for name in FIELDS}


class Runner:
    """Where the jobs of one run are solved: this process (``"local"``), or a
    :class:`mikp._ray.Pool` of Ray actors (``"ray"``) made at the first job with chunks to solve
    and kept for the next (a map's first pass and its flood waves share warm workers). A
    context manager: leaving it ends the actors.

    Raises:
        ValueError: an unknown backend, or ``retries`` not a count of at least 0.
    """

    def __init__(self, robot: _mikp.Robot, backend: str = "local", *, retries: int = 3) -> None:
        if backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
        if isinstance(retries, bool) or not isinstance(retries, (int, np.integer)) or retries < 0:
            raise ValueError(f"retries must be an integer of at least 0, got {retries!r}")
        self.robot, self.backend, self.retries = robot, backend, int(retries)
        self._pool: Any = None

    def __enter__(self) -> Runner:
        return self

    def __exit__(self, *exc: object) -> None:
        if self._pool is not None:
            self._pool.close()

    def run(self, job: Job, store: Store, *, progress: object = None, desc: str = "batch") -> dict[str, np.ndarray]:
        """Solves every chunk of ``job`` the store does not hold yet, writing each as it
        finishes, then returns all the answers. ``progress``: as in
        :meth:`mikp.Robot.solve_batch` (counted in problems).

        Raises:
            ImportError: ``backend="ray"`` without Ray (``pip install 'mikp[ray]'``).
            ChunkError: chunks that failed ``retries + 1`` times (Ray only; locally the error
                itself propagates).
        """
        done = store.done()
        todo = [c for c in range(job.chunks) if c not in done]
        report = _progress.callback(progress, desc, "problem")
        count = sum(len(job.span(c)) for c in done)

        def finished(c: int, result: dict[str, np.ndarray]) -> None:
            nonlocal count
            store.write(c, result)
            count += len(job.span(c))
            if report is not None:
                report(count, job.size)

        try:
            if report is not None:
                report(count, job.size)
            if self.backend == "local":
                for c in todo:
                    finished(c, job.solve(self.robot, c))
            else:
                if self._pool is None:
                    from mikp import _ray

                    _ray.import_ray()
                    self._pool = _ray.Pool(self.robot)
                failed = self._pool.run(job, todo, finished, retries=self.retries)
                if failed:
                    raise ChunkError(failed, store.path)
        finally:
            if isinstance(report, _progress.Bar):
                report.close()
        return store.assemble(job.chunks)


def run(
    robot: _mikp.Robot,
    job: Job,
    store: Store,
    *,
    backend: str = "local",
    progress: object = None,
    desc: str = "batch",
    retries: int = 3,
) -> dict[str, np.ndarray]:
    """One job's :meth:`Runner.run` on a runner of its own (see :class:`Runner`)."""
    with Runner(robot, backend, retries=retries) as runner:
        return runner.run(job, store, progress=progress, desc=desc)


def count(n: Any, what: str) -> int:
    """``n`` as a count of at least 1, or a ValueError naming ``what``."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"{what} must be an integer of at least 1, got {n!r}")
    return int(n)


def open_finished(path: str | os.PathLike[str], format: str, what: str) -> tuple[dict[str, Any], Path]:
    """The ``meta.json`` of the run or save at ``path``, checked to be a ``format`` one.

    Raises:
        FileNotFoundError: no ``meta.json`` there.
        ValueError: another format.
    """
    root = Path(path)
    if not (root / "meta.json").exists():
        raise FileNotFoundError(f"no {what} at {root} (no meta.json)")
    meta: dict[str, Any] = json.loads((root / "meta.json").read_text())
    if meta.get("format") != format:
        raise ValueError(f"{root} does not hold a {what} (format {meta.get('format')!r})")
    return meta, root


def finished_answers(root: Path, meta: dict[str, Any], *, only_success: bool = False) -> dict[str, np.ndarray]:
    """Every answer of the finished run at ``root`` (:meth:`Store.assemble`).

    Raises:
        ValueError: chunks are missing (running the same call again finishes the run).
    """
    store = Store(root, meta, only_success=only_success)
    chunks = -(-int(meta["size"]) // int(meta["chunk"]))
    missing = sorted(set(range(chunks)) - store.done())
    if missing:
        raise ValueError(f"the run at {root} is unfinished ({len(missing)} of {chunks} chunks missing): run the same call to finish it")
    return store.assemble(chunks)


def _atomic_write(target: Path, data: bytes) -> None:
    tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, target)


def _parquet() -> Any:
    try:
        import pyarrow as pa  # type: ignore[import-untyped]
        import pyarrow.parquet as pq  # type: ignore[import-untyped]
    except ImportError as exc:
        raise ImportError("saving to a path needs pyarrow (Parquet files): pip install 'mikp[maps]'") from exc
    return pa, pq


def as_options(options: dict[str, Any]) -> dict[str, Any]:
    """The solve keywords a job passes to :meth:`mikp.Robot.solve_batch` (``progress`` and
    ``starts`` are the job's own: a batch takes ``starts`` as its own argument and slices it
    per chunk, a map makes its own; the rest are checked there)."""
    for own in ("progress", "starts"):
        if own in options:
            raise TypeError(f"{own} is a keyword of the job, not a solve option")
    return dict(options)


def describe(obj: Any) -> Any:
    """A JSON description of supports, constraints, targets or options (what they pickle as),
    so that ``meta.json`` tells two jobs apart."""
    if obj is None or isinstance(obj, (str, int, float, bool)):
        return obj
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        return obj.item()
    if isinstance(obj, (list, tuple)):
        return [describe(o) for o in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, dict):
        return {str(k): describe(v) for k, v in obj.items()}
    if isinstance(obj, type) or callable(obj):
        return getattr(obj, "__qualname__", repr(obj))
    reducer = copyreg.dispatch_table.get(type(obj))
    if reducer is not None:
        return [type(obj).__name__, describe(reducer(obj)[1])]
    if "__reduce__" in type(obj).__dict__:
        return [type(obj).__name__, describe(obj.__reduce__()[1])]
    raise TypeError(f"cannot describe a {type(obj).__name__} for meta.json")
