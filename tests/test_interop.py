"""``mikp.interop``: configurations to and from Pinocchio, checked by Pinocchio's own forward
kinematics on every link (free-flyer Talos with its mimic gripper joints, fixed-base Panda with
its mimic finger), round trips, and plain link names as supports."""

from __future__ import annotations

import numpy as np
import pinocchio as pin  # type: ignore[import-untyped]
import pytest
from conftest import read_urdf_facts, urdf_path

import mikp
from mikp.interop import from_pinocchio, to_pinocchio


def random_base(rng: np.random.Generator) -> np.ndarray:
    base = np.eye(4)
    base[:3, :3] = np.asarray(pin.exp3(rng.normal(size=3)))
    base[:3, 3] = rng.normal(size=3)
    return base


def pin_link_poses(model: pin.Model, q_pin: np.ndarray) -> dict[str, np.ndarray]:
    data = model.createData()
    pin.framesForwardKinematics(model, data, q_pin)
    return {f.name: np.asarray(data.oMf[k].homogeneous) for k, f in enumerate(model.frames) if f.type == pin.BODY}


@pytest.mark.parametrize(("robot_id", "free_flyer"), [("talos", True), ("panda", False)])
def test_to_pinocchio_gives_the_configuration_pinocchio_places_every_link_by(robot_id: str, free_flyer: bool) -> None:
    path = urdf_path(robot_id)
    robot = mikp.Robot.from_urdf(path)
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer()) if free_flyer else pin.buildModelFromUrdf(str(path))
    mimics = read_urdf_facts(path).mimic
    assert mimics, f"{robot_id} has mimic joints: the conversion must fill them in"
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(robot.lower, robot.upper)
        base = random_base(rng) if free_flyer else np.eye(4)
        q_pin = to_pinocchio(robot, model, q, base)
        assert q_pin.shape == (model.nq,)
        if free_flyer:  # x y z, then the quaternion scalar last
            np.testing.assert_allclose(q_pin[:3], base[:3, 3])
            quat = pin.Quaternion(q_pin[6], *q_pin[3:6])  # Eigen's constructor: w first
            np.testing.assert_allclose(np.asarray(quat.matrix()), base[:3, :3], atol=1e-12)
        theirs = pin_link_poses(model, q_pin)
        ours = robot.fk(q, base_pose=base)
        assert set(ours) <= set(theirs)
        for link, pose in ours.items():
            np.testing.assert_allclose(pose, theirs[link], atol=1e-9, err_msg=link)
        q_back, base_back = from_pinocchio(robot, model, q_pin)
        np.testing.assert_allclose(q_back, q, atol=1e-12)
        np.testing.assert_allclose(base_back, base, atol=1e-12)


def test_from_pinocchio_reads_pinocchios_random_states() -> None:
    path = urdf_path("talos")
    robot = mikp.Robot.from_urdf(path)
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    pin.seed(5)
    q_pin = np.asarray(pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq)))
    q, base = from_pinocchio(robot, model, q_pin)
    # the mimic followers are mikp's to derive: put them back and Pinocchio agrees everywhere
    q_pin = to_pinocchio(robot, model, q, base)
    theirs = pin_link_poses(model, q_pin)
    for link, pose in robot.fk(q, base_pose=base).items():
        np.testing.assert_allclose(pose, theirs[link], atol=1e-9, err_msg=link)


def test_interop_refuses_mismatched_models_and_bases() -> None:
    panda = mikp.Robot.from_urdf(urdf_path("panda"))
    fixed = pin.buildModelFromUrdf(str(urdf_path("panda")))
    base = np.eye(4)
    base[0, 3] = 1.0
    with pytest.raises(ValueError, match="fixed base"):
        to_pinocchio(panda, fixed, panda.neutral(), base)
    ur5 = pin.buildModelFromUrdf(str(urdf_path("ur5")))
    with pytest.raises(ValueError, match="has no joint 'panda_joint1'"):
        to_pinocchio(panda, ur5, panda.neutral())
    with pytest.raises(ValueError, match="shape"):
        from_pinocchio(panda, fixed, np.zeros(fixed.nq + 1))


def test_a_solution_handed_to_pinocchio_reaches_the_target_there() -> None:
    path = urdf_path("talos")
    robot = mikp.Robot.from_urdf(path)
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    q0 = robot.neutral()
    hand = robot.link_pose(q0, "gripper_left_base_link")[:3, 3] + [0.1, 0.0, 0.1]
    sol = robot.solve([mikp.Target("gripper_left_base_link", hand)], supports=["left_sole_link", "right_sole_link"], q0=q0)
    assert sol.success
    theirs = pin_link_poses(model, to_pinocchio(robot, model, sol.q, sol.base_pose))
    np.testing.assert_allclose(theirs["gripper_left_base_link"][:3, 3], hand, atol=1e-6)
    for foot in ("left_sole_link", "right_sole_link"):  # the feet stayed where they were at q0
        np.testing.assert_allclose(theirs[foot], robot.link_pose(q0, foot), atol=1e-6)
