"""Searching for a goal thought moved, the actions that keep the goal signal (issue 33).

The agent learns, from the goal signal alone, which actions never switch it: taken with the
signal on (the random actions after a success), a turn on the spot leaves it on, and no turn
ever brought it. Searching for a goal thought moved, a place such an action leads to from a
place searched is searched too (the signal there is the same), and at a searched place the
search steps off the known world by the other actions first (``AgentConfig.search_kept``,
engine/agent/life.py). Nothing of the world is read but the signal and the scenes.
"""

from __future__ import annotations

from collections import Counter

import pytest

from engine.agent import Agent, AgentConfig
from worlds import load_world

GRID = "examples/worlds/grid_maze.sbl"


def test_the_turns_are_learned_to_keep_the_signal_and_the_drives_not():
    agent = Agent(load_world(GRID), config=AgentConfig(seed=1))
    assert agent._signal_keepers(agent.body.actions) == set()  # nothing seen yet: none
    agent.run_trials(6)
    uses = agent._signal_uses
    assert uses["forward"][1] > 0  # it brought the signal, or took the robot off the goal
    assert agent._signal_keepers(agent.body.actions) == {"left", "right"}, uses
    off = Agent(load_world(GRID), config=AgentConfig(seed=1, search_kept=0))
    off.run_trials(6)
    assert off._signal_keepers(off.body.actions) == set()


def _agent(kept: int) -> Agent:
    agent = Agent(load_world(GRID), config=AgentConfig(seed=3, search_kept=kept))
    agent.start(3)
    agent._signal_uses = {"left": [4, 0], "right": [4, 0], "forward": [4, 2], "backward": [4, 1]}
    return agent


def test_a_place_a_kept_action_leads_to_from_a_searched_one_is_searched():
    agent = _agent(3)
    # the place graph's edges: 0 -left-> 1 -right-> 2 -forward-> 3, and 1 -forward-> 4
    agent.planner.places.edges = {(0, "left"): Counter({1: 2}), (1, "right"): Counter({2: 1}),
                                  (2, "forward"): Counter({3: 1}), (1, "forward"): Counter({4: 1})}
    agent._searched = {0}
    kept = agent._signal_keepers(agent.body.actions)
    assert kept == {"left", "right"}
    assert agent._searched_with(kept) == {0, 1, 2}  # followed on; not 3 or 4: a forward may switch it
    assert agent._searched_with(set()) == {0}
    assert agent._searched == {0}  # the places visited are left as they were
    assert _agent(0)._signal_keepers(agent.body.actions) == set()
    agent._signal_uses["left"][1] = 1  # once it switched the signal: not kept
    assert agent._signal_keepers(agent.body.actions) == {"right"}
    agent._signal_uses = {a: [9, 0] for a in agent.body.actions}
    assert agent._signal_keepers(agent.body.actions) == set()  # every action: no telling


@pytest.mark.parametrize("kept", [3, 0])
def test_at_a_searched_place_the_search_steps_off_by_the_other_actions_first(kept):
    agent = _agent(kept)
    pg = agent.planner.places
    here = pg.place_of(agent.scene)  # a place with nothing tried from it
    agent._searched = {here}
    chosen = {agent._search(agent.scene, agent.body.actions) for _ in range(40)}
    if kept:
        assert chosen == {"forward", "backward"}
    else:
        assert chosen == {"forward", "backward", "left", "right"}


def test_search_kept_is_checked():
    with pytest.raises(ValueError, match="search_kept"):
        AgentConfig(search_kept=-1)
    with pytest.raises(ValueError, match="search_kept"):
        AgentConfig(search_kept=True)
