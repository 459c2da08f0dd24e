"""Noticing when greedy planning goes round in circles (SPEC M11; paper §4.3).

The paper: "When there are multiple goals to be achieved with arbitrary orders,
our greedy search method may cause oscillations in selecting which goal to
achieve first. This situation can be detected but it consumes several actions
while planning." An :class:`OscillationDetector` is told, after every planned
step, what the plan worked for (its target: a goal, or a goal and subgoal), the
action it chose, the scene it was chosen in and the target's distance there. It
reports two signs, each within the last ``window`` planned steps and each only
while nothing gets closer:

- **goals**: the target alternates between two (``A, B, A, B``: ``repeats``
  returns to each), and neither target's distance fell below the best it had
  when the alternation began (by ``margin``);
- **scenes**: the agent is back, for the ``repeats``-th time, in a scene it
  planned from before for the same target (the planned actions undo each
  other, or do nothing), and the distance is no smaller than on those visits.

Each oscillation is reported once, as an event dict in the agent's log format
(``kind`` ``oscillation``, ``goal``, ``pattern``, ``detail``, and ``between``: the
two targets, or ``actions``: the actions taken since the first visit), and
the detector starts watching afresh. Pure: no world, no randomness.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import dataclass
from typing import Any

from sbl_lang.terms import Scene


@dataclass(frozen=True)
class Step:
    """One planned step as the detector saw it."""

    target: str
    action: str
    scene: Hashable
    distance: float


def scene_key(scene: Any) -> Hashable:
    """What makes two scenes the same by default: the same percepts, in any order."""
    if isinstance(scene, Scene):
        return frozenset(scene.percepts)
    if isinstance(scene, dict):
        return frozenset((o, tuple(sorted(a.items()))) for o, a in scene.items())
    return scene


class OscillationDetector:
    """Watches planned steps for goals or scenes that come back without progress.

    ``key(scene)`` says which scenes count as the same (default: equal
    percepts; an agent in a noisy world passes a coarser key, such as its
    place).
    """

    def __init__(self, window: int = 8, repeats: int = 2, margin: float = 0.02,
                 key: Callable[[Any], Hashable] = scene_key) -> None:
        if window < 2 or repeats < 1:
            raise ValueError("window must be at least 2 and repeats at least 1")
        self.window, self.repeats, self.margin, self.key = window, repeats, margin, key
        self.steps: list[Step] = []
        self.reported = 0

    def reset(self) -> None:
        """Forget the steps seen (a goal reached, a new trial, an oscillation broken)."""
        self.steps.clear()

    def observe(self, target: str, action: str, scene: Any, distance: float,
                step: int | None = None) -> dict | None:
        """Note one planned step; an ``oscillation`` event dict when it completes one, else None."""
        self.steps.append(Step(target, action, self.key(scene), float(distance)))
        del self.steps[:-self.window]
        ev = self._goals() or self._scenes()
        if ev is None:
            return None
        self.reported += 1
        self.reset()
        ev = {"kind": "oscillation", "goal": target, **ev}
        if step is not None:
            ev["step"] = step
        return ev

    def _goals(self) -> dict | None:
        runs: list[list[Step]] = []
        for s in self.steps:
            if runs and runs[-1][0].target == s.target:
                runs[-1].append(s)
            else:
                runs.append([s])
        need = 2 * self.repeats
        if len(runs) < need:
            return None
        last = runs[-need:]
        a, b = last[0][0].target, last[1][0].target
        if a == b or any(r[0].target != (a if i % 2 == 0 else b) for i, r in enumerate(last)):
            return None
        for t in (a, b):
            mine = [r for r in last if r[0].target == t]
            first = min(s.distance for s in mine[0])
            later = min(s.distance for r in mine[1:] for s in r)
            if later < first - self.margin:
                return None  # this goal did get closer
        return {"pattern": "goals", "between": [a, b],
                "detail": f"the plans alternated between {a} and {b} {self.repeats} times "
                          "without getting closer to either"}

    def _scenes(self) -> dict | None:
        now = self.steps[-1]
        before = [s for s in self.steps[:-1] if s.scene == now.scene and s.target == now.target]
        if len(before) < self.repeats:
            return None
        if now.distance < min(s.distance for s in before) - self.margin:
            return None
        actions = [s.action for s in self.steps[self.steps.index(before[0]):]]
        return {"pattern": "scenes", "actions": actions,
                "detail": f"planned from the same scene {len(before) + 1} times for {now.target} "
                          f"without getting closer (actions {', '.join(actions)})"}
