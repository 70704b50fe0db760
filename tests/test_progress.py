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


def test_the_cli_shows_a_bar_on_demos_and_plans_after_a_second(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: object) -> None:
    import mikp.__main__ as cli
    from mikp._progress import Bar

    bar = cli._bar("demo", "solve")
    assert isinstance(bar, Bar) and bar.delay == 1.0 and bar.optional  # hidden for work under a second
    shown: list[str] = []
    monkeypatch.setattr(cli, "_bar", lambda desc, unit: shown.append(desc) or Bar(desc, unit))  # no delay
    assert cli.main(["demo", "reach", "--methods", "auto", "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err
    assert shown == ["demo", "plan"] and "demo" in err and "2/2" in err and "1/1" in err


def test_the_delay_counts_from_the_bar_not_from_its_first_call(capsys: pytest.CaptureFixture[str]) -> None:
    """A one-step plan calls its callback once, at the end: its bar must still show when the step
    took longer than the delay."""
    import time

    from mikp._progress import Bar

    slow = Bar("plan", "step", delay=0.05)
    time.sleep(0.1)  # one long step
    slow(1, 1)
    err = capsys.readouterr().err
    assert "plan: 100%" in err and "1/1" in err
    quick = Bar("plan", "step", delay=30.0)
    quick(1, 2)
    quick(2, 2)
    assert capsys.readouterr().err == ""
