"""sbl worlds as Gymnasium environments: :class:`SblEnv` and the registered ids.

Observations
    ``obs_type="scene"`` (the default): a fixed-size encoding of the scene, a float32 vector
    of 5 numbers per object of ``objects`` in that order: ``present`` (0 or 1), ``size``,
    ``x``, ``y``, ``value`` (0 where the object is absent or lacks the attribute). The
    objects are fixed at construction (default: every object the world's scenes can show:
    a scripted world's scene objects and sensors, the arena's colours, ``range`` and
    sensors); an object a fault adds later is left out. The bounds are the spans the world
    declares (its image), else unbounded. ``obs_type="image"``: the arena's camera image
    (uint8, height x width x 3); ``"both"``: a Dict of the two. ``info["scene"]`` is the
    scene itself, every step.
Actions
    Discrete, the world's action names at construction in order (``action_names``); an
    action the world does not offer now (a fault took it away) leaves the world as it is,
    with ``info["unavailable"]`` naming it.
Reward and episode end
    ``reward`` 1.0 on the goal signal (else ``step_reward``, 0 by default);
    ``terminated`` when the goal signal comes; ``truncated`` by the registered time limit
    (600 steps, the trial budget of the SBL agent), or a ``max_episode_steps`` of
    ``gymnasium.make``.
Trials and seeds
    One episode is one trial. ``reset(seed=S)`` starts a new life, trial 1, from the world's
    seed S; ``reset()`` without a seed starts the next trial of the same life (its events:
    a platform that moves at trial 4 moves at the fourth episode), or, the first time,
    trial 1 from a seed drawn from the environment's ``np_random``. The 10 random actions
    of the SBL protocol after a success are not part of the episode.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sbl_lang.terms import Scene

ATTRS = ("size", "x", "y", "value")
TRIAL_BUDGET = 600


def world_objects(world: Any) -> tuple[str, ...]:
    """Every object the world's scenes can show, in a stable order."""
    spec = getattr(world, "spec", None)
    names: list[str] = []
    scenes = getattr(spec, "scenes", None)
    if isinstance(scenes, dict):  # a scripted world
        for percepts in scenes.values():
            for p in percepts:
                if p.name not in names:
                    names.append(p.name)
    elif spec is not None and hasattr(spec, "camera"):  # an arena
        from ..colours import COLOUR_NAMES

        names.extend(COLOUR_NAMES)
        names.append("range")
    for s in getattr(spec, "sensors", ()) or ():
        if s.name not in names:
            names.append(s.name)
    return tuple(names)


def scripted_bounds(world: Any) -> dict[str, dict[str, tuple[float, float]]]:
    """The lowest and highest value of each object's attributes over a scripted world's scenes
    and sensors (empty for other worlds)."""
    spec = getattr(world, "spec", None)
    scenes = getattr(spec, "scenes", None)
    if not isinstance(scenes, dict):
        return {}
    out: dict[str, dict[str, tuple[float, float]]] = {}

    def see(name: str, attr: str, v: float) -> None:
        lo, hi = out.setdefault(name, {}).get(attr, (v, v))
        out[name][attr] = (min(lo, v), max(hi, v))

    for percepts in scenes.values():
        for p in percepts:
            for k, v in p.attrs:
                see(p.name, k, float(v))
    for sensor in getattr(spec, "sensors", ()) or ():
        if sensor.kind == "constant":
            see(sensor.name, "value", float(sensor.value))
        elif sensor.kind == "random":
            see(sensor.name, "value", float(sensor.low))
            see(sensor.name, "value", float(sensor.high))
    return out


class SblEnv(gym.Env):
    """An sbl world (``worlds.load_world``) as a ``gymnasium.Env`` (see the module docstring)."""

    def __init__(self, world: Any = None, path: str | None = None, obs_type: str = "scene",
                 objects: tuple[str, ...] | None = None, render_mode: str | None = None,
                 step_reward: float = 0.0) -> None:
        if world is None:
            from .. import load_world

            world = load_world(path)
        self.world = world
        if obs_type not in ("scene", "image", "both"):
            raise ValueError(f"obs_type is 'scene', 'image' or 'both', not {obs_type!r}")
        has_camera = "camera" in getattr(world, "render_modes", ())
        if obs_type != "scene" and not has_camera:
            raise ValueError(f"the world {world.name!r} has no camera image (obs_type {obs_type!r})")
        modes = ["rgb_array"] if getattr(world, "render_modes", ()) else []
        self.metadata = {"render_modes": modes, "render_fps": 4}
        if render_mode is not None and render_mode not in modes:
            raise ValueError(f"render_mode {render_mode!r} is not offered (modes: {modes or 'none'})")
        self.render_mode = render_mode
        self.obs_type = obs_type
        self.step_reward = float(step_reward)
        self.objects = tuple(objects) if objects is not None else world_objects(world)
        if not self.objects and obs_type != "image":
            raise ValueError(f"the world {world.name!r} names no objects to encode; pass objects=")
        self.action_names = tuple(world.actions)
        if not self.action_names:
            raise ValueError(f"the world {world.name!r} offers no actions")
        self.action_space = spaces.Discrete(len(self.action_names))
        meta = getattr(world, "sensor_metadata", {}) or {}
        image = meta.get("image")
        big = float(np.finfo(np.float32).max)  # unbounded, in a float32
        low = np.zeros((len(self.objects), 5), dtype=np.float32)
        high = np.full((len(self.objects), 5), big, dtype=np.float32)
        low[:, 4] = -big
        high[:, 0] = 1.0
        if image:
            w, h = float(image[0]), float(image[1])
            high[:, 1], high[:, 2], high[:, 3] = w * h, w, h
        for i, name in enumerate(self.objects):  # a scripted world's scenes bound their values
            seen = scripted_bounds(world).get(name, {})
            for j, attr in enumerate(ATTRS):
                if attr in seen:
                    lo, hi = seen[attr]
                    if attr == "value":  # the scenes' values, and 0 for the absent object
                        low[i, 4], high[i, 4] = min(lo, 0.0), max(hi, 0.0)
                    else:  # widen the image's bounds where a scene goes beyond them
                        low[i, 1 + j] = min(low[i, 1 + j], lo)
                        high[i, 1 + j] = max(high[i, 1 + j], hi) if image else max(hi, 0.0)
        scene_space = spaces.Box(low.reshape(-1), high.reshape(-1), dtype=np.float32)
        if obs_type == "scene":
            self.observation_space = scene_space
        else:
            w, h = (int(v) for v in image)
            image_space = spaces.Box(0, 255, (h, w, 3), dtype=np.uint8)
            self.observation_space = (image_space if obs_type == "image" else
                                      spaces.Dict({"scene": scene_space, "image": image_space}))
        self._started = False
        self._scene: Scene | None = None

    # ---- the encoding
    def encode(self, scene: Scene) -> np.ndarray:
        """The fixed-size vector of a scene (the module docstring's layout)."""
        out = np.zeros((len(self.objects), 5), dtype=np.float32)
        index = {n: i for i, n in enumerate(self.objects)}
        for p in scene.percepts:
            i = index.get(p.name)
            if i is None:
                continue
            out[i, 0] = 1.0
            for k, v in p.attrs:
                if k in ATTRS:
                    out[i, 1 + ATTRS.index(k)] = float(v)
        return out.reshape(-1)

    def _obs(self, scene: Scene) -> Any:
        if self.obs_type == "scene":
            return self.encode(scene)
        image = np.ascontiguousarray(self.world.render("camera"), dtype=np.uint8)
        return image if self.obs_type == "image" else {"scene": self.encode(scene), "image": image}

    def _info(self, scene: Scene) -> dict[str, Any]:
        return {"trial": self.world.trial, "step": self.world.step, "scene": scene}

    # ---- the Gymnasium API
    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[Any, dict]:
        super().reset(seed=seed)
        if seed is not None or not self._started:
            world_seed = seed if seed is not None else int(self.np_random.integers(2**31))
            scene = self.world.reset(seed=world_seed)
            self._started = True
        else:
            scene = self.world.next_trial()
        self._scene = scene
        return self._obs(scene), self._info(scene)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict]:
        if not self._started:
            raise RuntimeError("reset() the environment before stepping it")
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        name = self.action_names[int(action)]
        info_extra: dict[str, Any] = {}
        if name in self.world.actions:
            scene = self.world.act(name)
        else:
            assert self._scene is not None
            scene = self._scene
            info_extra["unavailable"] = name
        self._scene = scene
        goal = bool(self.world.goal)
        reward = 1.0 if goal else self.step_reward
        return self._obs(scene), reward, goal, False, {**self._info(scene), **info_extra}

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        modes = self.world.render_modes
        return np.asarray(self.world.render("overhead" if "overhead" in modes else modes[0]))


# ---- the registered worlds

def _from_text(text: str, name: str) -> Any:
    from .. import loads_world

    return loads_world(text, name)


def water_maze_moved_text() -> str:
    """The built-in water maze with E6's protocol: the start fixed, the platform moved at trials
    4 and 7 (as examples/worlds/water_maze_moved.sbl)."""
    from importlib import resources

    text = resources.files("worlds").joinpath("data", "water_maze.sbl").read_text(encoding="utf-8")
    lines = [ln for ln in text.splitlines() if not ln.startswith("at trial")]
    lines = [ln.replace("world water_maze:", "world water_maze_moved:") for ln in lines]
    lines += ["at trial 1: move platform to (34, 34).", "at trial 4: move platform to (12, 36).",
              "at trial 7: move platform to (36, 12)."]
    return "\n".join(lines) + "\n"


def make_world(name: str) -> Any:
    """The sbl world behind a registered id's name: water_maze, water_maze_moved, grid_maze,
    grid_maze_moved."""
    from ..gridmaze import grid_maze_text

    if name == "water_maze":
        from .. import load_world

        return load_world(None)
    if name == "water_maze_moved":
        return _from_text(water_maze_moved_text(), "<water_maze_moved>")
    if name == "grid_maze":
        return _from_text(grid_maze_text(), "<grid_maze>")
    if name == "grid_maze_moved":
        return _from_text(grid_maze_text(moves=((4, (0, 3)), (7, (3, 0))), name="grid_maze_moved"),
                          "<grid_maze_moved>")
    raise ValueError(f"no built-in world {name!r}")


def make_env(name: str | None = None, path: str | Path | None = None, **kwargs: Any) -> SblEnv:
    """The entry point of the registered ids."""
    world = make_world(name) if name is not None else None
    return SblEnv(world, path=None if path is None else str(path), **kwargs)


#: id -> built-in world
REGISTERED = {
    "sbl/WaterMaze-v0": "water_maze",
    "sbl/WaterMazeMoved-v0": "water_maze_moved",
    "sbl/GridMaze-v0": "grid_maze",
    "sbl/GridMazeMoved-v0": "grid_maze_moved",
}


def register_envs() -> None:
    """Register the ids (done on importing worlds.gym; again is harmless)."""
    for env_id, world in REGISTERED.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point="worlds.gym.env:make_env",
                         kwargs={"name": world}, max_episode_steps=TRIAL_BUDGET)
    if "sbl/World-v0" not in gym.registry:
        gym.register(id="sbl/World-v0", entry_point="worlds.gym.env:make_env",
                     max_episode_steps=TRIAL_BUDGET)
