"""Why a rule exists, in words: a walk of the lineage graph (SPEC M10, STYLE 7).

``explain(model, name)`` follows the rule's derivations back to the rule it
started from and tells, step by step, what was created from which scenes and
which change; which surprise (what was predicted, what was observed) split or
refined it, with which cause and why that cause is a difference between the
base scene and the surprised one; its sibling and abstract rule; whether and
why it was rejected or purged; and what it was turned into since. Every
sentence quotes the clause in the language and says it in words.

Pure: reads the model, returns text; ``:explain`` and ``sbl explain`` print it.
"""

from __future__ import annotations

import itertools
from typing import Any

from sbl_lang.printer import show, show_clause
from sbl_lang.terms import Atom, Rule

from ..model import Model
from . import lineage as LG
from . import words as W

#: how wide paragraphs are wrapped (clauses are never broken across lines)
WIDTH = 100


def explain(model: Model, name: str, width: int = WIDTH) -> str:
    """The lineage of rule ``name`` in words; :class:`lineage.UnknownRule` if there is none."""
    ri = LG.info(model, name)
    out: list[str] = [_statement(ri), W.wrap("In words: " + rule_words(model, ri.rule), width)]

    chain = LG.ancestry(model, name)
    out.append("How it came to be:")
    items = [origin(model, chain[0])]
    for parent, child in itertools.pairwise(chain):
        items.append(derived(model, parent, child))
    for i, text in enumerate(items, 1):
        out.append(W.wrap(text, width, f"{i:>2}. ", "    "))

    pair = pair_lines(model, name)
    if pair:
        out.append("Its pair:")
        out.extend(W.wrap(t, width, "  ", "    ") for t in pair)

    out.append("Since then:" if LG.rewrites_of(model, name) else "Now:")
    for text in fate(model, name):
        out.append(W.wrap(text, width, "  ", "  "))

    desc = LG.descendants(model, name)
    if desc:
        out.append(f"Descendants ({len(desc)}):")
        for depth, parent, child, data in desc:
            out.append("  " * depth + descendant_line(model, parent, child, data))
    else:
        out.append("Descendants: none.")
    return "\n".join(out)


# ---------------------------------------------------------------------------
# the pieces


def rule_words(model: Model, rule: Rule) -> str:
    known = model.relevance.seen
    return (f"if {W.clause(rule.condition, known=known)}, then after {rule.action} "
            f"{W.clause(rule.prediction, tense='present', known=known)}.")


def origin(model: Model, root: str) -> str:
    """How the first rule of a chain came to be: created from a change, or added from outside."""
    ri = LG.info(model, root)
    rule = ri.rule
    known = model.relevance.seen
    if ri.origin == "created" and ri.scenes:
        bc, bq = ri.scenes
        before = _scene(model, bc)
        text = (f"{root} was created at step {ri.born} from the scenes {bc} -> {bq}, in which "
                f"{W.clause(rule.prediction, known=known, before=before)} under {rule.action}: "
                f"{root} predicts that change, {show_clause(rule.prediction)}, when "
                f"{show_clause(rule.condition)} holds ({W.clause(rule.condition, known=known)}).")
        why = ri.data.get("reason")
        if why == "no prediction":
            text += f" No rule had predicted anything for {rule.action} then."
        elif why == "all general":
            text += (" Every rule that predicted was still general (never split), so rules "
                     "were created as well (the paper's safe practice, §4.2.1).")
        return text
    if ri.origin == "added":
        text = f"{root} was added from outside (typed or loaded) at step {ri.born}."
        if ri.scenes:
            text += (f" Its first right prediction, in {ri.scenes[0]} -> {ri.scenes[1]}, gave "
                     "it its base scenes.")
        else:
            text += " It has no base scenes yet: a surprise on it cannot be analysed."
        return text
    return f"{root} was made at step {ri.born} ({ri.origin}); the lineage holds no parent for it."


def derived(model: Model, parent: str, child: str) -> str:
    """One derivation edge of the chain, told from the child's side."""
    data = model.lineage.edges[parent, child]
    op = data.get("op")
    if op == "abstracted":
        return _abstracted(model, child, data)
    surprised = data.get("surprised", parent)
    rw = LG.rewrite(model, op, data.get("step", 0), surprised)
    branch = rw.branch(int(data.get("k", 0)))
    text = surprise(model, rw, parent) + " " + analysis(model, rw)
    if branch is None or branch.cause is None:
        return text
    why = _cause_words(model, rw, branch.cause)
    if op == "split":
        first, second = (branch.children + [None, None])[:2]
        text += (f" For the cause {show_clause(branch.cause)}, {why}; so {parent} was split "
                 f"into the complementary pair {first} (with the cause) and {second} (with its "
                 f"negation)")
        if branch.px is not None:
            sc = rw.scenes[2] if len(rw.scenes) > 2 else None
            px_words = W.clause(branch.px, known=model.relevance.seen,
                                before=_scene(model, sc) if sc else None)
            where = f" in {rw.scenes[2]} -> {rw.scenes[3]}" if len(rw.scenes) > 3 else ""
            text += (f", and Px = {show_clause(branch.px)}, what {rw_action(model, rw)} did to "
                     f"{branch.cause.obj}{where}: {px_words}")
        text += "."
        if child == first and rw.scenes:
            text += f" {child} keeps {parent}'s base scenes {rw.scenes[0]} -> {rw.scenes[1]}."
        elif child == second and len(rw.scenes) > 3:
            text += (f" {child} takes the surprised scenes {rw.scenes[2]} -> {rw.scenes[3]} as "
                     "its base.")
        return text
    # refined: the surprised rule is specialised, its sibling generalised
    special, general = _refined_pair(model, branch, surprised)
    sib = [p for p in branch.parents if p != surprised]
    sib_name = sib[0] if sib else "its sibling"
    text += (f" For the cause {show_clause(branch.cause)}, {why}; so the pair was refined: "
             f"{surprised} became {special} (its condition and the cause) and {sib_name} became "
             f"{general} (the negation of both); the predictions stay as they were.")
    return text


def surprise(model: Model, rw: LG.Rewrite, focus: str | None = None) -> str:
    """``At step N, R was surprised in A -> B: it predicted P (...), but Q was observed (...).``"""
    known = model.relevance.seen
    where = f" in {rw.scenes[2]} -> {rw.scenes[3]}" if len(rw.scenes) > 3 else ""
    who = rw.surprised
    if focus is not None and focus != who:
        head = f"At step {rw.step}, {focus}'s sibling {who} was surprised{where}"
    else:
        head = f"At step {rw.step}, {who} was surprised{where}"
    text = head
    if rw.predicted is not None:
        text += (f": it predicted {show_clause(rw.predicted)} "
                 f"({W.clause(rw.predicted, tense='present', known=known)})")
        if rw.observed is not None:
            before = _scene(model, rw.scenes[2]) if len(rw.scenes) > 2 else None
            text += (f", but {show_clause(rw.observed)} was observed "
                     f"({W.clause(rw.observed, known=known, before=before)})")
    return text + "."


def analysis(model: Model, rw: LG.Rewrite) -> str:
    """Which scenes the analysis compared and the causes (of which tier) it found."""
    causes = [b.cause for b in rw.branches if b.cause is not None]
    if len(rw.scenes) < 3:
        return f"The analysis gave {W.plural(len(causes), 'cause')}."
    tier = f" of tier {rw.tier} ({W.TIERS[rw.tier]})" if rw.tier in W.TIERS else ""
    listed = W.listing([show_clause(c) for c in causes])
    return (f"Comparing {rw.surprised}'s base-condition-scene {rw.scenes[0]} with the "
            f"surprised-condition-scene {rw.scenes[2]} gave "
            f"{W.plural(len(causes), 'cause')}{tier}: {listed}.")


def pair_lines(model: Model, name: str) -> list[str]:
    out = []
    sib = LG.sibling(model, name)
    if sib is not None and sib in model.lineage:
        s = LG.info(model, sib)
        out.append(f"sibling {sib} ({s.status}): {_rule_text(s.rule)}")
    ab = LG.abstract_of(model, name)
    if ab is not None and ab != name and ab in model.lineage:
        a = LG.info(model, ab)
        out.append(f"abstract rule {ab} ({a.status}): {_rule_text(a.rule)}, used only by the "
                   "planner")
    return out


def fate(model: Model, name: str) -> list[str]:
    """What became of the rule: rewrites since, its status now, rejection or purge and why."""
    ri = LG.info(model, name)
    out: list[str] = []
    for rw in LG.rewrites_of(model, name):
        text = surprise(model, rw, name) + " " + analysis(model, rw)
        mine = [c for b in rw.branches for c in b.children if _derived_from(model, c, name)]
        if rw.op == "split":
            text += f" So {name} was split into {W.listing(mine)}."
        else:
            text += f" The pair was refined once per cause: {name} became {W.listing(mine)}."
        out.append(text)
    st = ri.state
    status = ri.status
    counts = ""
    if st is not None:
        counts = f" It has fired {W.plural(st.fired, 'time')} and failed {st.failed}."
    if status == "active":
        out.append(f"{name} is active: it predicts when its condition holds.{counts}")
    elif status == "trace":
        f = ri.fate or {}
        why = f.get("detail") or f.get("reason", "")
        out.append(f"{name} is a trace since step {f.get('step', '?')} ({why}): kept so that it is "
                   f"not created again.{counts}")
    elif status == "abstract":
        out.append(f"{name} is an abstract rule: the planner uses it, it never predicts.")
    elif status == "advice":
        w = st.weight if st is not None else None
        out.append(f"{name} is advice{f' (weight {w})' if w else ''}: it predicts as given and "
                   f"surprises do not revise it.{counts}")
    elif status == "rejected":
        out.append(_rejected(ri) + counts)
    elif status == "purged":
        p = ri.purged or {}
        was = p.get("was", "?")
        if was == "rejected" or (ri.fate or {}).get("op") == "rejected":
            out.append(_rejected(ri))
        out.append(f"At step {p.get('step', '?')} it was purged ({p.get('reason', '')}): it was "
                   f"{'a ' if was in ('trace',) else ''}{was}, and it is gone from the model (only "
                   "its lineage is kept) so that an equal rule can be learned again.")
    if status not in ("rejected", "purged") and (ri.fate or {}).get("op") != "rejected":
        out.append(f"{name} has not been rejected.")
    if st is not None and st.base is not None:
        out.append(f"Its base scenes: {st.base[0]} -> {st.base[1]} (base-condition-scene, "
                   "base-consequence-scene).")
    if st is not None and st.surprise is not None:
        told = {tuple(rw.scenes[2:4]) for rw in LG.rewrites_of(model, name)}
        if tuple(st.surprise) not in told:
            out.append(f"Its last surprise was in {st.surprise[0]} -> {st.surprise[1]}; it led to "
                       f"no rewrite of {name}.")
    return out


def descendant_line(model: Model, parent: str, child: str, data: dict[str, Any]) -> str:
    c = LG.info(model, child)
    op = data.get("op", "?")
    what = f"{op} at step {data.get('step', '?')}"
    if data.get("cause") is not None:
        what += f" for {show_clause(data['cause'])}"
    return f"{child} ({c.status}), {what} from {parent}"


# ---------------------------------------------------------------------------
# helpers


def _abstracted(model: Model, child: str, data: dict[str, Any]) -> str:
    members = LG.abstracted_from(model, child)
    ri = LG.info(model, child)
    rule = ri.rule
    known = model.relevance.seen
    pair = " / ".join(members)
    return (f"At step {data.get('step', '?')}, with the pair {pair}, the abstract rule {child} "
            f"was made: {_rule_text(rule)}, that is, if {W.clause(rule.condition, known=known)}, "
            f"then after {rule.action} {W.clause(rule.prediction, tense='present', known=known)}. "
            "Abstract rules are used only by the planner; they never predict.")


def rw_action(model: Model, rw: LG.Rewrite) -> str:
    """The action of a rewrite: that of the surprised rule."""
    try:
        return LG.info(model, rw.surprised).rule.action
    except LG.UnknownRule:
        return "the action"


def _refined_pair(model: Model, branch: LG.Branch, surprised: str) -> tuple[str, str]:
    special = general = "?"
    for c in branch.children:
        d = LG.derivation(model, c)
        if d is not None and d[0] == surprised:
            special = c
        else:
            general = c
    return special, general


def _derived_from(model: Model, child: str, parent: str) -> bool:
    d = LG.derivation(model, child)
    return d is not None and d[0] == parent


def _cause_words(model: Model, rw: LG.Rewrite, cause: Atom) -> str:
    if len(rw.scenes) < 3:
        return "a difference between the base scene and the surprised one"
    b, s = rw.scenes[0], rw.scenes[2]
    return W.cause(cause, b, _scene(model, b) or {}, s, _scene(model, s) or {},
                   model.relevance.seen)


def _rejected(ri: LG.RuleInfo) -> str:
    f = ri.fate or {}
    reason = f.get("reason", "")
    detail = f.get("detail", "")
    why = {
        "consecutive failure": "consecutive failure (a rule of the pair failed and, the next time "
                               "the pair was used, its complementary rule failed too)",
        "contradiction": "a contradiction (right after the split neither rule of the pair "
                         "described the surprised transition)",
        "irrelevant feature": "its feature became irrelevant to the action",
    }.get(reason, reason)
    text = f"{ri.name} was rejected at step {f.get('step', '?')} because of {why}"
    if detail:
        text += f": {detail}"
    return text + (". A rejected rule stays as a reminder and blocks the re-creation of an equal "
                   "rule.")


def _scene(model: Model, name: str | None) -> dict[str, dict[str, Any]] | None:
    if name is None or name not in model.scenes:
        return None
    return model.scene_dict(name)


def _rule_text(rule: Rule) -> str:
    return f"{show_clause(rule.condition)} -> {rule.action} -> {show_clause(rule.prediction)}"


def _statement(ri: LG.RuleInfo) -> str:
    if ri.state is not None:
        return show(ri.state.statement())
    # a purged rule: its statement as it was, and what happened to it
    return show(ri.rule) + "   # purged"
