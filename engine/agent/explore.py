"""Choosing an action when no plan gives one (SPEC §3 life cycle, M12 advice).

Exploration is seeded and biased towards what the agent has not learned yet:
actions it has tried less in this kind of situation, and actions whose
predictions keep failing there. Advice weighs in: a ``never`` action is never
chosen where its condition holds; ``rarely`` and ``sometimes`` lower its chance.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np

from sbl_lang.terms import Scene

#: how much an advice weight multiplies an action's chance (and divides its planning cost)
ADVICE_FACTORS = {"never": 0.0, "rarely": 0.1, "sometimes": 0.5}


def situation(scene: Scene) -> frozenset[str]:
    """A coarse key for 'this kind of situation': which objects are in view."""
    return frozenset(p.name for p in scene.percepts)


@dataclass
class Explorer:
    """Counts tries and surprises per (situation, action) and samples accordingly."""

    rng: np.random.Generator
    situation: Callable[[Scene], object] = field(default=lambda scene: situation(scene))
    novelty: float = 2.0
    surprise: float = 1.0
    tries: dict = field(default_factory=lambda: defaultdict(int))
    surprises: dict = field(default_factory=lambda: defaultdict(int))

    def record(self, scene: Scene, action: str, surprised: bool) -> None:
        key = (self.situation(scene), action)
        self.tries[key] += 1
        if surprised:
            self.surprises[key] += 1

    def weights(self, scene: Scene, actions: Iterable[str], advice: Callable[[Scene, str], float]) -> dict[str, float]:
        sit = self.situation(scene)
        out: dict[str, float] = {}
        for a in actions:
            n = self.tries[(sit, a)]
            s = self.surprises[(sit, a)]
            w = 1.0 + self.novelty / (1.0 + n) + self.surprise * (s + 1.0) / (n + 2.0)
            out[a] = w * advice(scene, a)
        return out

    def choose(self, scene: Scene, actions: Iterable[str], advice: Callable[[Scene, str], float]) -> str | None:
        """A biased random action, or None when advice forbids every action here."""
        w = self.weights(scene, list(actions), advice)
        names = [a for a in w if w[a] > 0]
        if not names:
            return None
        p = np.array([w[a] for a in names], dtype=float)
        p /= p.sum()
        return names[int(self.rng.choice(len(names), p=p))]

    def uniform(self, scene: Scene, actions: Iterable[str], advice: Callable[[Scene, str], float]) -> str | None:
        """A plain random action (after a goal, or once the goal is thought moved), advice still obeyed."""
        names = [a for a in actions if advice(scene, a) > 0]
        if not names:
            return None
        factors = np.array([advice(scene, a) for a in names], dtype=float)
        factors /= factors.sum()
        return names[int(self.rng.choice(len(names), p=factors))]
