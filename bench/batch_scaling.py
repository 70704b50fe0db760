"""Batch scaling on this machine's cores: ``solve_batch`` and the kinematics batch calls with
1 thread vs 2 (issue 16: "batches that scale", aim >= 1.9x on 2 cores).

Each configuration runs in its own child process with ``RAYON_NUM_THREADS`` set before
``import mikp`` (rayon reads it when its pool starts), optionally pinned with ``taskset`` to
that many CPUs; the children alternate (1, 2, 1, 2, ...) so that load from other processes
hits both alike. Every child solves the same problems (Panda, reachable 6-D pose goals from
random configurations, the mid-limit start, ``restarts=10**6``, ``timeout=0.005``, as
``bench/ik_vs_tracik.py``) and checks each answer it calls a success against an independent
forward-kinematics pass (Pinocchio when installed, else mikp's own ``link_pose``); it reports
problems (or configurations) per second.

The load average and the share of CPU time other processes used during the run are printed:
on a shared machine, ratios measured while other jobs run are not the libraries' own.

    python bench/batch_scaling.py [--problems 2000] [--configs 20000] [--repeats 3] [--no-taskset]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from statistics import median

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchenv import cpu_model, nproc, robots_dir  # noqa: E402

PANDA = "panda_description/urdf/panda.urdf"
TIP = "panda_link8"


def cpu_jiffies() -> tuple[int, int]:
    """(busy, total) jiffies of the whole machine from /proc/stat."""
    f = [int(x) for x in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    idle = f[3] + f[4]
    return sum(f) - idle, sum(f)


def worker(args: argparse.Namespace) -> None:
    import numpy as np

    import mikp

    rdir = robots_dir(args.robots_dir)
    assert rdir is not None, "example-robot-data not found"
    arm = mikp.Robot.from_urdf(rdir / PANDA)
    rng = np.random.default_rng(args.seed)
    lo, hi = arm.lower, arm.upper
    qs = lo + (hi - lo) * rng.random((max(args.problems, args.configs), arm.dof))
    goals = arm.link_pose_batch(qs[: args.problems], TIP)
    lists = [[mikp.Target(TIP, g)] for g in goals]
    mid = (lo + hi) / 2
    out: dict[str, float] = {}
    # Warm the pool and the caches.
    arm.solve_batch(lists[:50], q0=mid, tol=1e-5, restarts=10**6, timeout=0.005)
    t0 = time.perf_counter()
    sols = arm.solve_batch(lists, q0=mid, tol=1e-5, restarts=10**6, timeout=0.005)
    out["solve_batch"] = len(lists) / (time.perf_counter() - t0)
    ok = [i for i, s in enumerate(sols) if s.success]
    out["success"] = len(ok) / len(sols)
    # Independent check of every success: the pose of the answer by a separate FK pass.
    try:
        import pinocchio as pin

        model = pin.buildModelFromUrdf(str(rdir / PANDA))
        data, fid = model.createData(), model.getFrameId(TIP)
        index = {n: k for k, n in enumerate(arm.joint_names)}

        def fk(q: np.ndarray) -> np.ndarray:
            qp = pin.neutral(model)
            for j in range(1, model.njoints):
                name = model.names[j]
                qp[model.joints[j].idx_q] = q[index[name]] if name in index else q[index["panda_finger_joint1"]]
            pin.forwardKinematics(model, data, qp)
            pin.updateFramePlacement(model, data, fid)
            return np.asarray(data.oMf[fid].homogeneous)

        out["checked_by"] = 1.0
    except ImportError:
        fk = lambda q: arm.link_pose(q, TIP)  # noqa: E731
        out["checked_by"] = 0.0
    worst = max((float(np.abs(fk(sols[i].q) - goals[i]).max()) for i in ok), default=0.0)
    out["worst_checked_error"] = worst
    cq = qs[: args.configs]
    poses, jacobians, coms = np.empty((len(cq), 4, 4)), np.empty((len(cq), 6, arm.dof)), np.empty((len(cq), 3))
    for name, call in {
        "link_pose_batch": lambda: arm.link_pose_batch(cq, TIP),
        "jacobian_batch": lambda: arm.jacobian_batch(cq, TIP),
        "com_batch": lambda: arm.com_batch(cq),
        "link_pose_batch, out=": lambda: arm.link_pose_batch(cq, TIP, out=poses),
        "jacobian_batch, out=": lambda: arm.jacobian_batch(cq, TIP, out=jacobians),
        "com_batch, out=": lambda: arm.com_batch(cq, out=coms),
    }.items():
        call()
        times = []
        for _ in range(5):
            t0 = time.perf_counter()
            call()
            times.append(time.perf_counter() - t0)
        out[name] = len(cq) / median(times)
    print(json.dumps(out))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--problems", type=int, default=2000)
    ap.add_argument("--configs", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=16)
    ap.add_argument("--robots-dir", default=None)
    ap.add_argument("--no-taskset", action="store_true", help="do not pin the children to CPUs")
    ap.add_argument("--_worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args._worker:
        return worker(args)
    print(f"date: {time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}")
    print(f"machine: {cpu_model()}, nproc {nproc()}; load average at start {tuple(round(x, 2) for x in os.getloadavg())}")
    busy0, total0 = cpu_jiffies()
    cpus = sorted(os.sched_getaffinity(0))
    runs: dict[int, list[dict[str, float]]] = {1: [], 2: []}
    own = 0.0
    for _ in range(args.repeats):
        for threads in (1, 2):
            env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
            cmd = [sys.executable, __file__, "--_worker", "--problems", str(args.problems)]
            cmd += ["--configs", str(args.configs), "--seed", str(args.seed)]
            if args.robots_dir:
                cmd += ["--robots-dir", args.robots_dir]
            if not args.no_taskset and len(cpus) >= threads:
                cmd = ["taskset", "-c", ",".join(map(str, cpus[:threads]))] + cmd
            r0 = os.times()
            res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
            r1 = os.times()
            own += (r1.children_user - r0.children_user) + (r1.children_system - r0.children_system)
            runs[threads].append(json.loads(res.stdout.strip().splitlines()[-1]))
    busy1, total1 = cpu_jiffies()
    hz = os.sysconf("SC_CLK_TCK")
    others = max(0.0, (busy1 - busy0) / hz - own) / max(1e-9, (total1 - total0) / hz)
    print(f"load average at end {tuple(round(x, 2) for x in os.getloadavg())}; other processes used {100 * others:.0f}% of the CPU time")
    print()
    print("| call | 1 thread [/s] | 2 threads [/s] | ratio (median of runs) | ratios per run |")
    print("|---|---:|---:|---:|---|")
    for key in ("solve_batch", "link_pose_batch", "jacobian_batch", "com_batch", "link_pose_batch, out=", "jacobian_batch, out=", "com_batch, out="):
        one = [r[key] for r in runs[1]]
        two = [r[key] for r in runs[2]]
        ratios = [b / a for a, b in zip(one, two)]
        per = " / ".join(f"{x:.2f}" for x in ratios)
        print(f"| {key} | {median(one):,.0f} | {median(two):,.0f} | {median(ratios):.2f} | {per} |")
    for t in (1, 2):
        s = [r["success"] for r in runs[t]]
        w = max(r["worst_checked_error"] for r in runs[t])
        by = "Pinocchio" if runs[t][0]["checked_by"] else "mikp link_pose"
        print(f"\n{t} thread(s): success {min(s):.1%}-{max(s):.1%}; worst error of a success by {by}: {w:.1e}")


if __name__ == "__main__":
    main()
