"""Rule refinement (§4.2 (7)-(10), SPEC M7): discriminate one rule, generalise its sibling.

A surprise on a rule ``C0 & φ -> a -> ηP`` whose sibling is
``C0 & !φ -> a -> !ηP``: for each cause ``Cx`` (numbered k) make the pair

    <rule>.r<k>:     C0 & φ & Cx     -> a -> ηP
    <sibling>.r<k>:  C0 & !(φ & Cx)  -> a -> !ηP

Predictions are unchanged (the sibling keeps its own prediction term), so the
pair stays complementary. Refined rules keep the base scenes of the rules
they replace, which become traces. A cause already among φ's atoms is skipped.
The new pair inherits the abstract rule and the "last failed" member (the
refined surprised rule), so that a failure of its sibling next time rejects
it (consecutive failure, M9b).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from sbl_lang.terms import Not, Rule, atoms_of, conjoin

from .analysis import Analysis
from .events import Event, Refined, Skipped
from .model import Pair, RuleState

if TYPE_CHECKING:  # pragma: no cover
    from .cycle import Cycle
    from .model import Model


def refine(model: Model, rs: RuleState, found: Analysis, cyc: Cycle,
           surprise: dict[str, Any]) -> list[Event]:
    pair = rs.pair
    assert pair is not None and rs.phi is not None
    sib = model.rule(pair.other(rs.name))
    events: list[Event] = []
    step, action = cyc.step, rs.action
    present = set(atoms_of(rs.phi))
    made = 0
    for k, cause in enumerate(found.causes, 1):
        if cause.atom in present:
            continue
        phi_s = conjoin(rs.phi, cause.atom)
        phi_t = Not(phi_s)
        cs = conjoin(rs.stem, phi_s)
        ct = conjoin(rs.stem, phi_t)
        existing = model.find_equal(cs, action, rs.prediction) or model.find_equal(
            ct, action, sib.prediction)
        if existing is not None:
            events.append(Skipped(step, rs.name, cause.atom, existing))
            continue
        ns = model.fresh(f"{rs.name}.r{k}")
        nt = model.fresh(f"{sib.name}.r{k}")
        s = RuleState(Rule(ns, cs, action, rs.prediction), stem=rs.stem, phi=phi_s, p0=rs.p0,
                      feature=rs.feature, base=rs.base, born=step, origin="refined")
        t = RuleState(Rule(nt, ct, action, sib.prediction), stem=rs.stem, phi=phi_t, p0=rs.p0,
                      feature=rs.feature, base=sib.base, born=step, origin="refined")
        first, second = (ns, nt) if pair.first == rs.name else (nt, ns)
        s.pair = t.pair = Pair(first, second, pair.stem, pair.p0, pair.cause, pair.px,
                               pair.abstract, last_failed=ns)
        edge = dict(surprise, op="refined", step=step, cause=cause.atom, tier=found.tier, k=k,
                    surprised=rs.name)
        for old, new in ((rs, s), (sib, t)) if first == ns else ((sib, t), (rs, s)):
            model.insert(new)
            model.link(old.name, new.name, **edge)
        events.append(Refined(step, rs.name, sib.name, (ns, nt), cause.atom, found.tier))
        made += 1
    if made:
        for old in (rs, sib):
            model.set_status(old, "trace", step, "refined", f"refined for {made} cause(s)")
    return events
