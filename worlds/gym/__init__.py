"""The Gymnasium bridge, both ways (docs/gymnasium.md).

- :class:`GymWorld`: a ``gymnasium.Env`` as an sbl world, with a scene function the user
  supplies; :func:`minigrid_world` and :func:`box_world` are ready ones.
- :class:`SblEnv`: an sbl world as a ``gymnasium.Env``; importing this package registers
  ``sbl/WaterMaze-v0``, ``sbl/WaterMazeMoved-v0``, ``sbl/GridMaze-v0``,
  ``sbl/GridMazeMoved-v0`` and ``sbl/World-v0`` (any world file, ``path=``).
"""

from __future__ import annotations

from .env import REGISTERED, SblEnv, make_world, register_envs
from .scenes import box_scene, box_world, minigrid_scene, minigrid_world
from .world import GymWorld, SceneFunctionError, SpaceError, as_scene

register_envs()

__all__ = [
           "REGISTERED",
           "GymWorld",
           "SblEnv",
           "SceneFunctionError",
           "SpaceError",
           "as_scene",
           "box_scene",
           "box_world",
           "make_world",
           "minigrid_scene",
           "minigrid_world",
           "register_envs",
]
