"""Command line entry point: ``mikp`` or ``python -m mikp``.

- ``mikp demo raise-hand|stand-to-sit|reach [--out DIR]``: a seed chapter 8 experiment on the
  built-in NAO, solved by every method with and without stability, as a table; with ``--out``
  the plots (posture, convergence, GCoM path, via-point metrics) as PNG files. ``mikp`` alone
  runs ``mikp demo raise-hand``.
- ``mikp solve [--urdf FILE] --target LINK X Y Z [--support LINK ...] [--stability MARGIN]
  [--self-collision [MARGIN]] [--method M]``: one IK
  solve, printed as a JSON object (or ``--format table``); exit code 0 when solved, 1 when not.
  The JSON is strictly valid: a non-finite number (an infinite residual) is written as ``null``.
- ``mikp info [--urdf FILE]``: chains, joints with limits, mass, and effector positions.

Errors in arguments or files print one line (``mikp: error: ...``) and exit with code 2.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np

import mikp
from mikp import demos


def _robot(urdf: str | None) -> mikp.Robot:
    return mikp.Robot.from_urdf(urdf) if urdf else mikp.models.nao()


def _info(robot: mikp.Robot) -> str:
    q = robot.neutral()
    lines = [repr(robot), "", "chains (last link: joints):"]
    for tip, joints in robot.chains:
        lines.append(f"  {tip}: {', '.join(joints)}")
    lines += ["", f"{'joint':<24} {'lower':>9} {'upper':>9} {'velocity':>9}  [rad or m, per s]"]
    for name, lo, hi, v in zip(robot.joint_names, robot.lower, robot.upper, robot.velocity_limits):
        lines.append(f"{name:<24} {lo:>9.4f} {hi:>9.4f} {v:>9.3f}")
    lines += ["", f"total mass: {robot.total_mass:.4f} kg", f"at the neutral posture ({robot.root_link} frame), in metres:"]
    poses = robot.fk(q)
    for tip, _ in robot.chains:
        x, y, z = poses[tip][:3, 3]
        lines.append(f"  {tip:<24} ({x:+.4f}, {y:+.4f}, {z:+.4f})")
    if robot.total_mass > 0:
        x, y, z = robot.com(q)
        lines.append(f"  {'centre of mass':<24} ({x:+.4f}, {y:+.4f}, {z:+.4f})")
    return "\n".join(lines)


def _write_plots(robot: mikp.Robot, demo: demos.Demo, rows: list[demos.DemoRow], out: Path) -> list[Path]:
    """The demo's figures as PNG files in ``out``; returns their paths."""
    from mikp import viz  # the viz extra: imported only when plots are asked for

    out.mkdir(parents=True, exist_ok=True)
    default = {r.stability: r for r in rows if r.method == "auto"} or {r.stability: r for r in rows}
    figures = {}
    for stable, row in default.items():
        sol = row.solution
        label = "with" if stable else "without"
        figures[f"{demo.name}-posture-{label}-stability.png"] = viz.posture(
            robot,
            sol.q,
            base_pose=sol.base_pose,
            supports=demo.supports,
            targets=demo.targets,
            title=f"{demo.title}\n{label} stability: margin {row.margin:+.4f} m, success {row.success}",
        )
    free = {r.method: r.solution for r in rows if not r.stability}
    figures[f"{demo.name}-convergence.png"] = viz.convergence(free, title=f"{demo.title}: convergence without stability")
    plan = robot.plan(demo.q0, [mikp.Step(demo.targets, demo.supports)], constraints=[mikp.Stability(demo.margin)])
    figures[f"{demo.name}-gcom-path.png"] = viz.gcom_path(
        robot, plan, demo.supports, title=f"{demo.title}: planned motion with stability (success {plan.success})"
    )
    counts = list(range(0, 9))
    figures[f"{demo.name}-via-points.png"] = viz.plan_metrics(
        counts, demos.via_point_study(robot, demo, counts), title=f"{demo.title}: path metrics (seed chapter 7)"
    )
    paths = []
    for name, fig in figures.items():
        fig.savefig(out / name, dpi=110)
        paths.append(out / name)
    return paths


def _demo(args: argparse.Namespace) -> int:
    robot = mikp.models.nao()
    demo = demos.DEMOS[args.name](robot)
    methods = args.methods.split(",") if args.methods else None
    unknown = sorted(set(methods or ()) - set(mikp.METHODS))
    if unknown:
        raise ValueError(f"unknown method(s) {', '.join(unknown)}; choose from {', '.join(mikp.METHODS)}")
    print(f"{demo.title} (built-in NAO, stability margin {demo.margin} m)")
    rows = demos.run(robot, demo, methods)
    print(demos.table(rows))
    if args.out:
        for path in _write_plots(robot, demo, rows, Path(args.out)):
            print(f"wrote {path}", file=sys.stderr)
    return 0


def _finite_or_none(value: object) -> object:
    """``value`` with every non-finite float (NaN, infinities) replaced by ``None``, so that
    ``json.dumps`` writes valid JSON (``null``) instead of ``NaN``/``Infinity``."""
    if isinstance(value, float):
        return value if np.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite_or_none(v) for v in value]
    return value


def _solution_json(robot: mikp.Robot, sol: mikp.Solution) -> dict[str, object]:
    out: dict[str, object] = {
        "success": sol.success,
        "status": sol.status,
        "q": sol.q.tolist(),
        "joint_names": sol.joint_names,
        "base_pose": sol.base_pose.tolist(),
        "residual": sol.residual,
        "iterations": sol.iterations,
        "method": sol.method,
        "time": sol.time,
    }
    if sol.margin is not None:
        out["margin"] = sol.margin
    if sol.min_distance is not None:
        out["min_distance"] = sol.min_distance
    return out


def _solve(args: argparse.Namespace) -> int:
    robot = _robot(args.urdf)
    targets = [mikp.Target(link, [float(v) for v in xyz]) for link, *xyz in args.target]
    supports = [mikp.Support(link) for link in args.support]
    constraints: list[mikp.Stability | mikp.SelfCollision] = [mikp.Stability(args.stability)] if args.stability is not None else []
    if args.self_collision is not None:
        constraints.append(mikp.SelfCollision(args.self_collision))
    for link in [t.link for t in targets] + args.support:
        robot.link_pose(robot.neutral(), link)  # an unknown link fails here, before any output
    print(f"solving {len(targets)} target(s) on {robot.name} with {args.method}...", file=sys.stderr)
    sol = robot.solve(
        targets,
        supports=supports,
        method=args.method,
        tol=args.tol,
        restarts=args.restarts,
        timeout=args.timeout,
        constraints=constraints,
    )
    if args.format == "json":
        print(json.dumps(_finite_or_none(_solution_json(robot, sol)), allow_nan=False))
    else:
        print(f"success {sol.success} ({sol.status}), method {sol.method}, {sol.iterations} iterations, "
              f"residual {sol.residual:.3e}, {sol.time * 1e3:.3f} ms")
        if sol.margin is not None:
            print(f"stability margin {sol.margin:+.4f} m")
        if sol.min_distance is not None:
            print(f"smallest distance {sol.min_distance:+.4f} m")
        for name, v in zip(sol.joint_names, sol.q):
            print(f"  {name:<24} {v:+.6f}")
    if not sol.success:
        print(f"mikp: warning: not solved ({sol.status}, residual {sol.residual:.3e})", file=sys.stderr)
    return 0 if sol.success else 1


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mikp", description="mikp: multiple-target inverse kinematics and stable postures")
    sub = parser.add_subparsers(dest="command")
    demo = sub.add_parser("demo", help="a seed chapter 8 experiment on the built-in NAO")
    demo.add_argument("name", choices=list(demos.DEMOS), help="which experiment")
    demo.add_argument("--out", metavar="DIR", help="write the plots as PNG files here (needs mikp[viz])")
    demo.add_argument("--methods", metavar="M,M", help="comma-separated methods (default: all)")
    core = mikp._mikp.defaults()["solve"]  # the core's defaults, not copies of them
    solve = sub.add_parser("solve", help="solve one IK problem and print the answer")
    solve.add_argument("--urdf", help="a URDF file (default: the built-in NAO)")
    solve.add_argument("--target", nargs=4, action="append", required=True, metavar=("LINK", "X", "Y", "Z"),
                       help="a link that must reach world position X Y Z [m] (repeatable)")
    solve.add_argument("--support", action="append", default=[], metavar="LINK", help="a link that stays put (repeatable)")
    solve.add_argument("--method", default=core["method"], choices=mikp.METHODS)
    solve.add_argument("--stability", type=float, metavar="MARGIN", help="keep the GCoM this far inside the support polygon [m]")
    clearance = mikp._mikp.defaults()["SelfCollision"]["margin"]
    solve.add_argument("--self-collision", type=float, nargs="?", const=clearance, metavar="MARGIN",
                       help=f"keep every checked link pair this far apart [m] (default {clearance})")
    solve.add_argument("--tol", type=float, default=core["tol"], help=f"tolerance [m, rad] (default {core['tol']})")
    solve.add_argument("--restarts", type=int, default=core["restarts"], help="random restarts after the first start")
    solve.add_argument("--timeout", type=float, help="time budget [s]")
    solve.add_argument("--format", choices=["json", "table"], default="json",
                       help="json (default): one object on stdout, strictly valid JSON: a non-finite number "
                            "(an infinite residual) is null; or a table")
    info = sub.add_parser("info", help="summarise a robot (default: the built-in NAO)")
    info.add_argument("--urdf", help="a URDF file instead of the built-in NAO")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Runs the command line; returns the exit code."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command is None:
        args = parser.parse_args(["demo", "raise-hand"])
    try:
        if args.command == "demo":
            return _demo(args)
        if args.command == "solve":
            return _solve(args)
        np.set_printoptions(precision=4, suppress=True)
        print(_info(_robot(args.urdf)))
        return 0
    except (mikp.MikpError, OSError, ValueError, KeyError, ImportError, RuntimeError) as e:
        if isinstance(e, BrokenPipeError):  # the reader (`| head`) has gone: not an error
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 0
        print(f"mikp: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mikp: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
