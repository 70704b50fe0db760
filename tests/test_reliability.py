"""Reliability: no Rust panic reaches Python as anything but a ``MikpError``, Ctrl-C and
timeouts stop long computations, threads give the sequential answers, memory stays bounded,
and deep models work (docs/reliability.md)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import mikp
import mikp._mikp
from conftest import chain_urdf

FAR = [0.0, -5.0, 0.0]  # 5 m from the NAO's shoulder: never reached


@pytest.mark.parametrize("in_thread", [False, True])
def test_an_internal_panic_is_a_mikp_error(in_thread: bool) -> None:
    with pytest.raises(mikp.MikpError, match="internal error in mikp"):
        mikp._mikp._internal_error_for_tests(in_thread)
    # The interpreter and the library still work afterwards.
    nao = mikp.models.nao()
    goal = _random_goals(nao, "r_gripper", 1, seed=0)[0]
    assert nao.solve([mikp.Target("r_gripper", goal)]).success


CHILD = textwrap.dedent(
    """
    import signal, sys, mikp
    signal.signal(signal.SIGINT, signal.default_int_handler)
    robot = mikp.models.nao()
    far = [mikp.Target("r_gripper", %r)]
    calls = {
        "solve": lambda: robot.solve(far, restarts=10**9, timeout=600),
        "solve_batch": lambda: robot.solve_batch([far, far, far], restarts=10**9, timeout=600),
        "plan": lambda: robot.plan(robot.neutral(), [mikp.Step(far)], restarts=10**9),
    }
    print("ready", flush=True)
    try:
        calls[sys.argv[1]]()
    except KeyboardInterrupt:
        print("KeyboardInterrupt", flush=True)
        sys.exit(3)
    """
    % (FAR,)
)


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child process is POSIX")
@pytest.mark.parametrize("call", ["solve", "solve_batch", "plan"])
def test_ctrl_c_stops_a_long_computation_with_keyboard_interrupt(call: str) -> None:
    # Each call would run for 10 minutes (or forever, for the plan without a timeout).
    proc = subprocess.Popen([sys.executable, "-c", CHILD, call], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None and proc.stdout.readline().strip() == "ready"
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail(f"{call}: Ctrl-C did not stop it within 20 s")
    assert proc.returncode == 3, err
    assert "KeyboardInterrupt" in out


def test_timeout_stops_a_huge_restart_count_with_an_honest_failure(nao: mikp.Robot) -> None:
    t0 = time.perf_counter()
    sol = nao.solve([mikp.Target("r_gripper", FAR)], restarts=10**30, timeout=0.3)
    wall = time.perf_counter() - t0
    assert not sol.success and sol.status == "timed_out"
    assert sol.starts_run > 1 and 0.3 <= sol.time <= wall
    assert wall < 10.0  # the budget is honoured (generously bounded for a loaded machine)
    assert np.all(sol.q >= nao.lower) and np.all(sol.q <= nao.upper)


def _random_goals(robot: mikp.Robot, link: str, n: int, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [robot.link_pose(rng.uniform(robot.lower, robot.upper), link)[:3, 3] for _ in range(n)]


def test_threads_on_shared_and_separate_robots_give_the_sequential_answers(nao: mikp.Robot) -> None:
    goals = _random_goals(nao, "r_gripper", 48, seed=3)

    def run(robot: mikp.Robot, goal: np.ndarray) -> np.ndarray:
        return robot.solve([mikp.Target("r_gripper", goal)], q0=robot.neutral(), restarts=4, seed=1).q

    sequential = [run(nao, g) for g in goals]
    with ThreadPoolExecutor(8) as pool:
        shared = list(pool.map(lambda g: run(nao, g), goals))
        separate = list(pool.map(lambda g: run(mikp.models.nao(), g), goals))
    for s, a, b in zip(sequential, shared, separate):
        np.testing.assert_array_equal(a, s)
        np.testing.assert_array_equal(b, s)


def test_solve_batch_and_multi_start_under_load(nao: mikp.Robot) -> None:
    goals = _random_goals(nao, "r_gripper", 24, seed=5)
    lists = [[mikp.Target("r_gripper", g)] for g in goals]
    sequential = [nao.solve(t, restarts=8, seed=2).q for t in lists]

    def batch(_: int) -> list[np.ndarray]:
        return [s.q for s in nao.solve_batch(lists, restarts=8, seed=2)]

    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(batch, range(4)))
    for qs in results:
        for a, s in zip(qs, sequential):
            np.testing.assert_array_equal(a, s)


def _rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


@pytest.mark.skipif(not os.path.exists("/proc/self/statm"), reason="needs Linux /proc")
def test_memory_stays_bounded_over_100k_solves(nao: mikp.Robot) -> None:
    goals = _random_goals(nao, "r_gripper", 100, seed=11)
    targets = [mikp.Target("r_gripper", g) for g in goals]
    q0 = nao.neutral()
    bad_q0 = np.full(nao.dof, np.nan)

    def work(i: int) -> None:
        if i % 1000 == 0:  # error paths allocate too
            with pytest.raises(ValueError):
                nao.solve(targets[0], q0=bad_q0)
        # One start each (the default restarts would run 33 for the 29 in 100 that fail in 20
        # iterations, and multiply the test's time by seven); the restarts' memory is the
        # parallel tests' and the batch tests' concern.
        sol = nao.solve(targets[i % 100], q0=q0, max_iter=20, restarts=0)
        assert sol.q.shape == (nao.dof,)

    for i in range(5000):
        work(i)
    before = _rss_bytes()
    for i in range(100_000):
        work(i)
    growth = _rss_bytes() - before
    assert growth < 5 * 2**20, f"RSS grew by {growth / 2**20:.1f} MiB over 100 000 solves"


def test_a_chain_of_3000_links_loads_and_solves_on_every_thread() -> None:
    robot = mikp.Robot.from_urdf_string(chain_urdf(3000))
    assert robot.dof == 2999
    q = np.full(robot.dof, 0.001)
    tip = robot.link_pose(q, "l2999")
    assert np.isfinite(tip).all() and robot.jacobian(q, "l2999").shape == (6, 2999)
    goal = tip[:3, 3]
    assert robot.solve([mikp.Target("l2999", goal)]).success
    # Worker threads have smaller stacks than the main thread.
    sols = robot.solve_batch([[mikp.Target("l2999", goal)]] * 2)
    assert all(s.success for s in sols)
    for s in sols:
        np.testing.assert_allclose(robot.link_pose(s.q, "l2999")[:3, 3], goal, atol=1e-6)
