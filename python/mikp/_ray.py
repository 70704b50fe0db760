"""The Ray backend of :class:`mikp._chunks.Runner`: a :class:`Pool` of one actor per Ray node,
holding a warm robot (sent once per actor, with its creation) for every job of a run (a map's
first pass and flood waves; each job put in the object store once and fetched once per
actor), solving chunks with rayon across the node's CPUs. Each actor has two chunks in flight
(one solving, one waiting), and each answer is handed back to the driver, which writes it, as
soon as it arrives.

Faults: an actor whose process dies is restarted by Ray (``max_restarts=-1``) and the chunks it
held are sent again, each alone on an actor that is up again, up to ``retries`` more times (a
chunk lost with another is not blamed for the loss: its last try is alone); a chunk lost more
often than that is returned as failed (the driver raises :class:`mikp._chunks.ChunkError`), never
dropped. An
exception raised by a solve itself (bad input) is not a fault: it propagates as it would
locally. Ray is imported here only, so the local backend never needs it."""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Callable
from typing import Any

import numpy as np

from mikp import _mikp
from mikp._chunks import Job

#: Chunks in flight per actor: one solving while the next waits, so a worker never idles
#: between chunks.
IN_FLIGHT = 2


def import_ray() -> Any:
    """The ``ray`` module, or an ImportError saying how to install it."""
    try:
        import ray
    except ImportError as exc:
        raise ImportError("backend='ray' needs Ray: pip install 'mikp[ray]'") from exc
    return ray


class ChunkWorker:
    """A Ray actor (one per node): the robot, made once, and the chunks' solves of the jobs
    it is sent (the job of the latest key kept, so each job reaches each actor once)."""

    def __init__(self, robot: _mikp.Robot, threads: int) -> None:
        # rayon's pool is made at the first parallel solve of this process: size it to the
        # CPUs Ray gave this actor.
        os.environ["RAYON_NUM_THREADS"] = str(threads)
        self.robot = robot
        self.key, self.job = -1, None

    def ready(self) -> int:
        """This worker's process id, once it is up."""
        return os.getpid()

    def solve(self, key: int, job: list[Any], c: int) -> dict[str, np.ndarray]:
        """Chunk ``c``'s answers (:meth:`Job.solve`) of the job numbered ``key``, whose object
        reference is ``job[0]`` (in a list, so that Ray does not fetch it for every chunk)."""
        if key != self.key:
            self.job, self.key = import_ray().get(job[0]), key
        assert self.job is not None
        answers: dict[str, np.ndarray] = self.job.solve(self.robot, c)
        return answers


class Pool:
    """The actors of a run, one per node of the Ray cluster (started on this machine with
    ``ray.init()`` when none is), made at the first job with chunks to solve and kept for the
    next ones (a map's flood waves) until :meth:`close`."""

    def __init__(self, robot: _mikp.Robot) -> None:
        self.robot = robot
        self.actors: list[Any] = []
        self.jobs = 0

    def _start(self) -> None:
        ray = import_ray()
        from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

        if not ray.is_initialized():
            ray.init()
        nodes = [n for n in ray.nodes() if n.get("Alive") and n.get("Resources", {}).get("CPU", 0) >= 1]
        if not nodes:
            raise RuntimeError("the Ray cluster has no node with a CPU")
        worker = ray.remote(ChunkWorker)
        for node in nodes:
            cpus = int(node["Resources"]["CPU"])
            where = NodeAffinitySchedulingStrategy(node["NodeID"], soft=True)
            self.actors.append(worker.options(num_cpus=cpus, max_restarts=-1, scheduling_strategy=where).remote(self.robot, cpus))

    def close(self) -> None:
        """Ends the actors."""
        if self.actors:
            ray = import_ray()
            for actor in self.actors:
                ray.kill(actor, no_restart=True)
        self.actors = []

    def run(self, job: Job, todo: list[int], finished: Callable[[int, dict[str, np.ndarray]], None], *, retries: int) -> dict[int, str]:
        """Solves the chunks ``todo`` of ``job``, calling ``finished(c, answers)`` on this
        thread as each arrives. Returns the chunks that failed ``retries + 1`` times, with
        their last error."""
        if not todo:
            return {}
        ray = import_ray()
        if not self.actors:
            self._start()
        actors = self.actors
        self.jobs += 1
        key, ref = self.jobs, [ray.put(job)]
        fresh, again = deque(todo), deque[int]()
        attempts: dict[int, int] = {}
        failed: dict[int, str] = {}
        in_flight: dict[Any, tuple[int, int]] = {}  # ref -> (chunk, actor)
        load = [0] * len(actors)  # chunks in flight per actor
        alone = [False] * len(actors)  # an actor retrying a lost chunk, with nothing else

        def fill() -> None:
            for a, actor in enumerate(actors):
                while not alone[a] and load[a] < IN_FLIGHT and (fresh or (again and load[a] == 0)):
                    if again and load[a] == 0:
                        # A lost chunk goes alone, to a worker that is up again (Ray retries the
                        # ping across the restart), so that its next loss is its own.
                        ray.get(actor.ready.options(max_task_retries=-1).remote())
                        c, alone[a] = again.popleft(), True
                    else:
                        c = fresh.popleft()
                    in_flight[actor.solve.remote(key, ref, c)] = (c, a)
                    load[a] += 1

        fill()
        while in_flight:
            (done,), _ = ray.wait(list(in_flight), num_returns=1)
            c, a = in_flight.pop(done)
            load[a] -= 1
            was_alone, alone[a] = alone[a], False
            try:
                answers = ray.get(done)
            except ray.exceptions.RayTaskError as exc:
                raise exc.cause from None
            except ray.exceptions.RayError as exc:  # the worker or its node was lost
                attempts[c] = attempts.get(c, 0) + 1
                if attempts[c] > retries and was_alone:
                    text = str(exc).strip()
                    failed[c] = f"{type(exc).__name__}: {text.splitlines()[0] if text else 'worker lost'}"
                else:
                    again.append(c)
            else:
                finished(c, answers)
            fill()
        return failed
