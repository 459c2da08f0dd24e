"""``AgentConfig.explore_frontier``: with no goal scene to track, the agent heads for the edge
of its place graph (a place with an action never taken from it) instead of acting at random.

Random exploration is what finds a first goal, and a random walk down a corridor of n cells
takes about n^2 actions to reach its end. Heading for the nearest untried (place, action)
takes at most five a cell: the untried forward, and at worst the untried ``wait`` and
backward, the previous cell's untried ``wait`` and the forward back. Measured in MiniGrid DoorKey-5x5 (seeds 1-60), the actions to the
first goal fell from a mean of 1,187 to 238 (docs/notes/sbl-agent.md).
"""

from __future__ import annotations

import pytest

from engine.agent import Agent, AgentConfig
from worlds import load_world, loads_world

CELLS = 12


def _corridor(cells: int = CELLS) -> str:
    """A corridor: forward goes one cell on, backward one back (nothing at the ends), and a
    ``wait`` that changes nothing; each cell's view its own (a mark of its own in view), the
    goal in the last cell."""
    lines = ['world corridor: scripted, title "a corridor", image (160, 120).',
             "actions: forward, backward, wait."]
    for i in range(cells):
        lines.append(f"scene c{i}: mark{i}(size=2000, x=80, y=40), white(size=9000, x=80, y=100).")
    for i in range(cells):
        on, back = min(i + 1, cells - 1), max(i - 1, 0)
        lines.append(f"transition c{i} -> forward -> c{on}.")
        lines.append(f"transition c{i} -> backward -> c{back}.")
        lines.append(f"transition c{i} -> wait -> c{i}.")
    lines += ["start: state c0.", f"state c{cells - 1}: goal."]
    return "\n".join(lines) + "\n"


def _first_trial(seed: int, frontier: bool) -> tuple[int, list[dict]]:
    log: list[dict] = []
    agent = Agent(loads_world(_corridor()), config=AgentConfig(seed=seed, explore_frontier=frontier),
                  log=log.append)
    (row,) = agent.run_trials(1)
    assert row.reached
    return row.actions, log


@pytest.mark.parametrize("seed", range(1, 6))
def test_the_frontier_reaches_a_corridors_end_within_five_actions_a_cell(seed):
    actions, log = _first_trial(seed, frontier=True)
    assert actions <= 5 * (CELLS - 1)
    vias = {e["via"] for e in log if e["kind"] == "action"}
    assert "frontier" in vias


def test_random_exploration_takes_longer_down_the_same_corridor():
    frontier = sum(_first_trial(seed, frontier=True)[0] for seed in range(1, 6))
    randomly = sum(_first_trial(seed, frontier=False)[0] for seed in range(1, 6))
    assert frontier * 2 < randomly


def test_the_frontier_is_on_where_percepts_are_exact_and_off_where_they_are_measured():
    assert AgentConfig().explore_frontier is None
    assert Agent(loads_world(_corridor()), config=AgentConfig())._frontier_on
    assert not Agent(load_world(None), config=AgentConfig())._frontier_on  # the arena: noisy
    assert Agent(load_world(None), config=AgentConfig(explore_frontier=True))._frontier_on
    assert not Agent(loads_world(_corridor()), config=AgentConfig(explore_frontier=False))._frontier_on
    with pytest.raises(ValueError, match="explore_frontier"):
        AgentConfig(explore_frontier=1)
