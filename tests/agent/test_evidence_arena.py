"""The paper's water maze (E5) in the built-in arena: what holds, seed by seed (slow).

    python -m pytest -m slow tests/agent/test_evidence_arena.py

The issue's E5 target, trials 5-9 within twice the oracle's actions, is NOT met
in the arena (docs/agent.md, "The arena", gives every figure); these tests
state only the parts of the claim that do hold, so that a change that breaks
them shows: trial 1 finds the platform by exploration alone, the agent records
goal scenes there and plans (homes) towards the goal afterwards, it reaches the
platform in most trials, and trials 5-9 take fewer actions than trial 1.
"""

from __future__ import annotations

import pytest

from .protocols import trials

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_e5_in_the_arena_trial_1_explores_then_goal_scenes_are_tracked(seed):
    run = trials(None, seed)
    first = run.trials[0]
    # trial 1: nothing to plan towards, the platform is found by exploration
    assert first.reached and run.planned_in(1) == 0, run.actions
    assert run.kinds(trial=1)["goal-added"] >= 1
    # afterwards the agent plans towards the goal scenes it recorded
    for t in range(2, 10):
        assert run.planned_in(t) > 0, (t, run.actions)
    assert sum(1 for t in run.trials if t.reached) >= 8, run.actions
    # it heads for where the signal came (homing), and the late trials are shorter than the first
    assert any(r["kind"] == "action" and r["via"] == "home" for r in run.log)
    late = run.trials[4:9]
    assert sum(t.actions for t in late) / len(late) < first.actions, run.actions
