"""MiniGrid as an sbl world (worlds/gym/scenes.py): its egocentric view as blobs."""

from __future__ import annotations

import pytest

minigrid = pytest.importorskip("minigrid", reason="the minigrid extra")

from minigrid.core.constants import COLOR_TO_IDX, OBJECT_TO_IDX

from engine.agent import Body
from worlds.gym import minigrid_world
from worlds.gym.scenes import MINIGRID_COLOURS, MINIGRID_OBJECTS


def test_the_copied_tables_are_minigrids():
    assert {n: i for i, n in enumerate(MINIGRID_OBJECTS)} == OBJECT_TO_IDX
    assert {n: i for i, n in enumerate(MINIGRID_COLOURS)} == COLOR_TO_IDX


def test_the_start_of_empty_6x6_is_seen_as_the_geometry_says():
    """At (1, 1) facing east in a 6 x 6 room (walls on its border): the 7 x 7 view looks east,
    so the north wall (y = 0) is the view's left column 2... the row of the agent's left
    neighbour; the goal at (4, 4) is 3 ahead and 3 to the right."""
    world = minigrid_world("MiniGrid-Empty-6x6-v0")
    scene = world.reset(seed=1)
    goal = scene.get("goal_green")
    # view column 3 + (right offset 3) = 6, view row 6 - (3 ahead) = 3
    assert goal.as_dict() == {"size": 1, "x": 6.0, "y": 3.0}
    assert scene.get("range").get("value") == 3  # free cells (2, 1), (3, 1), (4, 1), then the wall
    assert world.oracle() == 7  # 3 forward, turn right, 3 forward
    assert world.sensor_metadata["ranges"]["x"] == (0.0, 6.0)
    assert Body(world).span("wall_grey", "x") == 6.0


def test_doorkey_shows_the_door_state_and_the_oracle_needs_the_key():
    world = minigrid_world("MiniGrid-DoorKey-5x5-v0")
    scene = world.reset(seed=1)
    door = scene.get("door_yellow")
    assert door is not None and door.get("value") == 2  # locked
    assert world.oracle() is not None and world.oracle() >= 7
