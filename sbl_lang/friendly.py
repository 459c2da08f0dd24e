"""Syntax errors in words.

Lark reports an error as a parser state and a set of terminal names. We turn
that into what a person would say ("expected an action name after '->'") with a
table of typical mistakes, matched by parser state as in lark's
``examples/advanced/error_reporting_lalr.py``, and a few checks on the words of
the statement so far (a misspelt status word, a statement keyword that does not
exist). Whatever the table does not know falls back to the expected terminals,
named in words.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass

from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from . import terms as T
from .errors import Diagnostic, diagnostic_at

STATEMENT_KEYWORDS = (
    "scene", "rule", "active", "rejected", "trace", "abstract", "advice",
    "plan", "exploration", "experiment", "example", "goal", "at", "transition",
)  # fmt: skip


@dataclass(frozen=True)
class Mistake:
    """A typical mistake: a message and snippets that make the parser fail the same way.

    ``at_end`` reports the error just after the previous token (a missing '.'
    belongs to the line it is missing from, not to the next statement).
    ``token`` restricts the entry to an offending token text (a regular expression).
    """

    message: str
    examples: tuple[str, ...]
    at_end: bool = False
    token: str | None = None


R = "rule F1: "
MISTAKES: tuple[Mistake, ...] = (
    # ---- statement ends
    Mistake("missing '.' at the end of the rule", (
        R + "(a, %, 0) -> f -> (a, <)\nrule F2: (a, %, 0) -> f -> (a, <).",
        R + "(a, %, 0) -> f -> (a, <)",
        R + "(a, %, 0) -> f -> !(a, <)",
    ), at_end=True),
    Mistake("missing '.' at the end of the scene", (
        "scene s: red(size=1)\nscene t: red(size=2).",
        "scene s: red(size=1)",
        "scene s: red\nscene t: red.",
        "scene s: red",
    ), at_end=True),
    Mistake("missing '.' at the end of the sequence", (
        "plan p: s -> f -> (a, <)\nplan q: s -> f -> (a, <).",
        "plan p: s -> f -> (a, <)",
        "example e: s -> f -> t",
        "example e: s -> f -> t\nexample g: s -> f -> t.",
        "example e: s -> f -> {a}",
    ), at_end=True),
    Mistake("missing '.' at the end of the goal", (
        "goal g: red(size=1)\ngoal h: red(size=1).",
        "goal g: red(size=1) successes 1 failures 2",
        "goal g: red(size=1) successes 1",
    ), at_end=True),
    Mistake("missing '.' at the end of the statement", (
        "model: step 3\nmodel: step 4.",
        "model: step",
        "at step 3: flip camera",
        "transition a -> f -> b",
        "transition a -> f -> b 0.5",
    ), at_end=True),
    # ---- rules
    Mistake("expected a rule name after 'rule'", ("rule : (a, %, 0) -> f -> (a, <).", "rule (a, %, 0) -> f -> (a, <).", "rejected rule : (a, %, 0) -> f -> (a, <).")),
    Mistake("expected ':' after the rule name", ("rule F1 (a, %, 0) -> f -> (a, <).", "rule F1 -> (a, %, 0) -> f -> (a, <).")),
    Mistake("expected a condition such as (white, %, 0) after ':'", (R + "-> f -> (a, <).", R + ".")),
    Mistake("'=>' is not an arrow: write '->' between the condition, the action and the prediction", (
        R + "(a, %, 0) => f => (a, <).",
    ), token=r"=.*"),
    Mistake("'and', 'or' and 'not' are written '&', '|' and '!'", (R + "(a, %, 0) and (b, %, 0) -> f -> (a, <).",), token=r"(and|or|not|AND|OR|NOT)\b.*"),
    Mistake("expected '->' between the condition and the action", (
        R + "(a, %, 0) f -> (a, <).",
        R + "(a, %, 0) & (b, %, 0) f -> (a, <).",
        R + "!(a, %, 0) f -> (a, <).",
    )),
    Mistake("expected an action name after '->'", (
        R + "(a, %, 0) -> -> (a, <).",
        R + "(a, %, 0) -> (a, <).",
        R + "(a, %, 0) -> .",
    )),
    Mistake("expected '->' and a prediction after the action", (R + "(a, %, 0) -> f (a, <).", R + "(a, %, 0) -> f.")),
    Mistake("expected a prediction such as (white, <) after '->'", (R + "(a, %, 0) -> f -> .", R + "(a, %, 0) -> f -> -> (a, <).")),
    Mistake("'&&' and '||' are written '&' and '|'", (R + "(a, %, 0) && (b, %, 0) -> f -> (a, <).", R + "(a, %, 0) || (b, %, 0) -> f -> (a, <).")),
    Mistake("expected a clause such as (white, %, 0) after '&', '|' or '!'", (
        R + "(a, %, 0) & -> f -> (a, <).",
        R + "(a, %, 0) | -> f -> (a, <).",
        R + "! -> f -> (a, <).",
        R + "(a, %, 0) & . ",
    )),
    Mistake("'~' is the absence operator, as in (white, ~, 0); negation is written '!'", (R + "~(a, %, 0) -> f -> (a, <).",), token="~.*"),
    Mistake("unbalanced parentheses: a ')' is missing", (
        R + "((a, %, 0) & (b, %, 0) -> f -> (a, <).",
        R + "!((a, %, 0) & (b, %, 0) -> f -> (a, <).",
        R + "(a, %, 0) -> f -> ((a, <) | (b, >).",
        R + "((a, %, 0) & (b, %, 0).",
    )),
    Mistake("unbalanced parentheses: this ')' has no '('", (
        R + "(a, %, 0)) -> f -> (a, <).",
        R + "(a, %, 0) -> f -> (a, <)).",
        R + "(a, %, 0) & (b, %, 0)) -> f -> (a, <).",
    ), token=r"\).*"),
    # ---- atoms
    Mistake("expected a feature name after '(' in an atom such as (red, <, 2500)", (R + "(, %, 0) -> f -> (a, <).", R + "() -> f -> (a, <).", R + "(2, <, 1) -> f -> (a, <).")),
    Mistake("expected ',' after the feature, as in (red, <, 2500)", (R + "(a %, 0) -> f -> (a, <).", R + "(a) -> f -> (a, <).", R + "(a < 1) -> f -> (a, <).")),
    Mistake("expected an operator after the feature: % ~ < <= = >= > or x/y with < <= = >= >", (
        R + "(a, 1) -> f -> (a, <).",
        R + "(a, ) -> f -> (a, <).",
        R + "(a, less, 1) -> f -> (a, <).",
        R + "(a, !, 1) -> f -> (a, <).",
    )),
    Mistake("expected ',' and a value, or ')', after the operator", (R + "(a, < 1) -> f -> (a, <).", R + "(a, < -> f -> (a, <).")),
    Mistake("expected a number as the atom's value after ','", (R + "(a, <, ) -> f -> (a, <).", R + "(a, <, big) -> f -> (a, <).", R + "(a, <, ,) -> f -> (a, <).")),
    Mistake("expected ')' to close the atom", (R + "(a, <, 1 -> f -> (a, <).", R + "(a, <, 1, 2) -> f -> (a, <).", R + "(a, <, 1 & (b, %, 0) -> f -> (a, <).")),
    # ---- scenes and goals
    Mistake("expected a scene name after 'scene'", ("scene : red(size=1).", "scene red(size=1).")),
    Mistake("expected ':' after the scene name", ("scene s red(size=1).",)),
    Mistake("expected an object such as red(size=1000, x=80) after ':'", ("scene s: (size=1).", "scene s: 3.", "goal g: .", "goal g: (size=1).")),
    Mistake("expected ',' between two objects of a scene", ("scene s: red(size=1) white(size=2).", "goal g: red(size=1) white(size=2).")),
    Mistake("expected an attribute such as size=1000 inside the object's parentheses", ("scene s: red(=1).", "scene s: red(1).", "scene s: red(size=1,).")),
    Mistake("expected '=' between the attribute and its value, as in size=1000", ("scene s: red(size 1000).", "scene s: red(size).", "scene s: red(size: 1).")),
    Mistake("expected a number after '='", ("scene s: red(size=).", "scene s: red(size=big).", "scene s: red(size=,).")),
    Mistake("expected ',' between attributes or ')' to close the object", ("scene s: red(size=1 x=2).", "scene s: red(size=1.", "scene s: red(size=1 .")),
    Mistake("expected a goal name after 'goal'", ("goal : red(size=1).",)),
    Mistake("expected ':' after the goal name", ("goal g red(size=1).",)),
    Mistake("expected a whole number after 'successes'", ("goal g: red(size=1) successes failures 1.", "goal g: red(size=1) successes .")),
    Mistake("expected a whole number after 'failures'", ("goal g: red(size=1) failures .", "goal g: red(size=1) successes 1 failures .")),
    # ---- sequences and advice
    Mistake("expected an advice weight (never, rarely or sometimes) after 'advice'", (
        "advice cliff: (c, %, 0) -> f -> (d, %).",
        "advice always cliff: (c, %, 0) -> f -> (d, %).",
        "advice : (c, %, 0) -> f -> (d, %).",
    )),
    Mistake("expected the advice's name after its weight", ("advice never : (c, %, 0) -> f -> (d, %).", "advice never (c, %, 0) -> f -> (d, %).")),
    Mistake("expected the sequence's name after its kind", ("plan : s -> f -> (a, <).", "example : s -> f -> t.", "plan s -> f -> (a, <).")),
    Mistake("expected ':' after the name", ("plan p s -> f -> (a, <).", "advice never c (c, %, 0) -> f -> (d, %).")),
    Mistake("expected a start (a scene name, {objects} or a condition) after ':'", ("plan p: -> f -> (a, <).", "plan p: .", "advice never c: -> f -> (d, %).")),
    Mistake("expected '->' and an action after the start of the sequence", ("plan p: s.", "plan p: s f -> (a, <).", "plan p: (a, %, 0).", "example e: {a}.")),
    Mistake("expected '->' or '.' after this step of the sequence", ("plan p: s -> f -> (a, <) f -> (b, <).", "example e: s -> f -> t u.")),
    Mistake("expected an expectation (a prediction, a scene name or {objects}) after '->'", ("plan p: s -> f -> .", "plan p: s -> f -> -> g -> t.", "example e: s -> f -> .")),
    Mistake("expected '}' to close the inline scene", ("example e: s -> f -> {a(size=1).", "example e: s -> f -> {a(size=1) -> g -> t.")),
    # ---- worlds
    Mistake("expected 'step' or 'trial' after 'at'", ("at 3: flip camera.", "at : flip camera.")),
    Mistake("expected the step or trial number, as in 'at step 300:'", ("at step: flip camera.", "at step x: flip camera.", "at trial : move platform to (1, 2).")),
    Mistake("expected ':' after the step or trial number", ("at step 3 flip camera.", "at step 3.")),
    Mistake("expected what happens after ':', as in 'flip camera'", ("at step 3: .",)),
    Mistake("expected a state name after 'transition'", ("transition -> f -> b.", "transition : a -> f -> b.")),
    Mistake("expected '->' after the state", ("transition a f -> b.", "transition a.")),
    Mistake("expected the action after '->'", ("transition a -> -> b.", "transition a -> .")),
    Mistake("expected a target state after '->'", ("transition a -> f -> .", "transition a -> f -> 0.5.", "transition a -> f b.", "transition a -> f.")),
    Mistake("expected ',' between outcomes, or '.'", ("transition a -> f -> b c.", "transition a -> f -> b 0.5 c.")),
    # ---- records
    Mistake("expected ':' after the statement's keyword and name", ("model step 3.", "world w x: y.", "model w step 3.")),
    Mistake("expected a field name after ':' or ','", ("model: .", "model: step 3, .", "model: 3.", "model: step 3,, x.")),
    Mistake("expected ',' between fields or '.' at the end", ("model: step 3 : x.",)),
    Mistake("unterminated string: a '\"' is missing", ('model: title "abc.', 'model: title "abc'), token='".*'),
)  # fmt: skip


_table: dict[tuple[int, str | None], list[Mistake]] | None = None


def _state_of(e: UnexpectedInput) -> int | None:
    """The LR state the parser was in (lark gives a ParserState or a state number)."""
    st = getattr(e, "state", None)
    return getattr(st, "position", st)


def _token_type(e: UnexpectedInput) -> str:
    if isinstance(e, UnexpectedToken):
        return e.token.type
    return "<char>"


def _offending(e: UnexpectedInput, work: str) -> str:
    """The text at the error position, to the end of the line."""
    if isinstance(e, UnexpectedToken):
        if e.token.type == "$END":
            return ""
        pos = e.token.start_pos
    else:
        pos = e.pos_in_stream
    if pos is None:
        return ""
    end = work.find("\n", pos)
    return work[pos : end if end >= 0 else len(work)]


def _build_table() -> dict[int, list[tuple[str, Mistake]]]:
    from .parser import _local, get_parser

    parser = get_parser()
    table: dict[int, list[tuple[str, Mistake]]] = {}
    saved = {k: getattr(_local, k, None) for k in ("source", "text", "errors")}
    try:
        for mistake in MISTAKES:
            for ex in mistake.examples:
                _local.source, _local.text, _local.errors = "<example>", ex, []
                try:
                    parser.parse(ex)
                except UnexpectedInput as e:
                    st = _state_of(e)
                    if st is not None:
                        table.setdefault(st, []).append((_token_type(e), mistake))
                    continue
                raise AssertionError(f"friendly-error example parses: {ex!r}")
    finally:
        for k, v in saved.items():
            setattr(_local, k, v)
    return table


def _lookup(e: UnexpectedInput, work: str) -> Mistake | None:
    global _table
    if _table is None:
        _table = _build_table()  # type: ignore[assignment]
    entries = _table.get(_state_of(e), []) if _table else []  # type: ignore[union-attr]
    if not entries:
        return None
    text = _offending(e, work)
    ttype = _token_type(e)
    candidates = [m for t, m in entries if m.token is None or re.match(m.token, text)]
    # a mistake tied to the offending text wins; then one seen with the same token type
    for t, m in entries:
        if m.token is not None and re.match(m.token, text):
            return m
    for t, m in entries:
        if t == ttype and m.token is None:
            return m
    return candidates[0] if candidates else None


# ---------------------------------------------------------------------------
# words of the statement so far

_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z0-9_]+)*|->|\S")


def _statement_words(work: str, pos: int) -> list[str]:
    from .parser import _statement_start

    start = _statement_start(work, pos)
    chunk = work[start:pos]
    lines = []
    for line in chunk.split("\n"):
        if line.lstrip().startswith("%"):
            continue
        lines.append(line.split("#", 1)[0])
    return _WORD.findall(" ".join(lines))


def unknown_statement(word: str) -> str:
    """The message for a statement that starts with an unknown word."""
    known = list(STATEMENT_KEYWORDS) + list(T.RECORD_KEYWORDS)
    close = difflib.get_close_matches(word, known, n=1, cutoff=0.6)
    if close:
        return f"unknown statement '{word}'; did you mean '{close[0]}'?"
    return (
        f"unknown statement '{word}'; a statement starts with scene, rule, advice, plan, "
        f"exploration, experiment, example, goal, at, transition or a record keyword "
        f"such as {', '.join(sorted(T.RECORD_KEYWORDS)[:4])}"
    )


def _by_words(words: list[str], offending: str) -> str | None:
    """Mistakes recognised from the words of the statement rather than the parser state."""
    if not words:
        return None
    first = words[0]
    if first in STATEMENT_KEYWORDS or first in T.RECORD_KEYWORDS:
        return None
    if not re.match(r"[A-Za-z_]", first):
        return None
    if len(words) >= 2 and words[1] == "rule":
        close = difflib.get_close_matches(first, T.STATUSES, n=1, cutoff=0.5)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        return (
            f"unknown status word '{first}'{hint} (a rule's status is active, rejected, "
            f"trace or abstract)"
        )
    close = difflib.get_close_matches(first, list(STATEMENT_KEYWORDS) + list(T.RECORD_KEYWORDS), n=1, cutoff=0.6)
    if close:
        return f"unknown statement '{first}'; did you mean '{close[0]}'?"
    if len(words) >= 2 and words[1] == ":" and (offending.startswith("(") or offending.startswith("!")):
        return f"a rule starts with 'rule': write 'rule {first}: ...'"
    return unknown_statement(first)


# ---------------------------------------------------------------------------
# the fallback: expected terminals in words

_TERMINAL_WORDS = {
    "NAME": "a name",
    "OP": "an operator",
    "NUMBER": "a number",
    "STRING": "a string",
    "ATOM": "an atom such as (red, <, 2500)",
    "LPAR": "'('",
    "RPAR": "')'",
    "LBRACE": "'{'",
    "RBRACE": "'}'",
    "COMMA": "','",
    "COLON": "':'",
    "DOT": "'.'",
    "EQUAL": "'='",
    "BANG": "'!'",
    "AMPERSAND": "'&'",
    "VBAR": "'|'",
    "$END": "the end of the file",
}


def _words_for(expected: set[str]) -> str:
    from .parser import get_parser

    names = []
    terms = {t.name: t for t in get_parser().terminals}
    for e in sorted(expected):
        if e in _TERMINAL_WORDS:
            names.append(_TERMINAL_WORDS[e])
        elif e in terms and terms[e].pattern.type == "str":
            names.append(f"'{terms[e].pattern.value}'")
        else:
            names.append(e.lower())
    names = sorted(set(names))
    if len(names) == 1:
        return names[0]
    return ", ".join(names[:-1]) + " or " + names[-1]


def _previous_word(words: list[str]) -> str | None:
    return words[-1] if words else None


def describe(e: UnexpectedInput, text: str, work: str, source: str | None) -> Diagnostic:
    """A located, worded diagnostic for a lark error."""
    if isinstance(e, UnexpectedToken):
        tok = e.token
        if tok.type == "$END":
            pos = len(work)
            line, col = _line_col(work, pos)
        else:
            pos, line, col = tok.start_pos, tok.line, tok.column
        expected = set(e.expected)
    elif isinstance(e, UnexpectedCharacters):
        pos, line, col = e.pos_in_stream, e.line, e.column
        expected = set(e.allowed or ())
    else:  # pragma: no cover - LALR raises only the two above
        pos, line, col = 0, getattr(e, "line", 1), getattr(e, "column", 1)
        expected = set()
    offending = _offending(e, work)
    words = _statement_words(work, pos)

    message = _by_words(words, offending)
    if message is not None:
        line, col = _first_word(work, pos)
    mistake = None
    if message is None:
        mistake = _lookup(e, work)
        if mistake is not None:
            message = mistake.message
    if message is None:
        prev = _previous_word(words)
        shown = offending[:1] if isinstance(e, UnexpectedCharacters) else offending.split()[0] if offending.split() else ""
        got = f", found '{shown}'" if shown else ", found the end of the file"
        message = f"expected {_words_for(expected)}" + (f" after '{prev}'" if prev else "") + got
    elif mistake is not None and not mistake.at_end and offending:
        shown = offending.split()[0] if offending.split() else offending[:1]
        message += f" (found '{shown[:20]}')"
    if mistake is not None and mistake.at_end:
        line, col = _end_of_previous(work, pos)
    return diagnostic_at(message, text, source, line, col)


def _first_word(work: str, pos: int) -> tuple[int, int]:
    """Where the statement holding pos begins (its first non-blank, non-comment character)."""
    from .parser import _statement_start

    i = _statement_start(work, pos)
    while i < pos:
        c = work[i]
        if c.isspace():
            i += 1
            continue
        line_start = work.rfind("\n", 0, i) + 1
        if c == "#" or (c == "%" and not work[line_start:i].strip()):
            nl = work.find("\n", i)
            i = pos if nl < 0 else nl + 1
            continue
        break
    return _line_col(work, i)


def _line_col(work: str, pos: int) -> tuple[int, int]:
    line = work.count("\n", 0, pos) + 1
    col = pos - (work.rfind("\n", 0, pos) + 1) + 1
    return line, col


def _end_of_previous(work: str, pos: int) -> tuple[int, int]:
    """Just after the last non-blank, non-comment character before pos."""
    i = pos - 1
    while i >= 0:
        line_start = work.rfind("\n", 0, i + 1) + 1
        line = work[line_start : i + 1]
        stripped = line.split("#", 1)[0]
        if line.lstrip().startswith("%"):
            stripped = ""
        stripped = stripped.rstrip()
        if stripped:
            return _line_col(work, line_start + len(stripped))
        i = line_start - 2
    return 1, 1
