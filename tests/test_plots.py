"""``mikp.viz`` matplotlib figures: what they draw is what fresh kinematics, the support polygon
and the solver history say."""

from __future__ import annotations

import matplotlib.colors
import numpy as np
import pytest

import mikp
import mikp.viz
from mikp import demos

FEET = [mikp.Support("l_sole"), mikp.Support("r_sole")]


def test_posture_draws_fk_bones_hull_com_and_targets(nao: mikp.Robot) -> None:
    demo = demos.stand_to_sit(nao)
    base = np.eye(4)
    base[:3, 3] = [0.1, -0.2, 0.3]
    q = demo.q0
    fig = mikp.viz.posture(nao, q, base_pose=base, supports=FEET, targets=demo.targets)
    poses = nao.fk(q, base_pose=base)
    bones = {
        (tuple(np.round(poses[p][:3, 3], 9)), tuple(np.round(poses[c][:3, 3], 9)))
        for c, p in zip(nao.link_names, nao.link_parents)
        if p is not None and np.linalg.norm(poses[c][:3, 3] - poses[p][:3, 3]) > 1e-9
    }
    hull = nao.support_polygon(q, FEET, base_pose=base)
    com = nao.com(q, base_pose=base)
    for ax, (_, i, j) in zip(fig.axes, mikp.viz.plots.PLANES):
        segments = {
            (tuple(np.round(line.get_xdata(), 9)), tuple(np.round(line.get_ydata(), 9)))
            for line in ax.get_lines()
            if line.get_color() == "tab:blue" and len(line.get_xdata()) == 2
        }
        assert segments == {((a[i], b[i]), (a[j], b[j])) for a, b in bones}
        markers = {line.get_label(): (line.get_xdata(), line.get_ydata()) for line in ax.get_lines()}
        np.testing.assert_allclose(np.ravel(markers["CoM"]), [com[i], com[j]])
        goal = demo.targets[0].goal[:3, 3]
        np.testing.assert_allclose(np.ravel(markers["target torso"]), [goal[i], goal[j]])
    top = fig.axes[0]
    np.testing.assert_allclose(np.ravel(next(l for l in top.get_lines() if l.get_label() == "GCoM").get_xydata()), nao.gcom(q, FEET, base_pose=base))
    drawn = top.patches[0].get_xy()[:-1]  # the closed fill
    np.testing.assert_allclose(drawn[: len(hull)], hull)


def test_convergence_plots_each_history(nao: mikp.Robot) -> None:
    demo = demos.raise_hand(nao)
    sols = {m: nao.solve(demo.targets, supports=demo.supports, q0=demo.q0, method=m) for m in ("basic", "damped", "hierarchical")}  # type: ignore[arg-type]
    fig = mikp.viz.convergence(sols)
    for ax, col in zip(fig.axes, (0, 1)):
        lines = {line.get_label(): line for line in ax.get_lines()}
        assert set(lines) == set(sols)
        for name, sol in sols.items():
            np.testing.assert_allclose(lines[name].get_ydata(), np.maximum(sol.history[:, col], 1e-17))
            assert len(lines[name].get_xdata()) == sol.iterations == len(sol.history)


def test_gcom_path_of_a_plan_follows_the_recomputed_gcom(nao: mikp.Robot) -> None:
    demo = demos.stand_to_sit(nao)
    plan = nao.plan(demo.q0, [mikp.Step(demo.targets, demo.supports)], constraints=[mikp.Stability(demo.margin)])
    assert plan.success
    fig = mikp.viz.gcom_path(nao, plan, FEET, samples=50)
    track = next(l for l in fig.axes[0].get_lines() if l.get_label() == "GCoM").get_xydata()
    qs, bases = plan.dense(50)
    expected = np.array([nao.gcom(q, FEET, base_pose=b) for q, b in zip(qs, bases)])
    np.testing.assert_allclose(track, expected, atol=1e-12)
    # Stable along the whole plan: every drawn point is inside the drawn hull by the margin.
    assert min(nao.stability_margin(q, FEET, base_pose=b) for q, b in zip(qs, bases)) >= demo.margin - 1e-6
    with pytest.raises(ValueError, match="one pose per configuration"):
        mikp.viz.gcom_path(nao, qs, FEET, base_poses=bases[:3])


def test_plan_metrics_draws_the_given_values() -> None:
    metrics = {"linear": [{"L": 0.3, "E": 2.0, "accuracy": 0.01}, {"L": 0.25, "E": 1.5, "accuracy": 0.0}]}
    fig = mikp.viz.plan_metrics([1, 3], metrics)
    for ax, (key, _) in zip(fig.axes, mikp.viz.plots.METRICS):
        (line,) = ax.get_lines()
        np.testing.assert_allclose(line.get_xydata(), [[1, metrics["linear"][0][key]], [3, metrics["linear"][1][key]]])
    with pytest.raises(ValueError, match="2 entries for 3"):
        mikp.viz.plan_metrics([1, 2, 3], metrics)


def test_convergence_uses_log_iterations_an_outside_legend_and_distinct_neighbours(nao: mikp.Robot) -> None:
    demo = demos.raise_hand(nao)
    methods = demos.method_order()
    sols = {m: nao.solve(demo.targets, supports=demo.supports, q0=demo.q0, method=m, max_iter=demos.iterations_for(m)) for m in methods}  # type: ignore[arg-type]
    fig = mikp.viz.convergence(sols)
    fig.draw_without_rendering()
    for ax in fig.axes:
        assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
        assert ax.get_legend() is None  # the one legend is the figure's, outside the panels
    (legend,) = fig.legends
    assert [t.get_text() for t in legend.get_texts()] == [m for m in methods if len(sols[m].history)]
    box = legend.get_window_extent()
    for ax in fig.axes:
        assert not box.overlaps(ax.get_window_extent()), "the legend covers no curve"
    lines = [line for line in fig.axes[0].get_lines()]
    colours = [np.array(matplotlib.colors.to_rgb(line.get_color())) for line in lines]
    assert all(np.linalg.norm(a - b) > 0.25 for a, b in zip(colours, colours[1:])), "neighbouring methods differ"
    styles = {(tuple(c), line.get_marker()) for c, line in zip(colours, lines)}
    assert len(styles) == len(lines)


def test_plan_metrics_ticks_are_integers_without_offsets() -> None:
    counts = [0, 1, 2, 3, 4, 5, 6, 7, 8]
    flat = 1.163622684e-1
    rows = [{"L": flat + 1e-13 * k, "E": 1.0 + 1e-14 * k, "accuracy": 1e-7 * k} for k in counts]
    fig = mikp.viz.plan_metrics(counts, {"linear": rows})
    fig.draw_without_rendering()
    for ax in fig.axes:
        ticks = [t for t in ax.get_xticks() if ax.get_xlim()[0] <= t <= ax.get_xlim()[1]]
        assert ticks and all(float(t).is_integer() for t in ticks)
        assert ax.yaxis.get_major_formatter().get_offset() == ""
        assert ax.xaxis.get_major_formatter().get_offset() == ""
    low, high = fig.axes[0].get_ylim()
    assert low < flat < high and high - low >= 0.01 * flat * 0.99  # the flat metric shows its value
    labels = [t.get_text() for t in fig.axes[0].get_yticklabels()]
    assert any(label.startswith("0.11") for label in labels), labels


def test_plots_take_link_names_as_supports(nao: mikp.Robot) -> None:
    q = nao.postures["stand"]
    by_name = mikp.viz.posture(nao, q, supports=["l_sole", "r_sole"])
    np.testing.assert_allclose(by_name.axes[0].patches[0].get_xy()[:-1][: len(nao.support_polygon(q, FEET))], nao.support_polygon(q, FEET))
    track = mikp.viz.gcom_path(nao, np.array([q, q]), ["l_sole", "r_sole"])
    np.testing.assert_allclose(track.axes[0].get_lines()[0].get_xydata()[0], nao.gcom(q, FEET))


def test_joint_trajectory_draws_the_sampled_motion_and_its_limits(nao: mikp.Robot) -> None:
    demo = demos.raise_hand(nao)
    plan = nao.plan(demo.q0, [mikp.Step(demo.targets, demo.supports)], constraints=[mikp.Stability(demo.margin)])
    fig = mikp.viz.joint_trajectory(nao, plan, joints=["RShoulderPitch", "RElbowRoll"], dt=0.01)
    t, q, qd, qdd, _ = plan.at_rate(0.01)
    j = nao.joint_names.index("RElbowRoll")
    for ax, values, limit in zip(fig.axes, (q, qd, qdd), (nao.upper[j], plan.velocity_limits[j], plan.acceleration_limits[j])):
        line = next(l for l in ax.get_lines() if l.get_label() == "RElbowRoll")
        np.testing.assert_allclose(line.get_xydata(), np.column_stack([t, values[:, j]]))
        levels = [l.get_ydata()[0] for l in ax.get_lines() if l.get_linestyle() == "--"]
        assert any(np.isclose(level, limit) for level in levels)
    with pytest.raises(ValueError, match="unknown joints"):
        mikp.viz.joint_trajectory(nao, plan, joints=["nope"])


def test_support_regions_draws_the_projected_hull_and_the_friction_region() -> None:
    """Two floor contacts and a hand on a wall: the figure fills the projected hull and the
    friction region with the vertices ``support_region`` gives for each model, and marks the
    GCoM where ``gcom`` puts it; with the wall the two regions differ."""
    body = mikp.Robot.from_urdf_string(
        '<robot name="one"><link name="body"><inertial><origin xyz="0.1 0 0.8"/><mass value="1"/>'
        '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>'
    )
    q = np.zeros(0)
    supports = [
        mikp.Support("body", contacts=[[0.0, 0.1, 0.0], [0.0, -0.1, 0.0], [0.1, 0.1, 0.0], [0.1, -0.1, 0.0]], mu=0.8),
        mikp.Support("body", contacts=[[0.5, 0.0, 1.0]], normals=[-1.0, 0.0, 0.0], mu=0.8),
    ]
    fig = mikp.viz.support_regions(body, q, supports, mu=0.8)
    ax = fig.axes[0]
    drawn = {p.get_label(): p.get_path().vertices[:-1] for p in ax.patches}
    projected = body.support_region(q, supports)
    friction = body.support_region(q, supports, model="friction", mu=0.8)
    assert set(drawn) == {"projected hull", "friction region"}
    np.testing.assert_allclose(drawn["projected hull"][: len(projected)], projected, atol=1e-12)
    np.testing.assert_allclose(drawn["friction region"][: len(friction)], friction, atol=1e-12)
    assert len(projected) != len(friction) or not np.allclose(projected, friction, atol=1e-3)
    (marker,) = [line for line in ax.lines if line.get_label() == "GCoM"]
    np.testing.assert_allclose(np.ravel(marker.get_xydata()), body.gcom(q, supports), atol=1e-12)
