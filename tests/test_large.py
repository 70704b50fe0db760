"""Large inputs keep the time and memory promises (docs/reliability.md): a solve on tens of
thousands of joints needs memory linear in the joints and stops soon after its timeout or
Ctrl-C; a support of a hundred thousand contact points builds its polygon at once. The bounds
are loose: a hang or a many-fold overrun is the bug, not the speed."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import mikp
from conftest import chain_urdf

CHILD = textwrap.dedent(
    """
    import resource, signal, sys, numpy as np, mikp
    from conftest import chain_urdf
    signal.signal(signal.SIGINT, signal.default_int_handler)
    links, call = int(sys.argv[1]), sys.argv[2]
    robot = mikp.Robot.from_urdf_string(chain_urdf(links))
    tip = f"l{links - 1}"
    q0 = np.full(robot.dof, 0.001)
    near = [mikp.Target(tip, robot.link_pose(q0, tip)[:3, 3] + [1e-3, -1e-3, 0.0])]
    far = [mikp.Target(tip, [30.0, 0.0, 0.0])]
    print("ready", flush=True)
    try:
        if call == "memory":
            robot.solve(near, q0=q0, max_iter=3, timeout=20.0)
        else:
            robot.solve(far, q0=q0, restarts=10**9, timeout=600)
    except KeyboardInterrupt:
        print("KeyboardInterrupt", flush=True)
        sys.exit(3)
    print("peak", resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024, flush=True)
    """
)


def _child(links: int, call: str) -> subprocess.Popen[str]:
    proc = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(links), call],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=__file__.rsplit("/", 1)[0],
    )
    assert proc.stdout is not None and proc.stdout.readline().strip() == "ready"
    return proc


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="ru_maxrss in kB is Linux's")
def test_a_20000_joint_chain_solves_in_memory_linear_in_the_joints() -> None:
    # The dof x dof normal matrix alone would be 3.2 GB (3.4 GB of RSS was measured).
    out, err = _child(20_000, "memory").communicate(timeout=120)
    peak = int(out.split("peak")[1])
    assert peak < 1 << 30, f"peak RSS {peak >> 20} MiB; {err}"


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child process is POSIX")
def test_ctrl_c_stops_a_solve_on_a_20000_joint_chain_at_once() -> None:
    proc = _child(20_000, "interrupt")
    time.sleep(0.5)
    t0 = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("Ctrl-C did not stop the solve within 20 s")
    took = time.perf_counter() - t0
    assert proc.returncode == 3 and "KeyboardInterrupt" in out, err
    # The solve would run for 10 minutes; honoured "at once" is within a few of its polls (the
    # bound leaves room for a loaded machine, where 1.04 s was seen against the 0.1 s typical).
    assert took < 3.0, f"Ctrl-C honoured after {took:.2f} s"


def test_a_10000_joint_chain_keeps_its_timeout() -> None:
    robot = mikp.Robot.from_urdf_string(chain_urdf(10_001))
    q0 = np.full(robot.dof, 0.001)
    goal = robot.link_pose(q0, "l10000")[:3, 3] + [1e-3, -1e-3, 0.0]
    t0 = time.perf_counter()
    robot.solve([mikp.Target("l10000", goal)], q0=q0, max_iter=3, timeout=1.0)
    assert time.perf_counter() - t0 < 2.0, "max_iter=3, timeout=1"
    t0 = time.perf_counter()
    sol = robot.solve([mikp.Target("l10000", [30.0, 0.0, 0.0])], q0=q0, restarts=10**9, timeout=0.2)
    wall = time.perf_counter() - t0
    assert not sol.success and sol.status == "timed_out"
    assert wall < 1.0, f"timeout=0.2 took {wall:.2f} s"


def test_a_support_of_120000_contacts_keeps_a_tiny_timeout(nao: mikp.Robot) -> None:
    q0 = nao.postures["stand"]
    x, y = np.meshgrid(np.linspace(-0.05, 0.1, 400), np.linspace(-0.04, 0.04, 300))
    contacts = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    support = mikp.Support("l_sole", contacts=contacts)
    t0 = time.perf_counter()
    sol = nao.solve([], supports=[support], q0=q0, constraints=[mikp.Stability()], timeout=0.01)
    assert time.perf_counter() - t0 < 2.0
    assert sol.margin is not None
    assert nao.support_polygon(q0, [support]).shape == (4, 2), "the grid's corners"
