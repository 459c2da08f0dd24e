"""benchmarks/water_maze.py's ``--variants``: a ``learner`` object sets fields of the agent's own
learner (engine.agent.life.learner_config_for), checked like ``agent`` and ``plan``."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from benchmarks.common import variants
from engine.replication import water

GRID = Path(__file__).resolve().parents[2] / "examples" / "worlds" / "grid_maze.sbl"


def test_a_learner_variant_is_checked_like_the_agents():
    got = variants('{"base": {}, "n6": {"learner": {"fail_limit": 6, "max_causes": 2}}}')
    assert got["n6"] == {"learner": {"fail_limit": 6, "max_causes": 2}}
    for bad, says in (('{"x": {"learner": {"nope": 1}}}', "no setting named 'nope'"),
                      ('{"x": {"learner": {"fail_limit": "6"}}}', "fail_limit must be like 3"),
                      ('{"x": {"learner": {"max_causes": 1.5}}}', "max_causes")):
        with pytest.raises(argparse.ArgumentTypeError, match=says):
            variants(bad)


def test_run_one_gives_the_learner_fields_over_the_agents_own(monkeypatch):
    import engine.learner as learner_module  # run_one imports Learner from here when it runs

    made = []

    class Spy(learner_module.Learner):
        def __init__(self, config=None):
            made.append(config)
            super().__init__(config)

    monkeypatch.setattr(learner_module, "Learner", Spy)
    run = water.run_one(str(GRID), 1, {"learner": {"fail_limit": 7}}, trials=1)
    assert len(run["actions"]) == 1
    assert made and made[0].fail_limit == 7
    # the agent's own fields stay (one pair per surprise, exact comparisons in a scripted world)
    assert made[0].max_causes == 1 and made[0].tolerances["x"] == 0


def test_an_optional_number_setting_takes_a_number_or_null():
    """PlanConfig's width and height are ``float | None`` (None: scale by what the world
    declares): a variant may set them to a number or back to null, not to a string."""
    got = variants('{"a": {"plan": {"width": 160, "height": 120.0}}, "b": {"plan": {"width": null}}}')
    assert got["a"] == {"plan": {"width": 160, "height": 120.0}}
    assert got["b"] == {"plan": {"width": None}}
    with pytest.raises(argparse.ArgumentTypeError, match="width"):
        variants('{"x": {"plan": {"width": "160"}}}')


def test_a_setting_whose_default_is_none_for_auto_takes_true_false_or_null():
    from benchmarks.common import agent_settings

    for value in ("true", "false", "null"):
        assert variants(f'{{"x": {{"agent": {{"explore_frontier": {value}}}}}}}')["x"]["agent"] == {
            "explore_frontier": {"true": True, "false": False, "null": None}[value]}
    assert agent_settings('{"explore_frontier": false}') == {"explore_frontier": False}
    with pytest.raises(argparse.ArgumentTypeError, match="explore_frontier must be true, false or null"):
        variants('{"x": {"agent": {"explore_frontier": 1}}}')
