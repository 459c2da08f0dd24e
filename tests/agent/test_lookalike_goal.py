"""Regression (issue 35): a view of the goal that also comes where the goal is not is no proof
that the goal moved.

The world: the goal state ``g`` and the state ``s1`` beside the start show the same view, so
they are one place to the agent. The paper's rule (every goal scene tried in vain: the goal
moved) concluded "moved" in 89 of 100 trials of seeds 1-10 here, though the goal never
moves; each failure at a look-alike now counts only by how often that view came without
the goal before (engine/agent/goals.py, ``chance``), and a move is still concluded where the
goal's views were met only on the goal (the grid maze whose platform moves).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from engine.agent import Agent, AgentConfig
from engine.agent.goals import GoalList
from sbl_lang.terms import Percept, Scene
from worlds import load_world

LOOKALIKE = Path(__file__).with_name("data") / "lookalike.sbl"
ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
def test_a_look_alike_of_the_goal_view_does_not_make_the_goal_move(seed):
    log: list[dict] = []
    # without the entries (engine/agent/history.py), which tell the look-alike from the goal
    # by the way into it, so that it is not reached: the goal list's own guard is under test
    agent = Agent(load_world(str(LOOKALIKE)), config=AgentConfig(seed=seed, history=False),
                  log=log.append)
    agent.run_trials(10)
    failures = [r for r in log if r["kind"] == "goal-failure"]
    assert failures, "the look-alike was reached without the goal (the case under test)"
    given_up = {r["step"] for r in log if r["kind"] == "goal-given-up"}
    from_failures = [r for r in log if r["kind"] == "goal-moved" and r["step"] not in given_up]
    # the first failure at a view never yet seen without the goal looks like a move (nothing
    # tells them apart); after it the look-alike is known: at most one such conclusion a run,
    # where the paper's rule concluded one in nearly every trial
    assert len(from_failures) <= 1
    assert any(r["kind"] == "goal-doubted" for r in log)


def test_a_failure_at_a_view_only_ever_seen_on_the_goal_still_concludes_a_move():
    scene = Scene(None, (Percept("red", (("size", 100),)),))
    goals = GoalList([])
    goals.on_goal(scene, 1)
    events = goals.on_reached_without_goal("g1", 2, chance=0.0)
    assert [e.kind for e in events] == ["goal-failure", "goal-moved"]


def test_failures_at_a_look_alike_accumulate_until_they_are_unlikely_without_a_move():
    scene = Scene(None, (Percept("red", (("size", 100),)),))
    goals = GoalList([])
    goals.on_goal(scene, 1)
    kinds = [e.kind for e in goals.on_reached_without_goal("g1", 2, chance=0.6)]
    assert kinds == ["goal-failure", "goal-doubted"] and goals.doubted and not goals.moved
    goals.doubted = False  # the next trial
    goals.tried.clear()
    goals.failed.clear()
    kinds = [e.kind for e in goals.on_reached_without_goal("g1", 3, chance=0.6)]
    assert kinds == ["goal-failure", "goal-doubted"]  # 0.36 > 0.25
    goals.doubted = False
    goals.tried.clear()
    goals.failed.clear()
    kinds = [e.kind for e in goals.on_reached_without_goal("g1", 4, chance=0.6)]
    assert kinds == ["goal-failure", "goal-moved"]  # 0.216: a move is the likelier story


def test_a_platform_that_really_moves_is_still_concluded_moved():
    """The platform moves at trials 4 and 7 (from the corner (3, 3) to (0, 3), then (3, 0));
    the agent's views of the old place were met only on the goal, so failing there says
    'moved' at once (the move to (0, 3) lies on the way from the start and may be found
    before any failure)."""
    log: list[dict] = []
    world = load_world(str(ROOT / "examples" / "worlds" / "grid_maze_moved.sbl"))
    agent = Agent(world, config=AgentConfig(seed=1), log=log.append)
    agent.run_trials(8)
    assert any(r["kind"] == "goal-moved" and r["trial"] in (4, 7) for r in log)
    assert not any(r["kind"] == "goal-moved" and r["trial"] not in (4, 7) for r in log)


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
def test_where_the_goal_view_is_a_look_alike_the_agent_heads_for_what_brought_the_signal(seed):
    """The goal place is also where the look-alike s1 is; planning to the place would stop
    at s1 ("here already"). The agent plans instead to the actions that brought the signal
    (s2 -> forward), so once it has doubted the look-alike it goes straight to the goal:
    trials 5-10 within twice the oracle's 2 actions."""
    world = load_world(str(LOOKALIKE))
    agent = Agent(world, config=AgentConfig(seed=seed))
    trials = agent.run_trials(10)
    assert all(t.reached for t in trials)
    assert all(t.actions <= 2 * 2 for t in trials[4:]), [t.actions for t in trials]
