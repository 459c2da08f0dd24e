"""Regression (issue 35): a search for a goal thought moved does not go round between two
places for ever.

On MiniGrid's Empty-8x8 (seed 3) the search's way from one of two look-alike places led to
the other and back: 596 searched ``left``/``right`` in alternation, whole trials given up.
The agent now counts searched actions that reach no place unvisited since the "moved"
(``AgentConfig.search_patience``) and breaks such a run with one exploratory action, logged
as an oscillation of pattern ``search`` (engine/agent/life.py).
"""

from __future__ import annotations

import pytest

from engine.agent import Agent, AgentConfig
from worlds import load_world


def _longest_alternation(log: list[dict]) -> int:
    """The longest run of searched actions, each the one two before and not the one before."""
    acts = [e for e in log if e["kind"] == "action"]
    best = run = 0
    for i in range(2, len(acts)):
        a, b, c = acts[i - 2], acts[i - 1], acts[i]
        if b["via"] == c["via"] == "search" and c["action"] == a["action"] != b["action"]:
            run += 1
            best = max(best, run)
        else:
            run = 0
    return best


def test_searched_actions_that_reach_no_new_place_are_broken_by_one_exploratory_action():
    world = load_world("examples/worlds/grid_maze.sbl")
    log: list[dict] = []
    agent = Agent(world, config=AgentConfig(seed=1, search_patience=3), log=log.append)
    agent.start(1)
    agent._searched = {0}
    assert [agent._search_stuck() for _ in range(4)] == [False, False, False, True]
    assert [e["pattern"] for e in log if e["kind"] == "oscillation"] == ["search"]
    agent._searched.add(1)  # a place not visited since: progress, the count starts again
    assert [agent._search_stuck() for _ in range(3)] == [False, False, False]
    with pytest.raises(ValueError, match="search_patience"):
        AgentConfig(search_patience=-1)
    off = Agent(world, config=AgentConfig(seed=1, search_patience=0))
    off.start(1)
    assert not any(off._search_stuck() for _ in range(50))


def test_minigrid_empty_8x8_search_does_not_alternate_between_two_places():
    pytest.importorskip("minigrid", reason="the minigrid extra")
    from worlds.gym import minigrid_world

    world = minigrid_world("MiniGrid-Empty-8x8-v0")
    log: list[dict] = []
    # the life as traced, before a doubted goal was searched for where the signal came
    # (doubt_edges, tests/agent/test_doubted_search.py), which changes this life's course
    agent = Agent(world, config=AgentConfig(seed=3, doubt_edges=False, history=False), log=log.append)
    trials = agent.run_trials(6)
    # without the guard (search_patience=0) this life holds 596 alternating searched actions
    # and gives up trials 3, 5 and 6 at 600 actions
    assert _longest_alternation(log) < 24  # twice the default search_patience
    assert any(e["kind"] == "oscillation" and e.get("pattern") == "search" for e in log)
    assert sum(t.reached for t in trials) >= 5
