"""The ``mikp`` command line: demos with tables and PNG plots, ``solve`` as JSON checked by
fresh forward kinematics, ``info``, and one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import urdf_path
from matplotlib.image import imread

import mikp


def mikp_cli(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "mikp", *args], capture_output=True, text=True, timeout=timeout)


def table_rows(stdout: str) -> list[dict[str, str]]:
    lines = stdout.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("method"))
    keys = ["method", "stability", "success", "iterations", "residual", "margin", "time"]
    return [dict(zip(keys, line.split())) for line in lines[start + 1 :] if line.strip()]


def test_demo_raise_hand_runs_every_method_with_and_without_stability() -> None:
    result = mikp_cli("demo", "raise-hand")
    assert result.returncode == 0, result.stderr
    rows = table_rows(result.stdout)
    assert sorted({r["method"] for r in rows}) == sorted(mikp.METHODS)
    assert len(rows) == 2 * len(mikp.METHODS)
    literal = ("single_variable_diagonal", "single_variable_column_sum")
    assert all(r["success"] == "True" for r in rows if r["method"] not in literal and r["stability"] == "no")
    assert all(float(r["margin"]) >= 0.01 - 1e-6 for r in rows if r["stability"] == "yes" and r["success"] == "True")


@pytest.mark.parametrize("name", ["raise-hand", "stand-to-sit", "reach"])
def test_demo_writes_its_plots(name: str, tmp_path: Path) -> None:
    result = mikp_cli("demo", name, "--methods", "auto,damped", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    rows = table_rows(result.stdout)
    stable = next(r for r in rows if r["method"] == "auto" and r["stability"] == "yes")
    free = next(r for r in rows if r["method"] == "auto" and r["stability"] == "no")
    assert stable["success"] == "True" and float(stable["margin"]) >= 0.01 - 1e-6
    if name != "raise-hand":  # these two tip over without the constraint
        assert float(free["margin"]) < 0
    expected = {f"{name}-{kind}.png" for kind in ("posture-with-stability", "posture-without-stability", "convergence", "gcom-path", "via-points")}
    assert {p.name for p in tmp_path.iterdir()} == expected
    for png in tmp_path.iterdir():
        image = imread(png)
        assert image.shape[0] > 300 and image.shape[1] > 500
        assert image[..., :3].std() > 0.05, f"{png.name} looks blank"
        assert f"wrote {png}" in result.stderr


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
