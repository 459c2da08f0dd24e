"""Ready scene functions (and worlds) for common Gymnasium observations.

- :func:`minigrid_scene`: MiniGrid's egocentric view (``obs["image"]``, 7 x 7 cells of
  object, colour, state) as one blob per object type and colour: ``wall_grey(size=N,
  x=X, y=Y)``, the number of cells it covers and their mean column and row in the view
  (column 0-6 left to right, row 0 farthest, the agent at column 3, row 6); a door's
  ``value`` is its state (0 open, 1 closed, 2 locked); ``range(value=K)`` the free cells
  straight ahead. Unseen, empty and floor cells make no percept. The agent's own cell
  shows what it carries.
- :func:`box_scene`: a Box (or Discrete, MultiDiscrete) observation as one scalar percept
  per dimension, ``d0(value=V)``, ``d1(value=V)``...; a Discrete one as ``state(value=K)``.

Each comes with the percept ranges it declares (the agent scales by them).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np

from sbl_lang.terms import Percept, Scene

from .world import GymWorld, SpaceError, bfs_oracle

#: MiniGrid's object and colour indices (minigrid.core.constants), copied so that the scene
#: function runs without minigrid installed (and its tests check the copy against minigrid's)
MINIGRID_OBJECTS = ("unseen", "empty", "wall", "floor", "door", "key", "ball", "box", "goal",
                    "lava", "agent")
MINIGRID_COLOURS = ("red", "green", "blue", "purple", "yellow", "grey")
#: the ranges the MiniGrid scene declares: a 7 x 7 view
MINIGRID_RANGES = {"x": (0.0, 6.0), "y": (0.0, 6.0), "size": (0.0, 49.0), "value": (0.0, 6.0)}
#: MiniGrid's actions offered by default: all but ``done`` (unused by its environments)
MINIGRID_ACTIONS = ("left", "right", "forward", "pickup", "drop", "toggle")


def minigrid_scene(obs: Any) -> Scene:
    """MiniGrid's egocentric view as blobs (see the module docstring)."""
    image = obs["image"] if isinstance(obs, dict) else obs
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] != 3:
        raise ValueError(f"a MiniGrid view is (W, H, 3) cells, not an array of shape {image.shape}")
    w, h = image.shape[0], image.shape[1]
    kinds = image[:, :, 0].astype(int)
    colours = image[:, :, 1].astype(int)
    states = image[:, :, 2].astype(int)
    blobs: dict[str, list[tuple[int, int, int]]] = {}
    for i in range(w):
        for j in range(h):
            k = kinds[i, j]
            if k <= 1 or k == 3 or k >= len(MINIGRID_OBJECTS):  # unseen, empty, floor
                continue
            c = colours[i, j]
            name = f"{MINIGRID_OBJECTS[k]}_{MINIGRID_COLOURS[c] if c < len(MINIGRID_COLOURS) else c}"
            blobs.setdefault(name, []).append((i, j, states[i, j]))
    out = []
    for name in sorted(blobs):
        cells = blobs[name]
        attrs: list[tuple[str, float]] = [
            ("size", len(cells)),
            ("x", round(float(np.mean([c[0] for c in cells])), 3)),
            ("y", round(float(np.mean([c[1] for c in cells])), 3)),
        ]
        if name.startswith("door_"):
            attrs.append(("value", int(max(c[2] for c in cells))))
        out.append(Percept(name, tuple(attrs)))
    ax, ay = w // 2, h - 1
    ahead = 0
    for j in range(ay - 1, -1, -1):
        if kinds[ax, j] in (1, 3) or (kinds[ax, j] == 4 and states[ax, j] == 0):
            ahead += 1
        else:
            break
    out.append(Percept("range", (("value", ahead),)))
    return Scene(None, tuple(out))


def _minigrid_key(env: Any) -> object:
    u = env.unwrapped
    carrying = u.carrying
    return (tuple(int(v) for v in u.agent_pos), int(u.agent_dir),
            None if carrying is None else (carrying.type, carrying.color), u.grid.encode().tobytes())


def minigrid_world(env: Any, actions: Sequence[str] = MINIGRID_ACTIONS, layout: str = "fixed",
                   name: str | None = None) -> GymWorld:
    """A MiniGrid environment (an id such as ``"MiniGrid-Empty-6x6-v0"``, or a made env) as an
    sbl world: :func:`minigrid_scene`, the named ``actions`` of MiniGrid's action set, its own
    step limit lifted (the trial budget ends a trial), an oracle by breadth-first search over
    the true state and the true state itself for the baselines (both privileged)."""
    try:
        import gymnasium as gym
        import minigrid  # noqa: F401 - registers the MiniGrid-* ids
    except ImportError as e:  # pragma: no cover - depends on the install
        raise ImportError("MiniGrid worlds need the minigrid extra: pip install 'sbl[minigrid]'") from e
    if isinstance(env, str):
        env = gym.make(env)
    u = env.unwrapped
    every = [a.name for a in u.actions]
    missing = [a for a in actions if a not in every]
    if missing:
        raise ValueError(f"MiniGrid has no action {missing[0]!r} (its actions: {', '.join(every)})")
    index = {a: every.index(a) for a in actions}
    u.max_steps = 10**9  # the trial budget, not the environment, ends a trial
    cache: dict[object, int | None] = {}
    search = bfs_oracle(_minigrid_key, tuple(index.values()))

    def oracle(e: Any) -> int | None:
        k = _minigrid_key(e)
        if k not in cache:
            cache[k] = search(e.unwrapped)
        return cache[k]

    return GymWorld(env, minigrid_scene, actions=index, ranges=MINIGRID_RANGES, name=name,
                    oracle=oracle, true_state=_minigrid_key, layout=layout)


def box_scene(space: Any, names: Iterable[str] | None = None
              ) -> tuple[Callable[[Any], Scene], dict[str, tuple[float, float]]]:
    """A scene function for a Box, Discrete or MultiDiscrete observation space, and the ranges
    it declares (each finite bound of the space). SpaceError, naming the space, for any other
    (a Dict, an image: write a scene function for it)."""
    from gymnasium import spaces

    if isinstance(space, spaces.Discrete):
        start = int(space.start)
        return (lambda obs: Scene(None, (Percept("state", (("value", int(obs)),)),)),
                {"state.value": (float(start), float(start + space.n - 1))} if space.n > 1 else {})
    if isinstance(space, spaces.MultiDiscrete):
        if space.nvec.ndim != 1:
            raise SpaceError(f"the observation space {space} is not one-dimensional; "
                             "write a scene function for it")
        low, high = np.zeros(len(space.nvec)), space.nvec.astype(float) - 1
    elif isinstance(space, spaces.Box):
        if len(space.shape) != 1 or space.shape[0] > 64:
            raise SpaceError(f"the observation space {space} is not a vector of up to 64 numbers "
                             "(one percept each); write a scene function for it")
        low, high = space.low.astype(float), space.high.astype(float)
    else:
        raise SpaceError(f"the adapter cannot encode the observation space {space}; "
                         "write a scene function for it (docs/gymnasium.md)")
    n = len(low)
    labels = [f"d{i}" for i in range(n)] if names is None else [str(x) for x in names]
    if len(labels) != n or len(set(labels)) != n:
        raise SpaceError(f"{n} distinct percept names are needed for {space}, not {labels}")
    ranges = {f"{lab}.value": (float(lo), float(hi)) for lab, lo, hi in zip(labels, low, high)
              if np.isfinite(lo) and np.isfinite(hi) and hi > lo}

    def scene(obs: Any) -> Scene:
        v = np.asarray(obs, dtype=float).reshape(-1)
        if v.shape[0] != n:
            raise ValueError(f"an observation of {n} numbers was expected, not {v.shape[0]}")
        return Scene(None, tuple(Percept(lab, (("value", round(float(x), 6)),)) for lab, x in zip(labels, v)))

    return scene, ranges


def box_world(env: Any, names: Iterable[str] | None = None, actions: Iterable[str] | None = None,
              layout: str = "fixed", name: str | None = None) -> GymWorld:
    """An environment with a Box (Discrete, MultiDiscrete) observation space as an sbl world."""
    scene, ranges = box_scene(env.observation_space, names)
    return GymWorld(env, scene, actions=actions, ranges=ranges, name=name, layout=layout)
