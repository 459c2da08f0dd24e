"""The last surprise in words (``:why``): which rules, what they predicted, what happened, why.

Reads the learner's :class:`~engine.learner.SurpriseReport` (one entry per
surprised rule, with its outcome) and the lineage for what each outcome made.
"""

from __future__ import annotations

from sbl_lang.printer import show_clause

from ..learner import Learner, SurpriseEntry, SurpriseReport
from . import lineage as LG
from . import words as W

#: how many surprised rules ``:why`` tells about unless asked for all
SHOWN = 12


def why(learner: Learner, width: int = 100, limit: int | None = SHOWN) -> str:
    """The last surprise; ``limit`` caps the rules told about (None: every one)."""
    rep = learner.last_surprise
    if rep is None:
        return "No surprise yet: every prediction so far held (or nothing predicted)."
    n = len(rep.entries)
    shown = list(rep.entries) if limit is None else list(rep.entries[:limit])
    names = [e.rule for e in shown]
    if len(shown) < n:
        names.append(f"{n - len(shown)} more")
    head = (f"At step {rep.step}, {rep.action} in {rep.before} -> {rep.after} surprised "
            f"{W.plural(n, 'rule')}: {W.listing(names)}.")
    if rep.judged == "good":
        head += " It was a good surprise: the scene after matches a goal."
    elif rep.judged == "bad":
        head += " It was a bad surprise: the scene after matches no goal."
    if rep.step != learner.step:
        head += f" (The model is at step {learner.step} now.)"
    out = [W.wrap(head, width)]
    for e in shown:
        out.append(W.wrap(entry(learner, rep, e), width, "  ", "    "))
    if len(shown) < n:
        out.append(f"({n - len(shown)} more surprised rules: ':why all' tells about every one.)")
    return "\n".join(out)


def entry(learner: Learner, rep: SurpriseReport, e: SurpriseEntry) -> str:
    model = learner.model
    known = model.relevance.seen
    before = model.scene_dict(rep.before) if rep.before in model.scenes else None
    text = (f"{e.rule} predicted {show_clause(e.predicted)} "
            f"({W.clause(e.predicted, tense='present', known=known)})")
    if e.observed is not None:
        text += (f", but {show_clause(e.observed)} was observed "
                 f"({W.clause(e.observed, known=known, before=before)}).")
    else:
        text += ", but it did not hold."
    causes = W.listing([show_clause(c) for c in e.causes])
    base = e.base[0] if e.base else None
    if e.causes and base:
        tier = f" of tier {e.tier} ({W.TIERS[e.tier]})" if e.tier in W.TIERS else ""
        text += (f" Comparing its base-condition-scene {base} with the surprised-condition-scene "
                 f"{rep.before} gave {W.plural(len(e.causes), 'cause')}{tier}: {causes}.")
    outcome = e.outcome
    if outcome in ("split", "refined"):
        rw = LG.rewrite(model, outcome, rep.step, e.rule)
        made = [c for b in rw.branches for c in b.children]
        verb = "split into" if outcome == "split" else "refined, with its sibling, into"
        text += f" So {e.rule} was {verb} {W.listing(made) or 'new rules'}."
    elif outcome == "rejected":
        node = model.lineage.nodes.get(e.rule, {})
        fate = node.get("fate") or {}
        text += (f" So {e.rule} was rejected: {fate.get('reason', 'rejected')}"
                 f"{': ' + fate['detail'] if fate.get('detail') else ''}.")
    elif outcome == "unexplained":
        if not base:
            text += (f" {e.rule} has no base scene yet (it was added from outside and has not "
                     "predicted right once), so its surprise cannot be analysed: nothing changed.")
        else:
            text += (f" Its base-condition-scene {base} and the surprised-condition-scene "
                     f"{rep.before} do not differ in any relevant feature, so nothing was learned.")
    elif outcome == "advice":
        text += " It is advice: the surprise is recorded, the advice is kept as given."
    elif outcome == "unchanged":
        text += (" Every pair these causes would make repeats a known rule, so nothing "
                 "changed.")
    else:
        text += f" It was no longer active when its surprise was analysed (it was {outcome})."
    return text
