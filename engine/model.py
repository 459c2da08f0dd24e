"""The model: the rule store, complementary pairs, the lineage graph and the shared scenes.

Rules are kept in one store in the order they were made, indexed for matching
by action and stem (``C0``), and for relevance by action and feature. A rule
that is split or refined away becomes a *trace* (it stays, blocks
re-creation, and keeps its lineage node); rejected rules stay as reminders.
Scenes are stored once, by name, and rules refer to them by name.
"""

from __future__ import annotations

from bisect import insort
from dataclasses import replace
from operator import attrgetter
from typing import Any, Iterator

import networkx as nx

from sbl_lang.terms import And, Atom, Clause, Goal, Not, Rule, Scene, atoms_of, attribute_of

from .compare import SceneDict, Tolerances, scene_dict
from .evaluate import Condition, Prediction, compile_condition, compile_prediction
from .naming import choose_prefix
from .relevance import RelevanceTable

#: statuses of rules in the store ('purged' rules live on in the lineage only)
STATUSES = ("active", "rejected", "trace", "abstract", "advice")
#: statuses that block the re-creation of an equal rule (SPEC M2)
BLOCKING = ("active", "rejected", "trace")
#: statuses that predict (M1)
PREDICTING = ("active", "advice")


_seq = attrgetter("seq")


class ModelError(ValueError):
    """A request the model cannot honour (an unknown rule, a name already used...)."""


class Pair:
    """A complementary pair: the same stem ``C0``, conditions ``C0 & φ`` / ``C0 & !φ``.

    ``first`` descends from the ``C0 & Cx`` side of the split that made the
    pair. ``last_failed`` names the member that failed last (consecutive
    failure, M9b); it is inherited through refinement.
    """

    __slots__ = ("first", "second", "stem", "p0", "cause", "px", "abstract", "last_failed")

    def __init__(
        self,
        first: str,
        second: str,
        stem: Clause,
        p0: Clause,
        cause: Atom,
        px: Clause,
        abstract: str | None,
        last_failed: str | None = None,
    ) -> None:
        self.first, self.second = first, second
        self.stem, self.p0, self.cause, self.px = stem, p0, cause, px
        self.abstract = abstract
        self.last_failed = last_failed

    def other(self, name: str) -> str:
        return self.second if name == self.first else self.first

    def key(self) -> tuple:
        return (self.first, self.second, self.stem, self.p0, self.cause, self.px, self.abstract,
                self.last_failed)


class RuleState:
    """A rule in the model and what the engine knows about it.

    ``stem`` is the rule's ``C0`` (for an unsplit rule, its whole condition);
    ``phi`` the rest of the condition (``None`` for an unsplit rule);
    ``p0`` the base prediction of its lineage and ``feature`` the feature
    ``p0`` is about (``white.size``); ``base`` the base-condition and
    base-consequence scene names; ``surprise`` the last surprised scenes.
    """

    __slots__ = (
        "rule", "stem", "phi", "p0", "feature", "base", "surprise", "pair", "weight",
        "fired", "failed", "born", "origin", "seq", "_phi_fn", "_neg", "_pred_fn", "_abstract",
    )

    def __init__(
        self,
        rule: Rule,
        *,
        stem: Clause,
        phi: Clause | None,
        p0: Clause,
        feature: str,
        base: tuple[str, str] | None,
        born: int,
        origin: str,
        weight: str | None = None,
        abstract: str | None = None,
    ) -> None:
        self.rule = rule
        self.stem, self.phi, self.p0, self.feature = stem, phi, p0, feature
        self.base = base
        self.surprise: tuple[str, str] | None = None
        self.pair: Pair | None = None
        self.weight = weight
        self.fired = 0
        self.failed = 0
        self.born, self.origin = born, origin
        self.seq = 0
        self._abstract = abstract
        # compiled once, shared by every rule with an equal clause (so that one cycle can
        # evaluate each distinct clause once); a rule whose φ is !ψ keeps ψ's function, negated
        self._phi_fn: Condition | None = None
        self._neg = False
        self._pred_fn: Prediction | None = None

    # ---- the public face
    @property
    def name(self) -> str:
        return self.rule.name

    @property
    def status(self) -> str:
        return self.rule.status

    @property
    def action(self) -> str:
        return self.rule.action

    @property
    def condition(self) -> Clause:
        return self.rule.condition

    @property
    def prediction(self) -> Clause:
        return self.rule.prediction

    @property
    def sibling(self) -> str | None:
        return self.pair.other(self.name) if self.pair is not None else None

    @property
    def abstract(self) -> str | None:
        """The abstract rule of this rule's pair (spawned at the split, inherited by refinement)."""
        return self.pair.abstract if self.pair is not None else self._abstract

    @property
    def general(self) -> bool:
        """Never split nor refined: no sibling (§4.2.1's "general" rules)."""
        return self.pair is None

    def statement(self) -> Any:
        """The statement that writes this rule in the language (advice is a sequence)."""
        from sbl_lang.terms import Sequence, Step

        if self.status == "advice":
            return Sequence("advice", self.name, self.condition,
                            (Step(self.action, self.prediction),), self.weight)
        return self.rule

    def objects(self) -> set[str]:
        """The objects this rule mentions, in its condition or prediction."""
        return {a.obj for a in atoms_of(self.condition)} | {a.obj for a in atoms_of(self.prediction)}

    def __repr__(self) -> str:
        return f"<RuleState {self.status} {self.name}>"


def split_condition(condition: Clause, stem: Clause) -> Clause | None:
    """The ``φ`` of ``C0 & φ``: the condition without its stem, or ``None`` if it is the stem."""
    if condition == stem:
        return None
    if not isinstance(condition, And):
        raise ModelError("the condition does not start with the stem")
    n = len(stem.args) if isinstance(stem, And) else 1
    head = condition.args[:n]
    if (head[0] if n == 1 else And(tuple(head))) != stem or len(condition.args) == n:
        raise ModelError("the condition does not start with the stem")
    rest = condition.args[n:]
    return rest[0] if len(rest) == 1 else And(tuple(rest))


def resolve_feature(atom: Atom, known: set[str]) -> str:
    """``obj.attr`` for an atom, resolving "size, else value" from the features seen."""
    attr = attribute_of(atom)
    if attr is None:
        attr = "value" if (f"{atom.obj}.value" in known and f"{atom.obj}.size" not in known) else "size"
    return f"{atom.obj}.{attr}"


class Model:
    """The learner's whole memory; rewrites live in their own modules and call into it."""

    def __init__(self, tolerances: Tolerances | None = None) -> None:
        self.tol = tolerances if tolerances is not None else Tolerances()
        self._rules: dict[str, RuleState] = {}
        self._match: dict[str, dict[Clause, list[RuleState]]] = {}
        self._stem_fns: dict[Clause, Condition] = {}
        self._cond_fns: dict[Clause, Condition] = {}
        self._pred_fns: dict[Clause, Prediction] = {}
        self._atom_fns: dict[Atom, Condition] = {}
        self._units: dict[str, tuple[int, list]] = {}
        self._change_fns: dict[Atom, Prediction] = {}
        self._by_feature: dict[tuple[str, str], list[str]] = {}
        self._content: dict[tuple[Clause, str, Clause], str] = {}
        self.lineage: nx.DiGraph = nx.DiGraph()
        self.scenes: dict[str, Scene] = {}
        self._scene_dicts: dict[str, SceneDict] = {}
        self.relevance = RelevanceTable()
        self.goals: list[Goal] = []
        self.prefixes: dict[str, str] = {}
        self.counters: dict[str, int] = {}
        self._seq = 0
        self._edges = 0
        self.version = 0  # bumped whenever what predicts changes

    # ---- reading
    @property
    def tolerances(self) -> dict[str, float]:
        return self.tol.as_dict()

    def rule(self, name: str) -> RuleState:
        try:
            return self._rules[name]
        except KeyError:
            raise KeyError(name) from None

    def __contains__(self, name: object) -> bool:
        return name in self._rules

    def __len__(self) -> int:
        return len(self._rules)

    def __iter__(self) -> Iterator[RuleState]:
        return iter(list(self._rules.values()))

    def rules(
        self, status: str | None = None, action: str | None = None, feature: str | None = None
    ) -> list[RuleState]:
        """Rules in the order they were made, optionally of one status, action or feature."""
        if action is not None and feature is not None:
            pool: Any = (self._rules[n] for n in self._by_feature.get((action, feature), ()))
        else:
            pool = self._rules.values()
        return [
            r for r in pool
            if (status is None or r.status == status)
            and (action is None or r.action == action)
            and (feature is None or r.feature == feature)
        ]

    def abstract_rules(self, action: str | None = None) -> list[RuleState]:
        """Abstract rules ``C0 -> a -> Px`` for the planner (M6, M11)."""
        return self.rules("abstract", action)

    def actions(self) -> list[str]:
        """Actions the model has rules or names for, in the order it met them."""
        out = list(self.prefixes)
        for r in self._rules.values():
            if r.action not in out:
                out.append(r.action)
        return out

    def find_equal(self, condition: Clause, action: str, prediction: Clause) -> str | None:
        """The name of an active, rejected or trace rule equal to this one, if any."""
        return self._content.get((condition, action, prediction))

    def matching(self, action: str) -> dict[Clause, list[RuleState]]:
        """Predicting rules of an action grouped by stem (the index M1 walks)."""
        return self._match.get(action, {})

    def units(self, action: str) -> list[tuple[Condition, list[tuple]]]:
        """The matching plan of an action: per stem, its rules as units to evaluate.

        A complementary pair whose rules are ``C0 & ψ`` and ``C0 & !ψ`` is one
        unit ``(ψ, None, first, second)``: ψ is evaluated once and picks one of
        them. Other rules are ``(φ or None, negated, rule, None)``. Rebuilt when
        the predicting rules of the action change.
        """
        plan = self._units.get(action)
        if plan is not None and plan[0] == self.version:
            return plan[1]
        out = []
        for stem, group in self.matching(action).items():
            units: list[tuple] = []
            done: set[str] = set()
            for r in group:
                if r.name in done:
                    continue
                p = r.pair
                if p is not None and r._phi_fn is not None:
                    o = self._rules.get(p.other(r.name))
                    if (o is not None and o.status == r.status and o.stem == stem
                            and o._phi_fn is r._phi_fn and o._neg != r._neg):
                        pos, neg = (r, o) if not r._neg else (o, r)
                        units.append((r._phi_fn, None, pos, neg))
                        done.add(o.name)
                        continue
                units.append((r._phi_fn, r._neg, r, None))
            out.append((self.stem_fn(stem), units))
        self._units[action] = (self.version, out)
        return out

    def stem_fn(self, stem: Clause) -> Condition:
        fn = self._stem_fns.get(stem)
        if fn is None:
            fn = self._stem_fns[stem] = compile_condition(stem, self.tol, self._atom_fns)
        return fn

    def pairs(self) -> list[Pair]:
        """Every pair once, in the order of its first member."""
        out: list[Pair] = []
        seen: set[int] = set()
        for r in self._rules.values():
            p = r.pair
            if p is not None and id(p) not in seen and r.name == p.first:
                seen.add(id(p))
                out.append(p)
        return out

    # ---- names
    def prefix(self, action: str) -> str:
        p = self.prefixes.get(action)
        if p is None:
            p = self.prefixes[action] = choose_prefix(action, self.prefixes)
            self.counters.setdefault(action, 0)
        return p

    def taken(self, name: str) -> bool:
        return name in self._rules or name in self.lineage

    def fresh(self, name: str) -> str:
        """``name``, or ``name.v2``, ``name.v3``... when a rule of that name exists."""
        if not self.taken(name):
            return name
        k = 2
        while self.taken(f"{name}.v{k}"):
            k += 1
        return f"{name}.v{k}"

    def next_name(self, action: str) -> str:
        """The next created rule's name for an action: its letters and a new number."""
        prefix = self.prefix(action)
        n = self.counters.get(action, 0)
        while True:
            n += 1
            name = f"{prefix}{n}"
            if not self.taken(name):
                self.counters[action] = n
                return name

    # ---- scenes
    def scene_dict(self, name: str) -> SceneDict:
        d = self._scene_dicts.get(name)
        if d is None:
            d = self._scene_dicts[name] = scene_dict(self.scenes[name])
        return d

    def store_scene(self, scene: Scene, default_name: str, sd: SceneDict | None = None) -> str:
        """Store a scene once and return its name (its own name when it has a free one)."""
        same = frozenset(scene.percepts)
        for name in ([scene.name] if scene.name else []) + [default_name]:
            held = self.scenes.get(name)
            if held is None:
                self._put_scene(name, scene, sd)
                return name
            if held.percepts == scene.percepts or frozenset(held.percepts) == same:
                return name
        k = 1
        while True:
            name = f"{default_name}_{k}"
            held = self.scenes.get(name)
            if held is None:
                self._put_scene(name, scene, sd)
                return name
            if frozenset(held.percepts) == same:
                return name
            k += 1

    def _put_scene(self, name: str, scene: Scene, sd: SceneDict | None) -> None:
        self.scenes[name] = scene if scene.name == name else Scene(name, scene.percepts)
        if sd is not None:
            self._scene_dicts[name] = sd

    # ---- writing
    def insert(self, rs: RuleState, lineage: dict[str, Any] | None = None) -> RuleState:
        """Put a new rule into the store, its indexes and the lineage graph."""
        if self.taken(rs.name):
            raise ModelError(f"a rule named {rs.name} already exists")
        self._seq += 1
        rs.seq = self._seq
        self._rules[rs.name] = rs
        self._by_feature.setdefault((rs.action, rs.feature), []).append(rs.name)
        self._compile(rs)
        self._index(rs)
        data = {"rule": rs.rule, "status": rs.status, "born": rs.born, "origin": rs.origin,
                "scenes": rs.base}
        if lineage:
            data.update(lineage)
        self.lineage.add_node(rs.name, **data)
        return rs

    def link(self, parent: str, child: str, **data: Any) -> None:
        """Add a lineage edge ``parent -> child``; ``n`` keeps the order edges were made in."""
        self._edges += 1
        self.lineage.add_edge(parent, child, n=self._edges, **data)

    def edges(self) -> list[tuple[str, str, dict[str, Any]]]:
        """Lineage edges in the order they were made."""
        return sorted(self.lineage.edges(data=True), key=lambda e: e[2].get("n", 0))

    def _compile(self, rs: RuleState) -> None:
        phi = rs.phi
        rs._neg = isinstance(phi, Not)
        if phi is None:
            rs._phi_fn = None
        else:
            inner = phi.arg if isinstance(phi, Not) else phi
            fn = self._cond_fns.get(inner)
            if fn is None:
                fn = self._cond_fns[inner] = compile_condition(inner, self.tol, self._atom_fns)
            rs._phi_fn = fn
        fn = self._pred_fns.get(rs.prediction)
        if fn is None:
            fn = self._pred_fns[rs.prediction] = compile_prediction(rs.prediction, self.tol,
                                                                    self._change_fns)
        rs._pred_fn = fn

    def condition_holds(self, rs: RuleState, sd: SceneDict) -> bool:
        """Does a rule's condition hold in a scene (its stem, then its φ)?"""
        if not self.stem_fn(rs.stem)(sd):
            return False
        return rs._phi_fn is None or rs._phi_fn(sd) != rs._neg

    def _index(self, rs: RuleState) -> None:
        key = (rs.condition, rs.action, rs.prediction)
        if rs.status in BLOCKING:
            self._content.setdefault(key, rs.name)
        elif self._content.get(key) == rs.name:
            del self._content[key]
        groups = self._match.setdefault(rs.action, {})
        group = groups.get(rs.stem)
        if rs.status in PREDICTING:
            if group is None:
                group = groups[rs.stem] = []
            if rs not in group:
                if not group or group[-1].seq < rs.seq:
                    group.append(rs)  # the usual case: a new rule is the youngest
                else:
                    insort(group, rs, key=_seq)
                self.version += 1
        elif group is not None and rs in group:
            group.remove(rs)
            if not group:
                del groups[rs.stem]
            self.version += 1

    def set_status(self, rs: RuleState, status: str, step: int, reason: str | None = None,
                   detail: str | None = None) -> None:
        """Change a rule's status everywhere: the term, the indexes, the lineage node."""
        if status not in STATUSES:
            raise ModelError(f"unknown status {status!r}")
        rs.rule = replace(rs.rule, status=status)
        self._index(rs)
        node = self.lineage.nodes[rs.name]
        node["rule"] = rs.rule
        node["status"] = status
        if reason is not None:
            node["fate"] = {"op": status, "step": step, "reason": reason, "detail": detail or ""}

    def purge(self, rs: RuleState, step: int, reason: str) -> None:
        """Forget a rule so that it no longer blocks relearning; its lineage node stays."""
        key = (rs.condition, rs.action, rs.prediction)
        if self._content.get(key) == rs.name:
            del self._content[key]
        groups = self._match.get(rs.action, {})
        group = groups.get(rs.stem)
        if group is not None and rs in group:
            group.remove(rs)
            if not group:
                del groups[rs.stem]
            self.version += 1
        del self._rules[rs.name]
        for other in self._rules.values():  # a purged abstract rule no longer belongs to its pairs
            if other.pair is not None and other.pair.abstract == rs.name:
                other.pair.abstract = None
        names = self._by_feature.get((rs.action, rs.feature))
        if names is not None and rs.name in names:
            names.remove(rs.name)
        node = self.lineage.nodes[rs.name]
        node["status"] = "purged"
        node["purged"] = {"step": step, "reason": reason, "was": rs.status}
        node["rule"] = rs.rule

    def set_tolerances(self, tol: Tolerances) -> None:
        """Change the tolerances and recompile every rule with them."""
        self.tol = tol
        self._stem_fns.clear()
        self._cond_fns.clear()
        self._pred_fns.clear()
        self._atom_fns.clear()
        self._change_fns.clear()
        for rs in self._rules.values():
            self._compile(rs)
        self.version += 1

    def refers(self, rs: RuleState, feature: str) -> bool:
        """Does a rule refer to a feature: its own feature, or one of its atoms reads it?"""
        if rs.feature == feature:
            return True
        known = self.relevance.seen
        return any(resolve_feature(a, known) == feature
                   for a in atoms_of(rs.condition) + atoms_of(rs.prediction))
