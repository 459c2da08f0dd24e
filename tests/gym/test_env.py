"""sbl worlds as Gymnasium environments (worlds/gym/env.py)."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import worlds.gym  # noqa: F401 - registers the ids
from sbl_lang.terms import Percept, Scene
from worlds.gym import REGISTERED, SblEnv, make_world


@pytest.mark.parametrize("env_id", sorted(REGISTERED))
def test_every_registered_id_passes_gymnasiums_checker_without_a_warning(env_id):
    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a warning of the checker is a failure
        check_env(env.unwrapped, skip_render_check=True)
    assert env.spec.max_episode_steps == 600


def test_the_arena_offers_its_camera_image_as_an_option_and_renders():
    env = gym.make("sbl/WaterMaze-v0", obs_type="both", render_mode="rgb_array")
    obs, _ = env.reset(seed=2)
    assert obs["image"].shape == (120, 160, 3) and obs["image"].dtype == np.uint8
    assert env.observation_space.contains(obs)
    assert env.render().ndim == 3
    with pytest.raises(ValueError, match="no camera image"):
        SblEnv(make_world("grid_maze"), obs_type="image")


def test_the_scene_encoding_is_five_numbers_an_object_in_a_fixed_order():
    env = SblEnv(make_world("grid_maze"), objects=("red", "range", "blue"))
    v = env.encode(Scene(None, (Percept("range", (("value", 150),)),
                                Percept("red", (("size", 3429), ("x", 110), ("y", 46))),
                                Percept("white", (("size", 10),)))))
    assert v.tolist() == [1, 3429, 110, 46, 0, 1, 0, 0, 0, 150, 0, 0, 0, 0, 0]


def _goal_path(world) -> list[str]:
    """The fewest actions to the goal by breadth-first search over the scripted world's table
    (the test's own oracle)."""
    from collections import deque

    spec = world.spec
    start, goals = world.state, set(world.goal_states)
    prev = {start: None}
    queue = deque([start])
    while queue:
        s = queue.popleft()
        if s in goals:
            path = []
            while prev[s] is not None:
                s, a = prev[s]
                path.append(a)
            return path[::-1]
        for a in world.actions:
            outs = spec.transitions.get((s, a))
            t = s if outs is None else outs[0][0]
            if t not in prev:
                prev[t] = (s, a)
                queue.append(t)
    raise AssertionError("no path")


def test_reward_and_termination_on_the_goal_and_the_trials_of_a_life():
    env = SblEnv(make_world("grid_maze_moved"))
    world = env.world
    obs, info = env.reset(seed=5)
    assert info["trial"] == 1 and env.observation_space.contains(obs)
    for trial in range(1, 6):
        if trial > 1:
            _, info = env.reset()  # no seed: the next trial of the same life
            assert info["trial"] == trial
        path = _goal_path(world)
        for i, a in enumerate(path):
            obs, reward, terminated, truncated, info = env.step(env.action_names.index(a))
            assert terminated == (i == len(path) - 1) and not truncated
            assert reward == (1.0 if terminated else 0.0)
        # the platform moves at trial 4 (grid_maze_moved): the goal states of trial 4 differ
        assert ("c0_3n" in world.goal_states) == (trial >= 4)
    _, info = env.reset(seed=5)  # a seed: a new life, trial 1
    assert info["trial"] == 1 and "c3_3n" in world.goal_states


def test_an_action_taken_away_leaves_the_world_as_it_is():
    env = SblEnv(make_world("grid_maze"))
    obs, _ = env.reset(seed=1)
    env.world._actions.remove("left")  # as a 'remove action left' fault does
    obs2, reward, _, _, info = env.step(env.action_names.index("left"))
    assert info["unavailable"] == "left" and np.array_equal(obs, obs2) and reward == 0.0


def test_the_time_limit_truncates_an_episode_at_the_trial_budget():
    env = gym.make("sbl/GridMaze-v0", max_episode_steps=5)
    env.reset(seed=1)
    left = env.unwrapped.action_names.index("left")
    ends = [env.step(left)[3] for _ in range(5)]  # turning on the spot never reaches the goal
    assert ends == [False] * 4 + [True]
