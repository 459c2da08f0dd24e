"""Reading the lineage graph (SPEC M10): rules, their derivations, the rewrites they took part in.

The engine records every rewrite as an edge ``parent -> child`` with its
operation, step, scenes, surprise and cause, and every creation, rejection and
purge as node data. This module turns that graph into a few plain values
(:class:`RuleInfo`, :class:`Rewrite`) so that :mod:`engine.repl.explain` and
:mod:`engine.repl.graph` are walks over values, not over networkx internals.
Purged rules are gone from the store but live on here, so every name the
lineage knows can be explained.
"""

from __future__ import annotations

import difflib
import weakref
from dataclasses import dataclass, field
from typing import Any

from sbl_lang.terms import Atom, Clause, Rule

from ..model import Model, RuleState

#: the operations that derive a rule from another (an abstraction is not a derivation)
DERIVING = ("split", "refined")


class UnknownRule(KeyError):
    """A rule name neither the store nor the lineage knows; ``close`` holds near names."""

    def __init__(self, name: str, close: list[str]) -> None:
        super().__init__(name)
        self.name = name
        self.close = close

    def message(self) -> str:
        hint = f"; did you mean {', '.join(self.close)}?" if self.close else ""
        return f"unknown rule '{self.name}'{hint}"


@dataclass
class RuleInfo:
    """A rule as the lineage remembers it, with its live state when it is still in the store."""

    name: str
    rule: Rule
    status: str  # a store status, or 'purged'
    born: int
    origin: str
    scenes: tuple[str, str] | None
    data: dict[str, Any]
    state: RuleState | None

    @property
    def fate(self) -> dict[str, Any] | None:
        return self.data.get("fate")

    @property
    def purged(self) -> dict[str, Any] | None:
        return self.data.get("purged")


@dataclass
class Branch:
    """One cause of a rewrite and the rules it made."""

    k: int
    cause: Atom | None
    px: Clause | None
    children: list[str] = field(default_factory=list)
    parents: list[str] = field(default_factory=list)


@dataclass
class Rewrite:
    """One split or refinement: the surprise that caused it and a branch per cause."""

    op: str  # 'split' | 'refined'
    step: int
    surprised: str
    scenes: tuple[str, ...]
    predicted: Clause | None
    observed: Clause | None
    tier: int
    branches: list[Branch]

    def branch(self, k: int) -> Branch | None:
        for b in self.branches:
            if b.k == k:
                return b
        return None


def names(model: Model) -> list[str]:
    """Every rule name the model knows: the store's, then purged ones from the lineage."""
    out = [r.name for r in model]
    held = set(out)
    out.extend(n for n in model.lineage.nodes if n not in held)
    return out


def close_names(model: Model, name: str, n: int = 4) -> list[str]:
    """Rule names near a misspelt one (case-insensitive, then by similarity)."""
    known = names(model)
    folded = {k.lower(): k for k in known}
    if name.lower() in folded:
        return [folded[name.lower()]]
    found = difflib.get_close_matches(name.lower(), list(folded), n=n, cutoff=0.6)
    return [folded[f] for f in found]


def info(model: Model, name: str) -> RuleInfo:
    """The rule ``name`` as the lineage knows it; :class:`UnknownRule` when it does not."""
    g = model.lineage
    if name not in g:
        raise UnknownRule(name, close_names(model, name))
    data = g.nodes[name]
    state = model.rule(name) if name in model else None
    rule = state.rule if state is not None else data["rule"]
    return RuleInfo(name, rule, data.get("status", rule.status), data.get("born", 0),
                    data.get("origin", "?"), data.get("scenes"), dict(data), state)


def edges_in(model: Model, name: str) -> list[tuple[str, str, dict[str, Any]]]:
    g = model.lineage
    return sorted(g.in_edges(name, data=True), key=lambda e: e[2].get("n", 0))


def edges_out(model: Model, name: str) -> list[tuple[str, str, dict[str, Any]]]:
    g = model.lineage
    return sorted(g.out_edges(name, data=True), key=lambda e: e[2].get("n", 0))


def derivation(model: Model, name: str) -> tuple[str, dict[str, Any]] | None:
    """The edge a rule was derived by (split or refined): ``(parent, data)``, or None."""
    for parent, _, data in edges_in(model, name):
        if data.get("op") in DERIVING:
            return parent, data
    return None


def abstracted_from(model: Model, name: str) -> list[str]:
    """The pair members an abstract rule was made for, in the order the edges were made."""
    return [p for p, _, d in edges_in(model, name) if d.get("op") == "abstracted"]


def ancestry(model: Model, name: str) -> list[str]:
    """The chain of rules from the first ancestor down to ``name`` (inclusive).

    An abstract rule's chain goes through the first member of the pair it was
    made for.
    """
    chain = [name]
    seen = {name}
    cur = name
    while True:
        d = derivation(model, cur)
        if d is None:
            parents = abstracted_from(model, cur)
            if not parents:
                break
            nxt = parents[0]
        else:
            nxt = d[0]
        if nxt in seen:  # a cycle would be an engine bug; never loop on it
            break
        seen.add(nxt)
        chain.append(nxt)
        cur = nxt
    chain.reverse()
    return chain


#: per lineage graph (held weakly): its edge count and its edges by rewrite
_INDEX: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _rewrite_index(model: Model) -> dict[tuple[Any, Any, Any], list[tuple[str, str, dict]]]:
    """Edges grouped by (op, step, surprised rule), rebuilt when the lineage grows.

    Edges are only ever added, so the count of edges tells whether the index
    is current; a model of ten thousand rules is explained without a scan of
    the whole graph per sentence.
    """
    g = model.lineage
    n = g.number_of_edges()
    held = _INDEX.get(g)
    if held is not None and held[0] == n:
        return held[1]
    index: dict[tuple[Any, Any, Any], list[tuple[str, str, dict]]] = {}
    for parent, child, data in sorted(g.edges(data=True), key=lambda e: e[2].get("n", 0)):
        key = (data.get("op"), data.get("step"), data.get("surprised", parent))
        index.setdefault(key, []).append((parent, child, data))
    _INDEX[g] = (n, index)
    return index


def rewrite(model: Model, op: str, step: int, surprised: str) -> Rewrite:
    """Gather every edge of one rewrite (same op, step and surprised rule) into a value."""
    found: dict[int, Branch] = {}
    first: dict[str, Any] | None = None
    for parent, child, data in _rewrite_index(model).get((op, step, surprised), ()):
        if first is None:
            first = data
        k = int(data.get("k", 0))
        b = found.get(k)
        if b is None:
            b = found[k] = Branch(k, data.get("cause"), data.get("px"))
        if child not in b.children:
            b.children.append(child)
        if parent not in b.parents:
            b.parents.append(parent)
    data = first or {}
    surprise = data.get("surprise") or (None, None)
    return Rewrite(op, step, surprised, tuple(data.get("scenes") or ()), surprise[0], surprise[1],
                   int(data.get("tier", 0)), [found[k] for k in sorted(found)])


def rewrites_of(model: Model, name: str) -> list[Rewrite]:
    """The rewrites that replaced a rule (its derivations out), in the order they happened."""
    out: list[Rewrite] = []
    seen: set[tuple[str, int, str]] = set()
    for parent, _, data in edges_out(model, name):
        op = data.get("op")
        if op not in DERIVING:
            continue
        key = (op, data.get("step"), data.get("surprised", parent))
        if key in seen:
            continue
        seen.add(key)
        out.append(rewrite(model, op, key[1], key[2]))
    return out


def sibling(model: Model, name: str) -> str | None:
    """The other member of a rule's pair: from the store, else from the split or refinement."""
    if name in model:
        s = model.rule(name).sibling
        if s is not None:
            return s
    d = derivation(model, name)
    if d is None:
        return None
    parent, data = d
    rw = rewrite(model, data["op"], data["step"], data.get("surprised", parent))
    b = rw.branch(int(data.get("k", 0)))
    if b is None:
        return None
    others = [c for c in b.children if c != name]
    return others[0] if others else None


def abstract_of(model: Model, name: str) -> str | None:
    """The abstract rule of a rule's pair (kept in the store, or found on the lineage)."""
    if name in model:
        a = model.rule(name).abstract
        if a is not None:
            return a
    for _, child, data in edges_out(model, name):
        if data.get("op") == "abstracted":
            return child
    return None


def descendants(model: Model, name: str) -> list[tuple[int, str, str, dict[str, Any]]]:
    """Every rule derived from ``name``, depth first: ``(depth, parent, child, edge data)``.

    A rule reachable twice (an abstract rule has two parents) is listed once.
    """
    out: list[tuple[int, str, str, dict[str, Any]]] = []
    seen = {name}
    stack = [(1, name, e) for e in reversed(edges_out(model, name))]
    while stack:  # iterative: a long run can refine a rule hundreds of times over
        depth, node, (_, child, data) = stack.pop()
        if child in seen:
            continue
        seen.add(child)
        out.append((depth, node, child, data))
        stack.extend((depth + 1, child, e) for e in reversed(edges_out(model, child)))
    return out
