"""Clauses of the language said in English, for ``:explain``, ``:why`` and ``:predict``.

The language is exact but terse: ``(white, <) | !(red, >)`` is clear to the
person who wrote the engine, less so to a student reading why a rule exists.
Every sentence the REPL prints quotes the clause in the language *and* says it
in words, so the two can be checked against each other.

>>> from sbl_lang import Atom, Not, Or
>>> change(Atom("white", "<"))
"white's size decreased"
>>> clause(Or((Atom("white", "<"), Not(Atom("red", ">")))), tense="present")
"white's size decreases or red's size does not increase"
>>> condition(Atom("red", "<", 2500))
"red's size is less than 2500"
"""

from __future__ import annotations

import re
import textwrap
from collections.abc import Mapping

from sbl_lang.printer import format_number, simplest
from sbl_lang.terms import And, Atom, Clause, Not, attribute_of

# (past, past negated, present, present negated) for each base operator of a change
_CHANGE = {
    "<": ("decreased", "did not decrease", "decreases", "does not decrease"),
    ">": ("increased", "did not increase", "increases", "does not increase"),
    "=": ("stayed the same", "changed", "stays the same", "changes"),
    "<=": ("did not increase", "increased", "does not increase", "increases"),
    ">=": ("did not decrease", "decreased", "does not decrease", "decreases"),
}

_COMPARE = {
    "<": "less than",
    ">": "greater than",
    "=": "equal to",
    "<=": "at most",
    ">=": "at least",
}

TIERS = {
    1: "the presence of an object the rule does not mention",
    2: "a value of an object the rule does not mention",
    3: "ordinary: an object the rule mentions",
}


def attribute(atom: Atom, known: set[str] | frozenset[str] = frozenset()) -> str:
    """The attribute an atom reads: its own, or ``size`` (a blob) / ``value`` (a sensor)."""
    attr = attribute_of(atom)
    if attr is not None:
        return attr
    if f"{atom.obj}.value" in known and f"{atom.obj}.size" not in known:
        return "value"
    return "size"


def change(atom: Atom, tense: str = "past", negated: bool = False,
           known: set[str] | frozenset[str] = frozenset(),
           before: Mapping[str, object] | None = None) -> str:
    """A prediction atom ``(f, op)`` in words: what happened (or happens) to ``f``.

    ``before`` (the objects of the scene before, when known) lets presence say
    *vanished* / *appeared* rather than *was absent after* / *was present after*.
    """
    obj = atom.obj
    past = tense == "past"
    if atom.op in ("%", "~"):
        present_after = (atom.op == "%") != negated
        if past:
            if before is not None:
                was = obj in before
                if present_after:
                    return f"{obj} {'stayed in view' if was else 'appeared'}"
                return f"{obj} {'vanished' if was else 'stayed out of view'}"
            return f"{obj} was {'present' if present_after else 'absent'} after"
        return f"{obj} is {'present' if present_after else 'absent'}"
    words = _CHANGE.get(atom.base_op)
    if words is None:  # an operator the language may grow: say it as written
        return f"({atom.feature}, {atom.op}){' does not hold' if negated else ''}"
    k = (0 if past else 2) + (1 if negated else 0)
    return f"{obj}'s {attribute(atom, known)} {words[k]}"


def condition(atom: Atom, negated: bool = False,
              known: set[str] | frozenset[str] = frozenset()) -> str:
    """A condition atom ``(f, op, v)`` in words: a statement about one scene."""
    obj = atom.obj
    if atom.op in ("%", "~"):
        present = (atom.op == "%") != negated
        return f"{obj} is {'present' if present else 'absent'}"
    rel = _COMPARE.get(atom.base_op, atom.base_op)
    value = format_number(atom.value) if atom.value is not None else "?"
    verb = "is not" if negated else "is"
    return f"{obj}'s {attribute(atom, known)} {verb} {rel} {value}"


def clause(c: Clause, tense: str = "past", known: set[str] | frozenset[str] = frozenset(),
           before: Mapping[str, object] | None = None) -> str:
    """Any clause in words, from its simplest equivalent form (no stacked negations);
    predictions (no values) as changes, conditions as states."""

    def say(x: Clause, neg: bool, top: bool) -> str:
        if isinstance(x, Atom):
            if x.value is None:
                return change(x, tense, neg, known, before)
            return condition(x, neg, known)
        if isinstance(x, Not):
            if isinstance(x.arg, Atom):
                return say(x.arg, not neg, top)
            inner = say(x.arg, False, True)
            return f"not ({inner})"
        joiner = " and " if isinstance(x, And) else " or "
        if neg:
            return f"not ({say(x, False, True)})"
        parts = [say(a, False, False) for a in x.args]
        text = joiner.join(parts)
        return text if top else f"({text})"

    return say(simplest(c), False, True)


def cause(atom: Atom, base_name: str, base: Mapping[str, Mapping[str, object]],
          surprised_name: str, surprised: Mapping[str, Mapping[str, object]],
          known: set[str] | frozenset[str] = frozenset()) -> str:
    """Why a cause ``Cx`` is a difference: true in the base scene, false in the surprised one."""
    obj = atom.obj
    if atom.op == "%":
        return (f"{obj} was present in the base scene {base_name} and absent in the "
                f"surprised one {surprised_name}")
    if atom.op == "~":
        return (f"{obj} was absent in the base scene {base_name} and present in the "
                f"surprised one {surprised_name}")
    attr = attribute(atom, known)
    vb = base.get(obj, {}).get(attr)
    vs = surprised.get(obj, {}).get(attr)
    shown_b = f" ({format_number(vb)})" if isinstance(vb, (int, float)) else ""
    shown_s = f" ({format_number(vs)})" if isinstance(vs, (int, float)) else ""
    if atom.base_op in ("<", "<="):
        rel = "smaller"
    elif atom.base_op in (">", ">="):
        rel = "larger"
    else:
        rel = "different"
    return (f"{obj}'s {attr} was {rel} in the base scene {base_name}{shown_b} than in the "
            f"surprised one {surprised_name}{shown_s}")


def plural(n: int, word: str, many: str | None = None) -> str:
    """``1 cause``, ``2 causes``."""
    return f"{n} {word if n == 1 else (many or word + 's')}"


def listing(items: list[str], conj: str = "and") -> str:
    """``a``, ``a and b``, ``a, b and c``."""
    if not items:
        return ""
    if len(items) == 1:
        return items[0]
    return ", ".join(items[:-1]) + f" {conj} " + items[-1]


_ATOM = re.compile(r"\([\w.]+, [^()]*\)")


def wrap(text: str, width: int, first: str = "", rest: str = "") -> str:
    """Wrap a paragraph without breaking an atom such as ``(red, <, 2500)`` across lines."""
    if width <= 0:
        return first + text
    protected = _ATOM.sub(lambda m: m.group(0).replace(" ", "\xa0"), text)
    protected = re.sub(r" -> ", "\xa0->\xa0", protected)
    wrapped = textwrap.fill(protected, width=width, initial_indent=first, subsequent_indent=rest,
                            break_long_words=False, break_on_hyphens=False)
    return wrapped.replace("\xa0", " ")
