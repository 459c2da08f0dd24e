"""Regression (issue 35): a goal doubted, not thought moved, is searched for first where the
signal came from; and an imagined area never goes below nothing.

Doubted: every goal scene failed at look-alikes (views that also come without the goal), so
the agent believes the goal is where it was. The search used to tour every place not visited
since, as after a move; it now heads first for the (place, action) pairs that brought the
signal (the place graph's virtual goal place), then searches as before (engine/agent/life.py
``_search``, ``AgentConfig.doubt_edges``). MiniGrid Empty-8x8 seed 3, trials 5-15: 344
actions a trial without it, 126 with it. Measured without the entries of engine/agent/history.py
(``AgentConfig(history=False)``), which find Empty-8x8's goal there before any search, and
with random exploration before the first goal (``explore_frontier=False``), the life as traced.

The planner's imagination could shrink an area past zero, and the distance to the goal took
the logarithm of it: a ValueError on MiniGrid Empty-8x8 seed 76, trial 8.
"""

from __future__ import annotations

import math
import statistics

import pytest

from engine.agent import Agent, AgentConfig
from engine.agent.planner import _apply


def _late_mean(doubt_edges: bool) -> float:
    from worlds.gym import minigrid_world

    world = minigrid_world("MiniGrid-Empty-8x8-v0")
    agent = Agent(world, config=AgentConfig(seed=3, doubt_edges=doubt_edges, history=False,
                                              explore_frontier=False))
    return statistics.mean(t.actions for t in agent.run_trials(15)[4:])


def test_a_doubted_goal_is_searched_for_first_where_the_signal_came():
    pytest.importorskip("minigrid", reason="the minigrid extra")
    with_edges, without = _late_mean(True), _late_mean(False)
    assert with_edges < 200, with_edges
    assert without > 300, without  # the lever is what makes the difference here


def test_an_imagined_area_shrinks_to_nothing_not_below():
    assert _apply("size", 10.0, -5.0) == 0.0
    assert _apply("size", 100.0, math.log(2.0)) == pytest.approx(250.0)  # (100 + 50) * 2 - 50
    assert _apply("x", 10.0, -15.0) == -5.0  # a position may go anywhere


def test_minigrid_empty_8x8_seed_76_plans_through_trial_8():
    pytest.importorskip("minigrid", reason="the minigrid extra")
    from worlds.gym import minigrid_world

    agent = Agent(minigrid_world("MiniGrid-Empty-8x8-v0"), config=AgentConfig(seed=76))
    assert len(agent.run_trials(8)) == 8  # before the fix: ValueError (math domain error)
