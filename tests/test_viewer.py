"""The 3D viewer (mikp.viz): what the figure holds, checked against fresh kinematics, and what a
real browser draws from the exported HTML (headless Chromium, screenshot, robot-coloured pixels).
"""

from __future__ import annotations

import importlib
import re
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import matplotlib.colors as mcolors
import matplotlib.image as mimage
import numpy as np
import pytest
import trimesh

import mikp
import mikp.viz
from conftest import random_configurations, random_rigid, urdf_path
from mikp.viz.viewer import ROBOT_COLOR

FEET = [mikp.Support("l_sole"), mikp.Support("r_sole")]


@pytest.fixture(scope="module")
def nao() -> mikp.Robot:
    return mikp.models.nao()


@pytest.fixture(scope="module")
def panda() -> mikp.Robot:
    return mikp.Robot.from_urdf(urdf_path("panda"))


@pytest.fixture(scope="module")
def sit(nao: mikp.Robot) -> tuple[mikp.Plan, list[mikp.Target]]:
    """The seed's experiment 8.2 as a plan: the hips down and back, both feet planted, stable."""
    q0 = nao.postures["stand"]
    targets = [mikp.Target("torso", nao.link_pose(q0, "torso")[:3, 3] + [-0.09, 0.0, -0.05])]
    plan = nao.plan(q0, [mikp.Step(targets, FEET)], constraints=[mikp.Stability(0.01)])
    assert plan.success
    return plan, targets


def trace(fig: Any, name: str) -> Any:
    """The figure's trace called ``name``."""
    (out,) = [t for t in fig.data if t.name == name]
    return out


def points(t: Any) -> np.ndarray:
    """A trace's (n, 3) points (NaN rows are the gaps between segments)."""
    return np.column_stack([np.asarray(t.x, dtype=float), np.asarray(t.y, dtype=float), np.asarray(t.z, dtype=float)])


def segments(xyz: np.ndarray) -> list[np.ndarray]:
    """The runs of points between NaN gaps."""
    breaks = np.flatnonzero(np.isnan(xyz[:, 0]))
    runs = [run[~np.isnan(run[:, 0])] for run in np.split(xyz, breaks)]
    return [run for run in runs if len(run)]


def expected_sticks(robot: mikp.Robot, q: np.ndarray, base: np.ndarray) -> list[np.ndarray]:
    """The stick figure by fresh FK: the root's origin alone, then each link's parent's origin and
    its own, in ``link_names`` order."""
    origins = {link: pose[:3, 3] for link, pose in robot.fk(q, base).items()}
    return [np.array([origins[p], origins[link]] if p else [origins[link]]) for link, p in zip(robot.link_names, robot.link_parents)]


def assert_same_runs(drawn: list[np.ndarray], expected: list[np.ndarray]) -> None:
    assert [len(r) for r in drawn] == [len(r) for r in expected]
    np.testing.assert_allclose(np.vstack(drawn), np.vstack(expected), atol=1e-6)


def test_stick_figure_joins_each_link_origin_to_its_parents(nao: mikp.Robot) -> None:
    rng = np.random.default_rng(0)
    base = random_rigid(rng)
    for q in random_configurations(nao, 3, rng):
        fig = mikp.viz.figure(nao, q, base_pose=base)
        assert_same_runs(segments(points(trace(fig, "robot"))), expected_sticks(nao, q, base))


def test_support_polygon_gcom_and_targets_are_drawn_where_the_api_puts_them(nao: mikp.Robot) -> None:
    q = nao.postures["stand"]
    goal = nao.link_pose(q, "r_gripper")[:3, 3] + [0.0, 0.0, 0.08]
    fig = mikp.viz.figure(nao, q, supports=FEET, targets=[mikp.Target("r_gripper", goal)])
    sole = nao.link_pose(q, "l_sole")[2, 3]
    polygon = points(trace(fig, "support polygon"))
    np.testing.assert_allclose(polygon[:, :2], nao.support_polygon(q, FEET), atol=1e-6)
    np.testing.assert_allclose(polygon[:, 2], sole, atol=1e-6)
    assert len(trace(fig, "support polygon").i) == len(polygon) - 2  # a triangle fan fills it
    com, gcom = points(trace(fig, "CoM and GCoM"))
    np.testing.assert_allclose(com, nao.com(q), atol=1e-6)
    np.testing.assert_allclose(gcom, [*nao.gcom(q, FEET), sole], atol=1e-6)
    targets = trace(fig, "targets")
    np.testing.assert_allclose(points(targets), [goal], atol=1e-6)
    assert list(targets.text) == ["r_gripper"]


def test_a_plan_becomes_frames_at_its_own_pace(nao: mikp.Robot, sit: tuple[mikp.Plan, list[mikp.Target]]) -> None:
    plan, targets = sit
    fig = mikp.viz.figure(nao, plan, supports=FEET, targets=targets, frames=12)
    assert len(fig.frames) == 12 and len(fig.layout.sliders[0].steps) == 12
    play = fig.layout.updatemenus[0].buttons[0]
    assert play.label == "Play"
    assert play.args[1]["frame"]["duration"] == pytest.approx(1000 * plan.duration / 11)
    qs, bases = plan.dense(12)
    moving = list(fig.frames[0].traces)
    robot = moving.index(list(fig.data).index(trace(fig, "robot")))
    for frame, q, base in zip(fig.frames, qs, bases):
        assert_same_runs(segments(points(frame.data[robot])), expected_sticks(nao, q, base))
    assert "targets" not in {fig.data[i].name for i in moving}  # the goals stay put


def test_configurations_with_base_poses_animate_too(nao: mikp.Robot) -> None:
    rng = np.random.default_rng(1)
    qs = random_configurations(nao, 4, rng)
    bases = np.array([random_rigid(rng) for _ in qs])
    fig = mikp.viz.figure(nao, qs, base_pose=bases)
    assert len(fig.frames) == 4
    for frame, q, base in zip(fig.frames, qs, bases):
        assert_same_runs(segments(points(frame.data[0])), expected_sticks(nao, q, base))


def test_bad_inputs_are_refused(nao: mikp.Robot, sit: tuple[mikp.Plan, list[mikp.Target]]) -> None:
    with pytest.raises(ValueError, match="base_pose"):
        mikp.viz.figure(nao, sit[0], base_pose=np.eye(4))
    with pytest.raises(ValueError, match="frames"):
        mikp.viz.figure(nao, sit[0], frames=1)
    with pytest.raises(ValueError, match="configuration"):
        mikp.viz.figure(nao, np.zeros(nao.dof + 1))
    with pytest.raises(ValueError, match="base_pose"):
        mikp.viz.figure(nao, np.zeros((3, nao.dof)), base_pose=np.eye(4)[None].repeat(2, axis=0))


def test_panda_meshes_ride_on_their_links(panda: mikp.Robot) -> None:
    rng = np.random.default_rng(2)
    q1, q2 = random_configurations(panda, 2, rng)
    base = random_rigid(rng)
    mesh1, mesh2 = (trace(mikp.viz.figure(panda, q, base_pose=base, max_faces=8000), "robot") for q in (q1, q2))
    assert mesh1.type == "mesh3d" and len(mesh1.i) <= 8000 * 1.01
    links = np.array(mesh1.hovertext)
    assert set(links) == {g["link"] for g in panda.geometries("visual")}
    local = []  # each link's vertices back in the link frame, at each configuration
    for q, mesh in ((q1, mesh1), (q2, mesh2)):
        poses = panda.fk(q, base)
        local.append({link: (points(mesh)[links == link] - poses[link][:3, 3]) @ poses[link][:3, :3] for link in set(links)})
    for link, shape in local[0].items():
        assert np.linalg.norm(shape, axis=1).max() < 0.3, link  # the Panda's links are under 0.3 m
        np.testing.assert_allclose(local[1][link], shape, atol=1e-5, err_msg=link)  # rigidly attached


def test_collada_y_up_meshes_are_turned_z_up() -> None:
    """iCub's COLLADA files are Y_UP: each leg segment's mesh must point at the next joint."""
    icub = mikp.Robot.from_urdf(urdf_path("icub"))
    q = icub.neutral()
    fig = mikp.viz.figure(icub, q)
    mesh = trace(fig, "robot")
    links = np.array(mesh.hovertext)
    poses = icub.fk(q)
    for link, child in (("l_upper_leg", "l_lower_leg"), ("l_lower_leg", "l_ankle_1"), ("r_lower_leg", "r_ankle_1")):
        local = (points(mesh)[links == link] - poses[link][:3, 3]) @ poses[link][:3, :3]
        _, _, axes = np.linalg.svd(local - local.mean(axis=0))  # axes[0]: the mesh's long axis
        bone = np.linalg.inv(poses[link])[:3, :] @ poses[child][:, 3]
        assert abs(axes[0] @ bone) / np.linalg.norm(bone) > 0.9, link


def test_visual_files_are_found_like_ros_does_and_a_missing_one_warns_once(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    urdf = tmp_path / "robot" / "arm.urdf"
    urdf.parent.mkdir()
    trimesh.creation.box(extents=[0.1, 0.1, 0.1]).export(urdf.parent / "beside.stl")
    (tmp_path / "share" / "parts" / "meshes").mkdir(parents=True)
    trimesh.creation.icosphere(radius=0.05).export(tmp_path / "share" / "parts" / "meshes" / "ball.stl")
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "share"))
    links = {
        "base": '<cylinder radius="0.05" length="0.2"/>',
        "upper": '<mesh filename="package://parts/meshes/ball.stl" scale="2 2 2"/>',
        "lower": '<mesh filename="beside.stl"/>',
        "hand": '<mesh filename="package://parts/meshes/missing.stl"/>',
    }
    names = list(links)
    urdf.write_text(
        "<robot name='arm'>"
        + "".join(f"<link name='{n}'><visual><geometry>{g}</geometry></visual></link>" for n, g in links.items())
        + "".join(
            f"<joint name='j{k}' type='revolute'><parent link='{a}'/><child link='{b}'/><origin xyz='0 0 0.3'/>"
            "<axis xyz='0 1 0'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint>"
            for k, (a, b) in enumerate(zip(names, names[1:]))
        )
        + "</robot>"
    )
    robot = mikp.Robot.from_urdf(urdf)
    with pytest.warns(UserWarning, match="1 visual.*hand: mesh file 'package://parts/meshes/missing.stl' not found") as caught:
        fig = mikp.viz.figure(robot, robot.neutral())
    assert len(caught) == 1
    mesh = trace(fig, "robot")
    drawn = np.array(mesh.hovertext)
    assert set(drawn) == {"base", "upper", "lower"}
    ball = points(mesh)[drawn == "upper"] - [0.0, 0.0, 0.3]
    np.testing.assert_allclose(np.linalg.norm(ball, axis=1), 0.1, atol=1e-6)  # scaled by 2
    sticks = segments(points(trace(fig, "links without visuals")))
    np.testing.assert_allclose(np.array(sticks), [[[0, 0, 0.6], [0, 0, 0.9]]], atol=1e-6)


def test_without_plotly_the_error_says_what_to_install(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "plotly", None)
    monkeypatch.setitem(sys.modules, "plotly.graph_objects", None)
    for name in ("mikp.viz", "mikp.viz.viewer"):
        monkeypatch.delitem(sys.modules, name)
    with pytest.raises(ImportError, match=r"pip install 'mikp\[viz\]'"):
        importlib.import_module("mikp.viz")


# --- In a real browser ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def chromium() -> str:
    """The Chromium binary; the tests skip only where there is none (``.ci/run`` installs
    Debian's ``chromium``, which needs apt and root)."""
    found = next(filter(None, map(shutil.which, ("chromium", "chromium-browser", "google-chrome"))), None)
    if found is None:
        pytest.skip("no Chromium to render the exported HTML: `apt-get install chromium` (as .ci/run does)")
    return found


def screenshot(chromium: str, html: Path) -> np.ndarray:
    """What headless Chromium (software WebGL) shows of ``html`` in an 800x600 window, as (600,
    800, 3) RGB in [0, 1]."""
    png = html.with_suffix(".png")
    command = [
        chromium,
        "--headless=new",
        "--disable-gpu",
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        "--no-sandbox",
        f"--user-data-dir={html.parent / 'chromium-profile'}",
        "--hide-scrollbars",
        "--window-size=800,600",
        "--virtual-time-budget=10000",
        f"--screenshot={png}",
        html.as_uri(),
    ]
    result = subprocess.run(command, capture_output=True, text=True, timeout=180)
    assert png.is_file(), f"Chromium wrote no screenshot (exit {result.returncode}):\n{result.stderr[-3000:]}"
    return np.asarray(mimage.imread(png), dtype=float)[..., :3]


def robot_pixels(image: np.ndarray) -> np.ndarray:
    """Mask of the pixels in the robot's hue (shading changes brightness, not hue), right of the
    legend (whose robot swatch must not count)."""
    hue, saturation, value = np.moveaxis(np.asarray(mcolors.rgb_to_hsv(image), dtype=float), -1, 0)
    robot_hue = mcolors.rgb_to_hsv(mcolors.to_rgb(ROBOT_COLOR))[0]
    distance = np.abs(hue - robot_hue)
    mask: np.ndarray = (np.minimum(distance, 1.0 - distance) < 0.03) & (saturation > 0.5) & (value > 0.25)
    mask[:, :200] = False
    return mask


def assert_robot_drawn(image: np.ndarray) -> None:
    mask = robot_pixels(image)
    rows = np.flatnonzero(mask.any(axis=1))
    assert mask.sum() > 1500, f"only {mask.sum()} robot-coloured pixels"
    assert rows[-1] - rows[0] > 150, "the robot-coloured pixels do not span a robot's height"


def test_chromium_draws_the_nao_stick_figure_of_a_plan(
    chromium: str, tmp_path: Path, nao: mikp.Robot, sit: tuple[mikp.Plan, list[mikp.Target]]
) -> None:
    html = mikp.viz.export_html(nao, sit[0], tmp_path / "nao.html", supports=FEET, targets=sit[1], frames=20)
    assert "<script src=" not in html.read_text()  # plotly.js is inlined: the file opens offline
    image = screenshot(chromium, html)
    assert_robot_drawn(image)
    hsv = np.asarray(mcolors.rgb_to_hsv(image))
    blue = mcolors.rgb_to_hsv(mcolors.to_rgb("#1c7ed6"))[0]  # the support polygon's colour
    polygon = (np.abs(hsv[..., 0] - blue) < 0.03) & (hsv[..., 1] > 0.3) & (hsv[..., 2] > 0.3)
    assert polygon[:, 200:].sum() > 500, "the support polygon under the feet is visible"


def test_chromium_draws_the_panda_meshes(chromium: str, tmp_path: Path, panda: mikp.Robot) -> None:
    html = mikp.viz.export_html(panda, panda.neutral(), tmp_path / "panda.html", color=ROBOT_COLOR)
    assert_robot_drawn(screenshot(chromium, html))


def test_a_page_without_the_robot_fails_the_check(chromium: str, tmp_path: Path, nao: mikp.Robot) -> None:
    fig = mikp.viz.figure(nao, nao.postures["stand"], supports=FEET)
    trace(fig, "robot").visible = "legendonly"  # axes, polygon, CoM and the legend: no robot
    html = tmp_path / "empty.html"
    fig.write_html(html, include_plotlyjs=True)
    with pytest.raises(AssertionError, match="robot-coloured pixels"):
        assert_robot_drawn(screenshot(chromium, html))


def urdf_material_rgb(urdf: Path) -> dict[str, tuple[float, float, float]]:
    """Each link's visual colour as the URDF file says (links with one coloured visual only),
    read here on its own: the material's rgba, or the rgba of the material of that name."""
    import xml.etree.ElementTree as ET

    root = ET.parse(urdf).getroot()
    named = {}
    for m in root.iter("material"):
        c = m.find("color")
        if c is not None and m.get("name"):
            named[m.get("name")] = tuple(float(v) for v in c.get("rgba", "").split()[:3])
    out = {}
    for link in root.findall("link"):
        visuals = link.findall("visual")
        if len(visuals) != 1 or visuals[0].find("material") is None:
            continue
        m = visuals[0].find("material")
        c = m.find("color")
        rgb = tuple(float(v) for v in c.get("rgba", "").split()[:3]) if c is not None else named.get(m.get("name"))
        if rgb is not None:
            out[str(link.get("name"))] = rgb
    return out


@pytest.fixture(scope="module")
def talos() -> mikp.Robot:
    return mikp.Robot.from_urdf(urdf_path("talos"))


def test_meshes_wear_their_urdf_material_colours(talos: mikp.Robot) -> None:
    fig = mikp.viz.figure(talos, talos.neutral(), max_faces=6000)
    robot = trace(fig, "robot")
    face_link = np.asarray(robot.hovertext)[np.asarray(robot.i)]
    colours = np.array([[float(v) for v in c.removeprefix("rgb(").removesuffix(")").split(",")] for c in robot.facecolor]) / 255
    expected = urdf_material_rgb(urdf_path("talos"))
    checked = 0
    for link, rgb in expected.items():
        faces = face_link == link
        if faces.any():
            np.testing.assert_allclose(colours[faces], np.tile(rgb, (faces.sum(), 1)), atol=1 / 255, err_msg=link)
            checked += 1
    assert checked > 20 and len({tuple(c) for c in np.round(colours, 3)}) >= 2, "several colours, every link its own"
    one = trace(mikp.viz.figure(talos, talos.neutral(), max_faces=6000, color="#ff0000"), "robot")
    assert one.facecolor is None and one.color == "#ff0000"  # color= paints the whole robot


def test_ground_plane_sits_under_the_supports_or_the_robot(nao: mikp.Robot, panda: mikp.Robot) -> None:
    q = nao.postures["stand"]
    fig = mikp.viz.figure(nao, q, supports=FEET)
    ground = trace(fig, "ground")
    sole = min(nao.link_pose(q, f)[2, 3] for f in ("l_sole", "r_sole"))
    assert np.allclose(ground.z, sole - 0.002)  # just under the support polygon, which stays visible
    np.testing.assert_allclose(sorted(set(ground.x)), fig.layout.scene.xaxis.range)
    np.testing.assert_allclose(sorted(set(ground.y)), fig.layout.scene.yaxis.range)
    arm = mikp.viz.figure(panda, panda.neutral())
    lowest = np.nanmin(np.asarray(trace(arm, "robot").z, dtype=float))
    assert np.allclose(trace(arm, "ground").z, lowest - 0.002, atol=1e-6)
    assert "ground" not in [t.name for t in mikp.viz.figure(nao, q, ground=False).data]


def test_link_frames_are_each_links_axes(nao: mikp.Robot) -> None:
    rng = np.random.default_rng(2)
    q, base = random_configurations(nao, 1, rng)[0], random_rigid(rng)
    fig = mikp.viz.figure(nao, q, base_pose=base, link_frames=True)
    poses = nao.fk(q, base)
    for axis, name in enumerate("xyz"):
        runs = segments(points(trace(fig, f"link {name} axes")))
        assert len(runs) == len(poses)
        for run, pose in zip(runs, poses.values()):
            np.testing.assert_allclose(run[0], pose[:3, 3], atol=1e-6)
            direction = (run[1] - run[0]) / np.linalg.norm(run[1] - run[0])
            np.testing.assert_allclose(direction, pose[:3, axis], atol=1e-5)
    assert not [t for t in mikp.viz.figure(nao, q).data if "axes" in str(t.name)]


def hue_pixels(image: np.ndarray, colour: str, tol: float = 0.02) -> np.ndarray:
    """Mask of the saturated pixels of ``colour``'s hue right of the legend (shading changes
    brightness, not hue)."""
    hsv = np.asarray(mcolors.rgb_to_hsv(image), dtype=float)
    d = np.abs(hsv[..., 0] - mcolors.rgb_to_hsv(mcolors.to_rgb(colour))[0])
    mask: np.ndarray = (np.minimum(d, 1.0 - d) < tol) & (hsv[..., 1] > 0.5) & (hsv[..., 2] > 0.3)
    mask[:, :200] = False
    return mask


def test_chromium_draws_the_link_frames(chromium: str, tmp_path: Path, nao: mikp.Robot) -> None:
    """``link_frames=True``: each axis colour appears on the page, over the robot, and nowhere
    without the option (the same scene otherwise). The NAO's axes are 4% of its height long, a
    few pixels each, so the counts are small."""
    q = nao.postures["stand"]
    framed = screenshot(chromium, mikp.viz.export_html(nao, q, tmp_path / "frames.html", link_frames=True))
    plain = screenshot(chromium, mikp.viz.export_html(nao, q, tmp_path / "plain.html"))
    body = robot_pixels(plain)
    rows, cols = np.nonzero(body)
    for axis, colour in zip("xyz", mikp.viz.viewer.AXIS_COLORS):
        drawn, before = hue_pixels(framed, colour), hue_pixels(plain, colour)
        assert drawn.sum() > 60 and before.sum() < 10, (axis, drawn.sum(), before.sum())  # ~100-150 each here
        r, c = np.nonzero(drawn)
        assert rows.min() - 30 <= r.min() and r.max() <= rows.max() + 30, f"the {axis} axes are not on the robot"
        assert cols.min() - 30 <= c.min() and c.max() <= cols.max() + 30, f"the {axis} axes are not on the robot"


def test_view_without_a_browser_warns_with_the_page(nao: mikp.Robot, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    import webbrowser

    opened: list[str] = []
    monkeypatch.setattr(webbrowser, "open", lambda url, *a, **k: False)
    with pytest.warns(UserWarning, match="no browser could be opened; the page is (.+html)") as record:
        mikp.viz.view(nao, nao.postures["stand"], supports=FEET)
    page = Path(str(record[0].message).rsplit(" ", 1)[-1])
    assert page.is_file() and page.stat().st_size > 1_000_000 and "plotly" in page.read_text()[:100_000]
    monkeypatch.setattr(webbrowser, "open", lambda url, *a, **k: opened.append(url) or True)
    mikp.viz.view(nao, nao.postures["stand"], path=tmp_path / "here.html", plotlyjs="cdn")
    assert opened == [(tmp_path / "here.html").as_uri()]
    assert f"opened {tmp_path / 'here.html'}" in capsys.readouterr().err


def test_a_small_page_loads_plotly_from_a_url(chromium: str, tmp_path: Path, nao: mikp.Robot, sit: tuple[mikp.Plan, list[mikp.Target]]) -> None:
    import plotly

    big = mikp.viz.export_html(nao, sit[0], tmp_path / "big.html", supports=FEET, frames=20)
    cdn = mikp.viz.export_html(nao, sit[0], tmp_path / "cdn.html", supports=FEET, frames=20, plotlyjs="cdn")
    assert re.search(r'<script [^>]*src="https://cdn\.plot\.ly/plotly-[\d.]+\.min\.js"', cdn.read_text()) and cdn.stat().st_size < big.stat().st_size / 5
    # a page pointing at a plotly.js file (here a local copy, as a web server or CDN would hold it)
    local = tmp_path / "plotly.min.js"
    shutil.copy(Path(plotly.__file__).parent / "package_data" / "plotly.min.js", local)
    small = mikp.viz.export_html(nao, sit[0], tmp_path / "small.html", supports=FEET, frames=20, plotlyjs="plotly.min.js")
    assert small.stat().st_size < 1_000_000 and re.search(r'<script [^>]*src="plotly\.min\.js"', small.read_text())
    assert_robot_drawn(screenshot(chromium, small))
    with pytest.raises(ValueError, match="plotlyjs"):
        mikp.viz.export_html(nao, nao.neutral(), tmp_path / "x.html", plotlyjs="somewhere")


def colour_pixels(image: np.ndarray, rgb: tuple[float, float, float], tol: float = 0.06) -> int:
    return int((np.abs(image - np.array(rgb)).max(axis=-1) < tol).sum())


def test_chromium_draws_talos_in_its_colours_on_a_ground_plane(chromium: str, tmp_path: Path, talos: mikp.Robot) -> None:
    sole = np.array([[-0.1, -0.05, 0.0], [0.1, -0.05, 0.0], [0.1, 0.05, 0.0], [-0.1, 0.05, 0.0]])  # Talos's foot
    feet = [mikp.Support(link, contacts=sole) for link in ("left_sole_link", "right_sole_link")]
    html = mikp.viz.export_html(talos, talos.neutral(), tmp_path / "talos.html", supports=feet, max_faces=8000)
    image = screenshot(chromium, html)
    assert robot_pixels(image).sum() < 200, "Talos wears its own colours, not the default one"
    shades = np.asarray(mcolors.rgb_to_hsv(image))[..., 2]
    assert (shades[:, 200:] < 0.35).sum() > 1500, "Talos's dark parts are drawn"
    ground = mcolors.to_rgb("#ced4da")
    assert colour_pixels(image, tuple(0.5 * np.array(ground) + 0.5)) + colour_pixels(image, ground) > 2000, "the ground is drawn"


# --- Obstacles and near pairs (issue 13) ---------------------------------------------------------


def pose_at(xyz: list[float], rpy: tuple[float, float, float] = (0.3, -0.2, 0.5)) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    out = np.eye(4)
    out[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()
    out[:3, 3] = xyz
    return out


def test_each_obstacle_kind_is_drawn_as_its_shape_where_it_is(panda: mikp.Robot) -> None:
    corners = np.array([[0, 0, 0], [0.2, 0, 0], [0, 0.2, 0], [0, 0, 0.2], [0.05, 0.05, 0.05]])
    obstacles = [
        mikp.Obstacle.box([0.4, 0.2, 0.1], pose_at([0.6, 0.0, 0.3]), name="box"),
        mikp.Obstacle.sphere(0.1, pose_at([0.0, 0.6, 0.3]), name="sphere"),
        mikp.Obstacle.cylinder(0.05, 0.3, pose_at([-0.6, 0.0, 0.3]), name="cylinder"),
        mikp.Obstacle.capsule(0.05, 0.3, pose_at([0.0, -0.6, 0.3]), name="capsule"),
        mikp.Obstacle.convex(corners, pose_at([0.5, 0.5, 0.5])),
        mikp.Obstacle.half_space([0, 0, 1], -0.05, name="floor"),
    ]
    fig = mikp.viz.figure(panda, panda.neutral(), obstacles=obstacles)
    local = {}
    for o in obstacles[:5]:
        t = trace(fig, o.name or "obstacle 4")  # named as Robot.distances names them
        assert t.type == "mesh3d" and len(t.i) >= 4 and t.color == mikp.viz.viewer.OBSTACLE_COLOR
        local[o.kind] = (points(t) - o.pose[:3, 3]) @ o.pose[:3, :3]  # back in the obstacle frame
    box = np.abs(local["box"])
    np.testing.assert_allclose(box.max(axis=0), [0.2, 0.1, 0.05], atol=1e-6)  # its corners (the page holds float32)
    np.testing.assert_allclose(np.linalg.norm(local["sphere"], axis=1), 0.1, atol=1e-6)
    for kind in ("cylinder", "capsule"):
        radial, axial = np.linalg.norm(local[kind][:, :2], axis=1), local[kind][:, 2]
        assert radial.max() == pytest.approx(0.05, abs=1e-6) and np.abs(axial).max() <= 0.2 + 1e-6
    assert np.abs(local["cylinder"][:, 2]).max() == pytest.approx(0.15, abs=1e-6)
    assert np.abs(local["capsule"][:, 2]).max() == pytest.approx(0.15 + 0.05, rel=1e-3)  # the caps
    tip = local["capsule"][np.abs(local["capsule"][:, 2]) > 0.15]
    np.testing.assert_allclose(np.linalg.norm(tip - [0, 0, 0.15] * np.sign(tip[:, 2:]), axis=1), 0.05, atol=1e-6)
    hull = local["convex"]  # the hull's vertices are corners of the given points; the inner one is not
    assert len(hull) == 4 and all(np.isclose(corners, v, atol=1e-6).all(axis=1).any() for v in hull)
    floor = trace(fig, "floor")
    np.testing.assert_allclose(floor.z, -0.05, atol=1e-6)
    assert max(floor.x) - min(floor.x) == pytest.approx(np.ptp(fig.layout.scene.xaxis.range), rel=1e-5)
    single = mikp.viz.figure(panda, panda.neutral(), obstacles=obstacles[0], ground=False)
    assert [t.name for t in single.data][-1:] == ["box"]


def colliding_panda(panda: mikp.Robot) -> tuple[np.ndarray, mikp.Obstacle]:
    """A Panda configuration and a box around its hand: the hand collides, link0 is far."""
    q = panda.neutral()
    box = mikp.Obstacle.box([0.12, 0.12, 0.12], pose_at(list(panda.link_pose(q, "panda_hand")[:3, 3]), (0, 0, 0)), name="crate")
    return q, box


def face_colours(t: Any) -> dict[str, set[str]]:
    links = np.asarray(t.hovertext)[np.asarray(t.i)]
    out: dict[str, set[str]] = {}
    for link, colour in zip(links, t.facecolor):
        out.setdefault(str(link), set()).add(colour)
    return out


def test_colliding_and_near_pairs_are_highlighted_with_their_witness_segments(panda: mikp.Robot) -> None:
    q, box = colliding_panda(panda)
    near = 0.03
    records = panda.distances(q, obstacles=[box])
    colliding = [d for d in records if d.distance < 0]
    close = [d for d in records if 0 <= d.distance < near]
    assert colliding and any(d.b == "crate" for d in colliding)
    fig = mikp.viz.figure(panda, q, obstacles=[box], near=near)
    for name, expected in (("colliding pairs", colliding), ("near pairs", close)):
        runs = segments(points(trace(fig, name)))
        assert len(runs) == len(expected), name
        for run, d in zip(runs, expected):
            np.testing.assert_allclose(run, [d.point_a, d.point_b], atol=1e-6)
    colours = face_colours(trace(fig, "robot"))
    red = {link for d in colliding for link in (d.a, d.b) if link in colours}
    yellow = {link for d in close for link in (d.a, d.b) if link in colours} - red
    assert "panda_hand" in red
    for link, c in colours.items():
        if link in red:
            assert c == {mikp.viz.viewer.COLLIDING_COLOR}, link
        elif link in yellow:
            assert c == {mikp.viz.viewer.NEAR_COLOR}, link
        else:
            assert not c & {mikp.viz.viewer.COLLIDING_COLOR, mikp.viz.viewer.NEAR_COLOR}, link
    # without near= nothing is measured nor highlighted
    plain = mikp.viz.figure(panda, q, obstacles=[box])
    assert not {"colliding pairs", "near pairs"} & {t.name for t in plain.data}
    with pytest.raises(ValueError, match="near"):
        mikp.viz.figure(panda, q, near=-0.01)


def test_highlights_follow_the_motion_frame_by_frame(panda: mikp.Robot) -> None:
    q, box = colliding_panda(panda)
    away = q.copy()
    away[1] -= 1.2  # the shoulder back: the hand leaves the crate
    assert min(d.distance for d in panda.distances(away, obstacles=box) if d.b == "crate") > 0.05
    fig = mikp.viz.figure(panda, np.array([q, away]), obstacles=box, near=0.01)
    robot = [t.name for t in fig.data].index("robot")
    hit, free = (face_colours(dict_trace(frame.data[robot], fig.data[robot])) for frame in fig.frames)
    assert mikp.viz.viewer.COLLIDING_COLOR in hit["panda_hand"]
    assert mikp.viz.viewer.COLLIDING_COLOR not in free["panda_hand"]


def dict_trace(frame_trace: Any, base: Any) -> Any:
    """A frame's trace with the figure's constant attributes (hovertext, faces)."""
    from types import SimpleNamespace

    return SimpleNamespace(hovertext=base.hovertext, i=base.i, facecolor=frame_trace.facecolor)


def test_a_stick_figure_colours_its_highlighted_segments(tmp_path: Path) -> None:
    urdf = tmp_path / "two.urdf"  # two balls on sticks, no visuals: a stick figure
    ball = "<collision><geometry><sphere radius='0.05'/></geometry></collision>"
    urdf.write_text(
        f"<robot name='two'><link name='base'/><link name='a'>{ball}</link><link name='b'>{ball}</link>"
        "<joint name='ja' type='prismatic'><parent link='base'/><child link='a'/><origin xyz='0 0 0.5'/><axis xyz='1 0 0'/>"
        "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>"
        "<joint name='jb' type='fixed'><parent link='base'/><child link='b'/><origin xyz='0.5 0 0.5'/></joint></robot>"
    )
    robot = mikp.Robot.from_urdf(urdf)
    assert robot.collision_pairs == [("a", "b")]
    # the segments: base alone, base -> a, base -> b (each ended by a gap); a's ball reaches into b's
    stick = trace(mikp.viz.figure(robot, [0.45], near=0.0), "robot")
    assert list(stick.hovertext) == ["base", "", "base", "a", "", "base", "b", ""]
    assert list(stick.line.color) == [0, 0, 2, 2, 2, 2, 2, 2]  # 2: the colliding colour on the scale
    assert stick.line.colorscale[-1][1] == mikp.viz.viewer.COLLIDING_COLOR
    assert stick.marker.color[3] == mikp.viz.viewer.COLLIDING_COLOR and stick.marker.color[0] == ROBOT_COLOR
    near = trace(mikp.viz.figure(robot, [0.35], near=0.1), "robot")  # 5 cm apart: near, not colliding
    assert list(near.line.color) == [0, 0, 1, 1, 1, 1, 1, 1] and near.marker.color[3] == mikp.viz.viewer.NEAR_COLOR
    apart = trace(mikp.viz.figure(robot, [0.0], near=0.1), "robot")
    assert set(apart.line.color) == {0}


def test_chromium_draws_the_obstacle_and_the_collision(chromium: str, tmp_path: Path, panda: mikp.Robot) -> None:
    q, box = colliding_panda(panda)
    shown = screenshot(chromium, mikp.viz.export_html(panda, q, tmp_path / "hit.html", obstacles=box, near=0.0, ground=False))
    plain = screenshot(chromium, mikp.viz.export_html(panda, q, tmp_path / "plain.html", obstacles=box, ground=False))
    crimson = mcolors.to_rgb(mikp.viz.viewer.COLLIDING_COLOR)
    hue = lambda image: np.asarray(mcolors.rgb_to_hsv(image))[..., 0]  # noqa: E731
    target = mcolors.rgb_to_hsv(crimson)[0]
    def crimson_pixels(image: np.ndarray) -> int:
        d = np.abs(hue(image) - target)
        hsv = np.asarray(mcolors.rgb_to_hsv(image))
        return int(((np.minimum(d, 1 - d) < 0.02) & (hsv[..., 1] > 0.5) & (hsv[..., 2] > 0.25))[:, 200:].sum())
    assert crimson_pixels(shown) > 300, "the colliding links are drawn in the collision colour"
    assert crimson_pixels(plain) < 30, "without near= nothing is highlighted"
    grey = mcolors.rgb_to_hsv(mcolors.to_rgb(mikp.viz.viewer.OBSTACLE_COLOR))
    hsv = np.asarray(mcolors.rgb_to_hsv(plain))
    bluish_grey = (np.abs(hsv[..., 0] - grey[0]) < 0.05) & (hsv[..., 1] > 0.08) & (hsv[..., 1] < 0.45)
    assert bluish_grey[:, 200:].sum() > 300, "the obstacle is drawn"


def test_chromium_shows_each_axis_title_whole(chromium: str, tmp_path: Path, nao: mikp.Robot) -> None:
    """Each axis title, in a colour of its own, is drawn inside the window and away from its
    edges (a clipped title would touch an edge or be missing), with the animation's slider."""
    qs = np.array([nao.postures["stand"], nao.neutral()])
    fig = mikp.viz.figure(nao, qs)
    colours = {"x": "#0000ff", "y": "#00b000", "z": "#ff00ff"}  # hues the robot and the ground do not use
    for axis, colour in colours.items():
        fig.layout.scene[f"{axis}axis"].title.font.color = colour
    html = tmp_path / "axes.html"
    fig.write_html(html, include_plotlyjs=True)
    hsv = np.asarray(mcolors.rgb_to_hsv(screenshot(chromium, html)))
    for axis, colour in colours.items():
        d = np.abs(hsv[..., 0] - mcolors.rgb_to_hsv(mcolors.to_rgb(colour))[0])
        mask = (np.minimum(d, 1 - d) < 0.04) & (hsv[..., 1] > 0.4) & (hsv[..., 2] > 0.3)
        rows, cols = np.nonzero(mask)
        assert len(rows) > 40, f"the {axis} axis title is not drawn ({len(rows)} pixels)"
        assert rows.min() > 3 and cols.min() > 3 and rows.max() < hsv.shape[0] - 4 and cols.max() < hsv.shape[1] - 4, (
            f"the {axis} axis title touches the window's edge: rows {rows.min()}-{rows.max()}, columns {cols.min()}-{cols.max()}"
        )
        assert rows.max() - rows.min() < 80 and cols.max() - cols.min() < 80, f"{axis}: one title, not scattered pixels"
