"""Reachability maps and chunked batches (issue 19): every reached pose re-checked by
Pinocchio (and the NAO's stability by an independent hull and CoM); the same map from the local
and Ray backends, after a Ray worker is killed, and after the driver is killed and the run
resumed; chunks failing every time reported."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import hull, robots_dir, signed_distance
from pin_fk import PinFK

import mikp
from mikp import _chunks

NAO_URDF = Path(__file__).resolve().parents[1] / "crates" / "mikp-core" / "tests" / "data" / "nao_reference.urdf"
KINOVA = "kinova_description/robots/kinova.urdf"
TIP = "j2s6s200_end_effector"
FEET = [mikp.Support("l_sole"), mikp.Support("r_sole")]


def kinova() -> mikp.Robot:
    return mikp.Robot.from_urdf(robots_dir() / KINOVA)


def arm_map(backend: str = "local", **kw: Any) -> mikp.maps.ReachabilityMap:
    """A small Kinova map: 27 voxels of 0.2 m, 8 orientations, chunks of 40 poses (6 chunks);
    the top corners (about 1.1 m up) are out of the arm's reach."""
    box: dict[str, Any] = dict(lower=[-0.3, 0.0, 0.5], upper=[0.3, 0.6, 1.1], voxel=0.2, orientations=(4, 2), chunk=40)
    return mikp.maps.reachability(kinova(), TIP, backend=backend, **(box | kw))


def nao_map(nao: mikp.Robot, backend: str = "local", **kw: Any) -> mikp.maps.ReachabilityMap:
    """The NAO's right hand standing on both feet with stability: 3 x 3 x 2 voxels, 6 orientations."""
    q0 = nao.postures["stand"]
    hand = nao.link_pose(q0, "r_gripper")[:3, 3]
    box: dict[str, Any] = dict(lower=hand - [0.05, 0.15, 0.1], upper=hand + [0.1, 0.0, 0.0], voxel=0.05, orientations=6)
    return mikp.maps.reachability(
        nao, "r_gripper", supports=FEET, constraints=[mikp.Stability(0.01)], q0=q0, backend=backend, chunk=32, **(box | kw)
    )


def same(a: mikp.maps.ReachabilityMap, b: mikp.maps.ReachabilityMap) -> None:
    """Bit for bit."""
    assert np.array_equal(a.reached, b.reached)
    for x, y in zip(a.solutions, b.solutions):
        assert np.array_equal(x, y, equal_nan=True)


@pytest.fixture(scope="module")
def arm() -> mikp.maps.ReachabilityMap:
    return arm_map()


@pytest.fixture(scope="module")
def nao_hand(nao: mikp.Robot) -> mikp.maps.ReachabilityMap:
    return nao_map(nao)


@pytest.fixture(scope="module")
def ray_cluster() -> Iterator[Any]:
    ray = pytest.importorskip("ray", reason="the Ray tests need the ray extra (pip install 'mikp[ray]')")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    yield ray
    ray.shutdown()


def goal(m: mikp.maps.ReachabilityMap, row: int) -> np.ndarray:
    s = m.solutions
    g = np.eye(4)
    g[:3, :3] = m.orientations[s.orientation[row]]
    g[:3, 3] = m.centers[tuple(s.voxel[row])]
    return g


def test_orientation_set_is_rotations_spread_over_the_sphere() -> None:
    r = mikp.maps.orientation_set(50, 3)
    assert r.shape == (150, 3, 3)
    assert np.allclose(r @ r.transpose(0, 2, 1), np.eye(3), atol=1e-12)
    assert np.allclose(np.linalg.det(r), 1.0)
    axes = r[::3, :, 2]
    cos = np.clip(axes @ axes.T - 2 * np.eye(50), -1, 1)
    # Tammes' best 50 points are 29.5 deg apart; the Fibonacci lattice stays within 25 %.
    assert np.degrees(np.arccos(cos.max())) > 0.75 * 29.5
    rolls = float(r[0, :, 0] @ r[1, :, 0])
    assert rolls == pytest.approx(np.cos(2 * np.pi / 3))


def test_every_reached_arm_pose_is_reached_by_pinocchio(arm: mikp.maps.ReachabilityMap) -> None:
    fk = PinFK(kinova(), robots_dir() / KINOVA)
    assert arm.shape == (3, 3, 3) and len(arm.orientations) == 8
    assert 0 < arm.reached.sum() < arm.reached.size, "the box should hold reached and unreached poses"
    for row in range(len(arm.solutions.q)):
        reached, want = fk.pose(arm.solutions.q[row], TIP), goal(arm, row)
        assert np.abs(reached - want).max() < 1e-5
    assert np.array_equal(arm.index, arm.reached.mean(axis=-1))


def test_every_reached_nao_hand_pose_is_reached_standing_stable(nao: mikp.Robot, nao_hand: mikp.maps.ReachabilityMap) -> None:
    fk = PinFK(nao, NAO_URDF, aliases={"RHipYawPitch": "LHipYawPitch"})
    q0 = nao.postures["stand"]
    s = nao_hand.solutions
    assert 0 < len(s.q) < nao_hand.reached.size
    for row in range(len(s.q)):
        q, base = s.q[row], s.base_pose[row]
        assert np.abs(fk.pose(q, "r_gripper", base) - goal(nao_hand, row)).max() < 1e-5
        soles = []
        for foot in ("l_sole", "r_sole"):
            pose = fk.pose(q, foot, base)
            assert np.abs(pose - fk.pose(q0, foot)).max() < 1e-5, "a foot moved"
            soles.append(nao.contact_points(foot) @ pose[:3, :3].T + pose[:3, 3])
        com = fk.com(q, base)
        assert signed_distance(hull(np.vstack(soles)[:, :2]), com[:2]) >= 0.01 - 1e-6


def test_the_position_prefilter_skips_only_voxels_out_of_reach(arm: mikp.maps.ReachabilityMap) -> None:
    """Without the prefilter every orientation of every voxel is solved: each pose the
    prefiltered map reached is reached with the same solution, and on this map no pose is lost
    to the prefilter (a voxel whose position is out of reach has no pose reached)."""
    full = arm_map(prefilter=False)
    assert full.meta["prefilter"] is False and arm.meta["prefilter"] is True
    assert np.array_equal(full.reached, arm.reached), f"{int((full.reached & ~arm.reached).sum())} poses lost to the prefilter"
    same(arm, full)
    unreached = arm.index == 0
    assert unreached.any() and not unreached.all(), "the map has voxels in and out of reach"


def test_query_a_point_and_a_pose(arm: mikp.maps.ReachabilityMap) -> None:
    row = len(arm.solutions.q) // 2
    g = goal(arm, row)
    assert arm.query(g[:3, 3] + 0.09) == arm.index[tuple(arm.solutions.voxel[row])]
    assert arm.query([5.0, 5.0, 5.0]) == 0.0
    tilted = g.copy()
    tilted[:3, :3] = g[:3, :3] @ np.array([[1, 0, 0], [0, np.cos(0.1), -np.sin(0.1)], [0, np.sin(0.1), np.cos(0.1)]])
    assert np.array_equal(arm.query(tilted), arm.solutions.q[row])  # nearest sample: the same
    missed = np.argwhere(~arm.reached)[0]
    miss = np.eye(4)
    miss[:3, :3], miss[:3, 3] = arm.orientations[missed[3]], arm.centers[tuple(missed[:3])]
    assert arm.query(miss) is None
    with pytest.raises(ValueError, match="point or a"):
        arm.query(np.eye(3))


def test_save_and_load_give_the_same_map(arm: mikp.maps.ReachabilityMap, tmp_path: Path) -> None:
    arm.save(tmp_path / "m")
    same(arm, mikp.maps.load(tmp_path / "m"))


def test_a_run_path_is_the_map_and_resumes_without_solving_twice(arm: mikp.maps.ReachabilityMap, tmp_path: Path) -> None:
    calls: list[tuple[int, int]] = []
    first = arm_map(path=tmp_path / "run", progress=lambda d, t: calls.append((d, t)))
    same(arm, first)
    same(arm, mikp.maps.load(tmp_path / "run"))
    assert sorted(p.name for p in (tmp_path / "run" / "chunks").iterdir()) == [f"{c:06d}.parquet" for c in range(6)]
    waves = int((tmp_path / "run" / "flood" / "done.json").read_text().split(":")[1].strip(" }"))
    assert waves >= 1 and sorted(p.name for p in (tmp_path / "run" / "flood").iterdir()) == [f"{w:04d}" for w in range(1, waves + 1)] + ["done.json"]
    calls.clear()
    same(arm, arm_map(path=tmp_path / "run", progress=lambda d, t: calls.append((d, t))))
    assert calls[0] == (216, 216) and len(calls) == waves + 1, "the first pass and each wave are read back"
    assert all(d == t for d, t in calls), "a finished run is read back, nothing solved again"
    (tmp_path / "run" / "flood" / "done.json").unlink()
    with pytest.raises(ValueError, match="flood fill did not end"):
        mikp.maps.load(tmp_path / "run")
    with pytest.raises(ValueError, match="different job"):
        arm_map(path=tmp_path / "run", seed=1)


def test_chunking_and_thread_count_do_not_change_the_map(arm: mikp.maps.ReachabilityMap) -> None:
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    code = "import sys, pickle; sys.path[:0] = sys.argv[1:2]; import test_maps; m = test_maps.arm_map(chunk=7); sys.stdout.buffer.write(pickle.dumps((m.reached, tuple(m.solutions))))"
    out = subprocess.run([sys.executable, "-c", code, str(Path(__file__).parent)], env=env, capture_output=True, check=True)
    import pickle

    reached, solutions = pickle.loads(out.stdout)
    assert np.array_equal(reached, arm.reached)
    for x, y in zip(solutions, arm.solutions):
        assert np.array_equal(x, y, equal_nan=True)


@pytest.mark.parametrize("during", ["first pass", "flood wave"])
def test_killing_the_driver_and_resuming_gives_the_same_map(arm: mikp.maps.ReachabilityMap, tmp_path: Path, during: str) -> None:
    """Killed after two chunks of the first pass, or after the first chunk of the first flood
    wave (the progress callback of a wave counts that wave's poses)."""
    run = tmp_path / "run"
    kill = "done >= 80" if during == "first pass" else "total != 216 and done >= 40"
    script = textwrap.dedent(
        f"""
        import os, signal, sys
        sys.path.insert(0, {str(Path(__file__).parent)!r})
        import test_maps

        def progress(done, total):
            if {kill}:  # chunks of 40 written: die without any cleanup
                os.kill(os.getpid(), signal.SIGKILL)

        test_maps.arm_map(path={str(run)!r}, progress=progress)
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True)
    assert proc.returncode == -signal.SIGKILL, proc.stderr.decode()
    written = run / "chunks" if during == "first pass" else run / "flood" / "0001" / "chunks"
    assert sorted(p.name for p in written.iterdir()) == (["000000.parquet", "000001.parquet"] if during == "first pass" else ["000000.parquet"])
    with pytest.raises(ValueError, match="unfinished"):
        mikp.maps.load(run)
    calls: list[tuple[int, int]] = []
    same(arm, arm_map(path=run, progress=lambda d, t: calls.append((d, t))))
    resumed = calls[0] if during == "first pass" else next(c for c in calls if c[1] != 216)
    assert resumed[0] == (80 if during == "first pass" else 40), "the resumed run starts from the chunks written"


def test_the_flood_fill_reaches_what_restarts_reach_for_one_start_per_pose(arm: mikp.maps.ReachabilityMap, nao: mikp.Robot, nao_hand: mikp.maps.ReachabilityMap) -> None:
    """The flood-filled maps (the default: one start per pose, then waves from reached
    neighbours) reach at least 98 % of the poses that the solve's default of 64 restarts per
    pose reaches, and more than the first pass alone (so the waves did something)."""
    assert arm.meta["flood"] is True and arm.meta["options"]["restarts"] == mikp.maps.FLOOD_RESTARTS
    for flooded, plain, first in (
        (arm, arm_map(flood=False), arm_map(flood=False, restarts=mikp.maps.FLOOD_RESTARTS)),
        (nao_hand, nao_map(nao, flood=False), nao_map(nao, flood=False, restarts=mikp.maps.FLOOD_RESTARTS)),
    ):
        assert plain.meta["options"].get("restarts") is None, "without the flood fill the solve's own budget"
        assert flooded.reached.sum() >= 0.98 * plain.reached.sum(), (int(flooded.reached.sum()), int(plain.reached.sum()))
        assert flooded.reached.sum() > first.reached.sum()
        assert np.array_equal(first.reached & flooded.reached, first.reached), "the waves keep the first pass's poses"


def test_the_ray_backend_gives_the_same_maps(ray_cluster: Any, nao: mikp.Robot, arm: mikp.maps.ReachabilityMap, nao_hand: mikp.maps.ReachabilityMap) -> None:
    same(arm, arm_map("ray"))
    same(nao_hand, nao_map(nao, "ray"))


def worker_pids() -> set[int]:
    """The processes of mikp's Ray actors (their title is ``ray::ChunkWorker...``)."""
    pids = set()
    for proc in Path("/proc").iterdir():
        try:
            if proc.name.isdigit() and (proc / "cmdline").read_bytes().startswith(b"ray::ChunkWorker"):
                pids.add(int(proc.name))
        except OSError:
            continue
    return pids


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="finds Ray's worker processes in /proc")
def test_killing_a_ray_worker_mid_run_gives_the_same_map(ray_cluster: Any, arm: mikp.maps.ReachabilityMap, tmp_path: Path) -> None:
    killed: set[int] = set()
    later: set[int] = set()

    def progress(done: int, total: int) -> None:
        if 0 < done < total and not killed:
            killed.update(worker_pids())
            assert killed, "no Ray worker found"
            for pid in killed:
                os.kill(pid, signal.SIGKILL)
        elif done == total:
            later.update(worker_pids())

    same(arm, arm_map("ray", path=tmp_path / "run", progress=progress))
    assert later and not later & killed, "the chunks after the kill were solved by a restarted worker"


class DiesOnChunk1(_chunks.Job):
    """A job whose chunk 1 kills the process solving it, every time."""

    def problems(self, c: int) -> list[list[mikp.Target]]:
        if c == 1:
            os._exit(1)
        return [[mikp.Target("r_gripper", np.eye(4))]] * len(self.span(c))


def test_a_chunk_that_fails_every_time_is_reported_and_the_others_kept(ray_cluster: Any, nao: mikp.Robot, tmp_path: Path) -> None:
    ray_cluster.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    job = DiesOnChunk1(size=9, chunk=3, options={"max_iter": 5})
    store = _chunks.Store(tmp_path / "run", {"test": "dies"})
    with pytest.raises(mikp.maps.ChunkError, match="chunk 1") as err:
        _chunks.run(nao.chain("torso", "r_gripper"), job, store, backend="ray", retries=1)
    assert list(err.value.failed) == [1], err.value.failed
    assert store.done() == {0, 2}


def test_batch_solve_is_solve_batch_on_both_backends_and_resumes(ray_cluster: Any, tmp_path: Path) -> None:
    robot = kinova()
    rng = np.random.default_rng(3)
    qs = rng.uniform(-1, 1, (23, robot.dof)).clip(robot.lower, robot.upper)
    lists = [[mikp.Target(TIP, robot.link_pose(q, TIP))] for q in qs]
    lists[5] = [mikp.Target(TIP, np.array([[1, 0, 0, 3.0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]))]  # out of reach
    direct = robot.solve_batch(lists, seed=4, restarts=2)
    local = mikp.batch.solve(robot, lists, chunk=5, seed=4, restarts=2)
    assert local.success.tolist() == [s.success for s in direct] and not local.success[5]
    assert np.array_equal(local.q, np.array([s.q for s in direct]))
    assert np.array_equal(local.residual, np.array([s.residual for s in direct]))
    remote = mikp.batch.solve(robot, lists, chunk=5, seed=4, restarts=2, backend="ray", path=tmp_path / "b")
    for x, y in zip(local, remote):
        assert np.array_equal(x, y, equal_nan=True)
    (tmp_path / "b" / "chunks" / "000002.parquet").unlink()
    calls: list[int] = []
    again = mikp.batch.solve(robot, lists, chunk=5, seed=4, restarts=2, path=tmp_path / "b", progress=lambda d, t: calls.append(d))
    assert calls == [18, 23]
    for x, y in zip(local, again):
        assert np.array_equal(x, y, equal_nan=True)
    for x, y in zip(local, mikp.batch.load(tmp_path / "b")):
        assert np.array_equal(x, y, equal_nan=True)


def test_batch_solve_takes_one_start_per_problem_across_chunks(tmp_path: Path) -> None:
    """``starts=`` is sliced per chunk: the answers are ``solve_batch(starts=...)``'s bit for
    bit (and differ from those without starts), also after a resume."""
    robot = kinova()
    rng = np.random.default_rng(9)
    lo, hi = np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi)
    lists = [[mikp.Target(TIP, g)] for g in robot.link_pose_batch(lo + (hi - lo) * rng.random((13, robot.dof)), TIP)]
    starts = lo + (hi - lo) * rng.random((13, robot.dof))
    direct = robot.solve_batch(lists, starts=starts, restarts=1)
    out = mikp.batch.solve(robot, lists, starts=starts, chunk=4, restarts=1, path=tmp_path / "s")
    assert np.array_equal(out.q, np.array([s.q for s in direct])) and np.array_equal(out.success, [s.success for s in direct])
    plain = mikp.batch.solve(robot, lists, chunk=4, restarts=1)
    assert not np.array_equal(plain.q, out.q)
    (tmp_path / "s" / "chunks" / "000001.parquet").unlink()
    assert np.array_equal(mikp.batch.solve(robot, lists, starts=starts, chunk=4, restarts=1, path=tmp_path / "s").q, out.q)
    with pytest.raises(ValueError, match="different job"):
        mikp.batch.solve(robot, lists, starts=starts[::-1], chunk=4, restarts=1, path=tmp_path / "s")
    with pytest.raises(ValueError, match="one start per problem"):
        mikp.batch.solve(robot, lists, starts=starts[:-1])
    bad = starts.copy()
    bad[-1, 0] = np.nan
    with pytest.raises(ValueError, match="finite"):
        mikp.batch.solve(robot, lists, starts=bad, chunk=4, path=tmp_path / "nan")
    assert not (tmp_path / "nan").exists() or not list((tmp_path / "nan" / "chunks").glob("*.parquet")), "nothing solved before the error"


def test_bad_input_is_a_clear_error(nao: mikp.Robot, monkeypatch: pytest.MonkeyPatch) -> None:
    arm = nao.chain("torso", "r_gripper")
    box: dict[str, Any] = dict(lower=[0, 0, 0], upper=[0.1, 0.1, 0.1], voxel=0.05, orientations=2)
    with pytest.raises(ValueError, match="backend"):
        mikp.maps.reachability(arm, "r_gripper", backend="spark", **box)
    with pytest.raises(ValueError, match="voxel"):
        mikp.maps.reachability(arm, "r_gripper", **(box | {"voxel": 0.0}))
    with pytest.raises(ValueError, match="upper"):
        mikp.maps.reachability(arm, "r_gripper", **(box | {"upper": [0.1, 0.0, 0.1]}))
    with pytest.raises(ValueError, match="orientations"):
        mikp.maps.reachability(arm, "r_gripper", **(box | {"orientations": np.ones((2, 3, 3))}))
    with pytest.raises(ValueError, match="chunk"):
        mikp.maps.reachability(arm, "r_gripper", chunk=0, **box)
    with pytest.raises(mikp.UnknownLinkError):
        mikp.maps.reachability(arm, "l_gripper", **box)
    with pytest.raises(ValueError, match="empty"):
        mikp.batch.solve(arm, [])
    with pytest.raises(TypeError, match="starts"):
        mikp.maps.reachability(arm, "r_gripper", starts=np.zeros((1, arm.dof)), **box)
    with pytest.raises(FileNotFoundError):
        mikp.maps.load("/nonexistent/map")
    monkeypatch.setitem(sys.modules, "ray", None)
    with pytest.raises(ImportError, match=r"mikp\[ray\]"):
        mikp.maps.reachability(arm, "r_gripper", backend="ray", **box)


def test_pickling_gives_back_the_same_bits(nao: mikp.Robot) -> None:
    import pickle

    turn = np.array([[0.36, 0.48, -0.8, 0.1], [-0.8, 0.6, 0.0, 0.2], [0.48, 0.64, 0.6, 0.3], [0, 0, 0, 1]])
    target = mikp.Target("r_gripper", turn, offset=turn, mask="position", weight=2.0, priority=1)
    support = mikp.Support("l_sole", offset=turn, contacts=[[0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]], mu=0.4)
    box = mikp.Obstacle.box([0.1, 0.2, 0.3], pose=turn, name="box")
    for thing in (target, support, box, mikp.Obstacle.half_space([0, 0, 1], 0.1), mikp.Stability(0.02, model="friction")):
        back = pickle.loads(pickle.dumps(thing))
        assert type(back) is type(thing) and repr(back) == repr(thing)
        assert pickle.dumps(back) == pickle.dumps(thing), "the state round-trips exactly"
    assert pickle.loads(pickle.dumps(box))._pose_state() == box._pose_state()  # type: ignore[attr-defined]
    arm = pickle.loads(pickle.dumps(nao.chain("torso", "r_gripper").simplified_collision("capsules")))
    assert arm.name == nao.chain("torso", "r_gripper").name and arm.dof == 5
    q = np.full(5, 0.3)
    assert np.array_equal(arm.link_pose(q, "r_gripper"), nao.chain("torso", "r_gripper").link_pose(q, "r_gripper"))
    urdf = kinova()
    assert pickle.loads(pickle.dumps(urdf)).source_path == urdf.source_path
