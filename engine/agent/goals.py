"""The dynamic list of goal scenes for a hidden goal (SPEC M11, paper §4.6).

While the robot is on the hidden goal it records what it sees as goal scenes,
one per kind of view (a scene is added only if no similar one is listed);
meeting a similar scene on the goal counts a success, reaching a listed scene
without the goal signal counts a failure. The agent tracks the scene with the
best success ratio; when every listed scene has been tried in vain it
concludes that the goal moved, unless the failures were at look-alikes: views that
came without the goal signal before, while the goal stayed (each failure's
``chance``; the conclusion needs their product at most ``moved_chance``). With ``forget_moved`` the scenes listed when it
concluded so are forgotten for tracking (the paper, §1: the robot "will first be
surprised and then gradually forget the old goal") until one is met on the goal
again: after a second move only the scenes found since the first are tried (off
here, the paper's plain rule; the agent turns it on, ``HomingConfig.forget_moved``).
Pure: no world, no randomness.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from sbl_lang.terms import Goal, Percept, Scene

from .body import REFERENCE_SPANS


@dataclass(frozen=True)
class Similarity:
    """When a scene counts as the same view as a goal scene.

    Sizes and scalar values compare relatively, locations absolutely; an object
    present in one and not the other makes them different. The absolute
    tolerances are in the units of a 160 x 120 image (``reference``): ``xy_abs``
    pixels, ``value_abs`` on a span of 200; given the span the world declares for
    an attribute (``span``), they scale to it, so 14 pixels of 160 are 0.53 of a
    column in a view 7 cells wide.
    """

    size_rel: float = 0.35
    value_rel: float = 0.25
    value_abs: float = 4.0
    xy_abs: float = 14.0
    #: the spans of x, y and a value that the absolute tolerances are written for
    reference: tuple[float, float, float] = (
        REFERENCE_SPANS["x"], REFERENCE_SPANS["y"], REFERENCE_SPANS["value"])

    def close(self, attr: str, a: float, b: float, span: float | None = None) -> bool:
        if attr in ("x", "y"):
            ref = self.reference[0] if attr == "x" else self.reference[1]
            return abs(a - b) <= self.xy_abs * (span / ref if span else 1.0)
        if attr == "size":
            return abs(a - b) <= self.size_rel * max(abs(a), abs(b), 1.0)
        tol = self.value_abs * (span / self.reference[2] if span else 1.0)
        return abs(a - b) <= max(tol, self.value_rel * max(abs(a), abs(b)))


@dataclass(frozen=True)
class GoalEvent:
    """What happened to the goal list, for the event log."""

    kind: str  # goal-added | goal-success | goal-failure | goal-moved | goal-doubted | goal-tracking
    goal: str | None
    step: int
    detail: str = ""

    def describe(self) -> str:
        who = f" {self.goal}" if self.goal else ""
        return f"step {self.step}  {self.kind}{who}  {self.detail}".rstrip()

    def to_dict(self) -> dict:
        return {"kind": self.kind, "goal": self.goal, "step": self.step, "detail": self.detail}


def success_ratio(g: Goal) -> float:
    """Laplace-smoothed ratio of successes, so a new scene (1 success) beats a scene that failed."""
    return (g.successes + 1) / (g.successes + g.failures + 2)


@dataclass
class GoalList:
    """The agent's goal scenes; ``goals`` is the learner model's list, edited in place.

    ``features`` says which object attributes take part in similarity (the
    agent passes the relevant ones, so a random sensor cannot make every view
    look new).
    """

    goals: list[Goal]
    similarity: Similarity = field(default_factory=Similarity)
    features: Callable[[str, str], bool] = lambda obj, attr: True
    #: the span of an attribute the tolerances scale to (None: the reference image's)
    spans: Callable[[str, str], float | None] = lambda obj, attr: None
    tried: set[str] = field(default_factory=set)
    failed: set[str] = field(default_factory=set)
    moved: bool = False
    current: str | None = None
    #: forget, for tracking, the scenes listed when the goal was concluded moved
    forget_moved: bool = False
    #: the scenes listed when the goal was last concluded moved, not met on the goal since
    stale: set[str] = field(default_factory=set)
    #: whether a scene given up (not reached in the tracking budget) counts towards "moved";
    #: False: only scenes reached without the signal (failed) do, the paper's "tried"
    give_ups_conclude: bool = True
    #: the chance, by what the agent has seen, that every failure since the goal was last met
    #: happened with the goal still in place (the product of each failure's ``chance``)
    evidence: float = 1.0
    #: the goal is concluded moved when every scene was tried in vain and ``evidence`` is at
    #: most this; otherwise the scenes are tried again (a look-alike is no proof of a move)
    moved_chance: float = 0.25
    #: every scene was tried in vain at look-alikes this trial: search, believing nothing moved
    doubted: bool = False

    # ---- similarity
    def _view(self, percepts: Iterable[Percept]) -> dict[str, dict[str, float]]:
        out: dict[str, dict[str, float]] = {}
        for p in percepts:
            attrs = {k: float(v) for k, v in p.attrs if self.features(p.name, k)}
            if attrs or self.features(p.name, "exists"):
                out[p.name] = attrs
        return out

    def similar(self, scene: Scene, goal: Goal | Scene) -> bool:
        a, b = self._view(scene.percepts), self._view(goal.percepts)
        if set(a) != set(b):
            return False
        for obj, attrs in b.items():
            for attr, v in attrs.items():
                w = a[obj].get(attr)
                if w is not None and not self.similarity.close(attr, w, v, self.spans(obj, attr)):
                    return False
        return True

    def find_similar(self, scene: Scene) -> Goal | None:
        for g in self.goals:
            if self.similar(scene, g):
                return g
        return None

    # ---- updates
    def _replace(self, old: Goal, new: Goal) -> None:
        self.goals[self.goals.index(old)] = new

    def _new_name(self) -> str:
        used = {g.name for g in self.goals}
        k = len(self.goals) + 1
        while f"g{k}" in used:
            k += 1
        return f"g{k}"

    def on_goal(self, scene: Scene, step: int) -> GoalEvent:
        """The goal signal is on in this scene: add it or count a success."""
        self.moved = False
        self.doubted = False
        self.tried.clear()
        self.failed.clear()
        self.evidence = 1.0
        g = self.find_similar(scene)
        if g is not None:
            self.stale.discard(g.name)
        if g is None:
            name = self._new_name()
            self.goals.append(Goal(name, scene.percepts, 1, 0))
            return GoalEvent("goal-added", name, step, f"{len(self.goals)} goal scenes")
        new = Goal(g.name, g.percepts, g.successes + 1, g.failures)
        self._replace(g, new)
        return GoalEvent("goal-success", g.name, step, f"successes {new.successes} failures {new.failures}")

    def on_reached_without_goal(self, name: str, step: int, chance: float = 0.0) -> list[GoalEvent]:
        """A tracked goal scene was reached but no goal signal came: a failure.

        ``chance`` is how often this view came without the goal signal before while the goal
        stayed where it was (the agent's count at the place, engine/agent/life.py): 0 for a
        view only ever seen on the goal, whose failure is the paper's proof of a move; near
        1 for a look-alike of a view elsewhere, whose failure proves little."""
        self.evidence *= min(max(float(chance), 0.0), 1.0)
        out: list[GoalEvent] = []
        for g in self.goals:
            if g.name == name:
                new = Goal(g.name, g.percepts, g.successes, g.failures + 1)
                self._replace(g, new)
                out.append(GoalEvent("goal-failure", name, step, f"successes {new.successes} failures {new.failures}"))
                break
        self.tried.add(name)
        self.failed.add(name)
        if self.current == name:
            self.current = None
        return out + self._moved_if_all_tried(step)

    def _moved_if_all_tried(self, step: int) -> list[GoalEvent]:
        """Every listed scene tried in vain, failed or given up, in any order: the goal moved.

        With ``give_ups_conclude`` off, every scene must have been reached without the
        signal (failed): not reaching a scene says nothing of where the goal is."""
        done = self.tried if self.give_ups_conclude else self.failed
        if self.goals and all(g.name in done or self.forgotten(g.name) for g in self.goals):
            if self.evidence <= self.moved_chance:
                return [self._conclude_moved(step)]
            # every scene tried, but at look-alikes: no proof of a move. The scenes and their
            # counts stay as they are; the agent searches elsewhere for the rest of the trial
            self.doubted = True
            return [GoalEvent("goal-doubted", None, step,
                              f"every goal scene tried in vain, but where views like them came "
                              f"without the goal before (chance {self.evidence:.2f}): not moved; "
                              "searching this trial")]
        return []

    def forgotten(self, name: str) -> bool:
        """``forget_moved``: listed when the goal was last concluded moved, not met on it since."""
        return self.forget_moved and name in self.stale

    def _conclude_moved(self, step: int) -> GoalEvent:
        """Every listed scene was tried in vain: the goal moved.

        The goal is elsewhere now, so no listed scene may outrank a scene found
        after the move: each gets at least as many failures as successes.
        """
        self.moved = True
        self.stale = {g.name for g in self.goals}
        for i, g in enumerate(self.goals):
            if g.failures < g.successes:
                self.goals[i] = Goal(g.name, g.percepts, g.successes, g.successes)
        return GoalEvent("goal-moved", None, step, f"all {len(self.goals)} goal scenes tried in vain")

    def give_up(self, name: str, step: int) -> list[GoalEvent]:
        """A goal scene the planner could not reach in its budget counts as tried, not failed
        (and, with ``give_ups_conclude``, as evidence of a move)."""
        self.tried.add(name)
        if self.give_ups_conclude:
            self.evidence = 0.0
        if self.current == name:
            self.current = None
        return self._moved_if_all_tried(step)

    def untried(self) -> list[Goal]:
        """The goal scenes not tried in this trial and not forgotten, in the list's order."""
        return [g for g in self.goals if g.name not in self.tried and not self.forgotten(g.name)]

    def best(self) -> Goal | None:
        """The untried goal scene with the best success ratio (ties: more successes, then name),
        not forgotten."""
        candidates = self.untried()
        if not candidates or self.moved or self.doubted:
            return None
        return max(candidates, key=lambda g: (success_ratio(g), g.successes, _neg_name(g.name)))

    def get(self, name: str) -> Goal | None:
        for g in self.goals:
            if g.name == name:
                return g
        return None


def _neg_name(name: str) -> tuple:
    # earlier names win ties: compare by negative codepoints
    return tuple(-ord(c) for c in name)


def matches(scene: Scene, goal: Goal | Scene, tolerance: Callable[[str], float] | None = None) -> bool:
    """Does ``scene`` have what a goal a user wrote lists? (paper §4.3: a goal state is "a scene
    with a set of desired features").

    Every object the goal names must be in view, and every attribute it gives must be in
    the scene's percept and equal to it within ``tolerance(attr)`` (the learner's
    tolerances, the comparison the rules use; None: exactly). Objects and attributes the
    goal does not name are not looked at, so ``goal lit: lamp(value=1).`` is reached
    whatever else is in view. (A goal scene the agent recorded on the goal signal is a
    whole view and is compared whole, by :meth:`GoalList.similar`.)

    >>> from sbl_lang import loads
    >>> doc = loads("goal lit: lamp(value=1). scene s: lamp(value=1), switch(value=1), wall.")
    >>> goal, scene = doc.statements
    >>> matches(scene, goal), matches(scene.renamed(None), loads("goal g: lamp(value=0).").statements[0])
    (True, False)
    """
    have = {p.name: dict(p.attrs) for p in scene.percepts}
    for p in goal.percepts:
        attrs = have.get(p.name)
        if attrs is None:
            return False
        for attr, v in p.attrs:
            w = attrs.get(attr)
            if w is None or abs(float(w) - float(v)) > (tolerance(attr) if tolerance else 0.0):
                return False
    return True
