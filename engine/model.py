"""The model: the rule store, complementary pairs, the lineage graph and the shared scenes.

Rules are kept in one store in the order they were made, indexed for matching
by action and stem (``C0``), and for relevance by action and feature. A rule
that is split or refined away becomes a *trace* (it stays, blocks
re-creation, and keeps its lineage node); rejected rules stay as reminders.
Scenes are stored once, by name, and rules refer to them by name.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator
from dataclasses import replace
from operator import attrgetter
from typing import Any

import networkx as nx

from sbl_lang.terms import And, Atom, Clause, Goal, Not, Rule, Scene, atoms_of, attribute_of

from .compare import SceneDict, Tolerances, scene_dict
from .evaluate import Condition, Prediction, compile_block, compile_condition, compile_prediction
from .naming import choose_prefix
from .relevance import RelevanceTable

#: statuses of rules in the store ('purged' rules live on in the lineage only)
STATUSES = ("active", "rejected", "trace", "abstract", "advice")
#: statuses that block the re-creation of an equal rule (SPEC M2)
BLOCKING = ("active", "rejected", "trace")
#: statuses that predict (M1)
PREDICTING = ("active", "advice")


_seq = attrgetter("seq")
#: runs of fewer rules with one stem than this are put in one block with their neighbours
_SHORT_RUN = 4


#: a new matching block is compiled once its plan has been used this many times
COMPILE_AFTER = 8

#: purged rules whose records the lineage keeps: the most recently purged ones. An older one
#: is dropped with its lineage edges (what ``:why`` and ``sbl explain`` tell of it is lost, and
#: a rule split from it no longer names it as its parent); nothing the engine decides reads them.
PURGED_KEPT = 200
#: the engine's scenes are collected once the store holds this many more than it kept last time
SCENE_SLACK = 256
#: the compiled functions of clauses and atoms are kept for reuse; once they number more than
#: ``FN_SLACK`` plus ``FN_PER_RULE`` per rule of the store, they are let go (a rule keeps its
#: own, the rest are compiled again when next asked): a life of any length keeps them bounded
FN_SLACK = 1024
FN_PER_RULE = 2
#: the names the engine gives the scenes it stores (``t{step}``, ``t{step}_{k}``); only these
#: are ever dropped, a scene a user or a world named stays
ENGINE_SCENE = re.compile(r"t\d+(?:_\d+)?")


class _Plan:
    """The matching plan of an action: its blocks, in order, for one version of its rules."""

    __slots__ = ("blocks", "pending", "uses", "version")

    def __init__(self, version: int, blocks: tuple[Any, ...], pending: bool) -> None:
        self.version, self.blocks, self.pending, self.uses = version, blocks, pending, 0


class _Block:
    """Consecutive predicting rules of an action evaluated by one function."""

    __slots__ = ("atoms", "compiled", "fn")

    def __init__(self, fn: Any) -> None:
        self.fn, self.compiled = fn, False
        self.atoms: frozenset[Atom] | None = None  # found when the plan is compiled


_Section = tuple[Clause, list[tuple[Any, bool, "RuleState"]]]


def _sections(rules: tuple[RuleState, ...]) -> list[_Section]:
    """A block's rules as runs of one stem: ``(stem, [(φ without its !, negated, rule)])``."""
    sections: list[_Section] = []
    for r in rules:
        if not sections or not (sections[-1][0] is r.stem or sections[-1][0] == r.stem):
            sections.append((r.stem, []))
        phi = None if r.phi is None else (r.phi.arg if r._neg else r.phi)
        sections[-1][1].append((phi, r._neg, r))
    return sections


def _block_atoms(rules: tuple[RuleState, ...]) -> frozenset[Atom]:
    """The atoms (other than presence) of the conditions of a block's rules."""
    out: set[Atom] = set()
    for r in rules:
        out.update(a for a in atoms_of(r.condition) if a.op not in ("%", "~"))
    return frozenset(out)


class ModelError(ValueError):
    """A request the model cannot honour (an unknown rule, a name already used...)."""


class Pair:
    """A complementary pair: the same stem ``C0``, conditions ``C0 & φ`` / ``C0 & !φ``.

    ``first`` descends from the ``C0 & Cx`` side of the split that made the
    pair. ``last_failed`` names the member that failed last (consecutive
    failure, M9b); it is inherited through refinement.
    """

    __slots__ = ("abstract", "cause", "first", "last_failed", "p0", "px", "second", "stem")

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


class _ContentKey:
    """``(condition, action, prediction)`` as a key whose hash is computed once (clauses nest)."""

    __slots__ = ("content", "hash")

    def __init__(self, content: tuple[Clause, str, Clause]) -> None:
        self.content = content
        self.hash = hash(content)

    def __hash__(self) -> int:
        return self.hash

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _ContentKey) and self.content == other.content


class RuleState:
    """A rule in the model and what the engine knows about it.

    ``stem`` is the rule's ``C0`` (for an unsplit rule, its whole condition);
    ``phi`` the rest of the condition (``None`` for an unsplit rule);
    ``p0`` the base prediction of its lineage and ``feature`` the feature
    ``p0`` is about (``white.size``); ``base`` the base-condition and
    base-consequence scene names; ``surprise`` the last surprised scenes.
    """

    __slots__ = (
        "_abstract",
        "_key",
        "_neg",
        "_phi_fn",
        "_pred_fn",
        "base",
        "born",
        "failed",
        "feature",
        "fired",
        "origin",
        "p0",
        "pair",
        "phi",
        "rule",
        "seq",
        "stem",
        "surprise",
        "weight",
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
        self._key: _ContentKey | None = None  # (condition, action, prediction), hashed once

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
        # the rule's text, as people read it (issue 36: '<RuleState active F9.1.1>' said
        # nothing of the rule)
        from sbl_lang.printer import show

        return f"<{show(self.statement()).strip()}>"  # the status is its first word


def _content_key(rs: RuleState) -> _ContentKey:
    key = rs._key
    if key is None:
        key = rs._key = _ContentKey((rs.condition, rs.action, rs.prediction))
    return key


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
        # action -> stem -> its predicting rules in the order made (a dict: an ordered set)
        self._match: dict[str, dict[Clause, dict[RuleState, None]]] = {}
        self._stem_fns: dict[Clause, Condition] = {}
        self._cond_fns: dict[Clause, Condition] = {}
        self._pred_fns: dict[Clause, Prediction] = {}
        self._atom_fns: dict[Atom, Condition] = {}
        self._plain_atoms: dict[Atom, Condition] = {}  # atoms' functions without memory
        self._plans: dict[str, _Plan] = {}  # action -> its matching plan
        self._blocks: dict[str, dict[tuple[RuleState, ...], _Block]] = {}  # action -> its blocks
        self._action_versions: dict[str, int] = {}
        self._change_fns: dict[Atom, Prediction] = {}
        self._by_feature: dict[tuple[str, str], list[str]] = {}
        self._by_action: dict[str, list[str]] = {}
        self._statuses: dict[tuple[str, str], dict[str, int]] = {}  # (action, feature) -> counts
        self._totals: dict[str, int] = {}  # status -> how many rules of the store have it
        self._content: dict[_ContentKey, str] = {}
        self.lineage: nx.DiGraph = nx.DiGraph()
        self.scenes: dict[str, Scene] = {}
        self._scene_dicts: dict[str, SceneDict] = {}
        #: collect the engine's scenes once the store holds more than this many
        self.scenes_due = SCENE_SLACK
        self._purged: dict[str, None] = {}  # purged rules in the order purged (an ordered set)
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
        if status is not None and not self._totals.get(status):
            return []  # none of that status (advice, often): no walk through the store
        rules = self._rules
        if action is not None:  # the indexes hold the names of an action's rules in order
            if feature is not None:
                names = self._by_feature.get((action, feature), ())
            else:
                names = self._by_action.get(action, ())
            if status is None:
                return [rules[n] for n in names]
            return [r for r in map(rules.__getitem__, names) if r.rule.status == status]
        return [
            r for r in rules.values()
            if (status is None or r.rule.status == status)
            and (feature is None or r.feature == feature)
        ]

    def feature_rules(self, action: str, feature: str, youngest_first: bool = False
                      ) -> Iterator[RuleState]:
        """The rules of an action with a feature, one by one, in the order they were made."""
        names = self._by_feature.get((action, feature), [])
        return map(self._rules.__getitem__, reversed(names) if youngest_first else names)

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
        return self._content.get(_ContentKey((condition, action, prediction)))

    def matching(self, action: str) -> dict[Clause, list[RuleState]]:
        """Predicting rules of an action grouped by stem (the index M1 walks)."""
        return {stem: list(group) for stem, group in self._match.get(action, {}).items()}

    def match(self, action: str, sd: SceneDict) -> list[RuleState]:
        """M1: the predicting rules of an action whose condition holds in a scene, in order made.

        Walks the action's matching plan: its predicting rules in the order
        they were made, cut into blocks of consecutive rules with the same
        stem (short runs of one stem share a block), each a function that
        tests the stem once and a pair's φ once. The plan is rebuilt when the
        predicting rules of the action change, keeping the blocks that did
        not change. A new block is first evaluated through the rules' compiled
        closures; once its plan has been used a few times it is compiled into
        Python code (:func:`evaluate.compile_block`), which is much faster but
        costs more to make. The answer is the same either way.
        """
        plan = self._plans.get(action)
        version = self._action_versions.get(action, 0)
        if plan is None or plan.version != version:
            plan = self._plans[action] = self._plan(action, version)
        if plan.pending:
            plan.uses += 1
            if plan.uses >= COMPILE_AFTER:
                self._compile_plan(action, plan)
        out: list[RuleState] = []
        ap = out.append
        for b in plan.blocks:
            b(sd, ap)
        return out

    def _plan(self, action: str, version: int) -> _Plan:
        groups = self._match.get(action, {})
        rules = sorted((r for g in groups.values() for r in g), key=_seq)
        # runs of one stem; consecutive short runs (a burst of created rules) share a block
        runs: list[list[RuleState]] = []
        for r in rules:
            if runs and (runs[-1][0].stem is r.stem or runs[-1][0].stem == r.stem):
                runs[-1].append(r)
            else:
                runs.append([r])
        keys: list[tuple[RuleState, ...]] = []
        short: list[RuleState] = []
        for run in runs:
            if len(run) < _SHORT_RUN:
                short.extend(run)
                continue
            if short:
                keys.append(tuple(short))
                short = []
            keys.append(tuple(run))
        if short:
            keys.append(tuple(short))
        old = self._blocks.get(action, {})
        new: dict[tuple[RuleState, ...], _Block] = {}
        for key in keys:
            block = old.get(key)
            if block is None:
                block = _Block(self._interpreted(key))
            new[key] = block
        self._blocks[action] = new  # a rule is in one block: the keys are distinct, in order
        pending = any(not b.compiled for b in new.values())
        return _Plan(version, tuple(b.fn for b in new.values()), pending)

    def _compile_plan(self, action: str, plan: _Plan) -> None:
        """Compile the blocks of a plan still evaluated through closures."""
        blocks = self._blocks[action]
        # an atom in several blocks remembers its answer for the scene; the others need not
        using: dict[Atom, int] = {}
        for key, b in blocks.items():
            if b.atoms is None:
                b.atoms = _block_atoms(key)
            for a in b.atoms:
                using[a] = using.get(a, 0) + 1

        def atom_fn(atom: Atom) -> Condition:
            if using.get(atom, 0) > 1:
                return compile_condition(atom, self.tol, self._atom_fns)
            fn = self._plain_atoms.get(atom)
            if fn is None:
                fn = self._plain_atoms[atom] = compile_condition(atom, self.tol)
            return fn

        for key, b in blocks.items():
            if not b.compiled:
                b.fn = compile_block(_sections(key), atom_fn, self._clause_fn)
                b.compiled = True
        plan.blocks = tuple(b.fn for b in blocks.values())
        plan.pending = False

    def _interpreted(self, rules: tuple[RuleState, ...]) -> Any:
        """A block evaluated through the rules' compiled closures (what a new block starts as)."""
        sections = []
        for stem, entries in _sections(rules):
            runs: list[tuple[Any, list[RuleState], list[RuleState]]] = []
            last = None
            for phi, neg, r in entries:
                if phi is None or last is None or last != phi:
                    runs.append((None if phi is None else r._phi_fn, [], []))
                    last = phi
                runs[-1][2 if neg else 1].append(r)
            sections.append((self.stem_fn(stem), tuple(runs)))

        def block(sd: SceneDict, ap: Any) -> None:
            for stem_fn, runs in sections:
                if stem_fn(sd):
                    for fn, yes, no in runs:
                        for r in (yes if fn is None or fn(sd) else no):
                            ap(r)

        return block

    def _clause_fn(self, clause: Clause) -> Condition:
        fn = self._cond_fns.get(clause)
        if fn is None:
            fn = self._cond_fns[clause] = compile_condition(clause, self.tol, self._atom_fns)
        return fn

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

    def referenced_scenes(self) -> set[str]:
        """The scenes something refers to: a rule of the store (its base and surprised
        scenes), a lineage node or edge (a purged rule's too)."""
        keep: set[str] = set()
        for rs in self._rules.values():
            if rs.base:
                keep.update(rs.base)
            if rs.surprise:
                keep.update(rs.surprise)
        for _, d in self.lineage.nodes(data="scenes"):
            if d:
                keep.update(d)
        for _, _, d in self.lineage.edges(data="scenes"):
            if d:
                keep.update(d)
        return keep

    def droppable_scenes(self, keep: Iterable[str] = ()) -> list[str]:
        """The engine's scenes that nothing refers to (nor ``keep``): what :meth:`collect_scenes`
        drops and a saved model leaves out."""
        held = self.referenced_scenes()
        held.update(keep)
        return [n for n in self.scenes if n not in held and ENGINE_SCENE.fullmatch(n)]

    def collect_scenes(self, keep: Iterable[str] = ()) -> int:
        """Drop the engine's scenes no rule, lineage record or ``keep`` refers to, so that the
        store stays bounded over a lifetime; a scene a user or a world named stays. Returns
        how many were dropped; the next collection is due at twice what stays (plus slack)."""
        gone = self.droppable_scenes(keep)
        for n in gone:
            del self.scenes[n]
            self._scene_dicts.pop(n, None)
        self.scenes_due = 2 * len(self.scenes) + SCENE_SLACK
        return len(gone)

    # ---- writing
    def insert(self, rs: RuleState, lineage: dict[str, Any] | None = None) -> RuleState:
        """Put a new rule into the store, its indexes and the lineage graph."""
        if self.taken(rs.name):
            raise ModelError(f"a rule named {rs.name} already exists")
        self._seq += 1
        rs.seq = self._seq
        self._rules[rs.name] = rs
        self._by_feature.setdefault((rs.action, rs.feature), []).append(rs.name)
        self._by_action.setdefault(rs.action, []).append(rs.name)
        self._count(rs, 1)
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

    def _fn_count(self) -> int:
        return (len(self._stem_fns) + len(self._cond_fns) + len(self._pred_fns) + len(self._atom_fns)
                + len(self._change_fns) + len(self._plain_atoms))

    def _trim_fns(self) -> None:
        """Let the kept compiled functions go when there are more than ``FN_SLACK`` plus
        ``FN_PER_RULE`` a rule (issue 37: the clauses of a long life's rules, most of them long
        purged, were all kept). The rules keep theirs and the plans theirs; functions are pure,
        so what is compiled again answers as before."""
        if self._fn_count() > FN_SLACK + FN_PER_RULE * len(self._rules):
            self._clear_fns()

    def _clear_fns(self) -> None:
        for kept in (self._stem_fns, self._cond_fns, self._pred_fns, self._atom_fns,
                     self._change_fns, self._plain_atoms):
            kept.clear()

    def _compile(self, rs: RuleState) -> None:
        self._trim_fns()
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
        key = _content_key(rs)
        if rs.status in BLOCKING:
            self._content.setdefault(key, rs.name)
        elif self._content.get(key) == rs.name:
            del self._content[key]
        groups = self._match.setdefault(rs.action, {})
        group = groups.get(rs.stem)
        if rs.status in PREDICTING:
            if group is None:
                group = groups[rs.stem] = {}
            if rs not in group:
                if not group or next(reversed(group)).seq < rs.seq:
                    group[rs] = None  # the usual case: a new rule is the youngest
                else:
                    ordered = sorted([*group, rs], key=_seq)
                    group.clear()
                    group.update(dict.fromkeys(ordered))
                self._changed(rs.action)
        elif group is not None and rs in group:
            del group[rs]
            if not group:
                del groups[rs.stem]
            self._changed(rs.action)

    def _changed(self, action: str) -> None:
        """The predicting rules of an action changed: its matching plan is out of date."""
        self.version += 1
        self._action_versions[action] = self._action_versions.get(action, 0) + 1

    def _count(self, rs: RuleState, n: int) -> None:
        counts = self._statuses.setdefault((rs.action, rs.feature), {})
        counts[rs.rule.status] = counts.get(rs.rule.status, 0) + n
        self._totals[rs.rule.status] = self._totals.get(rs.rule.status, 0) + n

    def status_count(self, action: str, feature: str, status: str) -> int:
        """How many rules of an action with a feature have a status (as ``len(rules(...))``)."""
        return self._statuses.get((action, feature), {}).get(status, 0)

    def set_status(self, rs: RuleState, status: str, step: int, reason: str | None = None,
                   detail: str | None = None) -> None:
        """Change a rule's status everywhere: the term, the indexes, the lineage node."""
        if status not in STATUSES:
            raise ModelError(f"unknown status {status!r}")
        self._count(rs, -1)
        rs.rule = replace(rs.rule, status=status)
        self._count(rs, 1)
        self._index(rs)
        node = self.lineage.nodes[rs.name]
        node["rule"] = rs.rule
        node["status"] = status
        if reason is not None:
            node["fate"] = {"op": status, "step": step, "reason": reason, "detail": detail or ""}

    def purge(self, rs: RuleState, step: int, reason: str) -> None:
        """Forget a rule so that it no longer blocks relearning; its lineage node stays."""
        key = _content_key(rs)
        if self._content.get(key) == rs.name:
            del self._content[key]
        groups = self._match.get(rs.action, {})
        group = groups.get(rs.stem)
        if group is not None and rs in group:
            del group[rs]
            if not group:
                del groups[rs.stem]
            self._changed(rs.action)
        del self._rules[rs.name]
        self._count(rs, -1)
        for other in self._rules.values():  # a purged abstract rule no longer belongs to its pairs
            if other.pair is not None and other.pair.abstract == rs.name:
                other.pair.abstract = None
        for names in (self._by_feature.get((rs.action, rs.feature)),
                      self._by_action.get(rs.action)):
            if names is not None and rs.name in names:
                names.remove(rs.name)
        node = self.lineage.nodes[rs.name]
        node["status"] = "purged"
        node["purged"] = {"step": step, "reason": reason, "was": rs.status}
        node["rule"] = rs.rule
        self.note_purged(rs.name)

    def note_purged(self, name: str) -> None:
        """``name``'s lineage node is a purged rule's record; beyond :data:`PURGED_KEPT` of
        them the oldest purged goes, with its lineage edges."""
        self._purged[name] = None
        while len(self._purged) > PURGED_KEPT:
            oldest = next(iter(self._purged))
            del self._purged[oldest]
            if oldest in self.lineage:
                self.lineage.remove_node(oldest)

    def set_tolerances(self, tol: Tolerances) -> None:
        """Change the tolerances and recompile every rule with them."""
        self.tol = tol
        self._clear_fns()
        self._plans.clear()
        self._blocks.clear()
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
