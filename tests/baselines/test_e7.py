"""E7 (engine/replication/e7.py): the tasks, one run, and the summary's verdicts."""

from __future__ import annotations

import pytest

from engine.replication import EXPERIMENTS, e7, experiment


def test_e7_is_registered_with_the_experiment_interface():
    assert EXPERIMENTS["e7"] == "engine.replication.e7" and experiment("e7") is e7
    for name in ("NAME", "TITLE", "PUBLISHED", "tasks", "run_task", "summarise"):
        assert hasattr(e7, name)


def test_the_tasks_cover_every_world_and_agent_and_label_the_privileged_one():
    tasks = e7.tasks([1, 2], quick=False)
    worlds = {t["world"] for t in tasks}
    assert worlds == set(e7.WORLDS) and all(t["trials"] == 30 for t in tasks)
    arena = {t["agent"] for t in tasks if t["world"] == "water maze"}
    assert arena == set(e7.AGENTS)  # the arena offers no true state
    assert {t["agent"] for t in tasks if t["world"] == "grid maze"} == set(e7.AGENTS) | {e7.PRIVILEGED}
    assert {t["world"] for t in e7.tasks([1], quick=True)} == set(e7.QUICK_WORLDS)


@pytest.fixture(scope="module")
def rows():
    out = []
    for world in ("grid maze", "grid maze, moved"):
        for agent in e7.AGENTS:
            out.append(e7.run_task({"seed": 1, "world": world, "agent": agent, "trials": 6}))
    return out


def test_a_run_gives_a_row_of_plain_values(rows):
    r = rows[0]
    assert r["agent"] == "sbl" and len(r["actions"]) == 6 and all(o >= 0 for o in r["oracle"])
    assert all(isinstance(v, (int, float, str, list)) for v in r.values())


def test_the_summary_judges_each_world_from_the_runs(rows):
    summary = e7.summarise(rows, quick=True)
    grid = summary.data["worlds"]["grid maze"]
    assert set(grid) == set(e7.AGENTS)
    assert grid["sbl"]["late_mean"] == pytest.approx(sum(rows[0]["actions"][4:]) / 2)
    moved = summary.data["worlds"]["grid maze, moved"]
    assert moved["sbl"]["after_move_mean"] is not None and grid["sbl"]["after_move_mean"] is None
    assert [c.quantity.split(":")[0] for c in summary.claims] == ["grid maze", "grid maze, moved"]
    assert summary.figure.startswith(b"\x89PNG")


@pytest.mark.slow
def test_the_quick_run_docs_report_holds_in_every_world(tmp_path):
    """``sbl experiment e7 --quick --serial --seeds 1-3`` holds in its three worlds, as the full
    run does in them (docs/experiments.md, E7)."""
    from engine.replication.harness import run_experiment

    r = run_experiment(e7, [1, 2, 3], quick=True, out=tmp_path)
    verdicts = {c.quantity: c.verdict for c in r.summary.claims if c.verdict}
    assert set(verdicts) == {"grid maze: trials 5-15", "grid maze, moved: trials after a move (4-9)",
                             "MiniGrid Empty-6x6: trials 5-15"}
    assert set(verdicts.values()) == {"holds"}
