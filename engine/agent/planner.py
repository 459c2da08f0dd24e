"""Planning to a goal scene with the learned rules (SPEC M11, §3.1; paper §4.3).

Two layers, the place graph first when ``PlanConfig.use_places``: experience
abstracted into places and the actions between them (engine/agent/places.py).
When it has no step to offer (or with ``use_places=False``), the rules plan,
in three parts:

1. **Regression over the abstracted rules.** The differences between the
   current scene and the goal are the needed transitions
   (:func:`needed_transitions`: an object must appear or vanish, a size, a
   location or a value must grow or shrink). An abstract rule ``C0 -> a -> Px``
   (M6) says that ``a`` brings ``Px`` about from ``C0``; so does a rule never
   split, whose condition is its own ``C0``. Each such rule whose prediction
   serves a need is a link. Where its ``C0`` holds now, the link is a chain of
   one action; where it does not, ``C0`` becomes a subgoal (the transition that
   would make it hold) and regression goes on, up to ``regress_depth`` links,
   to the rules whose prediction would bring that about: a goal two learned
   transitions away is found as a chain of two actions.
2. **The details from the active rules whose conditions hold.** A candidate
   sequence is imagined step by step: in each imagined scene the engine's own
   matching (``learner.predict``) gives the active and advice rules that fire,
   and each one's prediction says which way its features change. A
   conjunction asserts every part; a disjunction (the ``P0 | !Px`` of a split
   rule) is believed by the part that held most often when its rule fired in
   the transitions the agent lived through (:meth:`Planner.remember` counts
   them), the rule's base transition counting as one firing, so that at first
   ``P0``, what the rule was made from, is believed. An asserted change is as
   large as the mean of what the rule's base transition and those firings
   showed (a size ratio, a shift), else as the changes the action's other rules
   saw; an object that appears takes the attributes it had in the base
   transition; a denied change (``!(red, >)``), ``=``, ``<=`` or ``>=`` leaves
   the feature as the base transition left it if that is allowed, else
   unchanged. Where rules disagree about a feature, the part believed more
   wins, then the rule with more condition atoms, then the younger. Signs come
   only from predictions; features no firing rule speaks of stay as they are.
3. **Greedy search.** The regression chains, and every sequence of up to
   ``depth`` actions whose first action starts a chain or has firing rules that
   predict a needed change, are scored by the goal distance of their last
   imagined scene plus their advice costs (``never``: forbidden) and
   ``step_cost`` per action; the plan is the best one if it brings the goal
   closer by ``margin``. The agent re-plans after every action.

Abstract rules never predict (M1): they choose what is worth imagining, never
what the imagination shows. A :class:`Plan` names the regression links and the
rules that filled it in. :meth:`Planner.plan_any` is the greedy choice among
several goals; :class:`engine.agent.oscillation.OscillationDetector` notices
when the plans that follow go round in circles.

Pure: it reads the learner's model and never changes it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from itertools import product
from typing import Any, NamedTuple

from sbl_lang.printer import format_clause
from sbl_lang.terms import And, Atom, Clause, Goal, Not, Or, Percept, Scene, atoms_of

from ..evaluate import compile_prediction
from .places import PlaceGraph

SceneDict = dict[str, dict[str, float]]


@dataclass(frozen=True)
class PlanConfig:
    """How far and how carefully the planner looks.

    ``depth`` is the look-ahead in actions; ``regress_depth`` how many links a
    regression chain may have (a goal reached by chaining two learned
    transitions needs 2); ``step_cost`` the price of one action in units of goal
    distance; ``presence`` the distance of one object missing from, or extra
    to, the goal view; ``margin`` how much closer a plan must bring the goal to
    be worth taking; ``chains`` caps the regression chains kept per plan.
    ``place_*`` and ``use_places`` set the place layer (engine/agent/places.py);
    ``place_capacity`` bounds its memory (None: no bound; at least 4), the places visited
    longest ago forgotten first (never a goal's place, so a life with more goal places
    than that grows past it);
    ``width`` and ``height``, when set, are the spans of ``x`` and ``y`` in the goal and
    place distances; None (the default): the spans the world declares (its percept
    ranges or its image, engine/agent/body.py), else those seen so far.
    ``neighbours`` is kept for old callers and no longer read.
    """

    depth: int = 3
    step_cost: float = 0.04
    presence: float = 1.0
    margin: float = 0.02
    neighbours: int = 1
    place_radius: float = 0.12
    place_neighbours: int = 5
    place_reach: float = 1.0
    use_places: bool = True
    place_values: str = "likely"
    place_capacity: int | None = 2000
    width: float | None = None
    height: float | None = None
    regress_depth: int = 3
    chains: int = 24

    def __post_init__(self) -> None:
        c = self.place_capacity
        if c is not None and (isinstance(c, bool) or not isinstance(c, int) or c < 4):
            raise ValueError(f"place_capacity must be None or a whole number of at least 4, not {c!r}")


@dataclass(frozen=True)
class Plan:
    """The chosen actions, the scenes imagined after each and the goal distance they reach.

    ``links`` names the rules regression went through to the first action
    (abstract rules, and rules never split), in chain order; ``active`` the
    active rules whose predictions the imagined scenes were made from; ``subgoal`` the condition
    regression had to make hold first (``"places"`` for a step on the place
    graph); ``goal`` the goal planned to, when :meth:`Planner.plan_any` chose it.
    """

    actions: tuple[str, ...]
    distance_now: float
    distance_after: float
    subgoal: str | None = None
    links: tuple[str, ...] = ()
    active: tuple[str, ...] = ()
    scenes: tuple[Scene, ...] = field(default=(), compare=False)
    goal: str | None = None

    @property
    def action(self) -> str:
        return self.actions[0]

    @property
    def rules(self) -> tuple[str, ...]:
        """Every rule the plan used: the regression links, then the rules that filled it in."""
        return self.links + tuple(n for n in self.active if n not in self.links)

    def explain(self) -> str:
        """The plan in a few words: what comes first, why, and what it should do."""
        if self.subgoal == "places":
            return (f"{self.action} first: on the place graph it leads towards the goal "
                    f"(about {self.distance_now:g} actions to go).")
        words = [f"{self.action} first, of {', '.join(self.actions)}"]
        if self.links:
            links = ", ".join(self.links)
            if self.subgoal:
                words.append(f"regression over {links} needs {self.subgoal} first")
            else:
                words.append(f"regression over {links} says it brings about what the goal needs")
        else:
            words.append("the rules that fire say it changes what the goal needs")
        if self.active:
            words.append(f"imagined with {', '.join(self.active)}")
        words.append(f"goal distance {self.distance_now:.3f} -> {self.distance_after:.3f}")
        return "; ".join(words) + "."


def to_dict(scene: Scene) -> SceneDict:
    return {p.name: {k: float(v) for k, v in p.attrs} for p in scene.percepts}


def to_scene(sd: Mapping[str, Mapping[str, float]]) -> Scene:
    return Scene(None, tuple(Percept(o, tuple((k, _num(v)) for k, v in a.items())) for o, a in sd.items()))


def _num(v: float) -> float | int:
    r = round(v, 1)
    return int(r) if float(r).is_integer() else r


# ---- what a prediction says


class Literal(NamedTuple):
    """One prediction atom a rule asserts (``positive``) or denies."""

    atom: Atom
    positive: bool


class Claim(NamedTuple):
    """What one rule says happens to one feature, and how strongly it is believed.

    ``kind`` is ``gone`` or ``there`` (existence, attr ``exists``), ``delta``
    (a change of ``value``: a log ratio for sizes, a difference otherwise) or
    ``appear`` (``value`` the attributes of the object that appears).
    """

    obj: str
    attr: str
    kind: str
    value: Any
    weight: tuple
    rule: str


class Link(NamedTuple):
    """A regression chain: its actions, the rules it went through, the subgoal it met first."""

    actions: tuple[str, ...]
    rules: tuple[str, ...]
    subgoal: str | None


_NEGATE = {"<": ">=", "<=": ">", "=": None, ">=": "<", ">": "<="}


def nnf(clause: Clause, positive: bool = True) -> Clause:
    """The clause with negations pushed down to its atoms (De Morgan)."""
    if isinstance(clause, Atom):
        return clause if positive else Not(clause)
    if isinstance(clause, Not):
        return nnf(clause.arg, not positive)
    args = tuple(nnf(a, positive) for a in clause.args)
    conj = isinstance(clause, And) == positive
    return And(args) if conj else Or(args)


def _nodes(clause: Clause) -> list[Clause]:
    """Every part of an NNF clause a belief is kept for: its disjuncts, conjuncts and literals."""
    out = [clause]
    if isinstance(clause, (And, Or)):
        for a in clause.args:
            out.extend(_nodes(a))
    return out


def _literals(clause: Clause) -> list[Literal]:
    if isinstance(clause, Atom):
        return [Literal(clause, True)]
    if isinstance(clause, Not):
        return [Literal(clause.arg, False)]  # nnf: only atoms are negated
    out: list[Literal] = []
    for a in clause.args:
        out.extend(_literals(a))
    return out


def _attr_of(atom: Atom, attrs: Mapping[str, float] | None) -> str | None:
    """The attribute a change atom is about (size, else value, for a bare magnitude)."""
    if atom.is_presence:
        return "exists"
    if atom.attr is not None:
        return atom.attr
    if atom.axis is not None:
        return atom.axis
    if attrs is None:
        return "size"
    return "size" if "size" in attrs else ("value" if "value" in attrs else "size")


def _delta(attr: str, before: float, after: float) -> float:
    if attr == "size":
        return math.log((after + 50.0) / (before + 50.0))
    return after - before


def _apply(attr: str, v: float, d: float) -> float:
    if attr == "size":  # an area: a shrink imagined past nothing leaves nothing
        return max(0.0, (v + 50.0) * math.exp(d) - 50.0)
    return v + d


def _direction(op: str) -> int:
    """+1 for a change atom that says a feature grows, -1 shrinks, 0 neither."""
    base = op[1:] if op[:1] in ("x", "y") else op
    return {">": 1, "<": -1}.get(base, 0)


def literal_needs(lit: Literal, attrs: Mapping[str, float] | None) -> tuple[str, str, int] | None:
    """The transition (object, attribute, direction) an asserted literal brings about."""
    atom = lit.atom
    if atom.op in ("%", "~"):
        appears = (atom.op == "%") == lit.positive
        return (atom.obj, "exists", 1 if appears else -1)
    if not lit.positive:
        return None
    d = _direction(atom.op)
    if d == 0:
        return None
    return (atom.obj, _attr_of(atom, attrs) or "size", d)


def condition_needs(clause: Clause, sd: SceneDict, holds: Callable[[Clause], bool]
                    ) -> list[tuple[str, str, int]] | None:
    """What must change for a condition to hold in ``sd``: the needs of its failing atoms.

    ``None`` when the condition cannot be turned into needs (a disjunction that
    fails, or an atom about equality).
    """
    if holds(clause):
        return []
    c = nnf(clause)
    parts = c.args if isinstance(c, And) else (c,)
    out: list[tuple[str, str, int]] = []
    for p in parts:
        if holds(p):
            continue
        neg = isinstance(p, Not)
        atom = p.arg if neg else p
        if not isinstance(atom, Atom):
            return None
        if atom.op in ("%", "~"):
            present = (atom.op == "%") != neg
            out.append((atom.obj, "exists", 1 if present else -1))
            continue
        op = atom.op
        if neg:
            op = (op[0] if op[0] in "xy" else "") + (_NEGATE.get(atom.base_op) or "=")
        d = {"<": -1, "<=": -1, ">": 1, ">=": 1}.get(op[1:] if op[0] in "xy" else op, 0)
        if d == 0:
            return None
        out.append((atom.obj, _attr_of(atom, sd.get(atom.obj)) or "size", d))
    return out


class Planner:
    """Goal regression over a learner's rules, with a greedy search on imagined scenes.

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
        self._believed: dict[tuple, tuple[tuple[Literal, float], ...]] = {}
        self._pred_fns: dict[Clause, Callable] = {}
        #: (rule, part of its prediction) -> [times it held, times the rule fired], lived
        self._held: dict[tuple[str, Clause], list[int]] = {}
        #: (rule, change atom) -> [sum of the changes seen when it held, how many]
        self._deltas: dict[tuple[str, Clause], list] = {}
        self._priors: dict[tuple, tuple[int, int]] = {}
        self._version = 0
        self._links: dict[str, tuple[int, list]] = {}
        self._fallback: dict[tuple, float | None] = {}
        self._fallback_version = -1
        self.places = PlaceGraph(radius=self.config.place_radius, features=self.features,
                                 values=self.config.place_values, declared=self._declared,
                                 capacity=self.config.place_capacity)
        #: the spans the world declares, ``(obj, attr) -> span | None`` (the agent sets its body's)
        self.declared: Callable[[str, str], float | None] = lambda obj, attr: None

    def _declared(self, obj: str, attr: str) -> float | None:
        """A span set in the config (``width``, ``height``) first, then the world's."""
        if attr == "x" and self.config.width is not None:
            return float(self.config.width)
        if attr == "y" and self.config.height is not None:
            return float(self.config.height)
        return self.declared(obj, attr)

    def remember(self, before: Scene, action: str, after: Scene) -> None:
        """Learn from a transition the agent lived through: its places and the edge between them,
        and, for each rule that fires in ``before``, which parts of its prediction held."""
        self.places.add(before, action, after)
        bd, ad = to_dict(before), to_dict(after)
        for rs in self.learner.predict(before, action):
            self._record(rs, bd, ad)
        self._version += 1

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
                if attr in ("x", "y"):
                    d += abs(v - gv) / self.places.span(obj, attr)
                elif attr == "size":
                    c = self.places.span(obj, "size") / 384.0  # 50 pixels in a 160 x 120 image
                    d += abs(math.log((v + c) / (gv + c))) / 2.0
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

    # ---- what the rules say
    def _base(self, rs) -> tuple[SceneDict, SceneDict] | None:
        """A rule's base transition (for an abstract rule, the one of its pair that shows Px)."""
        model = self.learner.model
        base = self._abstract_base(rs) if rs.status == "abstract" else rs.base
        if base and base[0] in model.scenes and base[1] in model.scenes:
            return model.scene_dict(base[0]), model.scene_dict(base[1])
        return None

    def _abstract_base(self, rs) -> tuple[str, str] | None:
        model = self.learner.model
        fn = self._predicts(rs.prediction)
        for parent in model.lineage.predecessors(rs.name) if rs.name in model.lineage else ():
            if parent not in model:
                continue
            b = model.rule(parent).base
            if b and b[0] in model.scenes and b[1] in model.scenes and fn(
                    model.scene_dict(b[0]), model.scene_dict(b[1])):
                return b
        return rs.base

    def _predicts(self, clause: Clause):
        fn = self._pred_fns.get(clause)
        if fn is None:
            if len(self._pred_fns) > 20000:
                self._pred_fns.clear()
            fn = self._pred_fns[clause] = compile_prediction(clause, self.learner.model.tol)
        return fn

    def _record(self, rs, before: SceneDict, after: SceneDict) -> None:
        """Count which parts of a firing rule's prediction held over a lived transition."""
        tree = nnf(rs.prediction)
        for node in _nodes(tree):
            held = self._predicts(node)(before, after)
            k = (rs.name, node)
            c = self._held.get(k)
            if c is None:
                c = self._held[k] = [0, 0]
            c[1] += 1
            if held:
                c[0] += 1
                if isinstance(node, Atom) and node.op not in ("%", "~"):
                    attrs = before.get(node.obj)
                    attr = _attr_of(node, attrs)
                    b, a = attrs, after.get(node.obj)
                    if b is not None and a is not None and attr in b and attr in a:
                        d = self._deltas.setdefault(k, [0.0, 0])
                        d[0] += _delta(attr, b[attr], a[attr])
                        d[1] += 1

    def belief(self, rs, node: Clause) -> float:
        """How often a part of a rule's prediction held when the rule fired (Laplace's rule,
        the rule's base transition counted as one firing)."""
        k = (rs.name, node)
        pk = (rs.name, node, rs.base)
        prior = self._priors.get(pk)
        if prior is None:
            base = self._base(rs)
            prior = (0, 0) if base is None else (int(self._predicts(node)(*base)), 1)
            self._priors[pk] = prior
        h, n = self._held.get(k, (0, 0))
        return (h + prior[0] + 1) / (n + prior[1] + 2)

    def believed(self, rs) -> tuple[tuple[Literal, float], ...]:
        """The literals a rule's prediction asserts, each with how far it is believed.

        A conjunction asserts every part; a disjunction (the ``P0 | !Px`` of a
        split rule) is believed by the part that held most often when the rule
        fired (:meth:`belief`; at first, the part that held in the rule's base
        transition, which for a split rule is ``P0``, what it was made from).
        """
        key = (rs.name, rs.prediction, rs.base, self._version)
        hit = self._believed.get(key)
        if hit is not None:
            return hit

        def choose(c: Clause) -> list[tuple[Literal, float]]:
            if isinstance(c, Or):
                best = max(range(len(c.args)), key=lambda i: (self.belief(rs, c.args[i]), -i))
                return choose(c.args[best])
            if isinstance(c, And):
                out: list[tuple[Literal, float]] = []
                for part in c.args:
                    out.extend(choose(part))
                return out
            return [(lit, self.belief(rs, c)) for lit in _literals(c)]

        out = tuple(choose(nnf(rs.prediction)))
        if len(self._believed) > 20000:
            self._believed.clear()
        self._believed[key] = out
        return out

    def _magnitude(self, rs, lit: Literal, attr: str, sign: int, action: str) -> float:
        """How much an asserted change changes: the mean of what the rule's base transition and
        the firings in which the change held showed; else what the action's other rules saw."""
        total, n = 0.0, 0
        base = self._base(rs)
        obj = lit.atom.obj
        if base is not None:
            b, a = base[0].get(obj), base[1].get(obj)
            if b is not None and a is not None and attr in b and attr in a:
                d = _delta(attr, b[attr], a[attr])
                if d * sign > 0:
                    total, n = d, 1
        seen = self._deltas.get((rs.name, lit.atom))
        if seen is not None and seen[1]:
            total += seen[0]
            n += seen[1]
        if n and total * sign > 0:
            return total / n
        return self._typical(action, obj, attr, sign)

    def claims(self, rs, sd: SceneDict, action: str) -> list[Claim]:
        """What a rule that fires in ``sd`` says happens to each feature it predicts about.

        A claim's weight is how far its literal is believed, then how specific
        the rule's condition is, then how young the rule is.
        """
        model = self.learner.model
        base = self._base(rs)
        spec = len(atoms_of(rs.condition))
        out: list[Claim] = []
        for lit, belief in self.believed(rs):
            atom = lit.atom
            obj = atom.obj
            attrs = sd.get(obj)
            w = (belief, spec, rs.seq)
            if atom.op in ("%", "~"):
                present = (atom.op == "%") == lit.positive
                if not present:
                    out.append(Claim(obj, "exists", "gone", None, w, rs.name))
                elif attrs is None:
                    shown = base[1].get(obj) if base is not None else None
                    out.append(Claim(obj, "exists", "appear", dict(shown or {}), w, rs.name))
                else:
                    out.append(Claim(obj, "exists", "there", None, w, rs.name))
                continue
            if attrs is None:
                continue  # a change needs the object before and after
            attr = _attr_of(atom, attrs)
            if attr is None or attr not in attrs:
                continue
            base_op = atom.base_op
            if lit.positive and base_op in (">", "<"):
                sign = 1 if base_op == ">" else -1
                out.append(Claim(obj, "exists", "there", None, w, rs.name))
                out.append(Claim(obj, attr, "delta", self._magnitude(rs, lit, attr, sign, action),
                                 w, rs.name))
                continue
            # '=', '<=', '>=' and denied changes: what the base did, within what is allowed
            seen, gone = None, False
            if base is not None and obj in base[0]:
                if obj not in base[1]:
                    gone = True
                elif attr in base[0][obj] and attr in base[1][obj]:
                    seen = _delta(attr, base[0][obj][attr], base[1][obj][attr])
            if gone and not lit.positive:
                out.append(Claim(obj, "exists", "gone", None, w, rs.name))
                continue
            tol = model.tol[attr]
            scale = abs(_delta(attr, attrs[attr], attrs[attr] + tol)) if tol else 0.0
            d = 0.0
            if seen is not None:
                s = 0 if abs(seen) <= scale else (1 if seen > 0 else -1)
                if s and s in _allowed(base_op, lit.positive):
                    d = seen
            if lit.positive:
                out.append(Claim(obj, "exists", "there", None, w, rs.name))
            out.append(Claim(obj, attr, "delta", d, w, rs.name))
        return out

    def _typical(self, action: str, obj: str, attr: str, sign: int) -> float:
        """How much a feature changes under an action, read from the base transitions of the
        action's rules that assert that change (for a rule whose own base does not show it)."""
        model = self.learner.model
        if self._fallback_version != model.version:
            self._fallback.clear()
            self._fallback_version = model.version
        key = (action, obj, attr, sign)
        if key in self._fallback:
            v = self._fallback[key]
        else:
            seen: list[float] = []
            for r in model.rules(action=action):
                if r.status not in ("active", "advice", "abstract"):
                    continue
                base = self._base(r)
                if base is None:
                    continue
                b, a = base[0].get(obj), base[1].get(obj)
                if b is None or a is None or attr not in b or attr not in a:
                    continue
                for lit, _ in self.believed(r):
                    if (lit.positive and lit.atom.obj == obj and _direction(lit.atom.op) == sign
                            and _attr_of(lit.atom, b) == attr):
                        d = _delta(attr, b[attr], a[attr])
                        if d * sign > 0:
                            seen.append(d)
                        break
            seen.sort()
            v = seen[len(seen) // 2] if seen else None
            self._fallback[key] = v
        if v is not None:
            return v
        step = max(model.tol[attr], 1.0)
        return math.log(1.0 + step / 100.0) * sign if attr == "size" else step * sign

    def fire(self, sd: SceneDict, action: str) -> list:
        """The active and advice rules of ``action`` whose condition holds in ``sd`` (M1)."""
        return self.learner.predict(to_scene(sd), action)

    def imagine(self, sd: SceneDict, action: str) -> tuple[SceneDict, tuple[str, ...]] | None:
        """The scene the firing rules predict after ``action`` in ``sd``, and the rules believed.

        ``None`` when no rule of the model fires (nothing is known of the action here).
        """
        fired = self.fire(sd, action)
        if not fired:
            return None
        best: dict[tuple[str, str], Claim] = {}
        for rs in fired:
            for c in self.claims(rs, sd, action):
                k = (c.obj, c.attr)  # attr 'exists' for gone, there and appear
                old = best.get(k)
                if old is None or c.weight > old.weight:
                    best[k] = c
        new = {o: dict(a) for o, a in sd.items()}
        used: list[str] = []
        for (obj, attr), c in best.items():
            if attr != "exists":
                continue
            if c.kind == "gone" and obj in new:
                del new[obj]
                used.append(c.rule)
            elif c.kind == "appear" and obj not in new:
                new[obj] = {k: float(v) for k, v in c.value.items()}
                used.append(c.rule)
        for (obj, attr), c in best.items():
            if attr == "exists" or obj not in new or obj not in sd or attr not in new[obj]:
                continue
            if c.value:
                new[obj][attr] = _apply(attr, new[obj][attr], c.value)
            used.append(c.rule)
        return new, tuple(dict.fromkeys(used))

    # ---- regression
    def links(self, action: str) -> list:
        """The rules regression goes through for an action: abstract rules, then rules never split."""
        model = self.learner.model
        hit = self._links.get(action)
        if hit is not None and hit[0] == model.version + len(model) * 1_000_003:
            return hit[1]
        out = list(model.abstract_rules(action))
        out += [r for r in model.rules(status="active", action=action) if r.general]
        self._links[action] = (model.version + len(model) * 1_000_003, out)
        return out

    def _serves(self, rs, need: tuple[str, str, int], sd: SceneDict) -> bool:
        obj, attr, d = need
        for lit, _ in self.believed(rs):
            got = literal_needs(lit, sd.get(obj))
            if got is None or got[0] != obj or got[2] != d:
                continue
            if got[1] == attr or (attr in ("size", "value") and got[1] in ("size", "value")
                                  and lit.atom.attr is None):
                return True
        return False

    def regress(self, scene: Scene, needs: list[tuple[str, str, int]], actions: tuple[str, ...],
                depth: int | None = None) -> list[Link]:
        """Regression chains from ``scene`` to the needed transitions, shortest first.

        A link is a rule (abstract, or never split) of an action whose
        prediction serves a need; if its condition holds in ``scene`` the chain
        is that action, else the condition is a subgoal and the chains that
        reach it come first.
        """
        sd = to_dict(scene)
        depth = self.config.regress_depth if depth is None else depth
        holds = lambda c: self.learner.holds(c, scene)
        out: dict[tuple[str, ...], Link] = {}
        memo: dict[tuple, list[Link]] = {}

        def reach(need: tuple[str, str, int], k: int) -> list[Link]:
            key = (need, k)
            if key in memo:
                return memo[key]
            memo[key] = []  # no cycles through the same need
            found: list[Link] = []
            for a in actions:
                for rs in self.links(a):
                    if not self._serves(rs, need, sd):
                        continue
                    sub = condition_needs(rs.condition, sd, holds)
                    if sub is None:
                        continue
                    if not sub:
                        found.append(Link((a,), (rs.name,), None))
                        continue
                    if k <= 1 or len(sub) > 1:
                        continue
                    for pre in reach(sub[0], k - 1):
                        found.append(Link(pre.actions + (a,), pre.rules + (rs.name,),
                                          pre.subgoal or format_clause(rs.condition)))
            found.sort(key=lambda ln: len(ln.actions))
            memo[key] = found[: self.config.chains]
            return memo[key]

        for need in needs:
            for ln in reach(need, depth):
                old = out.get(ln.actions)
                if old is None:
                    out[ln.actions] = ln
                elif ln.rules[-1] not in old.rules:
                    out[ln.actions] = Link(old.actions, old.rules + (ln.rules[-1],), old.subgoal)
        chains = sorted(out.values(), key=lambda ln: len(ln.actions))
        return chains[: self.config.chains]

    def candidates(self, scene: Scene, gview: SceneDict, actions: tuple[str, ...]) -> tuple[str, ...]:
        """The first actions worth imagining: those of regression chains, and those whose
        firing active rules predict a transition the goal needs."""
        needs = needed_transitions(to_dict(scene), gview, self.features)
        return self._first_actions(scene, needs, tuple(actions))[2]

    def _first_actions(self, scene: Scene, needs: list[tuple[str, str, int]], actions: tuple[str, ...]
                       ) -> tuple[list[Link], dict[str, tuple[str, ...]], tuple[str, ...]]:
        """(regression chains, the firing rules that serve a need per action, candidates)."""
        if not needs:
            return [], {}, ()
        sd = to_dict(scene)
        chains = self.regress(scene, needs, actions)
        first = {ln.actions[0] for ln in chains}
        details: dict[str, tuple[str, ...]] = {}
        for a in actions:
            serving = tuple(rs.name for rs in self.fire(sd, a)
                            if any(self._serves(rs, n, sd) for n in needs))
            if serving:
                details[a] = serving
                first.add(a)
        return chains, details, tuple(a for a in actions if a in first)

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
        needs = needed_transitions(sd, gview, self.features)
        chains, _details, candidates = self._first_actions(scene, needs, actions)
        if not candidates:
            return None

        memo: dict[tuple[str, ...], tuple[SceneDict, Scene, float, tuple[str, ...]] | None] = {
            (): (sd, scene, 0.0, ())}

        def reach(seq: tuple[str, ...]):
            if seq in memo:
                return memo[seq]
            prev = reach(seq[:-1])
            if prev is None:
                memo[seq] = None
                return None
            psd, pscene, pcost, pused = prev
            c = self.cost(pscene, seq[-1])
            if math.isinf(c):
                memo[seq] = None
                return None
            got = self.imagine(psd, seq[-1])
            if got is None:
                memo[seq] = None
                return None
            nsd, used = got
            res = (nsd, to_scene(nsd), pcost + c + cfg.step_cost, pused + used)
            memo[seq] = res
            return res

        seqs: list[tuple[str, ...]] = [ln.actions for ln in chains]
        for n in range(1, depth + 1):
            for tail in product(actions, repeat=n - 1):
                for a in candidates:
                    seqs.append((a,) + tail)
        best: tuple[float, int, tuple[str, ...]] | None = None
        for i, seq in enumerate(seqs):
            res = reach(seq)
            if res is None:
                continue
            score = self.distance(res[0], gview) + res[2]
            if best is None or score < best[0] - 1e-12:
                best = (score, i, seq)
        if best is None:
            return None
        seq = best[2]
        final = reach(seq)
        assert final is not None
        d_after = self.distance(final[0], gview)
        if d_after >= d0 - cfg.margin:
            return None
        # the regression links behind the plan: the chain it follows, else those of its first action
        link = max((ln for ln in chains if seq[: len(ln.actions)] == ln.actions), key=lambda ln: len(ln.actions),
                   default=None)
        if link is None:
            link = next((ln for ln in chains if ln.actions[0] == seq[0]), None)
        links = link.rules if link is not None else ()
        subgoal = link.subgoal if link is not None and seq[: len(link.actions)] == link.actions else None
        active = tuple(dict.fromkeys(final[3]))
        scenes = tuple(reach(seq[: k + 1])[1] for k in range(len(seq)))  # type: ignore[index]
        return Plan(seq, d0, d_after, subgoal, links, active, scenes)

    def plan_any(self, scene: Scene, goals: Iterable[Goal | Scene], actions: Iterable[str],
                 reached: float = 0.0) -> Plan | None:
        """Greedy choice among several goals (§4.3): the plan that ends nearest its goal.

        Goals already within ``reached`` of the scene are left out. The plan
        says which goal it chose (``Plan.goal``); choosing again after every
        action is what can make a greedy agent oscillate between goals.
        """
        actions = tuple(actions)
        best: Plan | None = None
        for g in goals:
            if self.distance(to_dict(scene), self.goal_view(g)) <= reached:
                continue
            p = self.plan(scene, g, actions)
            if p is None:
                continue
            if best is None or p.distance_after < best.distance_after - 1e-12:
                best = Plan(p.actions, p.distance_now, p.distance_after, p.subgoal, p.links,
                            p.active, p.scenes, getattr(g, "name", None))
        return best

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


def _allowed(base_op: str, positive: bool) -> set[int]:
    """Directions of change (-1, 0, +1) an atom ``(f, base_op)`` allows, asserted or denied."""
    ok = {"<": {-1}, "<=": {-1, 0}, "=": {0}, ">=": {0, 1}, ">": {1}}.get(base_op, {-1, 0, 1})
    return ok if positive else {-1, 0, 1} - ok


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


__all__ = ["Claim", "Link", "Literal", "Plan", "PlanConfig", "Planner", "condition_needs",
           "needed_transitions", "nnf", "to_dict", "to_scene"]
