"""A goal a user writes matches the scenes that have what it lists (issue 36, item 3; paper §4.3:
a goal state is "a scene with a set of desired features")."""

from __future__ import annotations

import json
from pathlib import Path

import sbl_lang
from engine.agent.goals import GoalList, matches
from engine.cli import main

SWITCH = """\
world switch: scripted, title "A light switch".
scene dark: lamp(value=0), switch(x=20, y=60).
scene lit: lamp(value=1), switch(x=20, y=60).
transition dark -> toggle -> lit.
transition lit -> toggle -> dark.
actions: toggle, wait.
"""


def _goal(text: str):
    return sbl_lang.loads(text).statements[0]


def _scene(text: str):
    return sbl_lang.loads(f"scene s: {text}.").statements[0]


def test_a_goal_matches_on_the_objects_and_attributes_it_lists() -> None:
    scene = _scene("lamp(value=1), switch(x=20, y=60), wall")
    assert matches(scene, _goal("goal g: lamp(value=1)."))  # switch and wall not looked at
    assert matches(scene, _goal("goal g: lamp."))  # an object with no attribute: in view
    assert matches(scene, _goal("goal g: switch(x=20), lamp(value=1)."))
    assert not matches(scene, _goal("goal g: lamp(value=0)."))  # a listed attribute differs
    assert not matches(scene, _goal("goal g: lamp(size=500)."))  # the lamp has no size
    assert not matches(scene, _goal("goal g: lamp(value=1), bulb."))  # bulb not in view


def test_a_listed_attribute_is_equal_within_the_tolerance() -> None:
    scene = _scene("red(size=3000, x=80)")
    goal = _goal("goal g: red(size=3300).")
    assert not matches(scene, goal)
    assert matches(scene, goal, {"size": 400}.get)
    assert not matches(scene, goal, {"size": 200}.get)


def test_a_recorded_goal_scene_is_still_compared_whole() -> None:
    """The goal scenes the agent records on the goal signal are views: an object in view that
    the view lacks makes another view (the hidden-goal strategy of §4.6 is unchanged)."""
    goals = GoalList([])
    view = _goal("goal g1: lamp(value=1), switch(x=20, y=60) successes 1 failures 0.")
    assert goals.similar(_scene("lamp(value=1), switch(x=20, y=60)"), view)
    assert not goals.similar(_scene("lamp(value=1), switch(x=20, y=60), wall"), view)
    assert not goals.similar(_scene("lamp(value=1)"), view)


def test_the_agent_reaches_a_goal_that_lists_part_of_the_scene(tmp_path: Path, capsys) -> None:
    world, goal = tmp_path / "switch.sbl", tmp_path / "lit.sbl"
    world.write_text(SWITCH)
    goal.write_text("goal lit: lamp(value=1).\n")
    out = tmp_path / "o"
    assert main(["run", str(world), "--goal", str(goal), "--steps", "20", "-q", "--out", str(out)]) == 0
    stdout, err = capsys.readouterr()
    events = [json.loads(ln) for ln in (out / "events.jsonl").read_text().splitlines()]
    reached = [e for e in events if e["kind"] == "goal-reached"]
    assert reached and reached[0]["goal"] == "lit"
    # the scene then is the lit one: the event comes right after a toggle from dark
    step = reached[0]["step"]
    toggles = [e for e in events if e["kind"] == "action" and e["step"] <= step]
    assert sum(1 for e in toggles if e["action"] == "toggle") % 2 == 1
    assert "goals reached    lit (trial 1, step " in stdout
    assert "warning" not in err


def test_a_goal_the_world_cannot_show_is_warned_and_never_reached(tmp_path: Path, capsys) -> None:
    world, goal = tmp_path / "switch.sbl", tmp_path / "big.sbl"
    world.write_text(SWITCH)
    goal.write_text("% the lamp has a value, not a size\ngoal big: lamp(size=500).\n")
    assert main(["run", str(world), "--goal", str(goal), "--steps", "20", "-q"]) == 0
    stdout, err = capsys.readouterr()
    assert (f"{goal}:2:1: warning: goal 'big' names lamp.size, which no lamp of this run had "
            "(lamp had value); it can never match") in err
    row = next(ln for ln in stdout.splitlines() if ln.strip().startswith("goals reached"))
    assert row.split()[-1] == "none"
