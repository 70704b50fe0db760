"""The Python model API: shapes, dtypes, the built-in NAO, and every error path."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mikp
from conftest import robots_dir

TEST_ARM = Path(__file__).resolve().parents[1] / "crates" / "mikp-core" / "tests" / "data" / "test_arm.urdf"
INERTIA = '<inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/>'


def urdf(body: str) -> str:
    return f'<?xml version="1.0"?><robot name="t">{body}</robot>'


def link(name: str, mass: float = 1.0) -> str:
    return f'<link name="{name}"><inertial><mass value="{mass}"/>{INERTIA}</inertial></link>'


def joint(name: str, kind: str, parent: str, child: str, lower: float = -1.0, upper: float = 1.0) -> str:
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<axis xyz="0 0 1"/><limit lower="{lower}" upper="{upper}" effort="1" velocity="1"/></joint>'
    )


@pytest.fixture(scope="module")
def arm() -> mikp.Robot:
    return mikp.Robot.from_urdf(TEST_ARM)


def test_properties_and_neutral(arm: mikp.Robot) -> None:
    assert arm.dof == len(arm.joint_names) == 5
    assert "finger_b_joint" not in arm.joint_names  # a mimic joint is not a coordinate
    assert arm.lower.dtype == np.float64 and arm.lower.shape == (5,)
    twist = arm.joint_names.index("twist")
    assert np.isinf(arm.lower[twist]) and np.isinf(arm.upper[twist])
    q0 = arm.neutral()
    assert np.all(q0 >= arm.lower) and np.all(q0 <= arm.upper)
    assert arm.total_mass == pytest.approx(4.6)
    assert arm.root_link == "base"
    assert "tool" in arm.link_names and repr(arm).startswith("Robot(")


def test_fk_link_pose_and_offsets_agree(arm: mikp.Robot) -> None:
    rng = np.random.default_rng(0)
    q = rng.uniform(np.maximum(arm.lower, -3), np.minimum(arm.upper, 3))
    poses = arm.fk(q)
    assert set(poses) == set(arm.link_names)
    offset = np.eye(4)
    offset[:3, 3] = [0.1, -0.2, 0.05]
    np.testing.assert_allclose(arm.link_pose(q, "tool", offset=offset), poses["tool"] @ offset, atol=1e-14)
    base = np.eye(4)
    base[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    base[:3, 3] = [1.0, 2.0, 3.0]
    np.testing.assert_allclose(arm.link_pose(q, "tool", base_pose=base), base @ poses["tool"], atol=1e-14)
    # Array-likes are accepted: lists and integer arrays.
    np.testing.assert_allclose(arm.link_pose(list(q), "tool"), poses["tool"])
    assert arm.jacobian(np.zeros(5, dtype=np.int64), "tool").shape == (6, 5)
    assert arm.com_jacobian(q).shape == (3, 5)


def test_jacobian_of_offset_point_shifts_by_the_lever_arm(arm: mikp.Robot) -> None:
    q = np.array([0.3, -0.4, 0.05, 1.0, 0.01])
    offset = np.eye(4)
    offset[:3, 3] = [0.05, 0.02, -0.03]
    j0 = arm.jacobian(q, "wrist")
    j1 = arm.jacobian(q, "wrist", offset=offset)
    lever = arm.link_pose(q, "wrist", offset=offset)[:3, 3] - arm.link_pose(q, "wrist")[:3, 3]
    np.testing.assert_allclose(j1[:3], j0[:3] + np.cross(j0[3:].T, lever).T, atol=1e-12)
    np.testing.assert_allclose(j1[3:], j0[3:])


def test_chain_from_python(arm: mikp.Robot) -> None:
    sub = arm.chain("upper", "tool")
    assert sub.root_link == "upper"
    assert sub.joint_names == ["elbow", "extend", "twist"]
    with pytest.raises(ValueError, match="not below"):
        arm.chain("tool", "base")


def test_nao_model(nao: mikp.Robot) -> None:
    assert nao.dof == 23
    assert mikp.models.nao(coupled_hips=False).dof == 24
    assert nao.joint_names[0] == "HeadYaw" and nao.joint_names[-1] == "RAnkleRoll"
    assert nao.total_mass == pytest.approx(5.30535, abs=1e-9)
    q = np.zeros(nao.dof)
    poses = nao.fk(q)
    for side, y in (("l", 0.05), ("r", -0.05)):
        sole = poses[f"{side}_sole"]
        np.testing.assert_allclose(sole[:3, :3], np.eye(3), atol=1e-12)  # flat feet
        np.testing.assert_allclose(sole[:3, 3], [0.0, y, -0.085 - 0.1 - 0.1029 - 0.04519], atol=1e-12)
    contacts = nao.contact_points("l_sole")
    assert contacts.shape == (32, 3) and np.all(contacts[:, 2] == 0.0)
    assert nao.contact_points("torso").shape == (0, 3)


def test_com_of_subtree_and_massless(arm: mikp.Robot) -> None:
    q = arm.neutral()
    poses = arm.fk(q)
    # finger_a is a 50 g point at its origin.
    np.testing.assert_allclose(arm.com(q, subtree="finger_a"), poses["finger_a"][:3, 3], atol=1e-14)
    with pytest.raises(mikp.MikpError, match="no mass"):
        arm.com(q, subtree="tool")


@pytest.mark.parametrize(
    ("body", "match"),
    [
        ("<robot name='x'><link name='a'>", "malformed|cannot read"),
        (link("a") + link("b") + joint("j", "planar", "a", "b"), "joint 'j'.*not supported"),
        (link("a") + link("b") + joint("j", "floating", "a", "b"), "joint 'j'.*not supported"),
        (link("a") + link("a"), "link 'a'.*duplicate"),
        (link("a") + link("b") + link("c") + joint("j", "revolute", "a", "b") + joint("j", "revolute", "b", "c"), "joint 'j'.*duplicate"),
        (link("a") + joint("j", "revolute", "a", "ghost"), "joint 'j'.*'ghost' does not exist"),
        (link("a") + link("b") + joint("j1", "revolute", "a", "b") + joint("j2", "revolute", "b", "a"), "cycle"),
        (link("a") + link("b") + joint("j", "revolute", "a", "b", lower=2, upper=1), "joint 'j'.*lower limit 2 is above upper limit 1"),
        (link("heavy", mass=-1), "link 'heavy'.*negative mass"),
        (link("a") + link("b") + '<joint name="free" type="revolute"><parent link="a"/><child link="b"/></joint>', "joint 'free'.*needs a <limit>"),
        (link("a") + link("b") + '<joint name="free" type="prismatic"><parent link="a"/><child link="b"/></joint>', "joint 'free'.*needs a <limit>"),
        (link("a") + link("b") + joint("j", "revolute", "a", "b").replace('velocity="1"', 'velocity="-2"'), "joint 'j'.*velocity limit -2 is negative"),
        (link("a") + link("b") + joint("j", "revolute", "a", "b").replace('effort="1"', 'effort="-5"'), "joint 'j'.*effort limit -5 is negative"),
        (link("a") + link("b") + joint("j", "revolute", "a", "b").replace('velocity="1"', 'velocity="nan"'), "joint 'j'.*velocity limit is NaN"),
        (link("a") + link("b") + joint("j", "revolute", "a", "b").replace('effort="1"', 'effort="nan"'), "joint 'j'.*effort limit is NaN"),
        ('<link name="odd"><inertial><mass value="inf"/>' + INERTIA + "</inertial></link>", "link 'odd'.*mass is not finite"),
    ],
)
def test_bad_models_raise_model_error(body: str, match: str) -> None:
    xml = body if body.startswith("<robot") else urdf(body)
    with pytest.raises(mikp.ModelError, match=match) as info:
        mikp.Robot.from_urdf_string(xml)
    assert isinstance(info.value, mikp.MikpError)


def test_a_missing_file_is_file_not_found_and_a_bad_file_a_model_error(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="nope.urdf") as info:
        mikp.Robot.from_urdf(tmp_path / "nope.urdf")
    assert info.value.filename == str(tmp_path / "nope.urdf")
    assert not isinstance(info.value, mikp.ModelError)
    with pytest.raises(IsADirectoryError):
        mikp.Robot.from_urdf(tmp_path)
    truncated = tmp_path / "truncated.urdf"
    truncated.write_text(TEST_ARM.read_text()[:700])
    with pytest.raises(mikp.ModelError):
        mikp.Robot.from_urdf(truncated)
    latin1 = tmp_path / "latin1.urdf"
    latin1.write_bytes(b"<robot name='\xe9'/>")
    with pytest.raises(mikp.ModelError, match="latin1.urdf"):
        mikp.Robot.from_urdf(latin1)


def test_unknown_link_is_a_key_error_with_suggestions(nao: mikp.Robot) -> None:
    with pytest.raises(mikp.UnknownLinkError) as info:
        nao.link_pose(nao.neutral(), "r_griper")
    assert isinstance(info.value, KeyError) and isinstance(info.value, mikp.MikpError)
    assert "r_gripper" in str(info.value) and not str(info.value).startswith("'")
    with pytest.raises(KeyError):
        nao.jacobian(nao.neutral(), "nope")
    with pytest.raises(KeyError):
        nao.chain("torso", "nope")


@pytest.mark.parametrize(
    "q",
    [np.zeros(22), np.zeros((23, 1)), np.zeros((1, 23)), np.full(23, np.nan), np.r_[np.zeros(22), np.inf], 0.0],
)
def test_bad_configurations_raise_value_error(nao: mikp.Robot, q: object) -> None:
    with pytest.raises(ValueError, match="q"):
        nao.fk(q)
    with pytest.raises(ValueError):
        nao.com(q)


def test_non_numeric_configurations_raise_numpy_errors_naming_q(nao: mikp.Robot) -> None:
    # Converted as np.asarray(q, dtype=float): numpy's ValueError / TypeError, naming q.
    with pytest.raises(ValueError, match="q must be an array of numbers"):
        nao.fk(["a"] * nao.dof)
    with pytest.raises(TypeError, match="q must be an array of numbers"):
        nao.fk({"a": 1})
    with pytest.raises(ValueError, match=r"q must have shape \(23,\)"):
        nao.fk(None)


@pytest.mark.parametrize(
    ("pose", "match"),
    [
        (np.eye(3), r"\(4, 4\)"),
        (np.diag([1.0, 1.0, -1.0, 1.0]), "reflection"),
        (np.diag([2.0, 1.0, 1.0, 1.0]), "orthonormal"),
        (np.r_[np.eye(4)[:3], [[0.0, 0.0, 1.0, 1.0]]], "last row"),
        (np.full((4, 4), np.nan), "finite"),
    ],
)
def test_non_rigid_poses_raise_value_error(nao: mikp.Robot, pose: np.ndarray, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        nao.fk(nao.neutral(), base_pose=pose)
    with pytest.raises(ValueError, match=match):
        nao.link_pose(nao.neutral(), "Head", offset=pose)


def test_batches_match_single_calls_and_check_shapes(nao: mikp.Robot) -> None:
    rng = np.random.default_rng(1)
    qs = rng.uniform(nao.lower, nao.upper, size=(7, nao.dof))
    poses = nao.link_pose_batch(qs, "r_gripper")
    jacs = nao.jacobian_batch(qs, "r_gripper")
    coms = nao.com_batch(qs)
    assert poses.shape == (7, 4, 4) and jacs.shape == (7, 6, nao.dof) and coms.shape == (7, 3)
    for i, q in enumerate(qs):
        np.testing.assert_array_equal(poses[i], nao.link_pose(q, "r_gripper"))
        np.testing.assert_array_equal(jacs[i], nao.jacobian(q, "r_gripper"))
        np.testing.assert_allclose(coms[i], nao.com(q), atol=1e-15)
    with pytest.raises(ValueError, match="qs"):
        nao.com_batch(qs[:, :5])
    bad = qs.copy()
    bad[3, 2] = np.nan
    with pytest.raises(ValueError, match="finite"):
        nao.jacobian_batch(bad, "Head")


def test_version_and_exports() -> None:
    assert mikp.__version__ == "0.1.0"
    for name in mikp.__all__:
        assert hasattr(mikp, name)


def test_a_non_physical_inertia_loads_with_a_model_warning_naming_the_link(tmp_path: Path) -> None:
    odd = urdf('<link name="odd"><inertial><mass value="2"/><inertia ixx="-1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>')
    with pytest.warns(mikp.ModelWarning, match="link 'odd': inertia tensor is not positive semi-definite") as record:
        robot = mikp.Robot.from_urdf_string(odd)
    assert len(record) == 1 and issubclass(record[0].category, UserWarning)
    assert robot.total_mass == 2.0
    file = tmp_path / "odd.urdf"
    file.write_text(odd)
    with pytest.warns(mikp.ModelWarning, match="link 'odd'"):
        mikp.Robot.from_urdf(file)
    # Under an "error" filter (as in this suite) the warning is raised.
    with pytest.raises(mikp.ModelWarning):
        mikp.Robot.from_urdf_string(odd)
    assert mikp.exceptions.ModelWarning is mikp.ModelWarning


def test_tiago_loads_with_warnings_for_its_antennas() -> None:
    with pytest.warns(mikp.ModelWarning) as record:
        tiago = mikp.Robot.from_urdf(robots_dir() / "tiago_description/robots/tiago.urdf")
    messages = [str(w.message) for w in record]
    assert any(m.startswith("link 'base_antenna_left_link': inertia tensor") for m in messages), messages
    assert all("inertia tensor is not positive semi-definite" in m for m in messages), messages
    assert tiago.dof > 0 and tiago.total_mass > 0


def heavy_legged(mass: float, x: float) -> str:
    """A foot (0.2 x 0.1 m box) at the origin and, on a revolute ankle, two links of ``mass``
    each at ``x`` metres."""
    heavy = "".join(
        f'<link name="{n}"><inertial><origin xyz="{x} 0 0.3"/><mass value="{mass}"/>{INERTIA}</inertial></link>'
        for n in ("leg", "load")
    )
    return urdf(
        '<link name="foot"><collision><geometry><box size="0.2 0.1 0.02"/></geometry></collision></link>'
        + heavy
        + '<joint name="ankle" type="revolute"><parent link="foot"/><child link="leg"/><axis xyz="0 1 0"/>'
        '<limit lower="-1" upper="1" velocity="1"/></joint>'
        '<joint name="weld" type="fixed"><parent link="leg"/><child link="load"/></joint>'
    )


def test_huge_masses_give_the_true_com_or_a_model_error() -> None:
    with pytest.raises(mikp.ModelError, match="robot: the link masses sum"):
        mikp.Robot.from_urdf_string(heavy_legged(1e308, 0.5))
    foot = [mikp.Support("foot")]
    for mass, x in [(1e300, 0.5), (1e300, 1e10), (1e-300, 0.5)]:
        robot = mikp.Robot.from_urdf_string(heavy_legged(mass, x))
        assert robot.total_mass == 2 * mass
        q = np.zeros(1)
        np.testing.assert_allclose(robot.com(q), [x, 0, 0.3], rtol=1e-12)
        np.testing.assert_allclose(robot.com_batch(np.zeros((2, 1))), [[x, 0, 0.3]] * 2, rtol=1e-12)
        np.testing.assert_allclose(robot.com_jacobian(q)[:, 0], [0.3, 0, -x], rtol=1e-9)
        assert robot.stability_margin(q, foot) == pytest.approx(-(x - 0.1), rel=1e-9)
        # A stability solve tilts the leg back over the foot where it can (0.5 m away) and fails
        # where it cannot (1e10 m away); either way its verdict is that of the true GCoM.
        sol = robot.solve([], supports=foot, q0=q, constraints=[mikp.Stability(0.0)], restarts=3)
        com = robot.com(sol.q)
        assert sol.margin == pytest.approx(robot.stability_margin(sol.q, foot), abs=1e-12)
        assert sol.success == (abs(com[0]) < 0.1 and abs(com[1]) < 0.05), (sol, com)
        assert sol.success == (x < 1.0)


def mimic_robot(multiplier: float, offset: float) -> str:
    """A revolute ``lead`` in [-1, 1] and a prismatic ``slide`` in [0, 0.1] that mimics it."""
    return urdf(
        link("a") + link("b") + link("c")
        + '<joint name="lead" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" velocity="1"/></joint>'
        '<joint name="slide" type="prismatic"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/>'
        f'<limit lower="0" upper="0.1" velocity="1"/><mimic joint="lead" multiplier="{multiplier}" offset="{offset}"/></joint>'
    )


def test_a_mimic_followers_limits_bound_its_leader() -> None:
    with pytest.warns(mikp.ModelWarning, match=r"joint 'lead': limits \[-1, 1\] narrowed to \[0, 0.1\].*joint 'slide'"):
        robot = mikp.Robot.from_urdf_string(mimic_robot(1.0, 0.0))
    np.testing.assert_array_equal([robot.lower, robot.upper], [[0.0], [0.1]])
    # A goal that needs the slide at 0.8 is an honest failure with the slide within its limits.
    goal = robot.link_pose([0.8], "c")[:3, 3]
    sol = robot.solve([mikp.Target("c", goal)], q0=[0.05], restarts=3)
    assert not sol.success and 0.0 <= sol.q[0] <= 0.1
    with pytest.warns(mikp.ModelWarning, match=r"narrowed to \[-0.025, 0.025\]"):
        robot = mikp.Robot.from_urdf_string(mimic_robot(-2.0, 0.05))
    with pytest.raises(mikp.ModelError, match="joint 'slide'.*outside its limits"):
        mikp.Robot.from_urdf_string(mimic_robot(0.0, 0.2))
    with pytest.raises(mikp.ModelError, match=r"joint 'slide'.*need lead in \[-5, -4.9\]"):
        mikp.Robot.from_urdf_string(mimic_robot(1.0, 5.0))


def test_huge_joint_values_are_refused_and_never_give_nan() -> None:
    for kind in ("revolute", "prismatic"):
        with pytest.raises(mikp.ModelError, match=r"joint 'j': lower limit -1e300 is beyond ±1e100"):
            mikp.Robot.from_urdf_string(urdf(link("a") + link("b") + joint("j", kind, "a", "b", lower=-1e300, upper=1e300)))
        robot = mikp.Robot.from_urdf_string(urdf(link("a") + link("b") + joint("j", kind, "a", "b", lower=-1e100, upper=1e100)))
        for q in (1e100, -1e99, 3.0):
            assert np.isfinite(robot.link_pose([q], "b")).all() and np.isfinite(robot.com([q])).all()
        for q in (1.3e154, 1e101):
            with pytest.raises(ValueError, match=r"joint 'j'.*beyond ±1e100"):
                robot.fk([q])
        # Random restarts over the whole range: every residual is a number, the best one wins.
        goal = robot.link_pose([0.3], "b")
        sol = robot.solve([mikp.Target("b", goal)], q0=[1e99], restarts=3, select="min_residual", max_iter=5)
        assert np.isfinite(sol.residual) and np.isfinite(sol.q).all()
