"""Rule splitting and abstraction (§4.2 (5)-(6), §4.3 (11); SPEC M5, M6, M9a).

A surprise on a rule never split before: for each cause ``Cx`` (numbered k
in the analysis order) make the pair

    <rule>.k.1:  C0 & Cx  -> a -> P0 | !Px
    <rule>.k.2:  C0 & !Cx -> a -> !P0 & Px

and its abstract rule ``<rule>.k.X: C0 -> a -> Px``. The first keeps the base
scenes of the split rule, the second takes the surprised scenes as its base.
The split rule becomes a trace. Right after the split the pair is checked for
a contradiction (neither rule describes the surprised transition).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from sbl_lang.terms import Atom, Clause, Not, Rule, conjoin, disjoin

from .analysis import Analysis, observed
from .events import Abstracted, Event, Skipped, Split
from .forgetting import contradiction, reject_pair
from .model import Pair, RuleState

if TYPE_CHECKING:  # pragma: no cover
    from .cycle import Cycle
    from .model import Model

_FLIP = {"%": "~", "~": "%"}


def negate_prediction(p: Clause) -> Clause:
    """``!p``, written as the paper prints it: ``!(f, ~)`` is ``(f, %)``, ``!!q`` is ``q``."""
    if isinstance(p, Atom) and p.op in _FLIP:
        return Atom(p.obj, _FLIP[p.op], p.value, p.attr)
    if isinstance(p, Not):
        return p.arg
    return Not(p)


def split(model: Model, rs: RuleState, found: Analysis, cyc: Cycle,
          surprise: dict[str, Any]) -> list[Event]:
    """Split an unsplit rule, one pair per cause; returns the events (split, abstract, ...)."""
    events: list[Event] = []
    step, action = cyc.step, rs.action
    made = 0
    for k, cause in enumerate(found.causes, 1):
        px = observed(cause, cyc.before, cyc.after, model.tol)
        c1 = conjoin(rs.stem, cause.atom)
        c2 = conjoin(rs.stem, Not(cause.atom))
        p1 = disjoin(rs.prediction, negate_prediction(px))
        p2 = conjoin(negate_prediction(rs.prediction), px)
        existing = model.find_equal(c1, action, p1) or model.find_equal(c2, action, p2)
        if existing is not None:
            events.append(Skipped(step, rs.name, cause.atom, existing))
            continue
        n1 = model.fresh(f"{rs.name}.{k}.1")
        n2 = model.fresh(f"{rs.name}.{k}.2")
        nx = model.fresh(f"{rs.name}.{k}.X")
        r1 = RuleState(Rule(n1, c1, action, p1), stem=rs.stem, phi=cause.atom, p0=rs.prediction,
                       feature=rs.feature, base=rs.base, born=step, origin="split")
        r2 = RuleState(Rule(n2, c2, action, p2), stem=rs.stem, phi=Not(cause.atom),
                       p0=rs.prediction, feature=rs.feature, base=cyc.names(), born=step,
                       origin="split")
        pair = Pair(n1, n2, rs.stem, rs.prediction, cause.atom, px, nx)
        r1.pair = r2.pair = pair
        ab = RuleState(Rule(nx, rs.stem, action, px, "abstract"), stem=rs.stem, phi=None, p0=px,
                       feature=rs.feature, base=rs.base, born=step, origin="abstracted")
        edge = dict(surprise, op="split", step=step, cause=cause.atom, px=px, tier=found.tier, k=k)
        for child in (r1, r2):
            model.insert(child)
            model.link(rs.name, child.name, **edge)
        model.insert(ab)
        for child in (r1, r2):
            model.link(child.name, nx, op="abstracted", step=step,
                                   scenes=surprise["scenes"])
        events.append(Split(step, rs.name, (n1, n2), cause.atom, px, found.tier))
        events.append(Abstracted(step, nx, (n1, n2), rs.stem, action, px))
        made += 1
        if contradiction(model, pair, cyc.before, cyc.after):
            events += reject_pair(model, pair, step, "contradiction",
                                  f"neither {n1} nor {n2} describes {surprise['scenes'][2]} -> "
                                  f"{surprise['scenes'][3]}")
    if made:
        model.set_status(rs, "trace", step, "split", f"split for {made} cause(s)")
    return events
