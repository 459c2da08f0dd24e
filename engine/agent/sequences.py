"""Executing prediction sequences in a world (SPEC M13, paper §4.1).

A sequence ``[s0, a1, p1, ..., an, pn]`` is run step by step: each action is
taken, the learner learns from the transition as from any other, and the
step's expectation is checked on it — a prediction clause on the transition,
or a recorded scene against the scene now seen. A surprise happens as soon as
a scene does not match; the run stops there. What that means depends on the
kind: a plan or an example is *completed* when nothing surprised, an
experiment is *confirmed* when only its last prediction failed (it was meant
to), an exploration has *done its job* when it surprised the learner.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from sbl_lang.terms import Scene, SceneRef, Sequence

from .goals import Similarity


@dataclass(frozen=True)
class SequenceResult:
    """How a sequence ran: the steps taken, where it was surprised, what it means."""

    name: str
    kind: str
    steps: int
    surprised_at: int | None  # 1-based step whose expectation failed, 0 = the start
    outcome: str
    events: tuple[Any, ...] = field(default=(), compare=False)

    def describe(self) -> str:
        where = "" if self.surprised_at is None else f", surprised at step {self.surprised_at}"
        return f"{self.kind} {self.name}: {self.outcome} ({self.steps} of its steps taken{where})"


class SequenceError(ValueError):
    """A sequence that cannot be run here (unknown scene, unknown action)."""


def _scene(x: Any, scenes: dict[str, Scene]) -> Scene | None:
    if isinstance(x, Scene):
        return x
    if isinstance(x, SceneRef):
        if x.name not in scenes:
            raise SequenceError(f"unknown scene '{x.name}'")
        return scenes[x.name]
    return None


def run_sequence(
    seq: Sequence,
    agent: Any,
    scenes: dict[str, Scene] | None = None,
    similarity: Similarity | None = None,
    on_step: Callable[[Any], None] | None = None,
) -> SequenceResult:
    """Run one sequence with an :class:`~engine.agent.Agent` in its world."""
    if seq.kind == "advice":
        raise SequenceError(f"advice '{seq.name}' goes into the model, it is not run (use --advice)")
    scenes = dict(scenes or {})
    scenes.update(agent.learner.model.scenes)
    sim = similarity or agent.config.similarity
    goals = agent.goals
    if agent.scene is None:
        agent.start()
    for st in seq.steps:
        if st.action not in agent.body.actions:
            raise SequenceError(
                f"{seq.kind} '{seq.name}' uses action '{st.action}', which the world does not offer "
                f"(it offers {', '.join(agent.body.actions)})"
            )
    # the start: a scene to be in, or a condition to hold
    start_scene = _scene(seq.start, scenes)
    if start_scene is not None:
        ok = _matches(goals, sim, agent.scene, start_scene)
    else:
        ok = agent.learner.holds(seq.start, agent.scene)
    if not ok:
        return SequenceResult(seq.name, seq.kind, 0, 0, "not applicable: the start does not hold here")
    events: list[Any] = []
    n = len(seq.steps)
    for i, st in enumerate(seq.steps, 1):
        before = agent.scene
        rec = agent.cycle(action=st.action)
        events.extend(rec.events)
        if on_step:
            on_step(rec)
        expect_scene = _scene(st.expect, scenes)
        if expect_scene is not None:
            met = _matches(goals, sim, agent.scene, expect_scene)
        else:
            met = agent.learner.predicted(st.expect, before, agent.scene)
        if not met:
            agent.emit({"kind": "sequence-surprise", "sequence": seq.name, "at": i})
            if seq.kind == "experiment":
                outcome = "confirmed: its last prediction failed, as designed" if i == n else "refuted early"
            elif seq.kind == "exploration":
                outcome = "surprised the learner, as meant"
            else:
                outcome = "surprised"
            return SequenceResult(seq.name, seq.kind, i, i, outcome, tuple(events))
    outcome = {
        "experiment": "not confirmed: every prediction held",
        "exploration": "no surprise",
    }.get(seq.kind, "completed")
    return SequenceResult(seq.name, seq.kind, n, None, outcome, tuple(events))


def _matches(goals: Any, sim: Similarity, seen: Scene, recorded: Scene) -> bool:
    from sbl_lang.terms import Goal

    probe = Goal(recorded.name or "scene", recorded.percepts)
    old = goals.similarity
    goals.similarity = sim
    try:
        return goals.similar(seen, probe)
    finally:
        goals.similarity = old
