"""Cross-checks of mikp's kinematics against Pinocchio on example-robot-data's URDFs.

Conventions bridged here (none of them is a mikp choice that the tests hide):

* ``pin.buildModelFromUrdf(path)`` (pin 4.1, default ``mimic=False``) turns each ``<mimic>``
  joint into an ordinary independent joint; we set its value to ``multiplier * leader +
  offset`` and add ``multiplier`` times its Jacobian column to the leader's mikp column.
* Pinocchio's continuous (unbounded revolute) joints have ``nq == 2`` (cos, sin), ``nv == 1``.
* ``pin.centerOfMass`` on a fixed-base model ignores ``model.inertias[0]`` (the masses welded to
  the universe), which mikp counts; the reference CoM is therefore summed by hand over every
  joint including joint 0, and Pinocchio's CoM Jacobian is rescaled by
  ``mass_without_root / total_mass`` (the root's CoM does not move with ``q``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin  # type: ignore[import-untyped]
import pytest
from conftest import URDF_ROBOTS, UrdfFacts, random_configurations, random_rigid, read_urdf_facts, skew, urdf_path

import mikp
from pin_fk import pin_configuration

ATOL = 1e-9
N_CONFIGS = 50

#: Links whose Jacobians are compared: chain tips (and links behind mimic joints); the first one
#: also gets a non-trivial offset point.
JACOBIAN_LINKS: dict[str, list[str]] = {
    "panda": ["panda_hand_tcp", "panda_link8", "panda_hand", "panda_leftfinger", "panda_rightfinger"],
    "ur5": ["tool0", "ee_link", "wrist_3_link"],
    "talos": [
        "gripper_left_fingertip_3_link",
        "gripper_right_fingertip_1_link",
        "wrist_left_ft_tool_link",
        "left_sole_link",
        "right_sole_link",
        "rgbd_optical_frame",
    ],
    "g1": ["left_rubber_hand", "right_rubber_hand", "left_ankle_roll_link", "right_ankle_roll_link", "head_link"],
    "icub": ["l_gripper", "r_gripper", "l_sole", "r_sole", "head"],
}

OFFSET_FRAME = "mikp_test_offset_frame"


@dataclass
class Case:
    robot_id: str
    robot: mikp.Robot
    facts: UrdfFacts
    model: pin.Model
    data: pin.Data
    #: (nv, dof): J_mikp = J_pin @ colmap
    colmap: np.ndarray
    qs: np.ndarray
    offset_link: str
    offset: np.ndarray

    def pin_q(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio configuration of the mikp configuration ``q`` (mimic joints filled in)."""
        return pin_configuration(self.model, self.robot, self.facts, q)

    def frame_id(self, name: str) -> int:
        assert self.model.existFrame(name, pin.BODY), f"Pinocchio has no BODY frame {name!r}"
        return int(self.model.getFrameId(name, pin.BODY))


def _column_map(robot: mikp.Robot, facts: UrdfFacts, model: pin.Model) -> np.ndarray:
    index = {n: k for k, n in enumerate(robot.joint_names)}
    colmap = np.zeros((model.nv, robot.dof))
    for j in range(1, model.njoints):
        name = model.names[j]
        jm = model.joints[j]
        assert jm.nv == 1, f"unexpected Pinocchio joint {name!r} with nv={jm.nv}"
        if name in index:
            colmap[jm.idx_v, index[name]] += 1.0
        else:
            m = facts.resolved_mimic(name)
            assert m is not None, f"Pinocchio joint {name!r} is neither in mikp's q nor a mimic joint"
            colmap[jm.idx_v, index[m[0]]] += m[1]
    return colmap


@pytest.fixture(scope="module", params=list(URDF_ROBOTS))
def case(request: pytest.FixtureRequest) -> Case:
    robot_id = request.param
    path = urdf_path(robot_id)
    robot = mikp.Robot.from_urdf(path)
    facts = read_urdf_facts(path)
    model = pin.buildModelFromUrdf(str(path))
    rng = np.random.default_rng(20240611 + list(URDF_ROBOTS).index(robot_id))

    # A frame at a non-trivial offset on the first Jacobian link, for the offset-point checks.
    offset_link = JACOBIAN_LINKS[robot_id][0]
    offset = random_rigid(rng, scale=0.2)
    parent = model.frames[model.getFrameId(offset_link, pin.BODY)]
    fid = model.addFrame(
        pin.Frame(
            OFFSET_FRAME,
            parent.parentJoint,
            model.getFrameId(offset_link, pin.BODY),
            parent.placement * pin.SE3(offset),
            pin.FrameType.OP_FRAME,
        )
    )
    assert model.frames[fid].name == OFFSET_FRAME

    return Case(
        robot_id=robot_id,
        robot=robot,
        facts=facts,
        model=model,
        data=model.createData(),
        colmap=_column_map(robot, facts, model),
        qs=random_configurations(robot, N_CONFIGS, rng),
        offset_link=offset_link,
        offset=offset,
    )


def _pin_fk(case: Case, q: np.ndarray) -> np.ndarray:
    qp = case.pin_q(q)
    pin.forwardKinematics(case.model, case.data, qp)
    pin.updateFramePlacements(case.model, case.data)
    return qp


# --------------------------------------------------------------------------------------------
# Structure
# --------------------------------------------------------------------------------------------


def test_joints_links_and_limits_match(case: Case) -> None:
    robot, model, facts = case.robot, case.model, case.facts
    pin_joints = {model.names[j] for j in range(1, model.njoints)}
    followers = {j for j in pin_joints if j in facts.mimic}
    assert set(robot.joint_names) == pin_joints - followers
    assert len(robot.joint_names) == robot.dof == model.nv - len(followers)
    assert not followers & set(robot.joint_names), "a mimic joint appears in q"

    body_frames = {f.name for f in model.frames if f.type == pin.FrameType.BODY}
    assert set(robot.link_names) == body_frames
    assert len(robot.link_names) == len(set(robot.link_names))
    assert robot.root_link in robot.link_names

    for k, name in enumerate(robot.joint_names):
        jm = model.joints[model.getJointId(name)]
        if jm.nq == 2:  # continuous
            assert robot.lower[k] == -np.inf and robot.upper[k] == np.inf, name
        else:
            assert robot.lower[k] == pytest.approx(model.lowerPositionLimit[jm.idx_q], abs=1e-12), name
            assert robot.upper[k] == pytest.approx(model.upperPositionLimit[jm.idx_q], abs=1e-12), name

    masses = sum(inertia.mass for inertia in model.inertias)
    assert robot.total_mass == pytest.approx(masses, rel=1e-12, abs=1e-12)


def test_link_names_root_first(case: Case) -> None:
    # Documented in _mikp.pyi: "Names of all links, root first."
    assert case.robot.link_names[0] == case.robot.root_link


# --------------------------------------------------------------------------------------------
# Forward kinematics
# --------------------------------------------------------------------------------------------


def test_fk_all_links(case: Case) -> None:
    fids = {name: case.frame_id(name) for name in case.robot.link_names}
    for q in case.qs:
        _pin_fk(case, q)
        poses = case.robot.fk(q)
        assert set(poses) == set(case.robot.link_names)
        for name, fid in fids.items():
            expected = case.data.oMf[fid].homogeneous
            np.testing.assert_allclose(poses[name], expected, rtol=0, atol=ATOL, err_msg=f"{case.robot_id}: {name}")


def test_link_pose_with_offset(case: Case) -> None:
    fid = case.model.getFrameId(OFFSET_FRAME)
    for q in case.qs:
        _pin_fk(case, q)
        got = case.robot.link_pose(q, case.offset_link, offset=case.offset)
        np.testing.assert_allclose(got, case.data.oMf[fid].homogeneous, rtol=0, atol=ATOL)
        np.testing.assert_allclose(
            case.robot.link_pose(q, case.offset_link), case.robot.fk(q)[case.offset_link], rtol=0, atol=1e-12
        )


# --------------------------------------------------------------------------------------------
# Jacobians
# --------------------------------------------------------------------------------------------


def test_frame_jacobians(case: Case) -> None:
    links = JACOBIAN_LINKS[case.robot_id]
    fids = {name: case.frame_id(name) for name in links}
    for q in case.qs:
        qp = case.pin_q(q)
        for name, fid in fids.items():
            jp = pin.computeFrameJacobian(case.model, case.data, qp, fid, pin.LOCAL_WORLD_ALIGNED)
            expected = jp @ case.colmap
            got = case.robot.jacobian(q, name)
            assert got.shape == (6, case.robot.dof)
            np.testing.assert_allclose(got, expected, rtol=0, atol=ATOL, err_msg=f"{case.robot_id}: {name}")


def test_offset_point_jacobian(case: Case) -> None:
    link_fid = case.frame_id(case.offset_link)
    off_fid = case.model.getFrameId(OFFSET_FRAME)
    for q in case.qs:
        qp = case.pin_q(q)
        got = case.robot.jacobian(q, case.offset_link, offset=case.offset)

        # 1. Pinocchio's Jacobian of a frame placed at the offset.
        j_off = pin.computeFrameJacobian(case.model, case.data, qp, off_fid, pin.LOCAL_WORLD_ALIGNED) @ case.colmap
        np.testing.assert_allclose(got, j_off, rtol=0, atol=ATOL)

        # 2. Shifting the link frame's Jacobian to the point: v(p) = v(o) + w x (p - o).
        j_o = pin.computeFrameJacobian(case.model, case.data, qp, link_fid, pin.LOCAL_WORLD_ALIGNED) @ case.colmap
        o = case.data.oMf[link_fid].translation
        p = case.data.oMf[link_fid].act(case.offset[:3, 3])
        shifted = j_o.copy()
        shifted[:3] -= skew(p - o) @ j_o[3:]
        np.testing.assert_allclose(got, shifted, rtol=0, atol=ATOL)

        # The offset's rotation must not change the Jacobian of the point.
        t_only = np.eye(4)
        t_only[:3, 3] = case.offset[:3, 3]
        np.testing.assert_allclose(case.robot.jacobian(q, case.offset_link, offset=t_only), got, rtol=0, atol=1e-12)


# --------------------------------------------------------------------------------------------
# Centre of mass
# --------------------------------------------------------------------------------------------


def _reference_com(case: Case) -> tuple[np.ndarray, float, float]:
    """Whole-robot CoM from data.oMi (joint 0 included), total mass, mass without joint 0."""
    model, data = case.model, case.data
    total = 0.0
    moment = np.zeros(3)
    for i in range(model.njoints):
        inertia = model.inertias[i]
        total += inertia.mass
        moment += inertia.mass * data.oMi[i].act(inertia.lever)
    return moment / total, total, total - model.inertias[0].mass


def test_com(case: Case) -> None:
    for q in case.qs:
        qp = _pin_fk(case, q)
        expected, total, without_root = _reference_com(case)
        np.testing.assert_allclose(case.robot.com(q), expected, rtol=0, atol=ATOL)
        assert case.robot.total_mass == pytest.approx(total, rel=1e-12)

        # Pinocchio's own centerOfMass agrees with the hand sum once the root mass is put back.
        c_pin = pin.centerOfMass(case.model, case.data, qp)
        assert case.data.mass[0] == pytest.approx(without_root, rel=1e-12)
        root = case.model.inertias[0]
        mixed = (without_root * c_pin + root.mass * root.lever) / total
        np.testing.assert_allclose(mixed, expected, rtol=0, atol=1e-12)


def test_subtree_com(case: Case) -> None:
    """mikp's CoM of the links below a joint's child link = the CoM of Pinocchio's subtree of that
    joint. (pin 4.1 stores data.com[j], j > 0, in joint j's local frame, hence the oMi[j].)"""
    model, data = case.model, case.data
    joints = [j for j in range(1, model.njoints) if model.names[j] in case.robot.joint_names]
    for q in case.qs[:5]:
        qp = case.pin_q(q)
        pin.centerOfMass(model, data, qp, True)
        pin.forwardKinematics(model, data, qp)
        for j in joints:
            child = case.facts.joints[model.names[j]][1]
            subtree = list(model.subtrees[j])
            mass = sum(model.inertias[i].mass for i in subtree)
            if mass == 0.0:
                with pytest.raises(mikp.MikpError):
                    case.robot.com(q, subtree=child)
                continue
            expected = sum(model.inertias[i].mass * data.oMi[i].act(model.inertias[i].lever) for i in subtree) / mass
            got = case.robot.com(q, subtree=child)
            np.testing.assert_allclose(got, expected, rtol=0, atol=ATOL, err_msg=child)
            np.testing.assert_allclose(got, data.oMi[j].act(data.com[j]), rtol=0, atol=ATOL, err_msg=child)
    np.testing.assert_allclose(
        case.robot.com(case.qs[0], subtree=case.robot.root_link), case.robot.com(case.qs[0]), rtol=0, atol=1e-12
    )


def test_com_jacobian(case: Case) -> None:
    model = case.model
    total = sum(inertia.mass for inertia in model.inertias)
    without_root = total - model.inertias[0].mass
    for q in case.qs:
        qp = case.pin_q(q)
        jc = pin.jacobianCenterOfMass(model, case.data, qp)  # d(CoM of joints 1..n)/dq
        assert case.data.mass[0] == pytest.approx(without_root, rel=1e-12)
        expected = jc @ case.colmap * (without_root / total)
        got = case.robot.com_jacobian(q)
        assert got.shape == (3, case.robot.dof)
        np.testing.assert_allclose(got, expected, rtol=0, atol=ATOL)


def test_com_jacobian_scaling_algebra(case: Case) -> None:
    """d com_total/dq = (M - m_root)/M * d com_without_root/dq, because the root's CoM is fixed:
    checked on Pinocchio alone with central differences, so the rescaling above is not assumed."""
    model, data = case.model, case.data
    q = case.qs[0]
    h = 1e-6
    jc = pin.jacobianCenterOfMass(model, data, case.pin_q(q)) @ case.colmap
    total = sum(inertia.mass for inertia in model.inertias)
    scale = (total - model.inertias[0].mass) / total
    fd = np.zeros((3, case.robot.dof))
    for k in range(case.robot.dof):
        dq = np.zeros(case.robot.dof)
        dq[k] = h
        _pin_fk(case, q + dq)
        cp = _reference_com(case)[0]
        _pin_fk(case, q - dq)
        cm = _reference_com(case)[0]
        fd[:, k] = (cp - cm) / (2 * h)
    np.testing.assert_allclose(fd, jc * scale, rtol=0, atol=1e-7 * max(1.0, np.abs(jc).max()))


# --------------------------------------------------------------------------------------------
# Base pose
# --------------------------------------------------------------------------------------------


def test_base_pose(case: Case) -> None:
    robot = case.robot
    rng = np.random.default_rng(7 + list(URDF_ROBOTS).index(case.robot_id))
    link = JACOBIAN_LINKS[case.robot_id][0]
    for q in case.qs[:10]:
        base = random_rigid(rng, scale=2.0)
        rot6 = np.kron(np.eye(2), base[:3, :3])
        fixed = robot.fk(q)
        moved = robot.fk(q, base_pose=base)
        assert set(moved) == set(fixed)
        for name in robot.link_names:
            np.testing.assert_allclose(moved[name], base @ fixed[name], rtol=0, atol=ATOL, err_msg=name)
        np.testing.assert_allclose(
            robot.link_pose(q, link, offset=case.offset, base_pose=base),
            base @ robot.link_pose(q, link, offset=case.offset),
            rtol=0,
            atol=ATOL,
        )
        np.testing.assert_allclose(
            robot.jacobian(q, link, offset=case.offset, base_pose=base),
            rot6 @ robot.jacobian(q, link, offset=case.offset),
            rtol=0,
            atol=ATOL,
        )
        np.testing.assert_allclose(
            robot.com(q, base_pose=base), base[:3, :3] @ robot.com(q) + base[:3, 3], rtol=0, atol=ATOL
        )
        np.testing.assert_allclose(
            robot.com_jacobian(q, base_pose=base), base[:3, :3] @ robot.com_jacobian(q), rtol=0, atol=ATOL
        )
        # The root link sits at the base pose.
        np.testing.assert_allclose(moved[robot.root_link], base, rtol=0, atol=ATOL)


# --------------------------------------------------------------------------------------------
# Continuous joints (none of the five robots has one): UR5 with every joint made continuous
# --------------------------------------------------------------------------------------------


def test_continuous_joints_ur5(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import re

    text = urdf_path("ur5").read_text()
    text = re.sub(r'type="revolute"', 'type="continuous"', text)
    path = tmp_path / "ur5_continuous.urdf"
    path.write_text(text)
    with pytest.warns(mikp.ModelWarning, match="collision mesh .* was not found"):  # copied away from its meshes
        robot = mikp.Robot.from_urdf(path)
    model = pin.buildModelFromUrdf(str(path))
    assert robot.dof == 6 and model.nq == 12 and model.nv == 6
    assert np.all(robot.lower == -np.inf) and np.all(robot.upper == np.inf)
    rng = np.random.default_rng(99)
    c = Case(
        robot_id="ur5_continuous",
        robot=robot,
        facts=read_urdf_facts(path),
        model=model,
        data=model.createData(),
        colmap=_column_map(robot, read_urdf_facts(path), model),
        qs=random_configurations(robot, 20, rng) * 3.0,  # also beyond [-pi, pi]
        offset_link="tool0",
        offset=np.eye(4),
    )
    fid = c.frame_id("tool0")
    for q in c.qs:
        qp = _pin_fk(c, q)
        for name in robot.link_names:
            np.testing.assert_allclose(
                robot.fk(q)[name], c.data.oMf[c.frame_id(name)].homogeneous, rtol=0, atol=ATOL, err_msg=name
            )
        jp = pin.computeFrameJacobian(model, c.data, qp, fid, pin.LOCAL_WORLD_ALIGNED) @ c.colmap
        np.testing.assert_allclose(robot.jacobian(q, "tool0"), jp, rtol=0, atol=ATOL)
