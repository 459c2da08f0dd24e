"""Surprise analysis (§4.2.1, SPEC M4): the possible causes of a surprise.

Compare the surprised rule's base-condition-scene with the
surprised-condition-scene. A cause is a condition atom true in the base scene
and false in the surprised one, with the value taken from the surprised scene:
a value higher in the surprised scene gives ``(f, <, v)``, a lower one
``(f, >, v)`` (``x<``/``x>``/``y<``/``y>`` for locations); an object present
in the base and absent in the surprised scene gives ``(obj, %, 0)``, the other
way ``(obj, ~, 0)``. Causes come in tiers and the first non-empty tier is the
answer: (1) presence differences of objects the rule does not mention, (2)
value differences of objects it does not mention, (3) differences of objects
it mentions. Differences within tolerance, and features irrelevant to the
action, are not differences.
"""

from __future__ import annotations

from typing import NamedTuple

from sbl_lang.terms import Atom, Clause

from .compare import (
    SceneDict,
    Tolerances,
    attr_key,
    change_op,
    condition_atom,
    needs_explicit,
    ordered_objects,
    prediction_atom,
)
from .relevance import RelevanceTable


class Cause(NamedTuple):
    """One possible cause: the atom and the feature it is about."""

    atom: Atom
    obj: str
    attr: str  # 'exists' for presence

    @property
    def feature(self) -> str:
        return f"{self.obj}.{self.attr}"


class Analysis(NamedTuple):
    tier: int  # 0 when nothing was found
    causes: tuple[Cause, ...]


def causes(
    base: SceneDict,
    surprised: SceneDict,
    mentioned: set[str],
    action: str,
    tol: Tolerances,
    relevance: RelevanceTable,
) -> Analysis:
    """The causes of a surprise, in the engine's order (docs/engine.md).

    Objects in the base scene's order, then those only in the surprised scene;
    for each object its presence, then its attributes in canonical order
    (size, x, y, value, others alphabetically).
    """
    tiers: tuple[list[Cause], list[Cause], list[Cause]] = ([], [], [])
    for obj in ordered_objects(base, surprised):
        b = base.get(obj)
        s = surprised.get(obj)
        known = obj in mentioned
        if (b is None) != (s is None):
            if not relevance.is_relevant(f"{obj}.exists", action):
                continue
            atom = Atom(obj, "%", 0) if s is None else Atom(obj, "~", 0)
            tiers[2 if known else 0].append(Cause(atom, obj, "exists"))
            continue
        if b is None or s is None:
            continue
        for attr in sorted(b, key=attr_key):
            if attr not in s:
                continue
            if not relevance.is_relevant(f"{obj}.{attr}", action):
                continue
            vb, vs = b[attr], s[attr]
            t = tol[attr]
            if vs > vb + t:
                op = "<"
            elif vs < vb - t:
                op = ">"
            else:
                continue
            atom = condition_atom(obj, attr, op, vs, needs_explicit(obj, attr, base, surprised))
            tiers[2 if known else 1].append(Cause(atom, obj, attr))
    for i, found in enumerate(tiers):
        if found:
            return Analysis(i + 1, tuple(found))
    return Analysis(0, ())


def strongest(found: Analysis, base: SceneDict, surprised: SceneDict, n: int) -> Analysis:
    """The ``n`` causes whose features differ most, keeping the engine's order among them.

    A presence difference counts as the largest; a value difference by its
    size relative to the larger of the two values. Ties keep the order of
    :func:`causes`, so the choice is deterministic.
    """
    if len(found.causes) <= n:
        return found

    def strength(c: Cause) -> float:
        if c.attr == "exists":
            return 2.0
        vb = base.get(c.obj, {}).get(c.attr)
        vs = surprised.get(c.obj, {}).get(c.attr)
        if vb is None or vs is None:
            return 0.0
        return abs(vb - vs) / max(abs(vb), abs(vs), 1.0)

    ranked = sorted(range(len(found.causes)), key=lambda i: (-strength(found.causes[i]), i))
    keep = sorted(ranked[:n])
    return Analysis(found.tier, tuple(found.causes[i] for i in keep))


def observed(cause: Cause, before: SceneDict, after: SceneDict, tol: Tolerances) -> Atom:
    """``Px``: what the action did to the cause's feature, from the surprised scenes.

    For a presence cause, the object's presence or absence after; for a value,
    its change (``>``, ``<`` or ``=`` within tolerance), or its absence after
    when it vanished.
    """
    obj, attr = cause.obj, cause.attr
    a = after.get(obj)
    if attr == "exists" or a is None:
        return Atom(obj, "%") if a is not None else Atom(obj, "~")
    b = before.get(obj)
    if b is None or attr not in b or attr not in a:
        return Atom(obj, "%")
    op = change_op(b[attr], a[attr], tol[attr])
    return prediction_atom(obj, attr, op, needs_explicit(obj, attr, before, after))


def observation(prediction: Clause, before: SceneDict, after: SceneDict, tol: Tolerances) -> Clause | None:
    """What actually happened to the features a prediction is about (for people and ':why')."""
    from sbl_lang.terms import atoms_of, conjoin

    seen: list[Atom] = []
    for a in atoms_of(prediction):
        attr = a.attr or (a.axis if a.axis else None)
        if a.is_presence:
            attr = "exists"
        if attr is None:
            pb, pa = before.get(a.obj, {}), after.get(a.obj, {})
            attr = "size" if ("size" in pb or "size" in pa) else "value"
        atom = observed(Cause(a, a.obj, attr), before, after, tol)
        if atom not in seen:
            seen.append(atom)
    if not seen:
        return None
    return conjoin(*seen)
