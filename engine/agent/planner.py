"""Planning to a goal scene with the learned rules (SPEC M11, paper §4.3).

Goal regression with a greedy search: the differences between the current
scene and the goal say which feature transitions are needed (an object must
appear or vanish, a size or a location must grow or shrink). The abstracted
rules ``C0 -> a -> Px`` and the active rules say which actions bring which
transitions about where their conditions hold; those actions are the
candidates, and when none applies the planner regresses to the condition of
an abstract rule that would (a subgoal). The details are filled in from the
full model: each rule that fires predicts how much its features change, read
off the transition it was learned from (its base scenes), so the planner can
look a few actions ahead on predicted scenes and take the first action of the
sequence that brings the goal closest. The agent re-plans after every action.

Pure: it reads the learner's model and never changes it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from itertools import product

from sbl_lang.terms import Goal, Percept, Scene

from .places import PlaceGraph

SceneDict = dict[str, dict[str, float]]


@dataclass(frozen=True)
class PlanConfig:
    """How far and how carefully the planner looks.

    ``depth`` is the look-ahead in actions; ``step_cost`` the price of one
    action in units of goal distance; ``presence`` the distance of one object
    missing from, or extra to, the goal view; ``margin`` how much closer a plan
    must bring the goal to be worth taking.
    """

    depth: int = 3
    step_cost: float = 0.04
    presence: float = 1.0
    margin: float = 0.02
    neighbours: int = 1
    memory: int = 0
    place_radius: float = 0.12
    place_neighbours: int = 5
    place_reach: float = 1.0
    use_places: bool = True
    place_values: str = "likely"
    width: float = 160.0
    height: float = 120.0


@dataclass(frozen=True)
class Plan:
    """The chosen actions, the predicted scenes after each and the goal distance they reach."""

    actions: tuple[str, ...]
    distance_now: float
    distance_after: float
    subgoal: str | None = None

    @property
    def action(self) -> str:
        return self.actions[0]


def to_dict(scene: Scene) -> SceneDict:
    return {p.name: {k: float(v) for k, v in p.attrs} for p in scene.percepts}


def to_scene(sd: Mapping[str, Mapping[str, float]]) -> Scene:
    return Scene(None, tuple(Percept(o, tuple((k, _num(v)) for k, v in a.items())) for o, a in sd.items()))


def _num(v: float) -> float | int:
    r = round(v, 1)
    return int(r) if float(r).is_integer() else r


class Planner:
    """Greedy goal regression over a learner's rules.

    ``learner`` is an :class:`engine.Learner`; ``cost(scene, action)`` adds the
    price of advice (``rarely`` and ``sometimes`` cost more, ``never`` is
    infinite where its condition holds); ``features(obj, attr)`` says which
    features count towards the goal distance (the relevant ones).
    """

    def __init__(
        self,
        learner,
        config: PlanConfig | None = None,
        cost: Callable[[Scene, str], float] | None = None,
        features: Callable[[str, str], bool] | None = None,
    ) -> None:
        self.learner = learner
        self.config = config or PlanConfig()
        self.cost = cost or (lambda s, a: 0.0)
        self.features = features or (lambda o, a: True)
        self._effects_cache: dict = {}
        self._cases: dict = {}
        #: remembered transitions per action: (scene before, scene after, True)
        self.memory: dict[str, list[tuple[SceneDict, SceneDict, bool]]] = {}

        self.places = PlaceGraph(radius=self.config.place_radius, features=self.features,
                                 values=self.config.place_values)

    def remember(self, before: Scene, action: str, after: Scene) -> None:
        """Learn from a transition the agent lived through: its places and, if kept, the case."""
        self.places.add(before, action, after)
        if self.config.memory:
            cases = self.memory.setdefault(action, [])
            cases.append((to_dict(before), to_dict(after), True))
            if len(cases) > self.config.memory:
                del cases[0]

    # ---- goal distance
    def distance(self, sd: Mapping[str, Mapping[str, float]], goal: SceneDict, all_features: bool = False) -> float:
        """How far a scene is from a goal view: presence mismatches, then relative differences."""
        cfg = self.config
        d = 0.0
        for obj, gattrs in goal.items():
            attrs = sd.get(obj)
            if attrs is None:
                d += cfg.presence
                continue
            for attr, gv in gattrs.items():
                v = attrs.get(attr)
                if v is None:
                    continue
                if attr == "x":
                    d += abs(v - gv) / cfg.width
                elif attr == "y":
                    d += abs(v - gv) / cfg.height
                elif attr == "size":
                    d += abs(math.log((v + 50.0) / (gv + 50.0))) / 2.0
                else:
                    d += abs(v - gv) / max(abs(gv), abs(v), 1.0) / 2.0
        for obj in sd:
            if obj not in goal and (all_features or self.features(obj, "exists")):
                d += cfg.presence
        return d

    def goal_view(self, goal: Goal | Scene) -> SceneDict:
        out: SceneDict = {}
        for p in goal.percepts:
            attrs = {k: float(v) for k, v in p.attrs if self.features(p.name, k)}
            if attrs or self.features(p.name, "exists"):
                out[p.name] = attrs
        return out

    # ---- the forward model filled in from the full model
    def cases(self, action: str) -> list[tuple[SceneDict, SceneDict, bool]]:
        """The transitions the model's rules of ``action`` were learned from (their base scenes).

        Every rule keeps the transition it was made from (created rules) or
        the surprise that made it (the second rule of a split pair): together
        they are the informative part of the agent's experience. The flag says
        whether the rule is active.
        """
        model = self.learner.model
        key = (action, model.version, len(model))
        hit = self._cases.get(action)
        if hit is not None and hit[0] == key:
            return hit[1]
        seen: dict[tuple[str, str], bool] = {}
        for r in model.rules(action=action):
            if r.base and r.base[0] in model.scenes and r.base[1] in model.scenes:
                seen[r.base] = seen.get(r.base, False) or r.status in ("active", "advice")
        out = [(self._dicts(model.scenes[b]), self._dicts(model.scenes[a]), act) for (b, a), act in seen.items()]
        self._cases[action] = (key, out)
        return out

    def effects(self, scene: Scene, action: str) -> dict[tuple[str, str], list[float]] | None:
        """Predicted changes of each feature under ``action`` in ``scene``.

        The rules that fire say what happens here; the transitions the model's
        rules were learned from say by how much: the ``neighbours`` base
        transitions whose first scene looks most like this one each contribute
        the change they show for every object seen in both (a size ratio, a
        location or value shift, an appearance with its attributes, a
        disappearance). ``None`` when the model knows nothing of the action.
        """
        cases = self.cases(action) + self.memory.get(action, [])
        if not cases:
            return None
        sd = to_dict(scene)
        ranked = sorted(range(len(cases)), key=lambda i: (self._match(sd, cases[i][0]), i))
        chosen = ranked[: self.config.neighbours]
        out: dict[tuple[str, str], list[float]] = {("", "cases"): [float(len(chosen))]}
        for i in chosen:
            bd, ad, _ = cases[i]
            _case_effects(sd, bd, ad, out)
        return out

    def _match(self, sd: SceneDict, case: SceneDict) -> float:
        return self.distance(sd, case, all_features=True) + self.distance(case, sd, all_features=True)

    def _dicts(self, scene: Scene) -> SceneDict:
        key = id(scene)
        hit = self._effects_cache.get(key)
        if hit is not None and hit[0] is scene:
            return hit[1]
        d = to_dict(scene)
        if len(self._effects_cache) > 4096:
            self._effects_cache.clear()
        self._effects_cache[key] = (scene, d)
        return d

    def imagine(self, sd: SceneDict, effects: dict[tuple[str, str], list[float]]) -> SceneDict:
        """The scene the effects predict after ``sd``."""
        new = {o: dict(a) for o, a in sd.items()}
        n = effects.get(("", "cases"), [1.0])[0]
        for (obj, attr), vals in effects.items():
            if attr != "exists":
                continue
            if obj in new:
                if 2 * sum(1 for v in vals if v < 0) > n:
                    del new[obj]  # most neighbours saw it vanish
            elif 2 * sum(1 for v in vals if v > 0) > n:
                new[obj] = _appeared_attrs(effects, obj)  # most saw it appear
        for (obj, attr), vals in effects.items():
            if attr == "exists" or attr.startswith("appeared") or obj not in new or attr not in new[obj]:
                continue
            if (obj, "exists") in effects and obj not in sd:
                continue
            mean = sum(vals) / len(vals)
            if attr == "size":
                new[obj][attr] = (new[obj][attr] + 50.0) * math.exp(mean) - 50.0
            else:
                new[obj][attr] = new[obj][attr] + mean
        return new

    # ---- search
    def plan(
        self, scene: Scene, goal: Goal | Scene, actions: Iterable[str], depth: int | None = None,
        targets: set[int] | None = None,
    ) -> Plan | None:
        """The best first action towards ``goal``, or None when no plan brings it closer."""
        cfg = self.config
        actions = tuple(actions)
        gview = self.goal_view(goal)
        sd = to_dict(scene)
        d0 = self.distance(sd, gview)
        if cfg.use_places:
            if not targets:
                goal_scene = goal.scene if isinstance(goal, Goal) else goal
                targets = set(self.places.near(goal_scene, cfg.place_radius))
            if targets:
                allowed = lambda a: not math.isinf(self.cost(scene, a))
                step = self.places.best_action(scene, set(targets), actions, cfg.place_neighbours,
                                               cfg.place_reach, allowed)
                if step is not None:
                    return Plan((step[0],), step[1], step[1] - 1.0, subgoal="places")
        depth = cfg.depth if depth is None else depth
        candidates = self.candidates(scene, gview, actions)
        if not candidates:
            return None
        best: tuple[float, tuple[str, ...]] | None = None
        memo: dict[tuple[str, ...], tuple[SceneDict, Scene, float] | None] = {(): (sd, scene, 0.0)}

        def reach(seq: tuple[str, ...]):
            if seq in memo:
                return memo[seq]
            prev = reach(seq[:-1])
            if prev is None:
                memo[seq] = None
                return None
            psd, pscene, pcost = prev
            c = self.cost(pscene, seq[-1])
            if math.isinf(c):
                memo[seq] = None
                return None
            eff = self.effects(pscene, seq[-1])
            if eff is None:
                memo[seq] = None
                return None
            nsd = self.imagine(psd, eff)
            res = (nsd, to_scene(nsd), pcost + c + cfg.step_cost)
            memo[seq] = res
            return res

        for n in range(1, depth + 1):
            for tail in product(actions, repeat=n - 1):
                for first in candidates:
                    seq = (first,) + tail
                    res = reach(seq)
                    if res is None:
                        continue
                    nsd, _, cost = res
                    score = self.distance(nsd, gview) + cost
                    if best is None or score < best[0] - 1e-12:
                        best = (score, seq)
        if best is None:
            return None
        final = reach(best[1])
        assert final is not None
        d_after = self.distance(final[0], gview)
        if d_after >= d0 - cfg.margin:
            return None
        return Plan(best[1], d0, d_after)

    def route(self, scene: Scene, goal: Goal | Scene, actions: tuple[str, ...],
              targets: set[int] | None = None) -> list[str] | None:
        """A route of known place transitions from here to the goal's places.

        ``targets`` are the places where the goal scene was met on the goal;
        without them, the places that look like the goal scene.
        """
        pg = self.places
        if len(pg) == 0:
            return None
        here = pg.near(scene, self.config.place_radius)
        if not here:
            return None
        if not targets:
            goal_scene = goal.scene if isinstance(goal, Goal) else goal
            targets = set(pg.near(goal_scene, self.config.place_radius))
        if not targets:
            return None
        return pg.route(here[0], set(targets), actions)

    def candidates(self, scene: Scene, gview: SceneDict, actions: tuple[str, ...]) -> tuple[str, ...]:
        """Regression: the actions whose rules bring about a transition the goal needs."""
        needs = needed_transitions(to_dict(scene), gview, self.features)
        if not needs:
            return ()
        out = []
        for a in actions:
            eff = self.effects(scene, a)
            if eff is None:
                continue
            if any(_serves(eff, need) for need in needs):
                out.append(a)
        return tuple(out)


def needed_transitions(sd: SceneDict, goal: SceneDict, features: Callable[[str, str], bool]) -> list[tuple[str, str, int]]:
    """(object, attribute, direction) the goal needs: +1 grow/appear, -1 shrink/vanish."""
    needs: list[tuple[str, str, int]] = []
    for obj, gattrs in goal.items():
        attrs = sd.get(obj)
        if attrs is None:
            needs.append((obj, "exists", 1))
            continue
        for attr, gv in gattrs.items():
            v = attrs.get(attr)
            if v is None or v == gv:
                continue
            needs.append((obj, attr, 1 if gv > v else -1))
    for obj in sd:
        if obj not in goal and features(obj, "exists"):
            needs.append((obj, "exists", -1))
    return needs


def _serves(eff: dict[tuple[str, str], list[float]], need: tuple[str, str, int]) -> bool:
    obj, attr, direction = need
    vals = eff.get((obj, attr))
    if not vals:
        return False
    mean = sum(vals) / len(vals)
    return mean * direction > 0


def _case_effects(sd: SceneDict, bd: SceneDict, ad: SceneDict, out: dict[tuple[str, str], list[float]]) -> None:
    """What one base transition ``bd -> ad`` says happens to the objects of ``sd``."""
    for obj in set(sd) | set(bd) | set(ad):
        b, a = bd.get(obj), ad.get(obj)
        if b is not None and a is None:
            if obj in sd:
                out.setdefault((obj, "exists"), []).append(-1.0)
        elif b is None and a is not None:
            if obj not in sd:
                out.setdefault((obj, "exists"), []).append(1.0)
                for k, v in a.items():
                    out.setdefault((obj, "appeared." + k), []).append(v)
        elif b is not None and a is not None and obj in sd:
            out.setdefault((obj, "exists"), []).append(0.0)
            for attr, vb in b.items():
                va = a.get(attr)
                if va is None:
                    continue
                if attr == "size":
                    out.setdefault((obj, attr), []).append(math.log((va + 50.0) / (vb + 50.0)))
                else:
                    out.setdefault((obj, attr), []).append(va - vb)


def _appeared_attrs(effects: dict[tuple[str, str], list[float]], obj: str) -> dict[str, float]:
    out = {}
    for (o, attr), vals in effects.items():
        if o == obj and attr.startswith("appeared."):
            out[attr.split(".", 1)[1]] = sum(vals) / len(vals)
    return out
