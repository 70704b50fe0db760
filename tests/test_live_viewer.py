"""``mikp.viz.LiveViewer``: a meshcat scene driven headless by ``display(q)`` in a loop; its
transforms checked against Pinocchio's forward kinematics, and what headless Chromium draws of
the live page (the robot, moved)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import urdf_path
from pin_fk import PinFK
from test_viewer import chromium, robot_pixels, screenshot  # noqa: F401  (the fixture too)

import mikp
import mikp.viz
from mikp.viz.viewer import ROBOT_COLOR


def test_display_sends_every_links_pose_as_pinocchio_computes_it() -> None:
    path = urdf_path("panda")
    panda = mikp.Robot.from_urdf(path)
    fk = PinFK(panda, path)
    rng = np.random.default_rng(8)
    with mikp.viz.LiveViewer(panda, max_faces=4000) as viewer:
        assert viewer.url.startswith("http://")
        for _ in range(100):  # a control loop
            q = rng.uniform(panda.lower, panda.upper)
            viewer.display(q)
        transforms = viewer.transforms(q)
        meshed = {link for link in transforms if "/" not in link}
        assert {"panda_link0", "panda_link7", "panda_hand"} <= meshed
        for link in meshed:
            np.testing.assert_allclose(transforms[link], fk.pose(q, link), atol=1e-9, err_msg=link)


def test_sticks_join_each_link_to_its_parent() -> None:
    nao = mikp.models.nao()  # no visuals: every link is a stick
    with mikp.viz.LiveViewer(nao) as viewer:
        q = nao.postures["stand"]
        base = np.eye(4)
        base[:3, 3] = [0.1, 0.2, 0.3]
        viewer.display(q, base)
        t = viewer.transforms(q, base)
        poses = nao.fk(q, base)
        for link, parent in zip(nao.link_names, nao.link_parents):
            np.testing.assert_allclose(t[f"sticks/{link}/joint"][:3, 3], poses[link][:3, 3])
            if parent is None:
                continue
            rod = t[f"sticks/{link}/rod"]
            a, b = poses[parent][:3, 3], poses[link][:3, 3]
            # the unit cylinder's ends (y = -1/2, +1/2) land on the two origins
            np.testing.assert_allclose(rod @ [0, -0.5, 0, 1], [*a, 1], atol=1e-12)
            np.testing.assert_allclose(rod @ [0, 0.5, 0, 1], [*b, 1], atol=1e-12)


def test_chromium_draws_the_live_scene_and_its_motion(chromium: str, tmp_path: Path) -> None:  # noqa: F811
    panda = mikp.Robot.from_urdf(urdf_path("panda"))
    with mikp.viz.LiveViewer(panda, color=ROBOT_COLOR, max_faces=4000) as viewer:
        page = tmp_path / "live.html"
        viewer.display(panda.neutral())
        page.write_text(viewer.static_html())  # the live scene, as the server holds it now
        neutral = screenshot(chromium, page)
        upright = robot_pixels(neutral)
        q = panda.neutral()
        q[1] = 1.5  # the shoulder forward: the arm leans over
        viewer.display(q)
        page.write_text(viewer.static_html())
        leaning = robot_pixels(screenshot(chromium, page))
    assert upright.sum() > 1500 and leaning.sum() > 1500, (upright.sum(), leaning.sum())
    assert (upright ^ leaning).sum() > 0.2 * upright.sum(), "display moved the drawn robot"
    # obstacles: a crate beside the arm changes what is drawn where it stands (meshcat's
    # background is a blue gradient: compare with the neutral scene above, without it)
    crate_pose = np.eye(4)
    crate_pose[:3, 3] = [0.45, 0.0, 0.25]
    crate = mikp.Obstacle.box([0.25, 0.25, 0.5], crate_pose, name="crate")
    with mikp.viz.LiveViewer(panda, color=ROBOT_COLOR, max_faces=4000, obstacles=crate) as viewer:
        assert viewer.obstacle_nodes == ["obstacles/crate"]
        viewer.display(panda.neutral())
        page.write_text(viewer.static_html())
        with_crate = screenshot(chromium, page)
    changed = np.abs(with_crate - neutral).max(axis=-1) > 0.08  # the same scene and view, but the crate
    assert changed.sum() > 2000, f"the crate changed only {changed.sum()} pixels"
    rows = np.flatnonzero(changed.any(axis=1))
    assert rows[-1] - rows[0] > 60, "the crate's pixels do not span a crate"


def test_without_meshcat_the_error_says_what_to_install(monkeypatch: pytest.MonkeyPatch) -> None:
    import sys

    monkeypatch.setitem(sys.modules, "meshcat", None)
    with pytest.raises(ImportError, match=r"pip install 'mikp\[viz\]'"):
        mikp.viz.LiveViewer(mikp.models.nao())
