"""Terms to canonical text. Hand-written: ``loads(dumps(t)) == t`` for every term.

Canonical form: one statement a line, ``(feature, op, value)`` with one space
after each comma, `` & `` / `` | `` between clauses, parentheses only where
precedence needs them (``!`` binds tightest, then ``&``, then ``|``), the status
word only when it is not ``active``, numbers in their shortest exact form.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

from . import terms as T


def format_number(v: T.Number) -> str:
    """The shortest text that parses back to the same number.

    Integral floats below 1e15 print as integers (2500.0 and 2500 are one value
    of the language); other floats use ``repr``, which round-trips exactly.

    >>> format_number(2500.0), format_number(0.1), format_number(1e16), format_number(-0.0)
    ('2500', '0.1', '1e+16', '0')
    """
    if isinstance(v, bool):
        raise TypeError("a boolean is not a number of the language")
    if isinstance(v, int):
        return str(v)
    if not math.isfinite(v):
        raise ValueError(f"the language has no way to write {v!r}")
    if v.is_integer() and abs(v) < 1e15:
        return str(int(v))
    return repr(float(v))


def format_atom(a: T.Atom) -> str:
    if a.value is None:
        return f"({a.feature}, {a.op})"
    return f"({a.feature}, {a.op}, {format_number(a.value)})"


def format_clause(c: T.Clause) -> str:
    """A clause with parentheses only where precedence (``!`` > ``&`` > ``|``) needs them.

    >>> a, b, c = (T.Atom(n, "%", 0) for n in "abc")
    >>> format_clause(T.And((a, T.Or((b, c)))))
    '(a, %, 0) & ((b, %, 0) | (c, %, 0))'
    >>> format_clause(T.Or((T.And((a, b)), T.Not(c))))
    '(a, %, 0) & (b, %, 0) | !(c, %, 0)'
    """
    if isinstance(c, T.Atom):
        return format_atom(c)
    if isinstance(c, T.Not):
        inner = c.arg
        if isinstance(inner, (T.And, T.Or)):
            return "!(" + format_clause(inner) + ")"
        return "!" + format_clause(inner)
    if isinstance(c, T.And):
        return " & ".join(
            "(" + format_clause(a) + ")" if isinstance(a, (T.And, T.Or)) else format_clause(a)
            for a in c.args
        )
    if isinstance(c, T.Or):
        return " | ".join(
            "(" + format_clause(a) + ")" if isinstance(a, T.Or) else format_clause(a)
            for a in c.args
        )
    raise TypeError(f"not a clause: {c!r}")


def format_percept(p: T.Percept) -> str:
    if not p.attrs:
        return p.name
    return p.name + "(" + ", ".join(f"{k}={format_number(v)}" for k, v in p.attrs) + ")"


def format_percepts(ps: Iterable[T.Percept]) -> str:
    return ", ".join(format_percept(p) for p in ps)


def _item(x: Any) -> str:
    if isinstance(x, T.SceneRef):
        return x.name
    if isinstance(x, T.Scene):
        return "{" + format_percepts(x.percepts) + "}"
    return format_clause(x)


def format_value(v: Any) -> str:
    r"""A record or event value; strings are quoted with their escapes.

    >>> print(format_value(T.Text('say "hi"\n')))
    "say \"hi\"\n"
    """
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return format_number(v)
    if isinstance(v, T.Word):
        return v.name
    if isinstance(v, T.Text):
        escaped = (
            v.value.replace("\\", "\\\\")
            .replace('"', '\\"')
            .replace("\n", "\\n")
            .replace("\t", "\\t")
        )
        return f'"{escaped}"'
    if isinstance(v, T.Vector):
        return "(" + ", ".join(format_number(x) for x in v.items) + ")"
    if isinstance(v, (T.Atom, T.Not, T.And, T.Or)):
        if isinstance(v, (T.And, T.Or)):
            # parenthesised so that a following value cannot be read into it
            return "(" + format_clause(v) + ")"
        return format_clause(v)
    if isinstance(v, str):
        return v
    raise TypeError(f"not a value of the language: {v!r}")


def format_statement(s: Any) -> str:
    if isinstance(s, T.Rule):
        status = "" if s.status == "active" else s.status + " "
        return (
            f"{status}rule {s.name}: {format_clause(s.condition)} -> {s.action} -> "
            f"{format_clause(s.prediction)}."
        )
    if isinstance(s, T.Scene):
        if s.name is None:
            raise ValueError("an inline scene is not a statement; give it a name")
        body = format_percepts(s.percepts)
        return f"scene {s.name}: {body}." if body else f"scene {s.name}: ."
    if isinstance(s, T.Sequence):
        head = f"advice {s.weight} {s.name}" if s.kind == "advice" else f"{s.kind} {s.name}"
        steps = "".join(f" -> {st.action} -> {_item(st.expect)}" for st in s.steps)
        return f"{head}: {_item(s.start)}{steps}."
    if isinstance(s, T.Goal):
        counts = ""
        if s.successes or s.failures:
            counts = f" successes {s.successes} failures {s.failures}"
        return f"goal {s.name}: {format_percepts(s.percepts)}{counts}."
    if isinstance(s, T.Event):
        return f"at {s.clock} {s.at}: " + " ".join(format_value(w) for w in s.words) + "."
    if isinstance(s, T.Transition):
        outs = ", ".join(t if p is None else f"{t} {format_number(p)}" for t, p in s.outcomes)
        return f"transition {s.source} -> {s.action} -> {outs}."
    if isinstance(s, T.Record):
        head = s.keyword if s.name is None else f"{s.keyword} {s.name}"
        fields = ", ".join(
            " ".join([f.key] + [format_value(v) for v in f.values]) for f in s.fields
        )
        return f"{head}: {fields}."
    raise TypeError(f"not a statement: {s!r}")


def dumps(terms: Any) -> str:
    """Canonical text for a document, a statement, a list of statements, or a clause.

    A document or a list gives one statement a line, ending with a newline.
    """
    if isinstance(terms, T.Document):
        terms = terms.statements
    if isinstance(terms, (list, tuple)):
        return "".join(format_statement(s) + "\n" for s in terms)
    if isinstance(terms, (T.Atom, T.Not, T.And, T.Or)):
        return format_clause(terms)
    if isinstance(terms, T.Percept):
        return format_percept(terms)
    return format_statement(terms)
