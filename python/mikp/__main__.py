"""Command line entry point: ``mikp`` or ``python -m mikp``.

- ``mikp demo NAME [--out DIR] [--methods M,M] [--progress auto|always|never]``: a seed
  chapter 8 experiment on the built-in NAO, solved by every method with and without
  stability, as a table; with ``--out`` the plots (posture, convergence, GCoM path, via-point
  metrics) as PNG files. Progress bars go to stderr: ``auto`` (default) shows one for work
  that lasts over a second. ``mikp`` alone runs ``mikp demo raise-hand``. ``mikp demo
  lean-on-wall [--out DIR]``: how far the NAO's hand reaches with the other hand on a wall,
  under the friction model (beyond the seed), and the regions' plot.
- ``mikp solve [--urdf FILE [--srdf FILE]] --target LINK X Y Z [--quat W X Y Z | --rpy R P Y]
  [--support LINK ...] [--contacts LINK FILE] [--stability MARGIN
  [--stability-model projected|friction] [--mu MU]]
  [--self-collision [MARGIN]] [--q0 FILE | --posture NAME] [--method M]
  [--max-iter N] [--timeout S]``: one IK solve, printed as a JSON object (or ``--format
  table``); exit code 0 when solved, 1 when not. ``--quat``/``--rpy`` after a ``--target`` make
  it a full pose target. The JSON is strictly valid: a non-finite number (an infinite residual)
  is written as ``null``, and its ``q`` can be read back by ``--q0``.
- ``mikp info [--urdf FILE] [--links]``: chains, joints with limits, mass, and effector
  positions; ``--links`` every link with its parent and position.
- ``mikp --version``.

Errors in arguments or files print one line (``mikp: error: ...``) and exit with code 2.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

import mikp
from mikp import demos
from mikp._progress import Bar


def _robot(args: argparse.Namespace) -> mikp.Robot:
    srdf = getattr(args, "srdf", None)
    if srdf and not args.urdf:
        raise ValueError("--srdf needs --urdf (the built-in NAO has its own postures)")
    return mikp.Robot.from_urdf(args.urdf, srdf=srdf) if args.urdf else mikp.models.nao()


def _columns(rows: Sequence[Sequence[str]], right: frozenset[int] = frozenset()) -> list[str]:
    """Rows of cells as lines whose columns line up whatever the names' lengths (two spaces
    between columns; the columns in ``right`` aligned right)."""
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return [
        "  ".join(c.rjust(w) if i in right else c.ljust(w) for i, (c, w) in enumerate(zip(r, widths))).rstrip()
        for r in rows
    ]


def _xyz(p: np.ndarray) -> str:
    return f"({p[0]:+.4f}, {p[1]:+.4f}, {p[2]:+.4f})"


def _info(robot: mikp.Robot, links: bool = False) -> str:
    q = robot.neutral()
    lines = [repr(robot), "", "chains (last link: joints):"]
    for tip, joints in robot.chains:
        lines.append(f"  {tip}: {', '.join(joints)}")
    joint_rows = [("joint", "lower", "upper", "velocity")] + [
        (name, f"{lo:.4f}", f"{hi:.4f}", f"{v:.3f}")
        for name, lo, hi, v in zip(robot.joint_names, robot.lower, robot.upper, robot.velocity_limits)
    ]
    table = _columns(joint_rows, right=frozenset({1, 2, 3}))
    lines += ["", table[0] + "  [rad or m, per s]", *table[1:]]
    lines += ["", f"total mass: {robot.total_mass:.4f} kg", f"at the neutral posture ({robot.root_link} frame), in metres:"]
    poses = robot.fk(q)
    points = [(tip, _xyz(poses[tip][:3, 3])) for tip, _ in robot.chains]
    if robot.total_mass > 0:
        points.append(("centre of mass", _xyz(robot.com(q))))
    lines += ["  " + line for line in _columns(points)]
    if links:
        rows = [("link", "parent", "position at the neutral posture [m]")] + [
            (name, parent or "-", _xyz(poses[name][:3, 3])) for name, parent in zip(robot.link_names, robot.link_parents)
        ]
        lines += ["", f"links ({len(robot.link_names)}):", *_columns(rows)]
    else:
        lines += ["", f"{len(robot.link_names)} links (list them with --links)"]
    if robot.postures:
        lines += ["", f"postures: {', '.join(robot.postures)}"]
    return "\n".join(lines)


def _write_plots(robot: mikp.Robot, demo: demos.Demo, rows: list[demos.DemoRow], out: Path, progress: str) -> list[Path]:
    """The demo's figures as PNG files in ``out`` (the plan's bar in the ``--progress`` mode);
    returns their paths."""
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
    for stable in (False, True):
        label = "with" if stable else "without"
        runs = {r.method: r.solution for r in rows if r.stability == stable}
        figures[f"{demo.name}-convergence-{label}-stability.png"] = viz.convergence(
            runs, title=f"{demo.title}: convergence {label} stability"
        )
    plan = robot.plan(
        demo.q0, [mikp.Step(demo.targets, demo.supports)], constraints=[mikp.Stability(demo.margin)], progress=_bar("plan", "step", progress)
    )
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


#: The delay of each ``--progress`` mode [s] (``None``: no bar).
PROGRESS_DELAYS: dict[str, float | None] = {"auto": 1.0, "always": 0.0, "never": None}


def _bar(desc: str, unit: str, mode: str) -> Bar | None:
    """The progress bar on stderr of a ``--progress`` mode: ``auto`` for work that lasts more
    than a second, ``always``, or ``never`` (``None``); none at all without tqdm."""
    delay = PROGRESS_DELAYS[mode]
    return None if delay is None else Bar(desc, unit, delay=delay, optional=True)


def _lean(out: str | None) -> int:
    """``mikp demo lean-on-wall``: :func:`mikp.demos.lean_on_wall` as a table; with ``out`` the
    regions and the leaning posture as PNG files."""
    robot = mikp.models.nao()
    lean = demos.lean_on_wall(robot)
    st = lean.stability
    print(f"right hand reaching forward, leaning on a wall (built-in NAO, friction model, mu {st.mu}, margin {st.margin} m)")
    rows = [("supports", "furthest reach x [m]", "margin [m]")]
    for label, reach, sol in (("feet", lean.feet_reach, lean.feet_solution), ("feet + left hand on the wall", lean.wall_reach, lean.wall_solution)):
        rows.append((label, f"{reach:.2f}", f"{sol.margin:+.4f}"))
    print("\n".join(_columns(rows, right=frozenset({1, 2}))))
    if out:
        from mikp import viz

        folder = Path(out)
        folder.mkdir(parents=True, exist_ok=True)
        sol, supports = lean.wall_solution, lean.feet + [lean.wall]
        figures = {
            "lean-on-wall-regions.png": viz.support_regions(robot, sol.q, supports, base_pose=sol.base_pose, mu=st.mu,
                                                            title="leaning on a wall: projected hull and friction region"),
            "lean-on-wall-posture.png": viz.posture(robot, sol.q, base_pose=sol.base_pose, supports=supports,
                                                    title=f"right hand {lean.wall_reach:.2f} m forward, left hand on the wall"),
        }
        for name, fig in figures.items():
            fig.savefig(folder / name, dpi=110)
            print(f"wrote {folder / name}", file=sys.stderr)
    return 0


def _demo(args: argparse.Namespace) -> int:
    if args.name == demos.LEAN:
        return _lean(args.out)
    robot = mikp.models.nao()
    demo = demos.DEMOS[args.name](robot)
    methods = args.methods.split(",") if args.methods else None
    unknown = sorted(set(methods or ()) - set(mikp.METHODS))
    if unknown:
        raise ValueError(f"unknown method(s) {', '.join(unknown)}; choose from {', '.join(mikp.METHODS)}")
    print(f"{demo.title} (built-in NAO, stability margin {demo.margin} m)")
    rows = demos.run(robot, demo, methods, progress=_bar("demo", "solve", args.progress))
    print(demos.table(rows))
    if args.out:
        for path in _write_plots(robot, demo, rows, Path(args.out), args.progress):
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


def _numbers(path: str) -> np.ndarray:
    """The numbers in a file: JSON (a list, nested lists) or text separated by spaces, commas
    or newlines (one row per line)."""
    text = Path(path).read_text()
    try:
        return np.asarray(json.loads(text), dtype=float)
    except json.JSONDecodeError:
        rows = [line.replace(",", " ").split() for line in text.splitlines() if line.strip() and not line.startswith("#")]
        try:
            values = [[float(v) for v in row] for row in rows]
        except ValueError as e:
            raise ValueError(f"{path}: {e}") from None
        widths = {len(row) for row in values}
        if len(widths) > 1:
            raise ValueError(f"{path}: rows of different lengths {sorted(widths)}")
        out: np.ndarray = np.asarray(values[0] if len(values) == 1 else values, dtype=float)
        return out


def _start(robot: mikp.Robot, args: argparse.Namespace) -> tuple[np.ndarray | None, np.ndarray | None]:
    """``(q0, base_pose)`` from ``--posture NAME`` or ``--q0 FILE`` (``None`` when not given).

    The file holds ``q`` as numbers in ``robot.joint_names`` order, as JSON ``{joint: value}``
    (joints left out keep their neutral value), or is the JSON ``mikp solve`` printed (its
    ``q``, and its ``base_pose`` as the start's base pose)."""
    if args.posture is not None:
        if args.posture not in robot.postures:
            known = ", ".join(robot.postures) or "none (give --srdf)"
            raise ValueError(f"unknown posture {args.posture!r}; {robot.name} has: {known}")
        return robot.postures[args.posture], None
    if args.q0 is None:
        return None, None
    text = Path(args.q0).read_text()
    try:
        data = json.loads(text)
    except json.JSONDecodeError:
        return _numbers(args.q0).ravel(), None
    if isinstance(data, dict) and "q" in data:
        names = data.get("joint_names")
        if names is not None and names != robot.joint_names:
            raise ValueError(f"{args.q0}: its joint_names are not {robot.name}'s")
        base = np.asarray(data["base_pose"], dtype=float) if data.get("base_pose") is not None else None
        return np.asarray(data["q"], dtype=float), base
    if isinstance(data, dict):
        q = robot.neutral()
        index = {name: i for i, name in enumerate(robot.joint_names)}
        for name, value in data.items():
            if name not in index:
                raise ValueError(f"{args.q0}: unknown joint {name!r} (joints: {', '.join(robot.joint_names)})")
            q[index[name]] = float(value)
        return q, None
    return np.asarray(data, dtype=float), None


def _rotation(kind: str, values: list[float]) -> np.ndarray:
    """The rotation matrix of a quaternion ``(w, x, y, z)`` (normalised) or of URDF roll, pitch,
    yaw [rad] (fixed axes x, then y, then z: ``Rz(yaw) Ry(pitch) Rx(roll)``)."""
    if not np.all(np.isfinite(values)):
        raise ValueError(f"--{kind} must be finite, got {values}")
    if kind == "quat":
        n = float(np.linalg.norm(values))
        if n < 1e-9:
            raise ValueError("--quat W X Y Z must not be zero")
        w, x, y, z = np.asarray(values) / n
        return np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ])
    r, p, y = values
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    out: np.ndarray = rz @ ry @ rx
    return out


def _targets(args: argparse.Namespace) -> list[mikp.Target]:
    """The ``--target`` options, each a position target or, with ``--quat``/``--rpy`` after it,
    a full pose target."""
    out = []
    for link, xyz, rotation in args.target:
        position = [float(v) for v in xyz]
        if rotation is None:
            out.append(mikp.Target(link, position))
            continue
        kind, values = rotation
        goal = np.eye(4)
        goal[:3, :3] = _rotation(kind, [float(v) for v in values])
        goal[:3, 3] = position
        out.append(mikp.Target(link, goal))
    return out


def _supports(args: argparse.Namespace) -> list[mikp.Support]:
    contacts = {}
    for link, path in args.contacts:
        if link not in args.support:
            raise ValueError(f"--contacts {link} {path}: {link} is not a --support")
        points = _numbers(path)
        if points.ndim != 2 or points.shape[1] != 3:
            raise ValueError(f"{path}: contact points must be rows of 3 numbers (x y z in the {link} frame), got shape {points.shape}")
        contacts[link] = points
    return [mikp.Support(link, contacts=contacts.get(link)) for link in args.support]


def _solve(args: argparse.Namespace) -> int:
    robot = _robot(args)
    targets = _targets(args)
    supports = _supports(args)
    q0, base_pose = _start(robot, args)
    if args.stability is None and (args.stability_model is not None or args.mu is not None):
        raise ValueError("--stability-model and --mu need --stability MARGIN")
    model = {} if args.stability_model is None else {"model": args.stability_model}
    friction = {} if args.mu is None else {"mu": args.mu}
    constraints: list[mikp.Stability | mikp.SelfCollision] = (
        [mikp.Stability(args.stability, **model, **friction)] if args.stability is not None else []
    )
    if args.self_collision is not None:
        constraints.append(mikp.SelfCollision(args.self_collision))
    for link in [t.link for t in targets] + args.support:
        robot.link_pose(robot.neutral(), link)  # an unknown link fails here, before any output
    print(f"solving {len(targets)} target(s) on {robot.name} with {args.method}...", file=sys.stderr)
    sol = robot.solve(
        targets,
        supports=supports,
        q0=q0,
        base_pose=base_pose,
        method=args.method,
        tol=args.tol,
        max_iter=args.max_iter,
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
        for line in _columns([(name, f"{v:+.6f}") for name, v in zip(sol.joint_names, sol.q)], right=frozenset({1})):
            print("  " + line)
    if not sol.success:
        print(f"mikp: warning: not solved ({sol.status}, residual {sol.residual:.3e})", file=sys.stderr)
    return 0 if sol.success else 1


class _TargetAction(argparse.Action):
    """``--target LINK X Y Z``: a new target, as ``(link, xyz, rotation)`` (rotation ``None``
    until a ``--quat`` or ``--rpy`` follows it)."""

    def __call__(self, parser: argparse.ArgumentParser, ns: argparse.Namespace, values: object, option: str | None = None) -> None:
        link, *xyz = list(values)  # type: ignore[call-overload]
        getattr(ns, self.dest).append((link, xyz, None))


class _RotationAction(argparse.Action):
    """``--quat W X Y Z`` / ``--rpy R P Y``: the orientation of the ``--target`` just before."""

    def __call__(self, parser: argparse.ArgumentParser, ns: argparse.Namespace, values: object, option: str | None = None) -> None:
        targets = ns.target
        if not targets:
            parser.error(f"{option} must follow the --target it orients")
        link, xyz, rotation = targets[-1]
        if rotation is not None:
            parser.error(f"--target {link} has two orientations (one --quat or --rpy per --target)")
        targets[-1] = (link, xyz, (self.dest, values))


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mikp", description="mikp: multiple-target inverse kinematics and stable postures")
    parser.add_argument("--version", action="version", version=f"mikp {mikp.__version__}")
    sub = parser.add_subparsers(dest="command")
    demo = sub.add_parser("demo", help="a seed chapter 8 experiment on the built-in NAO")
    demo.add_argument("name", choices=[*demos.DEMOS, demos.LEAN], help="which experiment")
    demo.add_argument("--out", metavar="DIR", help="write the plots as PNG files here (needs mikp[viz])")
    demo.add_argument("--methods", metavar="M,M", help="comma-separated methods (default: all)")
    demo.add_argument("--progress", choices=list(PROGRESS_DELAYS), default="auto",
                      help="progress bars on stderr: auto (default: for work over a second), always or never")
    core = mikp._mikp.defaults()["solve"]  # the core's defaults, not copies of them
    solve = sub.add_parser("solve", help="solve one IK problem and print the answer")
    solve.add_argument("--urdf", help="a URDF file (default: the built-in NAO)")
    solve.add_argument("--srdf", help="the URDF's SRDF: its group_state postures for --posture")
    solve.add_argument("--target", nargs=4, action=_TargetAction, default=[], metavar=("LINK", "X", "Y", "Z"),
                       help="a link that must reach world position X Y Z [m] (repeatable; required)")
    orient = "the orientation of the --target before it, which then must reach that full pose"
    solve.add_argument("--quat", nargs=4, type=float, action=_RotationAction, metavar=("W", "X", "Y", "Z"),
                       help=f"{orient}: a quaternion, scalar first (w x y z; normalised)")
    solve.add_argument("--rpy", nargs=3, type=float, action=_RotationAction, metavar=("R", "P", "Y"),
                       help=f"{orient}: roll, pitch, yaw [rad] about the fixed x, y, z axes (URDF's rpy)")
    solve.add_argument("--support", action="append", default=[], metavar="LINK", help="a link that stays put (repeatable)")
    solve.add_argument("--contacts", nargs=2, action="append", default=[], metavar=("LINK", "FILE"),
                       help="the contact points of the support LINK for the support polygon: a file of rows x y z "
                            "[m, in the link frame] (text or JSON)")
    start = solve.add_mutually_exclusive_group()
    start.add_argument("--q0", metavar="FILE", help="the start configuration: numbers in joint order, JSON "
                       "{joint: value}, or the JSON a previous `mikp solve` printed (its q and base_pose)")
    start.add_argument("--posture", metavar="NAME", help="start from the robot's named posture (the NAO's, or an SRDF's group_state)")
    solve.add_argument("--method", default=core["method"], choices=mikp.METHODS)
    solve.add_argument("--stability", type=float, metavar="MARGIN", help="keep the GCoM this far inside the support polygon [m]")
    stab = mikp._mikp.defaults()["Stability"]
    solve.add_argument("--stability-model", choices=["projected", "friction"],
                       help=f"projected: the seed's hull of the contacts along gravity (default {stab['model']}); friction: "
                            "the static-equilibrium region with friction cones at the contacts (normals: each support frame's z)")
    solve.add_argument("--mu", type=float, help=f"friction coefficient of the friction model (default {stab['mu']})")
    clearance = mikp._mikp.defaults()["SelfCollision"]["margin"]
    solve.add_argument("--self-collision", type=float, nargs="?", const=clearance, metavar="MARGIN",
                       help=f"keep every checked link pair this far apart [m] (default {clearance}); a pair never "
                            "that far apart (Robot.collision_pair_reach) only from touching")
    solve.add_argument("--tol", type=float, default=core["tol"], help=f"tolerance [m, rad] (default {core['tol']})")
    solve.add_argument("--max-iter", type=int, default=core["max_iter"], metavar="N",
                       help=f"iterations per start (default {core['max_iter']})")
    solve.add_argument("--restarts", type=int, default=core["restarts"], help="more starts after the first: the library posture, the interval search, then random (default: the core's budget)")
    solve.add_argument("--timeout", type=float, metavar="S", help="time budget of the whole solve [s] (default none)")
    solve.add_argument("--format", choices=["json", "table"], default="json",
                       help="json (default): one object on stdout, strictly valid JSON: a non-finite number "
                            "(an infinite residual) is null; or a table")
    info = sub.add_parser("info", help="summarise a robot (default: the built-in NAO)")
    info.add_argument("--urdf", help="a URDF file instead of the built-in NAO")
    info.add_argument("--srdf", help="the URDF's SRDF (its postures are listed)")
    info.add_argument("--links", action="store_true", help="list every link with its parent and position")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Runs the command line; returns the exit code."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command == "solve" and not args.target:
        parser.error("solve needs at least one --target LINK X Y Z")
    if args.command is None:
        args = parser.parse_args(["demo", "raise-hand"])
    try:
        if args.command == "demo":
            return _demo(args)
        if args.command == "solve":
            return _solve(args)
        np.set_printoptions(precision=4, suppress=True)
        print(_info(_robot(args), links=args.links))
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
