"""Regression (issue 35): planning and search never repeat an action that leaves the scene
unchanged (593 ``forward``s into a wall on MiniGrid).

Two parts: on the place graph an action whose every known outcome is the place it was taken
from gets no vote (engine/agent/places.py), and the agent does not plan or search the same
idle action again in the same scene (engine/agent/life.py).
"""

from __future__ import annotations

import pytest

from engine.agent import Agent, AgentConfig
from engine.agent.places import PlaceGraph
from sbl_lang.terms import Percept, Scene


def _scene(size: int) -> Scene:
    return Scene(None, (Percept("red", (("size", size), ("x", 80), ("y", 40))),))


def test_an_action_that_leaves_the_scene_unchanged_is_no_step_towards_the_goal():
    pg = PlaceGraph(radius=0.05)
    wall, free, goal = _scene(9000), _scene(2000), _scene(400)
    pg.add(wall, "forward", wall)  # forward into the wall: nowhere
    pg.add(free, "forward", goal)
    targets = {pg.place_of(goal, create=False)}
    assert pg.best_action(wall, targets, ("forward",)) is None
    assert pg.best_action(free, targets, ("forward",))[0] == "forward"
    # a step that changes the scene within the same place still counts (places alias cells)
    near = _scene(9050)
    pg.add(near, "forward", wall)
    assert not pg.idle(pg.place_of(near, create=False), "forward")


def _repeats_of_an_idle_action(log: list[dict], scenes: list[tuple[Scene, Scene]]) -> int:
    """How often a planned action was the one just taken in the same scene, which had left it
    unchanged."""
    actions = [r for r in log if r["kind"] == "action"]
    n = 0
    for i in range(1, len(actions)):
        (b0, a0), (b1, _) = scenes[i - 1], scenes[i]
        if actions[i]["planned"] and b0 == a0 == b1 and actions[i]["action"] == actions[i - 1]["action"]:
            n += 1
    return n


def test_minigrid_empty_holds_no_repeated_planned_idle_action():
    pytest.importorskip("minigrid", reason="the minigrid extra")
    from worlds.gym import minigrid_world

    world = minigrid_world("MiniGrid-Empty-6x6-v0")
    seen: list[tuple[Scene, Scene]] = []
    act = world.act

    def watched(action):
        before = world._scene
        after = act(action)
        seen.append((before, after))
        return after

    world.act = watched
    log: list[dict] = []
    agent = Agent(world, config=AgentConfig(seed=1, trial_budget=300), log=log.append)
    trials = agent.run_trials(3)
    # before the fix, seed 1 planned 575 idle pickups in a row in trial 3
    assert _repeats_of_an_idle_action(log, seen) == 0
    assert any(t.reached for t in trials)  # and the agent lives on MiniGrid, finding its goal


def test_an_edge_that_brought_the_goal_leads_to_the_virtual_goal_place():
    from engine.agent.places import GOAL

    pg = PlaceGraph(radius=0.05)
    before, look = _scene(2000), _scene(9000)
    pg.add(before, "forward", look)  # the goal came here, in a view that also comes elsewhere
    pg.add(look, "left", before)
    pg.goal_edges = {(pg.place_of(before, create=False), "forward"): 1.0}
    assert pg.best_action(before, {GOAL}, ("left", "forward"))[0] == "forward"
    assert pg.steps_to({GOAL})[pg.place_of(look, create=False)] == 2.0  # left, then forward
    pg.goal_edges = {}
    assert pg.best_action(before, {GOAL}, ("left", "forward")) is None
