"""Terms to canonical text. Hand-written: ``loads(dumps(t)) == t`` for every term.

Canonical form: one statement a line, ``(feature, op, value)`` with one space
after each comma, `` & `` / `` | `` between clauses, parentheses only where
precedence needs them (``!`` binds tightest, then ``&``, then ``|``), the status
word only when it is not ``active``, numbers in their shortest exact form.

The canonical text is exact (SPEC §2: parsing it gives the same term, so a saved
model reloads to the same state). For people, :func:`show` writes a term in its
simplest equivalent form (:func:`simplest`): the engine's templates stack
negations (refining the second rule of a pair negates a condition that is already
a negation), and ``!(!a & b)`` reads better as ``a | !b``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import replace
from functools import lru_cache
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


def term_text(t: Any) -> str:
    """The canonical text of any term, as its ``repr`` shows it (a statement without its '.')."""
    if isinstance(t, (T.Atom, T.Not, T.And, T.Or)):
        return format_clause(t)
    if isinstance(t, T.Percept):
        return format_percept(t)
    if isinstance(t, T.Scene) and t.name is None:
        return "{" + format_percepts(t.percepts) + "}"
    if isinstance(t, T.SceneRef):
        return t.name
    if isinstance(t, T.Step):
        return f"-> {t.action} -> {_item(t.expect)}"
    if isinstance(t, (T.Vector, T.Text, T.Word)):
        return format_value(t)
    if isinstance(t, T.Field):
        return " ".join([t.key] + [format_value(v) for v in t.values])
    if isinstance(t, T.Document):
        n = len(t.statements)
        return f"{n} statement{'' if n == 1 else 's'}" + (f" from {t.source}" if t.source else "")
    return format_statement(t)[:-1]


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


# ---------------------------------------------------------------------------
# the simplest equivalent form, for people

#: a prediction about presence and its negation: ``!(f, ~)`` is ``(f, %)`` (what the engine
#: writes when it negates a prediction, engine/splitting.py)
_FLIP = {"%": "~", "~": "%"}


def _negations(c: T.Clause) -> int:
    if isinstance(c, T.Atom):
        return 0
    if isinstance(c, T.Not):
        return 1 + _negations(c.arg)
    return sum(_negations(a) for a in c.args)


def _cost(c: T.Clause) -> tuple[int, int]:
    return _negations(c), len(format_clause(c))


@lru_cache(maxsize=8192)
def _forms(c: T.Clause) -> tuple[T.Clause, T.Clause]:
    """(the simplest form of ``c``, the simplest form of ``!c``)."""
    if isinstance(c, T.Atom):
        if c.value is None and c.op in _FLIP:
            return c, T.Atom(c.obj, _FLIP[c.op], None, c.attr)
        return c, T.Not(c)
    if isinstance(c, T.Not):
        pos, neg = _forms(c.arg)
        return neg, pos
    parts = [_forms(a) for a in c.args]
    if isinstance(c, T.And):
        pos = T.conjoin(*(p for p, _ in parts))
        de_morgan = T.disjoin(*(n for _, n in parts))
    else:
        pos = T.disjoin(*(p for p, _ in parts))
        de_morgan = T.conjoin(*(n for _, n in parts))
    kept = T.Not(pos)  # the paper's form, !(a & b): kept unless De Morgan is simpler
    return pos, (de_morgan if _cost(de_morgan) < _cost(kept) else kept)


def simplest(c: T.Clause) -> T.Clause:
    """The simplest clause equivalent to ``c``: fewest negations, then the shortest text.

    ``!!p`` is ``p``; ``!(f, ~)`` is ``(f, %)`` (a prediction: f present after the
    action); a negated ``&`` or ``|`` stays as the paper prints it, ``!(a & b)``, unless
    De Morgan's law needs fewer negations (``!(!a & b)`` is ``a | !b``). Nested
    ``&`` in ``&`` (and ``|`` in ``|``) are merged. Spans are dropped.

    >>> from sbl_lang import loads
    >>> def s(text):
    ...     rule = loads(f"rule r: {text} -> a -> (x, >).").rules[0]
    ...     return format_clause(simplest(rule.condition))
    >>> s("!!(red, <, 2500)")
    '(red, <, 2500)'
    >>> s("(white, %, 0) & !((red, <, 2500) & (red, y<, 40))")
    '(white, %, 0) & !((red, <, 2500) & (red, y<, 40))'
    >>> s("(white, %, 0) & !(!(yellow, %, 0) & (red, <, 9564))")
    '(white, %, 0) & ((yellow, %, 0) | !(red, <, 9564))'
    >>> format_clause(simplest(loads("rule r: (a, %, 0) -> a -> !(!(white, ~) & (red, >)).").rules[0].prediction))
    '(white, ~) | !(red, >)'
    """
    return _strip(_forms(_strip(c))[0])


def _strip(c: T.Clause) -> T.Clause:
    """The clause without spans (equal terms, one cache entry)."""
    if isinstance(c, T.Atom):
        return c if c.span is None else replace(c, span=None)
    if isinstance(c, T.Not):
        return T.Not(_strip(c.arg))
    return type(c)(tuple(_strip(a) for a in c.args))


def show_clause(c: T.Clause) -> str:
    """A clause as people read it: the canonical text of its simplest form."""
    return format_clause(simplest(c))


def show(terms: Any) -> str:
    """Text for people: :func:`dumps` with every rule's and advice's clauses in their simplest
    form. Parsing it gives an equivalent term (the same, when no clause could be simpler)."""
    return dumps(_simplified(terms))


def _simplified(t: Any) -> Any:
    if isinstance(t, (T.Atom, T.Not, T.And, T.Or)):
        return simplest(t)
    if isinstance(t, T.Rule):
        return replace(t, condition=simplest(t.condition), prediction=simplest(t.prediction))
    if isinstance(t, T.Sequence):
        start = t.start if isinstance(t.start, (T.Scene, T.SceneRef)) else simplest(t.start)
        steps = tuple(st if isinstance(st.expect, (T.Scene, T.SceneRef))
                      else replace(st, expect=simplest(st.expect)) for st in t.steps)
        return replace(t, start=start, steps=steps)
    if isinstance(t, T.Document):
        return [_simplified(s) for s in t.statements]
    if isinstance(t, (list, tuple)):
        return [_simplified(s) for s in t]
    return t
