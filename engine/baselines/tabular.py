"""Tabular Q-learning, Dyna-Q and a random agent, living by the SBL agent's trial protocol.

Each lives through the same :class:`~engine.agent.body.Body` as the SBL agent (action
names, scenes, the goal signal, declared sensor metadata) and runs trials the same way
(:meth:`TabularAgent.run_trials`): seek the goal for at most ``trial_budget`` actions, then
``random_after_goal`` random actions after a success (learned from like any other), and
gives the same :class:`~engine.agent.life.TrialRecord` rows, filled by a harness's
:class:`~engine.agent.body.Witness`.

The state is the scene, hashed (:class:`SceneKey`): exact for symbolic percepts; for
measured ones (the arena's camera) each attribute binned over the span the world declares.
``state="true"`` keys on the world's true state instead, where the world offers one
(``true_state()``, or a scripted world's ``state``): privileged, and reported as such.

The reward is 1 on the goal signal and 0 otherwise; reaching the goal ends the episode
(a terminal state, no bootstrap), so the random actions after a success, which start on
the goal, teach nothing (in a Gymnasium world the episode has ended and they do nothing). Every random choice comes from one generator seeded
with ``seed``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable
from dataclasses import dataclass
from typing import Any

import numpy as np

from sbl_lang.terms import Scene

from ..agent.body import Body, Witness
from ..agent.life import TrialRecord

#: the baselines by name (``make_baseline``)
BASELINES = ("q-learning", "dyna-q", "random")


@dataclass(frozen=True)
class BaselineConfig:
    """The learners' settings: ``alpha`` the learning rate, ``gamma`` the discount,
    ``epsilon`` the exploration rate (epsilon-greedy, ties broken at random), ``planning`` the
    simulated updates per real step (Dyna-Q, Sutton 1990: 50), ``bins`` the bins per
    declared span for measured percepts; the trial protocol's ``trial_budget`` and
    ``random_after_goal`` as in AgentConfig."""

    seed: int = 0
    alpha: float = 0.5
    gamma: float = 0.95
    epsilon: float = 0.1
    planning: int = 50
    bins: int = 8
    trial_budget: int = 600
    random_after_goal: int = 10
    state: str = "scene"

    def __post_init__(self) -> None:
        for name in ("alpha", "gamma", "epsilon"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and 0.0 <= v <= 1.0):
                raise ValueError(f"{name} is a number from 0 to 1, not {v!r}")
        if self.state not in ("scene", "true"):
            raise ValueError(f"state is 'scene' or 'true', not {self.state!r}")
        for name in ("planning", "bins", "trial_budget", "random_after_goal"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise ValueError(f"{name} is a whole number of 0 or more, not {v!r}")


class SceneKey:
    """A scene as a hashable state: exact percepts, or binned ones where they are measured."""

    def __init__(self, body: Body, bins: int) -> None:
        self.measured = body.measured
        self.bins = max(int(bins), 1)
        self._span = body.span

    def __call__(self, scene: Scene) -> Hashable:
        if not self.measured:
            return frozenset(scene.percepts)
        out = []
        for p in scene.percepts:
            attrs = []
            for k, v in p.attrs:
                if k == "size":  # areas: by octaves
                    attrs.append((k, int(math.log2(max(float(v), 1.0)))))
                else:
                    span = self._span(p.name, k) or (200.0 if k == "value" else 1.0)
                    attrs.append((k, int(float(v) * self.bins // span)))
            out.append((p.name, tuple(attrs)))
        return frozenset(out)


class TabularAgent:
    """The shared trial protocol and epsilon-greedy choice; subclasses learn (or not)."""

    kind = "tabular"

    def __init__(self, world: Any, config: BaselineConfig | None = None,
                 witness: Witness | None = None, log: Callable[[dict], None] | None = None) -> None:
        self.config = config or BaselineConfig()
        self.body = world if isinstance(world, Body) else Body(world)
        self.witness = witness
        self._log = log or (lambda record: None)
        self.rng = np.random.default_rng(self.config.seed)
        if self.config.state == "true":
            fn = getattr(world, "true_state", None)
            if fn is None and hasattr(world, "state"):
                fn = lambda: world.state
            elif fn is not None and not getattr(world, "offers_true_state", True):
                fn = None
            if fn is None or isinstance(world, Body):
                raise ValueError(f"the world {getattr(world, 'name', world)!r} offers no true state")
            self._true: Callable[[], Hashable] | None = fn
        else:
            self._true = None
        self._key = SceneKey(self.body, self.config.bins)
        self.q: dict[tuple[Hashable, str], float] = {}
        self.scene: Scene | None = None
        self.state: Hashable = None
        self.trials: list[TrialRecord] = []
        self.actions_taken = 0

    @property
    def label(self) -> str:
        return self.kind + (" (true state, privileged)" if self._true is not None else "")

    def key(self, scene: Scene) -> Hashable:
        return self._true() if self._true is not None else self._key(scene)

    # ---- choosing
    def greedy(self, state: Hashable, actions: tuple[str, ...]) -> str:
        values = [self.q.get((state, a), 0.0) for a in actions]
        best = max(values)
        ties = [a for a, v in zip(actions, values) if v >= best - 1e-12]
        return ties[int(self.rng.integers(len(ties)))]

    def choose(self, explore_only: bool = False) -> str:
        actions = self.body.actions
        if not actions:
            raise RuntimeError("the body offers no action now")
        if explore_only or self.rng.random() < self.config.epsilon:
            return actions[int(self.rng.integers(len(actions)))]
        return self.greedy(self.state, actions)

    def learn(self, s: Hashable, a: str, r: float, s2: Hashable, done: bool) -> None:
        """One real transition (Q-learning's update; Dyna-Q adds planning)."""

    # ---- the trial protocol
    def start(self, seed: int | None = None) -> None:
        self.scene = self.body.reset(seed=self.config.seed if seed is None else seed)
        self.state = self.key(self.scene)

    def cycle(self, explore_only: bool = False) -> bool:
        action = self.choose(explore_only)
        before, terminal = self.state, self.body.goal
        self.scene = self.body.act(action)
        self.actions_taken += 1
        goal = self.body.goal
        self.state = self.key(self.scene)
        if not terminal:  # a state on the goal is terminal: nothing is learned from leaving it
            self.learn(before, action, 1.0 if goal else 0.0, self.state, goal)
        self._log({"kind": "action", "action": action, "goal": goal, "step": self.body.step,
                   "trial": self.body.trial})
        return goal

    def run_trial(self) -> TrialRecord:
        body = self.body
        trial = body.trial
        seen = self.witness.trial() if self.witness is not None else {}
        first = body.step + 1
        n, reached = 0, False
        while n < self.config.trial_budget:
            n += 1
            if self.cycle():
                reached = True
                break
        if reached:
            for _ in range(self.config.random_after_goal):
                self.cycle(explore_only=True)
        return TrialRecord(trial, seen.get("start", ""), seen.get("platform", ""), n,
                           seen.get("oracle"), reached, first, body.step)

    def run_trials(self, trials: int) -> list[TrialRecord]:
        for i in range(trials):
            if i == 0 and self.scene is None:
                self.start()
            elif i > 0:
                self.scene = self.body.next_trial()
                self.state = self.key(self.scene)
            self.trials.append(self.run_trial())
        return self.trials


class RandomAgent(TabularAgent):
    """Uniformly random actions: the floor any learner should beat."""

    kind = "random"

    def choose(self, explore_only: bool = False) -> str:
        actions = self.body.actions
        return actions[int(self.rng.integers(len(actions)))]


class QLearning(TabularAgent):
    """One-step tabular Q-learning (Watkins 1989), epsilon-greedy."""

    kind = "q-learning"

    def _update(self, s: Hashable, a: str, r: float, s2: Hashable, done: bool) -> None:
        c = self.config
        future = 0.0 if done else max((self.q.get((s2, b), 0.0) for b in self.body.actions), default=0.0)
        old = self.q.get((s, a), 0.0)
        self.q[(s, a)] = old + c.alpha * (r + c.gamma * future - old)

    def learn(self, s: Hashable, a: str, r: float, s2: Hashable, done: bool) -> None:
        self._update(s, a, r, s2, done)


class DynaQ(QLearning):
    """Dyna-Q (Sutton 1990): Q-learning plus ``planning`` updates per step replayed from a
    model of the last outcome of each (state, action) seen."""

    kind = "dyna-q"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.model: dict[tuple[Hashable, str], tuple[float, Hashable, bool]] = {}
        self._seen: list[tuple[Hashable, str]] = []

    def learn(self, s: Hashable, a: str, r: float, s2: Hashable, done: bool) -> None:
        self._update(s, a, r, s2, done)
        if (s, a) not in self.model:
            self._seen.append((s, a))
        self.model[(s, a)] = (r, s2, done)
        for _ in range(self.config.planning):
            ps, pa = self._seen[int(self.rng.integers(len(self._seen)))]
            pr, ps2, pdone = self.model[(ps, pa)]
            self._update(ps, pa, pr, ps2, pdone)


def make_baseline(kind: str, world: Any, seed: int = 0, witness: Witness | None = None,
                  **settings: Any) -> TabularAgent:
    """A baseline by name (``q-learning``, ``dyna-q``, ``random``) with its settings."""
    classes = {"q-learning": QLearning, "dyna-q": DynaQ, "random": RandomAgent}
    if kind not in classes:
        raise ValueError(f"unknown baseline {kind!r} (baselines: {', '.join(BASELINES)})")
    return classes[kind](world, BaselineConfig(seed=seed, **settings), witness=witness)
