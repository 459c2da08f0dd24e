"""Rule forgetting (§4.4, SPEC M9): rejected rules stay as reminders and block re-creation.

A pair is rejected on a *contradiction* (right after a split, neither rule
describes the surprised transition) or on *consecutive failure* (a member
fails and, the next time the pair is used, the other member fails too).
Rejecting a pair rejects the abstract rule it spawned once no active pair
carries that abstract rule any more (refinement passes it on).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

from .compare import SceneDict
from .events import Event, Rejected

if TYPE_CHECKING:  # pragma: no cover
    from .model import Model, Pair, RuleState


def reject_rules(
    model: Model, rules: Iterable[RuleState], step: int, reason: str, detail: str
) -> list[Event]:
    """Mark rules rejected (with the reason on their lineage nodes) and orphaned abstract rules."""
    events: list[Event] = []
    abstracts: list[str] = []
    for r in rules:
        if r.status == "rejected":
            continue
        model.set_status(r, "rejected", step, reason, detail)
        events.append(Rejected(step, r.name, reason, detail))
        if r.abstract is not None and r.abstract not in abstracts:
            abstracts.append(r.abstract)
    for name in abstracts:
        if name not in model:
            continue
        ab = model.rule(name)
        if ab.status != "abstract":
            continue
        if not any(x.rule.status == "active" and x.abstract == name
                   for x in model.feature_rules(ab.action, ab.feature, youngest_first=True)):
            why = f"the pairs that spawned it are rejected ({detail})"
            model.set_status(ab, "rejected", step, reason, why)
            events.append(Rejected(step, name, reason, why))
    return events


def reject_pair(model: Model, pair: Pair, step: int, reason: str, detail: str) -> list[Event]:
    members = [model.rule(n) for n in (pair.first, pair.second) if n in model]
    return reject_rules(model, members, step, reason, detail)


def describes(rs: RuleState, before: SceneDict, after: SceneDict, model: Model) -> bool:
    """Does a rule describe a transition: its condition held before and its prediction held?"""
    return model.condition_holds(rs, before) and bool(rs._pred_fn(before, after))


def contradiction(model: Model, pair: Pair, before: SceneDict, after: SceneDict) -> bool:
    """Right after a split: neither rule of the new pair describes the surprised transition."""
    a, b = model.rule(pair.first), model.rule(pair.second)
    return not describes(a, before, after, model) and not describes(b, before, after, model)
