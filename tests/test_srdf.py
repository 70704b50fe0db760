"""SRDF files: named postures become the posture library, disabled pairs are recorded.

The oracle for postures is Pinocchio's own SRDF reader (``loadReferenceConfigurations``).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin  # type: ignore[import-untyped]
import pytest
from conftest import robots_dir

import mikp

CASES = [
    ("talos_data/robots/talos_reduced.urdf", "talos_data/srdf/talos.srdf", "half_sitting"),
    ("panda_description/urdf/panda.urdf", "panda_description/srdf/panda.srdf", "default"),
]


@pytest.mark.parametrize(("urdf", "srdf", "state"), CASES)
def test_group_states_are_postures_equal_to_pinocchios(urdf: str, srdf: str, state: str) -> None:
    root = robots_dir()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mikp.ModelWarning)
        robot = mikp.Robot.from_urdf(root / urdf, srdf=root / srdf)
    assert state in robot.postures
    q = robot.postures[state]
    model = pin.buildModelFromUrdf(str(root / urdf))
    pin.loadReferenceConfigurations(model, str(root / srdf), False)
    reference = model.referenceConfigurations[state]
    # Every independent joint agrees with the value Pinocchio read, clamped to the limits as
    # mikp does; joints the state leaves out are at mikp's neutral value.
    for k, name in enumerate(robot.joint_names):
        joint = model.joints[model.getJointId(name)]
        assert joint.nq == 1
        expected = np.clip(reference[joint.idx_q], robot.lower[k], robot.upper[k])
        assert q[k] == pytest.approx(expected, abs=1e-12), name
    assert np.all((robot.lower <= q) & (q <= robot.upper))


def test_the_srdf_postures_are_algorithm_2s_library() -> None:
    """A goal met at Talos's ``half_sitting``: from the neutral posture, ``posture_library``
    (Algorithm 2) starts from the SRDF's posture and has nothing left to do; without the SRDF
    there is no such posture to start from and the same solve has to iterate."""
    root = robots_dir()
    urdf, srdf = root / CASES[0][0], root / CASES[0][1]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mikp.ModelWarning)  # the free-flyer root_joint it names
        robot = mikp.Robot.from_urdf(urdf, srdf=srdf)
    plain = mikp.Robot.from_urdf(urdf)
    assert "half_sitting" not in plain.postures
    half = robot.postures["half_sitting"]
    assert np.linalg.norm(half - robot.neutral()) > 0.5, "half_sitting is far from the neutral posture"
    links = ("arm_left_7_link", "arm_right_7_link", "left_sole_link", "right_sole_link", "head_2_link")
    targets = [mikp.Target(link, robot.link_pose(half, link)) for link in links]
    library = robot.solve(targets, q0=robot.neutral(), method="posture_library")
    assert library.success and library.iterations == 0
    np.testing.assert_array_equal(library.q, half)
    without = plain.solve(targets, q0=plain.neutral(), method="posture_library")
    assert without.iterations > 0


def test_disabled_pairs_are_recorded_for_links_the_model_has() -> None:
    root = robots_dir()
    urdf, srdf = root / CASES[1][0], root / CASES[1][1]
    robot = mikp.Robot.from_urdf(urdf, srdf=srdf)
    text = srdf.read_text()
    assert robot.disabled_collisions, "the Panda SRDF disables collisions"
    names = set(robot.link_names)
    for a, b in robot.disabled_collisions:
        assert a in names and b in names
        assert f'link1="{a}" link2="{b}"' in text or f'link1="{b}" link2="{a}"' in text
    assert mikp.Robot.from_urdf(urdf).disabled_collisions == []


def test_srdf_problems_are_typed(tmp_path: Path) -> None:
    urdf = robots_dir() / CASES[1][0]
    bad = tmp_path / "bad.srdf"
    bad.write_text('<robot name="p"><group_state name="s" group="g"><joint name="x" value="abc"/></group_state></robot>')
    with pytest.raises(mikp.ModelError, match="not a finite number"):
        mikp.Robot.from_urdf(urdf, srdf=bad)
    bad.write_text('<robot name="p"><disable_collisions link1="panda_link0"/></robot>')
    with pytest.raises(mikp.ModelError, match="link2"):
        mikp.Robot.from_urdf(urdf, srdf=bad)
    with pytest.raises(FileNotFoundError):
        mikp.Robot.from_urdf(urdf, srdf=tmp_path / "missing.srdf")
    odd = tmp_path / "odd.srdf"
    odd.write_text(
        '<robot name="p"><group_state name="s" group="g"><joint name="nope" value="1"/>'
        '<joint name="panda_joint1" value="9"/></group_state>'
        '<disable_collisions link1="panda_link0" link2="ghost" reason="Never"/></robot>'
    )
    with pytest.warns(mikp.ModelWarning) as record:
        robot = mikp.Robot.from_urdf(urdf, srdf=odd)
    messages = " ".join(str(w.message) for w in record)
    assert "'nope'" in messages and "clamped" in messages and "ghost" in messages
    j = robot.joint_names.index("panda_joint1")
    assert robot.postures["s"][j] == robot.upper[j]
