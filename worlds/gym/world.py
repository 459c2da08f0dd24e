"""Gymnasium environments as sbl worlds: :class:`GymWorld`.

Any ``gymnasium.Env`` with a discrete action space becomes a source of scenes the SBL
agent (and the baselines) can live in, given a *scene function*: the user's rule for
turning one observation into the percepts the agent sees. The protocol:

    scene_fn(observation) -> Scene | Iterable[Percept]

a pure function of the observation (no environment state), returning objects with
numeric attributes (``size``, ``x``, ``y``, ``value`` or any other name). The world
checks the first scene it makes (at ``reset``, before any run) and every one after it:
anything else is a :class:`SceneFunctionError` naming the value.

The goal signal is the environment's success: an episode that ends ``terminated`` with a
reward above 0. After that the episode is over, so the world holds its last scene and
the goal signal on; actions are no-ops until the next trial (the agent's random actions
after a success then learn nothing new, which is what an ended episode means).

Trials map onto episodes: ``reset(seed)`` starts trial 1 with ``env.reset(seed=seed)``;
``next_trial()`` starts the next episode with the same seed when ``layout="fixed"`` (the
water-maze protocol: the same start and the same goal every trial; the default) or with
``seed + trial - 1`` when ``layout="fresh"`` (a new layout each trial). An episode cut
short by the environment (``truncated``) starts a new episode of the same trial with
the next seed of that sequence, and ``truncations`` counts them; the ready adapters lift
MiniGrid's own step limit so that the trial budget, not the environment, ends a trial.
The environment's randomness is its own, seeded from the world's seed; the agent's comes
from its own seed (AgentConfig.seed): two different generators.
"""

from __future__ import annotations

import copy
from collections import deque
from collections.abc import Callable, Iterable, Mapping
from numbers import Real
from typing import Any, ClassVar

import numpy as np

from sbl_lang.terms import Event, Percept, Scene

from ..base import Clocked, check_seed


class SceneFunctionError(ValueError):
    """A scene function returned something that is not a scene."""


class SpaceError(ValueError):
    """An environment's space the adapter cannot use (an action space that is not discrete,
    an observation space it cannot encode)."""


SceneFn = Callable[[Any], "Scene | Iterable[Percept]"]


def as_scene(value: object) -> Scene:
    """A scene function's answer as a Scene, or a SceneFunctionError that names it."""
    if isinstance(value, Scene):
        percepts = value.percepts
    elif isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Iterable):
        raise SceneFunctionError(
            f"a scene function returns a Scene or percepts, not {_short(value)}")
    else:
        percepts = tuple(value)
    names = set()
    for p in percepts:
        if not isinstance(p, Percept):
            raise SceneFunctionError(f"a scene holds percepts, not {_short(p)}")
        if p.name in names:
            raise SceneFunctionError(f"a scene holds one percept per object; '{p.name}' twice")
        names.add(p.name)
        for k, v in p.attrs:
            if isinstance(v, bool) or not isinstance(v, Real) or not np.isfinite(float(v)):
                raise SceneFunctionError(
                    f"percept {p.name}: attribute {k} is a finite number, not {_short(v)}")
    return Scene(None, tuple(percepts))


def _short(value: object) -> str:
    text = repr(value)
    return f"{type(value).__name__} {text[:60]}{'...' if len(text) > 60 else ''}"


def discrete_actions(env: Any, names: Iterable[str] | None) -> list[str]:
    """The action names for a Discrete action space (``a0``, ``a1``... unless named)."""
    from gymnasium import spaces

    space = env.action_space
    if not isinstance(space, spaces.Discrete):
        raise SpaceError(f"the action space is {space}; the SBL agent takes named actions, so "
                         "an environment for it has a Discrete action space")
    n = int(space.n)
    if names is None:
        return [f"a{i}" for i in range(n)]
    names = [str(a) for a in names]
    if len(names) != n or len(set(names)) != n:
        raise SpaceError(f"{n} distinct action names are needed for {space}, not {names}")
    return names


class GymWorld(Clocked):
    """A ``gymnasium.Env`` as an sbl World (see the module docstring).

    Parameters
    ----------
    env
        The environment (made by the caller; closed by :meth:`close`).
    scene_fn
        Observation -> scene (the protocol above).
    actions
        Names for the actions ``0..n-1`` of the Discrete action space, or a mapping
        name -> index to offer only some of them (default ``a0``, ``a1``...).
    ranges
        The percept ranges the world declares, ``{"x": (lo, hi), ...}`` (per attribute,
        or per ``"object.attr"``): what the agent scales its tolerances and distances by.
    oracle
        ``oracle(env) -> int | None``, the fewest actions to the goal from the current
        state (privileged; for the harness's records only), or None.
    true_state
        ``true_state(env) -> hashable``, the environment's true state (privileged; the
        baselines' labelled variant only), or None.
    layout
        ``"fixed"``: every trial is an episode from the same seed; ``"fresh"``: a new one.
    """

    render_modes: tuple[str, ...] = ("rgb_array",)
    metadata: ClassVar[dict[str, list[str]]] = {"render_modes": ["rgb_array"]}

    def __init__(
        self,
        env: Any,
        scene_fn: SceneFn,
        actions: Iterable[str] | Mapping[str, int] | None = None,
        ranges: Mapping[str, tuple[float, float]] | None = None,
        name: str | None = None,
        oracle: Callable[[Any], int | None] | None = None,
        true_state: Callable[[Any], object] | None = None,
        layout: str = "fixed",
    ) -> None:
        if layout not in ("fixed", "fresh"):
            raise ValueError(f"layout is 'fixed' or 'fresh', not {layout!r}")
        if not callable(scene_fn):
            raise SceneFunctionError(f"the scene function is a callable, not {_short(scene_fn)}")
        self.env = env
        if isinstance(actions, Mapping):
            every = discrete_actions(env, None)
            self._index = {}
            for a, i in actions.items():
                if not isinstance(i, (int, np.integer)) or not 0 <= int(i) < len(every):
                    raise SpaceError(f"action {a!r}: index {i!r} is not in {env.action_space}")
                self._index[str(a)] = int(i)
        else:
            self._index = {a: i for i, a in enumerate(discrete_actions(env, actions))}
        self._scene_fn = scene_fn
        self._ranges = {k: (float(lo), float(hi)) for k, (lo, hi) in (ranges or {}).items()}
        for k, (lo, hi) in self._ranges.items():
            if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
                raise ValueError(f"percept range {k}: ({lo:g}, {hi:g}) is not a finite range")
        spec = getattr(env, "spec", None)
        self.name = name or (spec.id if spec is not None else type(env).__name__)
        self._oracle_fn = oracle
        self._true_state_fn = true_state
        self.layout = layout
        self._seed: int | None = None
        self._episode_seed: int | None = None
        self._started = False
        self._step = 0
        self._trial = 1
        self._applied: tuple[Event, ...] = ()
        self._scene: Scene | None = None
        self._goal = False
        self._over = False
        self._episodes = 0
        #: episodes the environment cut short (truncated) inside a trial
        self.truncations = 0
        self._oracle_cache: dict[object, int | None] = {}

    # ---- the World protocol
    @property
    def actions(self) -> tuple[str, ...]:  # step, trial, applied: Clocked's
        return tuple(self._index)

    @property
    def goal(self) -> bool:
        return self._goal

    @property
    def sensor_metadata(self) -> dict[str, object]:
        """Declared: the percept ranges given at construction; percepts are symbols (exact)."""
        out: dict[str, object] = {"measured": False}
        if self._ranges:
            out["ranges"] = dict(self._ranges)
        return out

    def reset(self, seed: int | None = None) -> Scene:
        """Trial 1: the first episode, from ``seed`` (None: the environment's own entropy)."""
        check_seed(seed)
        self._seed = None if seed is None else int(seed)
        self._step, self._trial, self._episodes = 0, 1, 0
        self.truncations = 0
        self._started = True
        return self._new_episode()

    def next_trial(self) -> Scene:
        self._need_reset()
        self._trial += 1
        return self._new_episode()

    def act(self, action: str) -> Scene:
        self._need_reset()
        if action not in self._index:
            raise ValueError(f"unknown action '{action}' (available: {', '.join(self._index)})")
        self._step += 1
        self._applied = ()
        if self._over:  # the episode ended on the goal: nothing happens until the next trial
            assert self._scene is not None
            return self._scene
        obs, reward, terminated, truncated, _ = self.env.step(self._index[action])
        self._scene = self._to_scene(obs)
        if terminated:
            self._goal = float(reward) > 0
            self._over = True
            if not self._goal:  # ended without success (lava): the next episode of the trial
                self._over = False
                return self._new_episode(same_trial=True)
        elif truncated:
            self.truncations += 1
            return self._new_episode(same_trial=True)
        return self._scene

    def apply(self, event: Event) -> None:
        raise ValueError("a Gymnasium world takes no events (its environment has its own)")

    def oracle(self) -> int | None:
        if self._oracle_fn is None or not self._started:
            return None
        if self._goal:
            return 0
        return self._oracle_fn(self.env)

    def true_state(self) -> object:
        """The environment's true state (privileged; None when the world offers none)."""
        if self._true_state_fn is None:
            return None
        return self._true_state_fn(self.env)

    @property
    def offers_true_state(self) -> bool:
        return self._true_state_fn is not None

    def render(self, mode: str = "rgb_array") -> np.ndarray:
        if mode != "rgb_array":
            raise ValueError(f"unknown render mode '{mode}' (modes: rgb_array)")
        self._need_reset()
        frame = self.env.render()
        if frame is None:
            raise ValueError("the environment renders nothing (make it with render_mode='rgb_array')")
        return np.asarray(frame)

    def describe_state(self) -> str:
        if not self._started:
            return ""
        u = getattr(self.env, "unwrapped", self.env)
        pos, d = getattr(u, "agent_pos", None), getattr(u, "agent_dir", None)
        if pos is not None:
            return f"({int(pos[0])}, {int(pos[1])}) dir {d}"
        return f"episode seed {self._episode_seed}"

    def close(self) -> None:
        self.env.close()

    # ---- inside
    def _need_reset(self) -> None:
        if not self._started:
            raise RuntimeError("reset() the world before acting in it")

    def _new_episode(self, same_trial: bool = False) -> Scene:
        self._episodes += 1
        if self._seed is None:
            seed = None
        elif self.layout == "fixed" and not same_trial:
            seed = self._seed
        else:  # a fresh layout per trial, or the next episode of a trial cut short
            seed = self._seed + self._episodes - 1
        self._episode_seed = seed
        obs, _ = self.env.reset(seed=seed)
        self._goal = False
        self._over = False
        self._applied = ()
        self._scene = self._to_scene(obs)
        return self._scene

    def _to_scene(self, obs: object) -> Scene:
        return as_scene(self._scene_fn(obs))


def bfs_oracle(key: Callable[[Any], object], actions: Iterable[int], limit: int = 20000
               ) -> Callable[[Any], int | None]:
    """An oracle by breadth-first search over copies of the environment: the fewest actions to
    an episode that ends with a reward above 0 (None: none within ``limit`` states). ``key``
    names an environment's state, so that states met twice are searched once."""
    acts = tuple(actions)

    def oracle(env: Any) -> int | None:
        start = copy.deepcopy(env)
        seen = {key(start)}
        queue = deque([(start, 0)])
        while queue and len(seen) < limit:
            e, d = queue.popleft()
            for a in acts:
                f = copy.deepcopy(e)
                _, r, term, trunc, _ = f.step(a)
                if term and float(r) > 0:
                    return d + 1
                if term or trunc:
                    continue
                k = key(f)
                if k not in seen:
                    seen.add(k)
                    queue.append((f, d + 1))
        return None

    return oracle
