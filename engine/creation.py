"""Rule creation (§4.2.1 (4), SPEC M2): one rule ``C0 -> a -> P0`` per observed change.

``P0`` is the change of one relevant feature and ``C0`` its prerequisite, the
presence of the feature's object (the absence, for an object that appeared).
Unchanged features make no rule; a rule equal to an active, rejected or trace
rule is not made again. The scenes before and after become the rule's
base-condition-scene and base-consequence-scene.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from sbl_lang.terms import Atom, Rule

from .compare import needs_explicit, prediction_atom
from .events import Created, Event
from .model import RuleState

if TYPE_CHECKING:  # pragma: no cover
    from .cycle import Cycle
    from .model import Model


def candidates(cyc: Cycle) -> list[tuple[Atom, Atom, str]]:
    """``(C0, P0, feature)`` for every change of a feature relevant to the cycle's action."""
    out = []
    relevance = cyc.model.relevance
    for ch in cyc.changes:
        if not relevance.is_relevant(ch.feature, cyc.action):
            continue
        if ch.op == "~":
            out.append((Atom(ch.obj, "%", 0), Atom(ch.obj, "~"), ch.feature))
        elif ch.op == "%":
            out.append((Atom(ch.obj, "~", 0), Atom(ch.obj, "%"), ch.feature))
        else:
            explicit = needs_explicit(ch.obj, ch.attr, cyc.before, cyc.after)
            out.append((Atom(ch.obj, "%", 0), prediction_atom(ch.obj, ch.attr, ch.op, explicit),
                        ch.feature))
    return out


def create(model: Model, cyc: Cycle, reason: str) -> list[Event]:
    """Create the rules of a cycle's changes; ``reason`` says why creation ran."""
    events: list[Event] = []
    for c0, p0, feature in candidates(cyc):
        if model.find_equal(c0, cyc.action, p0) is not None:
            continue
        name = model.next_name(cyc.action)
        base = cyc.names()
        rs = RuleState(Rule(name, c0, cyc.action, p0), stem=c0, phi=None, p0=p0, feature=feature,
                       base=base, born=cyc.step, origin="created")
        model.insert(rs, {"reason": reason})
        events.append(Created(cyc.step, name, c0, cyc.action, p0, base, reason))
    return events
