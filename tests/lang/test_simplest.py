"""The simplest equivalent form of a clause, for people (issue 36, item 6), and the terms' reprs.

The canonical printer stays exact (SPEC §2); ``simplest`` must give an equivalent clause
that round-trips exactly through the canonical printer, never more negations than it was
given, and leave every rule the paper prints as printed.
"""

from __future__ import annotations

from itertools import product
from pathlib import Path

from hypothesis import given, settings

import sbl_lang
from sbl_lang import terms as T
from sbl_lang.printer import format_clause, show, show_clause, simplest

from .strategies import conditions, predictions

ROOT = Path(__file__).resolve().parents[2]


def _key(a: T.Atom) -> tuple:
    """An atom as a boolean variable: (f, ~) is the negation of (f, %) (value-less only)."""
    if a.value is None and a.op == "~":
        return (a.obj, a.attr, "%", None)
    return (a.obj, a.attr, a.op, a.value)


def _truth(c: T.Clause, env: dict) -> bool:
    if isinstance(c, T.Atom):
        v = env[_key(c)]
        return (not v) if (c.value is None and c.op == "~") else v
    if isinstance(c, T.Not):
        return not _truth(c.arg, env)
    if isinstance(c, T.And):
        return all(_truth(a, env) for a in c.args)
    return any(_truth(a, env) for a in c.args)


def _equivalent(a: T.Clause, b: T.Clause) -> bool:
    keys = sorted({_key(x) for x in T.atoms_of(a) + T.atoms_of(b)}, key=repr)
    if len(keys) > 10:
        keys = keys[:10]  # pragma: no cover - the strategies make at most 8 leaves
    for values in product((False, True), repeat=len(keys)):
        env = dict(zip(keys, values))
        if _truth(a, env) != _truth(b, env):
            return False
    return True


def _negs(c: T.Clause) -> int:
    return format_clause(c).count("!")


def _cond(text: str) -> T.Clause:
    return sbl_lang.loads(f"rule r: {text} -> a -> (x, >).").rules[0].condition


def _pred(text: str) -> T.Clause:
    return sbl_lang.loads(f"rule r: (a, %, 0) -> a -> {text}.").rules[0].prediction


@settings(max_examples=100, deadline=None)
@given(conditions)
def test_the_simplest_condition_is_equivalent_and_round_trips(c: T.Clause) -> None:
    s = simplest(c)
    assert _equivalent(c, s)
    assert _negs(s) <= _negs(c)
    assert simplest(s) == s  # already as simple as it gets
    assert _cond(show_clause(c)) == s  # the canonical printer is exact on it


@settings(max_examples=100, deadline=None)
@given(predictions)
def test_the_simplest_prediction_is_equivalent_and_round_trips(p: T.Clause) -> None:
    s = simplest(p)
    assert _equivalent(p, s)
    assert _negs(s) <= _negs(p)
    assert _pred(show_clause(p)) == s


def test_stacked_negations_are_undone() -> None:
    assert show_clause(_cond("!!(red, <, 2500)")) == "(red, <, 2500)"
    assert show_clause(_cond("!!!(red, <, 2500)")) == "!(red, <, 2500)"
    assert show_clause(_pred("!(white, ~)")) == "(white, %)"
    # the engine's refinement of a pair's second rule (template 10 on phi = !Cx)
    assert (show_clause(_cond("(white, %, 0) & !(!(yellow, %, 0) & (red, <, 9564))"))
            == "(white, %, 0) & ((yellow, %, 0) | !(red, <, 9564))")
    assert (show_clause(_cond("(white, %, 0) & !(!((red, <, 5526) & (range, >, 151)) & (yellow, %, 0))"))
            == "(white, %, 0) & ((red, <, 5526) & (range, >, 151) | !(yellow, %, 0))")


def test_every_rule_the_paper_prints_is_already_simplest() -> None:
    """!(a & b) stays as the paper prints it (template 10), and so does every other rule."""
    doc = sbl_lang.load(ROOT / "examples" / "paper" / "rules.sbl")
    assert doc.rules
    for r in doc.rules:
        assert simplest(r.condition) == r.condition, r.name
        assert simplest(r.prediction) == r.prediction, r.name
    assert show(doc) == sbl_lang.dumps(doc)


def test_show_simplifies_rules_and_advice_and_leaves_the_rest() -> None:
    doc = sbl_lang.loads("rule r: !!(a, %, 0) -> go -> !!(b, >).\n"
                         "advice never n: !!(c, %, 0) -> go -> (d, %).\n"
                         "scene s: a(size=1).\n")
    assert show(doc) == ("rule r: (a, %, 0) -> go -> (b, >).\n"
                         "advice never n: (c, %, 0) -> go -> (d, %).\n"
                         "scene s: a(size=1).\n")
    assert sbl_lang.dumps(doc).startswith("rule r: !!(a, %, 0) -> go -> !!(b, >).")  # exact


def test_terms_show_their_text() -> None:
    doc = sbl_lang.loads("rule F1.1.1: (white, %, 0) & (red, <, 2500) -> forward -> (white, <) | !(red, >).\n"
                         "scene s3b: red(size=1000, x=80).\n"
                         "goal g1: red(size=3000) successes 3 failures 1.\n"
                         "advice never cliff: (cliff, %, 0) -> forward -> (destruction, %).\n")
    rule, scene, goal, advice = doc.statements
    assert repr(rule) == ("<rule F1.1.1: (white, %, 0) & (red, <, 2500) -> forward -> "
                          "(white, <) | !(red, >)>")
    assert repr(scene) == "<scene s3b: red(size=1000, x=80)>"
    assert repr(goal) == "<goal g1: red(size=3000) successes 3 failures 1>"
    assert repr(advice) == "<advice never cliff: (cliff, %, 0) -> forward -> (destruction, %)>"
    assert repr(rule.condition) == "<And (white, %, 0) & (red, <, 2500)>"
    assert repr(scene.percepts[0]) == "<Percept red(size=1000, x=80)>"
    assert repr(doc) == "<Document 4 statements>"
    assert repr(T.Atom("a", "<", float("nan"))).startswith("Atom(obj='a'")  # unwritable: fields
