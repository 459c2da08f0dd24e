"""The agent's boundary (SPEC §3.1): the SBL agent reads nothing of its world but its body.

A proxy world raises on every member beyond the body's (action names, act, reset,
next trial, goal signal, clock, declared sensor metadata); the default agent runs
whole trials through it in the arena and in a scripted world. The given-odometry
extension, which is handed motions and the lens, is the one that would trip it.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from engine.agent import Agent, AgentConfig, Body
from worlds import load_world

#: what a body may read of a world
BODY = frozenset({"actions", "act", "reset", "next_trial", "goal", "step", "trial", "sensor_metadata"})
ROOT = Path(__file__).resolve().parents[2]


class ForbiddenRead(Exception):
    """The agent read a member of the world that SPEC §3.1 does not give it."""


class Strict:
    """A world that answers only the body's members (and, with ``without``, fewer)."""

    def __init__(self, world, without: frozenset[str] = frozenset()) -> None:
        object.__setattr__(self, "_world", world)
        object.__setattr__(self, "_allowed", BODY - without)
        object.__setattr__(self, "reads", [])

    def __getattr__(self, name):
        if name not in object.__getattribute__(self, "_allowed"):
            if name in BODY:  # a member this world does not offer
                raise AttributeError(name)
            raise ForbiddenRead(f"the agent read world.{name}")
        object.__getattribute__(self, "reads").append(name)
        return getattr(object.__getattribute__(self, "_world"), name)


def test_the_proxy_catches_a_read_of_the_motions_the_lens_the_pose_and_the_oracle():
    strict = Strict(load_world(None))
    for name in ("motions", "lens", "pose", "oracle", "platform", "spec", "physics", "describe_state"):
        with pytest.raises(ForbiddenRead):
            getattr(strict, name)


@pytest.mark.parametrize("world, steps", [
    (None, 120), ("examples/worlds/grid_maze.sbl", 400),
    ("examples/worlds/lab.sbl", 120), ("examples/worlds/grid_6x3.sbl", 400)])  # not tuned on
def test_the_default_agent_lives_through_its_body_alone(world, steps):
    strict = Strict(load_world(world))
    log: list[dict] = []
    agent = Agent(strict, config=AgentConfig(seed=3), log=log.append)
    trials = agent.run_steps(steps)
    assert agent.actions_taken == steps or trials[-1].reached
    assert {"act", "reset", "actions", "goal"} <= set(strict.reads)
    # the records the agent cannot know are left empty for a harness's witness to fill
    assert all(t.oracle is None and t.start == "" for t in trials)
    if world == "examples/worlds/grid_maze.sbl":  # small: the platform is found by exploring
        assert any(t.reached for t in trials)
        assert any(r["kind"] == "goal-added" for r in log)


def test_the_given_odometry_agent_is_the_one_that_reads_more():
    from engine.given import OdometryAgent

    with pytest.raises(ForbiddenRead, match="motions"):
        OdometryAgent(Strict(load_world(None)))


def test_a_world_without_a_goal_signal_is_said_so_and_learning_goes_on():
    log: list[dict] = []
    agent = Agent(Strict(load_world("examples/worlds/grid_maze.sbl"), without=frozenset({"goal"})),
                  config=AgentConfig(seed=1), log=log.append)
    agent.run_steps(60)
    assert agent.actions_taken == 60
    assert [r["kind"] for r in log].count("no-goal-signal") == 1
    assert len(agent.learner.model.rules("active")) > 0


def test_sensor_metadata_is_all_a_body_declares():
    body = Body(load_world(None))
    assert body.image == (160.0, 120.0) and body.measured
    scripted = Body(load_world("examples/worlds/grid_maze.sbl"))
    assert scripted.image == (160.0, 120.0) and not scripted.measured
    # no member of a body leads back to the world
    assert not hasattr(body, "__dict__") and not hasattr(body, "world")


def _imports_and_reads(path: Path) -> tuple[set[str], set[str]]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    mods: set[str] = set()
    attrs: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            mods.add(("." * node.level) + (node.module or ""))
        elif isinstance(node, ast.Import):
            mods.update(a.name for a in node.names)
        elif isinstance(node, ast.Attribute):
            attrs.add(node.attr)
    return mods, attrs


def test_the_sbl_agents_modules_import_no_extension_and_read_no_motions_or_lens():
    for path in sorted((ROOT / "engine" / "agent").glob("*.py")):
        mods, attrs = _imports_and_reads(path)
        assert not any("given" in m for m in mods), (path.name, mods)
        assert not {"motions", "lens"} & attrs, path.name


DARK = """
world dark: scripted, title "a room that goes dark", image (160, 120).
scene lit: red(size=2000, x=80, y=40), range(value=150).
scene dark: .
scene near: red(size=6000, x=80, y=50), range(value=200).
transition lit -> forward -> near.
transition near -> backward -> lit.
transition lit -> left -> dark.
transition dark -> right -> lit.
actions: forward, backward, left, right.
start: state lit.
state near: goal.
at step 30: remove action left.
"""


def test_an_empty_scene_and_an_action_taken_away_leave_the_agent_running(tmp_path):
    """A scene with no objects (the lights out) and a fault that takes an action away: the
    agent keeps running, the log says what happened, and no learned rule is lost to it."""
    path = tmp_path / "dark.sbl"
    path.write_text(DARK, encoding="utf-8")
    world = load_world(str(path))
    log: list[dict] = []
    agent = Agent(Strict(world), config=AgentConfig(seed=4), log=log.append)
    agent.run_steps(30)
    names = {r.name for r in agent.learner.model}
    agent.run_steps(60)
    assert agent.actions_taken >= 90 - 10  # a trial ending on the goal may cut the last one short
    assert "left" not in world.actions
    assert names <= {r.name for r in agent.learner.model}  # rules change status, none vanish
    assert not any(r["kind"] == "action" and r["action"] == "left" and r["step"] > 30 for r in log)


def test_declared_percept_ranges_reach_the_agent_through_its_body_alone():
    """A Gymnasium world declares its percept ranges (sensor metadata); the agent scales by
    them, reading nothing else of the world (issue 35)."""
    pytest.importorskip("minigrid", reason="the minigrid extra")
    from worlds.gym import minigrid_world

    strict = Strict(minigrid_world("MiniGrid-Empty-6x6-v0"))
    agent = Agent(strict, config=AgentConfig(seed=2, trial_budget=60))
    agent.run_steps(60)
    assert "sensor_metadata" in strict.reads
    assert agent.body.span("wall_grey", "x") == 6.0 and agent.planner.places.span("range", "value") == 6.0
    # 14 pixels of a 160-pixel image are 0.525 of a column of a 7-cell view
    assert agent.goals.similarity.close("x", 2.0, 2.5, agent.body.span("wall_grey", "x"))
    assert not agent.goals.similarity.close("x", 2.0, 2.6, agent.body.span("wall_grey", "x"))
