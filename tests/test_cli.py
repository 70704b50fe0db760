"""The ``mikp`` command line: demos with tables and PNG plots, ``solve`` as JSON checked by
fresh forward kinematics, ``info``, and one-line errors."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import urdf_path
from matplotlib.image import imread

import mikp
from mikp import demos


def mikp_cli(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "mikp", *args], capture_output=True, text=True, timeout=timeout)


def table_rows(stdout: str) -> list[dict[str, str]]:
    """The demo table's rows by column (columns are two or more spaces apart); ``method`` is the
    method asked for, ``resolved`` what ``auto`` resolved to, ``marker`` the end-of-row note."""
    lines = stdout.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("method"))
    keys = ["method", "stability", "success", "status", "iterations", "residual", "margin", "time", "marker"]
    rows = []
    for line in lines[start + 1 :]:
        if not line.strip() or line.startswith(demos.TIPS_OVER):
            continue
        row = dict(zip(keys, re.split(r"\s{2,}", line.strip())))
        row.setdefault("marker", "")
        method, _, resolved = row["method"].partition(" (")
        row["method"], row["resolved"] = method, resolved.rstrip(")") or method
        rows.append(row)
    return rows


def test_demo_raise_hand_runs_every_method_with_and_without_stability() -> None:
    result = mikp_cli("demo", "raise-hand", "--progress", "always")
    assert result.returncode == 0, result.stderr
    rows = table_rows(result.stdout)
    assert sorted({r["method"] for r in rows}) == sorted(mikp.METHODS)
    assert len(rows) == 2 * len(mikp.METHODS)
    literal = ("single_variable_diagonal", "single_variable_column_sum", "top_k_seed", "mikp_star_seed", "interval_init_seed")
    assert all(r["success"] == "True" for r in rows if r["method"] not in literal and r["stability"] == "no")
    assert all(float(r["margin"]) >= 0.01 - 1e-6 for r in rows if r["stability"] == "yes" and r["success"] == "True")
    # the progress bar goes to stderr (never to stdout, which holds the table) and ends full
    assert "demo:" not in result.stdout
    bars = re.findall(r"demo: +(\d+)%\|[^|]*\| *(\d+)/(\d+)", result.stderr)
    assert bars and bars[-1] == ("100", str(len(rows)), str(len(rows))), result.stderr[-500:]


def test_demo_progress_never_shows_no_bar() -> None:
    result = mikp_cli("demo", "reach", "--methods", "damped", "--progress", "never")
    assert result.returncode == 0, result.stderr
    assert "demo:" not in result.stderr and "%|" not in result.stderr


@pytest.mark.parametrize("name", ["raise-hand", "stand-to-sit", "reach"])
def test_demo_writes_its_plots(name: str, tmp_path: Path) -> None:
    result = mikp_cli("demo", name, "--methods", "auto,damped", "--out", str(tmp_path), "--progress", "always")
    assert result.returncode == 0, result.stderr
    rows = table_rows(result.stdout)
    stable = next(r for r in rows if r["method"] == "auto" and r["stability"] == "yes")
    free = next(r for r in rows if r["method"] == "auto" and r["stability"] == "no")
    assert stable["success"] == "True" and float(stable["margin"]) >= 0.01 - 1e-6
    if name != "raise-hand":  # these two tip over without the constraint
        assert float(free["margin"]) < 0
    expected = {f"{name}-{kind}.png" for kind in ("posture-with-stability", "posture-without-stability", "convergence-with-stability", "convergence-without-stability", "gcom-path", "via-points")}
    assert {p.name for p in tmp_path.iterdir()} == expected
    for png in tmp_path.iterdir():
        image = imread(png)
        assert image.shape[0] > 300 and image.shape[1] > 500
        assert image[..., :3].std() > 0.05, f"{png.name} looks blank"
        assert f"wrote {png}" in result.stderr
    # the stable plan behind the plots draws its own bar, one step long
    bars = re.findall(r"plan: +(\d+)%\|[^|]*\| *(\d+)/(\d+)", result.stderr)
    assert bars and bars[-1] == ("100", "1", "1"), result.stderr[-500:]


def test_demo_lean_on_wall_prints_both_reaches_and_draws_both_regions(tmp_path: Path) -> None:
    result = mikp_cli("demo", "lean-on-wall", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    feet, wall = (re.split(r"\s{2,}", line.strip()) for line in lines[2:4])
    assert feet[0] == "feet" and wall[0].startswith("feet + left hand")
    assert float(wall[1]) > float(feet[1]) and float(feet[2]) >= 0.005 - 1e-6 and float(wall[2]) >= 0.005 - 1e-6
    assert {p.name for p in tmp_path.iterdir()} == {"lean-on-wall-regions.png", "lean-on-wall-posture.png"}
    for png in tmp_path.iterdir():
        assert imread(png)[..., :3].std() > 0.05, f"{png.name} looks blank"


def test_solve_takes_the_friction_model_as_the_api_does(nao: mikp.Robot) -> None:
    # the CLI only converts: its answer is the API's with the same Stability, bit for bit
    q0 = nao.postures["stand"]
    goal = nao.link_pose(q0, "r_gripper")[:3, 3] + [0.15, 0.0, -0.05]
    feet = [mikp.Support("l_sole"), mikp.Support("r_sole")]
    args = ["--target", "r_gripper", *map(str, goal), "--support", "l_sole", "--support", "r_sole", "--posture", "stand"]
    out = json.loads(mikp_cli("solve", *args, "--stability", "0.01", "--stability-model", "friction", "--mu", "0.4").stdout)
    api = nao.solve([mikp.Target("r_gripper", goal)], supports=feet, q0=q0, constraints=[mikp.Stability(0.01, model="friction", mu=0.4)])
    assert out["success"] and api.success and out["q"] == api.q.tolist() and out["margin"] == api.margin
    wrong = mikp_cli("solve", *args, "--mu", "0.4")
    assert wrong.returncode == 2 and "need --stability" in wrong.stderr
    bad = mikp_cli("solve", *args, "--stability", "0.01", "--stability-model", "friction", "--mu", "-1")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "mu" in bad.stderr.splitlines()[-1]


def test_demo_rejects_unknown_methods_in_one_line() -> None:
    result = mikp_cli("demo", "reach", "--methods", "auto,newton")
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0 and "newton" in result.stderr


def test_solve_prints_json_that_fresh_fk_confirms() -> None:
    path = urdf_path("panda")
    robot = mikp.Robot.from_urdf(path)
    rng = np.random.default_rng(4)
    goal = robot.link_pose(rng.uniform(robot.lower, robot.upper), "panda_link8")[:3, 3]
    result = mikp_cli("solve", "--urdf", str(path), "--target", "panda_link8", *map(str, goal), "--restarts", "10")
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout)
    assert {"success", "q", "joint_names", "base_pose", "residual", "iterations", "method", "time"} <= set(out)
    assert out["success"] is True and out["joint_names"] == robot.joint_names
    q = np.array(out["q"])
    np.testing.assert_allclose(robot.link_pose(q, "panda_link8", base_pose=np.array(out["base_pose"]))[:3, 3], goal, atol=1e-6)
    assert "solving" in result.stderr  # progress on stderr, only JSON on stdout


def test_solve_with_supports_and_stability_as_a_table(nao: mikp.Robot) -> None:
    q0 = nao.neutral()
    goal = nao.link_pose(q0, "r_gripper")[:3, 3] + [-0.05, 0.0, 0.08]
    args = ["--target", "r_gripper", *map(str, goal), "--support", "l_sole", "--support", "r_sole", "--stability", "0.01"]
    result = mikp_cli("solve", *args, "--format", "table")
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("success True") and "stability margin +0.0" in result.stdout
    joints = dict(line.split() for line in result.stdout.splitlines()[2:])
    assert list(joints) == nao.joint_names
    as_json = json.loads(mikp_cli("solve", *args).stdout)
    assert as_json["margin"] >= 0.01 - 1e-6
    q = np.array(as_json["q"])
    base = np.array(as_json["base_pose"])
    np.testing.assert_allclose(nao.link_pose(q, "r_gripper", base_pose=base)[:3, 3], goal, atol=1e-6)
    assert nao.stability_margin(q, [mikp.Support("l_sole"), mikp.Support("r_sole")], base_pose=base) >= 0.01 - 1e-6


def test_solve_unreachable_is_exit_code_1_with_an_honest_answer() -> None:
    result = mikp_cli("solve", "--target", "r_gripper", "3", "0", "0")
    assert result.returncode == 1
    out = json.loads(result.stdout)
    assert out["success"] is False and out["residual"] > 1.0
    assert "mikp: warning: not solved" in result.stderr


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["solve", "--target", "r_griper", "0", "0", "0"], "unknown link 'r_griper'"),
        (["solve", "--target", "r_gripper", "x", "0", "0"], "could not convert"),
        (["solve", "--target", "r_gripper", "nan", "0", "0"], "finite"),
        (["solve", "--urdf", "/no/such.urdf", "--target", "a", "0", "0", "0"], "/no/such.urdf"),
        (["info", "--urdf", "BAD"], "cannot read URDF"),
    ],
)
def test_errors_are_one_line_without_traceback(args: list[str], message: str, tmp_path: Path) -> None:
    if "BAD" in args:
        bad = tmp_path / "bad.urdf"
        bad.write_text("<robot name='x'><link name='a'>")
        args = [str(bad) if a == "BAD" else a for a in args]
    result = mikp_cli(*args)
    assert result.returncode == 2
    assert result.stderr.startswith("mikp: error:") and message in result.stderr
    assert "Traceback" not in result.stderr and result.stderr.strip().count("\n") == 0


def test_bad_arguments_are_argparse_errors() -> None:
    result = mikp_cli("solve", "--target", "r_gripper", "0", "0")
    assert result.returncode == 2 and "Traceback" not in result.stderr


def test_info_lists_chains_joints_limits_and_mass(nao: mikp.Robot) -> None:
    result = mikp_cli("info")
    assert result.returncode == 0, result.stderr
    out = result.stdout
    for tip, joints in nao.chains:
        assert f"  {tip}: {', '.join(joints)}" in out
    for name, lo, hi in zip(nao.joint_names, nao.lower, nao.upper):
        assert any(line.split()[:3] == [name, f"{lo:.4f}", f"{hi:.4f}"] for line in out.splitlines() if line.strip())
    assert f"total mass: {nao.total_mass:.4f} kg" in out
    panda = mikp_cli("info", "--urdf", str(urdf_path("panda")))
    assert panda.returncode == 0 and "panda_joint7" in panda.stdout


def strict_json(text: str) -> dict[str, object]:
    """``json.loads`` that refuses ``NaN``, ``Infinity`` and ``-Infinity`` (not JSON)."""

    def refuse(name: str) -> object:
        raise ValueError(f"not JSON: {name}")

    out = json.loads(text, parse_constant=refuse)
    assert isinstance(out, dict)
    return out


def test_solve_json_is_strict_even_with_an_infinite_residual() -> None:
    # A goal at 1e308 m is refused (double precision cannot resolve it to the tolerance), as one
    # line on stderr and exit code 2; the JSON writer itself turns non-finite numbers into null.
    r = mikp_cli("solve", "--target", "r_gripper", "1e308", "1e308", "1e308")
    assert r.returncode == 2 and not r.stdout and "double precision" in r.stderr, r.stderr
    from mikp.__main__ import _finite_or_none

    text = json.dumps(_finite_or_none({"residual": float("inf"), "q": [1.0, float("nan")]}), allow_nan=False)
    assert strict_json(text) == {"residual": None, "q": [1.0, None]}
    assert "null" in mikp_cli("solve", "--help").stdout


def test_demo_table_shows_status_what_auto_resolved_to_and_who_tips_over() -> None:
    result = mikp_cli("demo", "reach", "--methods", "auto,damped")
    assert result.returncode == 0, result.stderr
    rows = table_rows(result.stdout)
    assert [r["method"] for r in rows] == ["auto", "auto", "damped", "damped"]
    free = next(r for r in rows if r["method"] == "auto" and r["stability"] == "no")
    stable = next(r for r in rows if r["method"] == "auto" and r["stability"] == "yes")
    # auto is damped without constraints and the strict hierarchy with them (the stub says so)
    assert (free["resolved"], stable["resolved"]) == ("damped", "hierarchical")
    assert all(r["status"] in ("converged", "max_iterations", "stalled") for r in rows)
    assert all((r["status"] == "converged") == (r["success"] == "True") for r in rows)
    # the far reach tips the robot over without stability: solved, negative margin, marked
    for r in rows:
        tips = r["success"] == "True" and float(r["margin"]) < 0
        assert (r["marker"] == demos.TIPS_OVER) == tips, r
    assert free["marker"] == demos.TIPS_OVER and stable["marker"] == ""
    assert any(line.startswith(demos.TIPS_OVER + ":") for line in result.stdout.splitlines())
    header = result.stdout.splitlines()[1]
    assert all(line.index(r["iterations"]) + len(r["iterations"]) == header.index("iterations") + len("iterations")
               for line, r in zip(result.stdout.splitlines()[2:], rows))


def test_demo_order_puts_auto_and_what_it_resolves_to_first() -> None:
    order = demos.method_order()
    assert sorted(order) == sorted(mikp.METHODS) and order[:2] == ["auto", "damped"]
    assert order[-3:] == [m for m in mikp.METHODS if m.startswith("single_variable")]


def test_version() -> None:
    result = mikp_cli("--version")
    assert result.returncode == 0 and result.stdout.strip() == f"mikp {mikp.__version__}"


def test_info_links_lists_every_link_in_aligned_columns() -> None:
    path = urdf_path("talos")  # long link names (arm_left_7_link, ...) and a deep tree
    robot = mikp.Robot.from_urdf(path)
    result = mikp_cli("info", "--urdf", str(path), "--links")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    start = lines.index(f"links ({len(robot.link_names)}):") + 1
    table = lines[start : start + 1 + len(robot.link_names)]
    assert table[0].split()[:2] == ["link", "parent"]
    poses = robot.fk(robot.neutral())
    for line, name, parent in zip(table[1:], robot.link_names, robot.link_parents):
        assert line.split()[:2] == [name, parent or "-"]
        xyz = [float(v) for v in line[line.index("(") + 1 : line.index(")")].split(",")]
        np.testing.assert_allclose(xyz, poses[name][:3, 3], atol=1e-4)
    columns = {line.index("(") for line in table[1:]} | {table[0].index("position")}
    assert len(columns) == 1, "the position column starts at one place on every row"
    joints = [line for line in lines if line.split()[:1] and line.split()[0] in robot.joint_names]
    assert len({len(line) for line in joints}) == 1, "the joint table's columns line up"
    nao = mikp_cli("info")
    assert "panda_link8" in mikp_cli("info", "--urdf", str(urdf_path("panda")), "--links").stdout
    assert "list them with --links" in nao.stdout and "postures: zero, stand" in nao.stdout


def pin_quaternion_matrix(w: float, x: float, y: float, z: float) -> np.ndarray:
    import pinocchio as pin  # type: ignore[import-untyped]

    return np.asarray(pin.Quaternion(w, x, y, z).normalized().matrix())  # Eigen: scalar first


@pytest.mark.parametrize("form", ["quat", "rpy"])
def test_solve_orientation_targets_reach_the_pose_pinocchio_computes(form: str) -> None:
    import pinocchio as pin

    from pin_fk import PinFK

    path = urdf_path("panda")
    robot = mikp.Robot.from_urdf(path)
    fk = PinFK(robot, path)
    rng = np.random.default_rng(11)
    goal = fk.pose(rng.uniform(robot.lower, robot.upper), "panda_link8")
    if form == "quat":
        quat = pin.Quaternion(goal[:3, :3])
        values = [quat.w, quat.x, quat.y, quat.z]
        np.testing.assert_allclose(pin_quaternion_matrix(*values), goal[:3, :3], atol=1e-12)
    else:
        values = list(pin.rpy.matrixToRpy(goal[:3, :3]))
    args = ["--target", "panda_link8", *(repr(float(v)) for v in goal[:3, 3]), f"--{form}", *(repr(float(v)) for v in values)]
    result = mikp_cli("solve", "--urdf", str(path), *args, "--restarts", "20", "--max-iter", "400")
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout)
    reached = fk.pose(np.array(out["q"]), "panda_link8", np.array(out["base_pose"]))
    np.testing.assert_allclose(reached[:3, 3], goal[:3, 3], atol=1e-6)
    np.testing.assert_allclose(reached[:3, :3], goal[:3, :3], atol=1e-5)


def test_solve_orientation_options_must_follow_a_target_once() -> None:
    before = mikp_cli("solve", "--quat", "1", "0", "0", "0", "--target", "r_gripper", "0", "0", "0")
    twice = mikp_cli("solve", "--target", "r_gripper", "0", "0", "0", "--rpy", "0", "0", "0", "--quat", "1", "0", "0", "0")
    zero = mikp_cli("solve", "--target", "r_gripper", "0", "0", "0", "--quat", "0", "0", "0", "0")
    for result, message in [(before, "must follow the --target"), (twice, "two orientations"), (zero, "must not be zero")]:
        assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr
    assert "scalar first (w x y z" in " ".join(mikp_cli("solve", "--help").stdout.split())


def test_solve_starts_from_a_previous_answer_a_posture_or_a_file(nao: mikp.Robot, tmp_path: Path) -> None:
    hand = nao.link_pose(nao.postures["stand"], "r_gripper")[:3, 3]
    feet = ["--support", "l_sole", "--support", "r_sole"]
    first = mikp_cli("solve", "--target", "r_gripper", *map(str, hand + [0.02, 0, 0.03]), *feet, "--posture", "stand")
    assert first.returncode == 0, first.stderr
    (tmp_path / "first.json").write_text(first.stdout)
    # from the answer just printed, the same target is met at once: no iteration
    again = mikp_cli("solve", "--target", "r_gripper", *map(str, hand + [0.02, 0, 0.03]), *feet, "--q0", str(tmp_path / "first.json"))
    assert again.returncode == 0 and json.loads(again.stdout)["iterations"] == 0, again.stderr
    # the posture, as numbers in a text file and as JSON by joint name, is the same start
    q = nao.postures["stand"]
    (tmp_path / "q.txt").write_text(" ".join(map(str, q)))
    (tmp_path / "q.json").write_text(json.dumps(dict(zip(nao.joint_names, q.tolist()))))
    here = nao.link_pose(q, "r_gripper")[:3, 3]
    for arg in (str(tmp_path / "q.txt"), str(tmp_path / "q.json")):
        r = mikp_cli("solve", "--target", "r_gripper", *map(str, here), "--q0", arg)
        assert r.returncode == 0 and json.loads(r.stdout)["iterations"] == 0, r.stderr
    bad = mikp_cli("solve", "--target", "r_gripper", "0", "0", "0", "--posture", "fly")
    assert bad.returncode == 2 and "unknown posture 'fly'" in bad.stderr and "stand" in bad.stderr
    both = mikp_cli("solve", "--target", "r_gripper", "0", "0", "0", "--posture", "stand", "--q0", "x")
    assert both.returncode == 2 and "not allowed with" in both.stderr


def test_solve_max_iter_and_timeout_reach_the_solver() -> None:
    r = mikp_cli("solve", "--target", "r_gripper", "0.3", "0", "0", "--max-iter", "3", "--restarts", "0")
    out = json.loads(r.stdout)
    assert r.returncode == 1 and out["iterations"] == 3 and out["status"] == "max_iterations"
    slow = mikp_cli("solve", "--target", "r_gripper", "3", "0", "0", "--restarts", "100000000", "--timeout", "0.3")
    assert slow.returncode == 1 and json.loads(slow.stdout)["status"] == "timed_out", slow.stderr


def test_solve_contacts_define_the_support_polygon(nao: mikp.Robot, tmp_path: Path) -> None:
    # a narrow sole under each foot: rectangles x in [-0.01, 0.02] in each sole frame, whose
    # hull (the feet side by side, flat at the neutral posture) is the rectangle spanning both
    corners = np.array([[-0.01, -0.02, 0.0], [0.02, -0.02, 0.0], [0.02, 0.02, 0.0], [-0.01, 0.02, 0.0]])
    (tmp_path / "sole.txt").write_text("\n".join(" ".join(map(str, c)) for c in corners))
    feet = ["--support", "l_sole", "--support", "r_sole", "--contacts", "l_sole", str(tmp_path / "sole.txt"),
            "--contacts", "r_sole", str(tmp_path / "sole.txt")]
    hand = nao.link_pose(nao.neutral(), "r_gripper")[:3, 3]
    r = mikp_cli("solve", "--target", "r_gripper", *map(str, hand + [0.03, 0, 0]), *feet, "--stability", "0.005")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    q0 = nao.neutral()
    world = [nao.link_pose(q0, foot)[:3, :3] @ c + nao.link_pose(q0, foot)[:3, 3] for foot in ("l_sole", "r_sole") for c in corners]
    xs, ys = [p[0] for p in world], [p[1] for p in world]
    com = nao.com(np.array(out["q"]), base_pose=np.array(out["base_pose"]))
    by_hand = min(com[0] - min(xs), max(xs) - com[0], com[1] - min(ys), max(ys) - com[1])
    assert out["margin"] == pytest.approx(by_hand, abs=1e-9) and by_hand >= 0.005 - 1e-6
    stray = mikp_cli("solve", "--target", "r_gripper", "0", "0", "0", "--contacts", "l_sole", str(tmp_path / "sole.txt"))
    assert stray.returncode == 2 and "not a --support" in stray.stderr
    (tmp_path / "two.txt").write_text("0 0\n1 1\n")
    flat = mikp_cli("solve", "--target", "r_gripper", "0", "0", "0", "--support", "l_sole", "--contacts", "l_sole", str(tmp_path / "two.txt"))
    assert flat.returncode == 2 and "rows of 3 numbers" in flat.stderr


def test_talos_on_its_soles_with_stability_and_self_collision() -> None:
    """The issue's command: supports without ``contacts=`` take their sole outlines from the
    collision meshes fixed to the sole frames; ``--self-collision`` keeps the pairs apart."""
    urdf = str(urdf_path("talos").with_name("talos_reduced.urdf"))
    base = ["solve", "--urdf", urdf, "--support", "left_sole_link", "--support", "right_sole_link",
            "--stability", "0.01", "--target", "arm_right_7_link", "0.3", "-0.3", "0.9"]
    plain = mikp_cli(*base)
    assert plain.returncode == 0, plain.stderr
    out = json.loads(mikp_cli(*base, "--self-collision").stdout)
    assert out["success"] and out["margin"] >= 0.01 - 1e-6
    assert out["min_distance"] >= mikp._mikp.defaults()["SelfCollision"]["margin"] - 1e-6
