"""Advice (SPEC M12): 'never' is a hard constraint for exploration and planning; 'rarely'
and 'sometimes' lower an action's chance. Tested in the arena with examples/advice/arena.sbl."""

from __future__ import annotations

from collections import Counter

import sbl_lang
from engine.agent import Agent, AgentConfig
from engine.cli.run import load_advice
from worlds import load_world

ADVICE = "examples/advice/arena.sbl"


def _drive(agent: Agent, steps: int) -> list[tuple[object, str, bool]]:
    """(scene before, action, planned) of each cycle."""
    out = []
    for _ in range(steps):
        before = agent.scene
        rec = agent.cycle()
        out.append((before, rec.action, rec.planned))
    return out


def test_never_means_never_where_the_condition_holds_in_the_arena():
    world = load_world(None)
    agent = Agent(world, config=AgentConfig(seed=3))
    assert load_advice([ADVICE], world, agent.learner) == 2
    agent.start()
    bump = sbl_lang.loads("rule x: (range, >, 200) -> forward -> (range, >).").rules[0].condition
    # start facing a wall from close by, so the advice applies from the first action
    agent.scene = world.set_pose((24.0, 44.0, 90.0))
    # drive until the robot has met walls the IR sensor sees a few times (how soon depends
    # on the path, which every draw from the agent's one generator changes)
    history, near = [], []
    while len(near) < 5 and len(history) < 1500:
        history += _drive(agent, 100)
        near = [(s, a) for s, a, _ in history if agent.learner.holds(bump, s)]
    assert len(near) >= 5, "the robot should meet walls the IR sensor sees"
    assert all(a != "forward" for _, a in near)
    # and forward is taken elsewhere, so the advice is what stopped it
    assert any(a == "forward" for s, a, _ in history if not agent.learner.holds(bump, s))


def test_never_is_honoured_by_the_planner_too():
    world = load_world("examples/worlds/grid_maze.sbl")
    agent = Agent(world, config=AgentConfig(seed=2))
    agent.run_trials(4)  # learn the way to the platform first
    sbl_lang_advice = sbl_lang.loads("advice never no_forward: (white, %, 0) -> forward -> (white, <).")
    agent.learner.add(sbl_lang_advice.statements[0])
    cond = sbl_lang_advice.statements[0].start
    agent.next_trial()
    history = _drive(agent, 60)
    assert any(p for _, _, p in history), "the agent should still plan"
    assert all(not (a == "forward" and agent.learner.holds(cond, s)) for s, a, _ in history)


def test_rarely_and_sometimes_lower_the_chance_of_an_action():
    counts = {}
    for weight in (None, "sometimes", "rarely"):
        world = load_world("examples/worlds/grid_maze.sbl")
        agent = Agent(world, config=AgentConfig(seed=7))
        if weight:
            agent.learner.add(sbl_lang.loads(
                f"advice {weight} turn_less: (range, %, 0) -> left -> (range, =).").statements[0])
        agent.start()
        c = Counter(agent.cycle(explore_only=True).action for _ in range(400))
        counts[weight] = c["left"]
    assert counts["rarely"] < counts["sometimes"] < counts[None]
    assert counts["rarely"] < counts[None] / 3
