"""Gymnasium environments as sbl worlds (worlds/gym/world.py, worlds/gym/scenes.py)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from engine.agent import Agent, AgentConfig, Body
from sbl_lang.terms import Percept, Scene
from worlds.gym import GymWorld, SceneFunctionError, SpaceError, box_scene, box_world


class Corridor(gym.Env):
    """Cells 0..4 in a row; action 1 steps right, 0 left; reaching cell 4 ends the episode with
    reward 1; the start is cell 0, or a random cell with ``random_start``; ``limit`` truncates."""

    def __init__(self, random_start: bool = False, limit: int = 1000):
        self.observation_space = spaces.Box(0.0, 4.0, (1,), dtype=np.float32)
        self.action_space = spaces.Discrete(2)
        self.random_start, self.limit = random_start, limit

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.pos = int(self.np_random.integers(0, 3)) if self.random_start else 0
        self.t = 0
        return np.array([self.pos], dtype=np.float32), {}

    def step(self, action):
        self.pos = max(0, min(4, self.pos + (1 if action == 1 else -1)))
        self.t += 1
        done = self.pos == 4
        return (np.array([self.pos], dtype=np.float32), float(done), done, self.t >= self.limit, {})


def test_a_box_observation_is_one_scalar_percept_a_dimension_with_its_declared_range():
    world = box_world(Corridor(), names=["cell"], actions=["back", "on"])
    scene = world.reset(seed=0)
    assert scene == Scene(None, (Percept("cell", (("value", 0.0),)),))
    assert world.sensor_metadata["ranges"] == {"cell.value": (0.0, 4.0)}
    assert Body(world).span("cell", "value") == 4.0 and Body(world).span("cell", "x") is None


def test_the_goal_signal_is_a_successful_end_and_the_world_holds_still_after_it():
    world = box_world(Corridor(), actions=["back", "on"])
    world.reset(seed=0)
    for _ in range(3):
        world.act("on")
        assert not world.goal
    last = world.act("on")
    assert world.goal and world.oracle() is None  # no oracle given: none
    assert world.act("back") == last and world.goal  # the episode ended: nothing moves
    first = world.next_trial()
    assert world.trial == 2 and not world.goal and first.percepts[0].get("value") == 0.0


def test_fixed_layouts_repeat_the_seed_and_fresh_ones_do_not():
    starts = {}
    for layout in ("fixed", "fresh"):
        world = box_world(Corridor(random_start=True), layout=layout)
        seen = [world.reset(seed=3)] + [world.next_trial() for _ in range(6)]
        starts[layout] = {s.percepts[0].get("value") for s in seen}
    assert len(starts["fixed"]) == 1 and len(starts["fresh"]) > 1


def test_a_truncated_episode_goes_on_as_a_new_episode_of_the_same_trial():
    world = box_world(Corridor(limit=3), actions=["back", "on"])
    world.reset(seed=0)
    for _ in range(3):
        world.act("back")
    assert world.truncations == 1 and world.trial == 1 and world.step == 3


def test_the_agent_lives_in_a_gymnasium_world_and_reaches_its_goal():
    world = box_world(Corridor(), names=["cell"], actions=["back", "on"])
    agent = Agent(world, config=AgentConfig(seed=1))
    trials = agent.run_trials(6)
    assert all(t.reached for t in trials)
    assert trials[-1].actions <= 8  # the oracle is 4; a learner that knew nothing took more first


# ---- bad input, said before the run starts

def test_an_action_space_that_is_not_discrete_is_named():
    env = Corridor()
    env.action_space = spaces.Box(-1.0, 1.0, (1,))
    with pytest.raises(SpaceError, match=r"action space is Box\(-1.0, 1.0"):
        box_world(env)


def test_an_observation_space_the_adapter_cannot_encode_is_named():
    space = spaces.Dict({"a": spaces.Discrete(2)})
    with pytest.raises(SpaceError, match="cannot encode the observation space Dict"):
        box_scene(space)
    with pytest.raises(SpaceError, match=r"not a vector of up to 64 numbers"):
        box_scene(spaces.Box(0, 255, (7, 7, 3), dtype=np.uint8))


def test_a_scene_function_that_returns_no_scene_is_named_at_reset():
    world = GymWorld(Corridor(), lambda obs: 42)
    with pytest.raises(SceneFunctionError, match="not int 42"):
        world.reset(seed=0)
    world = GymWorld(Corridor(), lambda obs: [Percept("a", (("value", float("nan")),))])
    with pytest.raises(SceneFunctionError, match="attribute value is a finite number"):
        world.reset(seed=0)
    world = GymWorld(Corridor(), lambda obs: ["red"])
    with pytest.raises(SceneFunctionError, match="holds percepts, not str 'red'"):
        world.reset(seed=0)
    with pytest.raises(SceneFunctionError, match="is a callable"):
        GymWorld(Corridor(), "not a function")
