"""``progress=`` of ``solve_batch`` and ``plan``: a tqdm bar with ``True``, a callable's calls
otherwise; the answers do not change."""

from __future__ import annotations

import numpy as np
import pytest

import mikp
from mikp import demos


def goals(nao: mikp.Robot, n: int) -> list[list[mikp.Target]]:
    hand = nao.link_pose(nao.postures["stand"], "r_gripper")[:3, 3]
    return [[mikp.Target("r_gripper", hand + [0.0, 0.0, 0.002 * k])] for k in range(n)]


def test_solve_batch_reports_a_growing_count_ending_at_the_total(nao: mikp.Robot) -> None:
    lists = goals(nao, 300)
    calls: list[tuple[int, int]] = []
    sols = nao.solve_batch(lists, supports=["l_sole", "r_sole"], q0=nao.postures["stand"], restarts=3, progress=lambda d, t: calls.append((d, t)))
    assert calls and calls[-1] == (300, 300) and all(t == 300 for _, t in calls)
    done = [d for d, _ in calls]
    assert done == sorted(set(done)), "each call a new, larger count"
    plain = nao.solve_batch(lists, supports=["l_sole", "r_sole"], q0=nao.postures["stand"], restarts=3)
    assert all(np.array_equal(a.q, b.q) for a, b in zip(sols, plain))


def test_progress_true_draws_a_tqdm_bar_on_stderr(nao: mikp.Robot, capsys: pytest.CaptureFixture[str]) -> None:
    nao.solve_batch(goals(nao, 20), supports=["l_sole", "r_sole"], q0=nao.postures["stand"], progress=True)
    err = capsys.readouterr().err
    assert "solve_batch" in err and "20/20" in err
    demo = demos.stand_to_sit(nao)
    plan = nao.plan(demo.q0, [mikp.Step(demo.targets, demo.supports)] * 2, constraints=[mikp.Stability(0.01)], progress=True)
    err = capsys.readouterr().err
    assert plan.success and "plan" in err and "2/2" in err


def test_a_failing_callback_stops_the_batch_and_bad_values_are_refused(nao: mikp.Robot) -> None:
    def fail(done: int, total: int) -> None:
        raise RuntimeError(f"stop at {done}")

    with pytest.raises(RuntimeError, match="stop at"):
        nao.solve_batch(goals(nao, 200), supports=["l_sole", "r_sole"], q0=nao.postures["stand"], restarts=3, progress=fail)
    with pytest.raises(TypeError, match="progress must be"):
        nao.solve_batch(goals(nao, 2), progress="yes")
    with pytest.raises(TypeError, match="progress must be"):
        nao.plan(nao.neutral(), [], progress=3)


def test_the_cli_progress_modes(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: object) -> None:
    import mikp.__main__ as cli
    from mikp._progress import Bar

    auto, always = cli._bar("demo", "solve", "auto"), cli._bar("demo", "solve", "always")
    assert isinstance(auto, Bar) and auto.delay == 1.0 and auto.optional  # hidden for work under a second
    assert isinstance(always, Bar) and always.delay == 0.0 and cli._bar("demo", "solve", "never") is None
    shown: list[str] = []
    made = cli._bar
    monkeypatch.setattr(cli, "_bar", lambda desc, unit, mode: shown.append(f"{desc} {mode}") or made(desc, unit, mode))
    assert cli.main(["demo", "reach", "--methods", "auto", "--out", str(tmp_path), "--progress", "always"]) == 0
    err = capsys.readouterr().err
    assert shown == ["demo always", "plan always"] and "demo" in err and "2/2" in err and "1/1" in err


@pytest.mark.parametrize(("age", "shown"), [(0.0, False), (0.9, False), (1.1, True), (30.0, True)])
def test_a_delayed_bar_counts_its_delay_from_when_it_is_made(
    age: float, shown: bool, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    # the CLI's `--progress auto` bar: work that ends within its delay of the bar's making shows
    # nothing, work that ends later shows the full bar even when its first report is its last
    # (a one-step plan); the bar's clock is set by hand, so no timing of this machine is involved
    from mikp._progress import Bar

    bar = Bar("plan", "step", delay=1.0)
    made = bar._made
    monkeypatch.setattr("mikp._progress.time.monotonic", lambda: made + age)
    bar(1, 1)
    err = capsys.readouterr().err
    assert ("plan: 100%" in err and "1/1" in err) == shown, err
