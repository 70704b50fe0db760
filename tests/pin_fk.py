"""Independent forward kinematics with Pinocchio, to re-check what mikp computes and solves."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin  # type: ignore[import-untyped]

import mikp
from conftest import UrdfFacts, read_urdf_facts


def pin_configuration(
    model: pin.Model,
    robot: mikp.Robot,
    facts: UrdfFacts,
    q: np.ndarray,
    aliases: dict[str, str] | None = None,
    others_at_zero: bool = False,
) -> np.ndarray:
    """Pinocchio's configuration for mikp's ``q``: joints matched by name, mimic joints (which
    Pinocchio 4.1 keeps as independent joints) filled in from their leader, ``aliases`` mapping
    a Pinocchio joint to the mikp joint whose value it takes. With ``others_at_zero`` (a mikp
    chain cut from the full URDF), joints mikp does not have stay at 0."""
    index = {n: k for k, n in enumerate(robot.joint_names)}
    aliases = aliases or {}
    qp = pin.neutral(model)
    for j in range(1, model.njoints):
        name = model.names[j]
        jm = model.joints[j]
        if name in index:
            v = q[index[name]]
        elif name in aliases:
            v = q[index[aliases[name]]]
        else:
            m = facts.resolved_mimic(name)
            if m is not None and m[0] in index:
                v = m[1] * q[index[m[0]]] + m[2]
            else:
                assert others_at_zero, f"Pinocchio joint {name!r} is neither in mikp's q nor a mimic joint"
                v = 0.0
        if jm.nq == 1 and jm.nv == 1:
            qp[jm.idx_q] = v
        elif jm.nq == 2 and jm.nv == 1:  # continuous joint: (cos, sin)
            qp[jm.idx_q : jm.idx_q + 2] = (np.cos(v), np.sin(v))
        else:
            raise AssertionError(f"unexpected Pinocchio joint {name!r}: nq={jm.nq} nv={jm.nv}")
    return np.asarray(qp)


class PinFK:
    """World poses of links by Pinocchio, for a mikp robot built from the same URDF."""

    def __init__(
        self, robot: mikp.Robot, urdf: Path | str, aliases: dict[str, str] | None = None, others_at_zero: bool = False
    ) -> None:
        self.robot = robot
        self.model = pin.buildModelFromUrdf(str(urdf))
        self.data = self.model.createData()
        self.facts = read_urdf_facts(urdf)
        self.aliases = aliases
        self.others_at_zero = others_at_zero

    def pose(self, q: np.ndarray, link: str, base_pose: np.ndarray | None = None) -> np.ndarray:
        """The (4, 4) world pose of ``link`` at ``q`` with the root at ``base_pose``."""
        qp = pin_configuration(self.model, self.robot, self.facts, q, self.aliases, self.others_at_zero)
        pin.forwardKinematics(self.model, self.data, qp)
        pin.updateFramePlacements(self.model, self.data)
        fid = self.model.getFrameId(link, pin.BODY)
        assert fid < len(self.model.frames), f"Pinocchio has no frame {link!r}"
        pose = np.asarray(self.data.oMf[fid].homogeneous)
        return pose if base_pose is None else np.asarray(base_pose) @ pose

    def com(self, q: np.ndarray, base: np.ndarray) -> np.ndarray:
        """The whole-body CoM in the world with the root at ``base``, every body (the root's
        too) included: Pinocchio's fixed-base ``centerOfMass`` leaves the root's out."""
        qp = pin_configuration(self.model, self.robot, self.facts, q, self.aliases, self.others_at_zero)
        pin.forwardKinematics(self.model, self.data, qp)
        total, moment = 0.0, np.zeros(3)
        for i in range(self.model.njoints):
            inertia = self.model.inertias[i]
            total += inertia.mass
            moment += inertia.mass * self.data.oMi[i].act(inertia.lever)
        return np.asarray(base[:3, :3] @ (moment / total) + base[:3, 3])
