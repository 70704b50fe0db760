"""Every URDF of example-robot-data that Pinocchio loads, mikp loads, with the same forward
kinematics of every link and the same centre of mass at a few random configurations.

The only exceptions are files wrong in a way mikp must refuse (:data:`REFUSED`, also listed in
``docs/reliability.md``). Files Pinocchio itself refuses are not mikp's to load. Meshes are
never read. Pinocchio's fixed-base ``centerOfMass`` leaves out the root link's inertia, so the
reference CoM is summed over every body, the root included (as in ``test_pinocchio.py``).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin  # type: ignore[import-untyped]
import pytest
from conftest import random_configurations, read_urdf_facts, robots_dir

import mikp
from pin_fk import pin_configuration

ATOL = 1e-9
N_CONFIGS = 3

#: File (relative to the robots directory) -> why mikp refuses it (a pattern of the ModelError).
REFUSED: dict[str, str] = {
    # Its Left_index_q2 (and the other fingers' q2 joints) mimic "index_q1" etc., joints the file
    # does not have (they are Left_index_q1, ...); Pinocchio drops such a mimic silently and
    # leaves the joint independent, which is not what the file says.
    "alex_description/urdf/alex_psyonic_hands.urdf": r"joint 'Left_index_q2': mimics joint 'index_q1', which does not exist",
}


def _urdfs() -> list[Path]:
    return sorted(robots_dir().rglob("*.urdf"))


def _pinocchio(path: Path) -> pin.Model | None:
    try:
        return pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError):
        return None


def test_the_refusal_table_names_real_files_that_pinocchio_loads() -> None:
    for rel in REFUSED:
        path = robots_dir() / rel
        assert path.is_file(), rel
        assert _pinocchio(path) is not None, rel


@pytest.mark.parametrize("rel", [str(p.relative_to(robots_dir())) for p in _urdfs()])
def test_mikp_loads_what_pinocchio_loads_with_the_same_kinematics(rel: str) -> None:
    path = robots_dir() / rel
    model = _pinocchio(path)
    if model is None:
        pytest.skip(f"Pinocchio does not load {rel} either")
    if rel in REFUSED:
        with pytest.raises(mikp.ModelError, match=REFUSED[rel]):
            mikp.Robot.from_urdf(path)
        return
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = mikp.Robot.from_urdf(path)
    assert all(issubclass(w.category, mikp.ModelWarning) for w in caught), [str(w.message) for w in caught]
    data = model.createData()
    facts = read_urdf_facts(path)
    frames = {link: model.getFrameId(link, pin.BODY) for link in robot.link_names}
    missing = [link for link, f in frames.items() if f >= len(model.frames)]
    assert not missing, f"Pinocchio has no frame for {missing}"
    total = sum(inertia.mass for inertia in model.inertias)
    assert robot.total_mass == pytest.approx(total, rel=1e-12, abs=1e-15)
    rng = np.random.default_rng(7)
    qs = random_configurations(robot, N_CONFIGS, rng) if robot.dof else np.zeros((1, 0))
    for q in qs:
        qp = pin_configuration(model, robot, facts, q)
        pin.forwardKinematics(model, data, qp)
        pin.updateFramePlacements(model, data)
        poses = robot.fk(q)
        for link, f in frames.items():
            np.testing.assert_allclose(poses[link], data.oMf[f].homogeneous, rtol=0, atol=ATOL, err_msg=f"{rel}: {link}")
        if total > 0.0:
            moment = sum(inertia.mass * data.oMi[i].act(inertia.lever) for i, inertia in enumerate(model.inertias))
            np.testing.assert_allclose(robot.com(q), moment / total, rtol=0, atol=ATOL, err_msg=rel)
