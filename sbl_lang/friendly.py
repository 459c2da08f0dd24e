"""Syntax errors in words.

Lark reports an error as a parser state and a set of terminal names. We turn
that into what a person would say ("expected an action name after '->'") with a
table of typical mistakes, matched by parser state as in lark's
``examples/advanced/error_reporting_lalr.py``, and a few checks on the words of
the statement so far (a misspelt status word, a statement keyword that does not
exist) and on characters that are not of the language (the paper's ``∧``).
Whatever the table does not know falls back to the expected terminals, named in
words: a message never shows a lark terminal name.

LALR merges the states of similar statements (the end of a rule and the end of
a plan are one state), so an entry may be restricted to some statements, to an
offending text, or by a predicate on the statement's words; messages may name
the statement (``{statement}``), the word before the error (``{previous}``) and
the offending text (``{token}``).
"""

from __future__ import annotations

import difflib
import re
import unicodedata
from collections.abc import Callable
from dataclasses import dataclass

from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from . import terms as T
from .errors import Diagnostic, diagnostic_at
from .recovery import begins_statement, first_word, statement_start, swallowed_statement

STATEMENT_KEYWORDS = (
    "scene", "rule", "active", "rejected", "trace", "abstract", "advice",
    "plan", "exploration", "experiment", "example", "goal", "at", "transition",
)  # fmt: skip

_KINDS = {
    "scene": "scene", "rule": "rule", "advice": "advice", "goal": "goal", "at": "event",
    "transition": "transition", "plan": "sequence", "exploration": "sequence",
    "experiment": "sequence", "example": "sequence",
}  # fmt: skip

SEQUENCES = ("sequence", "advice")


@dataclass(frozen=True)
class Context:
    """What the table may look at besides the parser state."""

    words: tuple[str, ...]  # the words of the statement before the error
    rest: str  # the offending text, to the end of its line ('' at the end of the file)
    token: str  # the offending token (or character)
    kind: str  # rule, scene, sequence, advice, goal, event, transition, record, statement
    same_line: bool = True  # is the offending text on the line of the word before it?
    expected: frozenset[str] = frozenset()  # what the parser would have taken, as written

    @property
    def previous(self) -> str:
        return self.words[-1] if self.words else ""

    @property
    def statement(self) -> str:
        """The statement in words: 'rule', 'plan', 'event', "'model' statement"."""
        if self.kind == "sequence":
            return self.words[0]
        if self.kind == "record":
            return f"'{self.words[0]}' statement"
        return self.kind


@dataclass(frozen=True)
class Mistake:
    """A typical mistake: a message and snippets that make the parser fail the same way.

    ``at_end`` reports the error just after the previous token (a missing '.'
    belongs to the line it is missing from, not to the next statement).
    ``token`` restricts the entry to an offending text (a regular expression
    matched at the error), ``kinds`` to some statements, ``when`` to contexts
    for which it returns true; ``detail`` adds a computed remark. An entry with
    ``expects`` applies in any parser state that would have taken one of those
    (``'->'``, ``'&'``, ``NAME``...): a '=>' typed for '->' is the same mistake
    wherever it is made.
    """

    message: str
    examples: tuple[str, ...]
    at_end: bool = False
    token: str | None = None
    kinds: tuple[str, ...] | None = None
    when: Callable[[Context], bool] | None = None
    detail: Callable[[Context, str, int], str] | None = None
    expects: tuple[str, ...] | None = None

    def applies(self, ctx: Context) -> bool:
        if self.token is not None and not re.match(self.token, ctx.rest):
            return False
        if self.kinds is not None and ctx.kind not in self.kinds:
            return False
        if self.expects is not None and not ctx.expected.intersection(self.expects):
            return False
        return self.when is None or self.when(ctx)

    def text(self, ctx: Context) -> str:
        return self.message.format(
            statement=ctx.statement, previous=ctx.previous, token=_clip(ctx.token)
        )

    def matches(self, message: str) -> bool:
        """Could this entry have written the message? (for tests and tools)"""
        parts = re.split(r"(\{\w+\})", self.message.replace("{{", "\0").replace("}}", "\1"))
        rx = "".join(
            ".+?"
            if re.fullmatch(r"\{\w+\}", p)
            else re.escape(p.replace("\0", "{").replace("\1", "}"))
            for p in parts
        )
        return re.match(rx, message) is not None


def _after_a_step(ctx: Context) -> bool:
    """Is the error after at least one '-> action ->' of a sequence?"""
    return ":" in ctx.words and "->" in ctx.words[ctx.words.index(":") :]


def _before_a_step(ctx: Context) -> bool:
    return not _after_a_step(ctx)


def _on_the_same_line(ctx: Context) -> bool:
    return ctx.same_line


def _next_on_the_line(ctx: Context) -> bool:
    """After a step, with more on the same line: a missing '->' rather than a missing '.'."""
    return _after_a_step(ctx) and ctx.same_line and ctx.rest != ""


def _unclosed(ctx: Context, work: str, pos: int) -> str:
    """Where the innermost '(' left open before the error is."""
    start = statement_start(work, pos)
    stack: list[int] = []
    i = start
    while i < pos:
        c = work[i]
        if c == '"':
            end = work.find('"', i + 1)
            i = pos if end < 0 else end + 1
            continue
        if c == "#":
            nl = work.find("\n", i)
            i = pos if nl < 0 else nl + 1
            continue
        if c == "(":
            stack.append(i)
        elif c == ")" and stack:
            stack.pop()
        i += 1
    if not stack:
        return ""
    line, col = _line_col(work, stack[-1])
    here = _line_col(work, pos)[0]
    if line == here:
        return f" (the '(' at column {col} is not closed)"
    return f" (the '(' at line {line}, column {col} is not closed)"


R = "rule F1: "
NAME_THEN_ARROW = r"[A-Za-z_][A-Za-z0-9_.]*[ \t]*->"
MISTAKES: tuple[Mistake, ...] = (
    # ---- statement ends and starts
    Mistake("missing '.' at the end of the {statement}", (
        "scene s: red(size=1, x=2)\nscene t: red(size=2).",
        "tolerance: size 50\ntolerance: x 2.",
        "model: step 3\nrule F1: (a, %, 0) -> f -> (a, <).",
        R + "(a, %, 0) -> f -> (a, <)\nrule F2: (a, %, 0) -> f -> (a, <).",
        R + "(a, %, 0) -> f -> (a, <)",
        R + "(a, %, 0) -> f -> !(a, <)",
        R + "(a, %, 0) -> f -> (a, <) | (b, >)",
        "scene s: red(size=1)\nscene t: red(size=2).",
        "scene s: red(size=1)",
        "scene s: red\nscene t: red.",
        "scene s: red",
        "plan p: s -> f -> (a, <)\nplan q: s -> f -> (a, <).",
        "plan p: s -> f -> (a, <)",
        "example e: s -> f -> t",
        "example e: s -> f -> t\nexample g: s -> f -> t.",
        "example e: s -> f -> {a}",
        "advice never c: (c, %, 0) -> f -> (d, %)",
        "goal g: red(size=1)\ngoal h: red(size=1).",
        "goal g: red(size=1) successes 1 failures 2",
        "goal g: red(size=1) successes 1",
        "model: step 3\nmodel: step 4.",
        "model: step",
        "at step 3: flip camera",
        "transition a -> f -> b",
        "transition a -> f -> b 0.5",
    ), at_end=True),
    Mistake("a statement starts with a keyword such as rule, scene, plan, example, advice or goal", (
        "(a, %, 0) -> f -> (a, <).", "-> f.", "3.", ": x.", '"x".', "{a}.", ".", "!(a, %, 0).",
        R + "(a, %, 0) -> f -> (a, <).\n(a, %, 0).", R + "(a, %, 0) -> f -> (a, <). )",
        "scene s: .\n-> f.",
    )),
    # ---- rules
    Mistake("expected 'rule' after the status word '{previous}'", (
        "rejected rul F1: (a, %, 0) -> f -> (a, <).",
        "abstract F1: (a, %, 0) -> f -> (a, <).",
        "trace : (a, %, 0) -> f -> (a, <).",
    )),
    Mistake("expected a rule name after 'rule'", ("rule : (a, %, 0) -> f -> (a, <).", "rule (a, %, 0) -> f -> (a, <).", "rejected rule : (a, %, 0) -> f -> (a, <).")),
    Mistake("expected ':' after the rule name", ("rule F1 (a, %, 0) -> f -> (a, <).", "rule F1 -> (a, %, 0) -> f -> (a, <).")),
    Mistake("expected a condition such as (white, %, 0) after ':'", (R + "-> f -> (a, <).", R + ".", R + '"abc" -> f -> (a, <).')),
    Mistake("'=>' is not an arrow: write '->' between the condition, the action and the prediction", (
        R + "(a, %, 0) => f => (a, <).", R + "(a, %, 0) -> f => (a, <).", R + "(a, x<, 0 ) => f -> (a, <).",
    ), token=r"=>", expects=("->", "ARROW_ACTION")),
    Mistake("'{token}' is not a connective: write '&' for and, '|' for or, '!' for not", (
        R + "(a, %, 0) and (b, %, 0) -> f -> (a, <).",
        R + "(a, %, 0) or (b, %, 0) -> f -> (a, <).",
        R + "not (a, %, 0) -> f -> (a, <).",
        R + "(a, %, 0) -> f -> (a, <) and (b, >).",
    ), token=r"(and|or|not|AND|OR|NOT)\b", expects=("&", "|", "!", "->", "ARROW_ACTION", ".")),
    Mistake("expected '->' between the condition and the action", (
        R + "(a, %, 0) f -> (a, <).",
        R + "(a, %, 0) & (b, %, 0) f -> (a, <).",
        R + "!(a, %, 0) f -> (a, <).",
    )),
    Mistake("expected an action name after '->'", (
        R + "(a, %, 0) -> -> (a, <).",
        R + "(a, %, 0) -> (a, <).",
        R + "(a, %, 0) -> .",
        "plan p: s -> -> t.",
        "transition a -> -> b.",
        "transition a -> .",
    )),
    Mistake("expected '->' and a prediction after the action", (R + "(a, %, 0) -> f (a, <).", R + "(a, %, 0) -> f."), kinds=("rule",)),
    Mistake("expected '->' and what is expected after the action", ("plan p: s -> f (a, <).", "example e: s -> f t."), kinds=SEQUENCES),
    Mistake("expected '->' and the target state after the action", ("transition a -> f.", "transition a -> f b."), kinds=("transition",)),
    Mistake("expected a prediction such as (white, <) after '->'", (R + "(a, %, 0) -> f -> .", R + "(a, %, 0) -> f -> -> (a, <)."), kinds=("rule",)),
    Mistake("'&&' and '||' are written '&' and '|'", (R + "(a, %, 0) && (b, %, 0) -> f -> (a, <).", R + "(a, %, 0) || (b, %, 0) -> f -> (a, <)."), token=r"[&|]", expects=("!",)),
    Mistake("expected an atom such as (white, %, 0) or a '(' after '{previous}'", (
        R + "(a, %, 0) & -> f -> (a, <).",
        R + "(a, %, 0) | -> f -> (a, <).",
        R + "! -> f -> (a, <).",
        R + "(a, %, 0) & . ",
    )),
    Mistake("expected '&' or '|' between two clauses", (
        R + "(a, %, 0) (b, %, 0) -> f -> (a, <).",
        R + "(a, %, 0) -> f -> (a, <) (b, >).",
        R + "(a, %, 0) -> f -> (a, <) !(b, >).",
        R + "!(a, %, 0) ((b, %, 0)) -> f -> (a, <).",
    ), token=r"[(!]", when=_on_the_same_line),
    Mistake("'~' is the absence operator, as in (white, ~, 0); negation is written '!'", (R + "~(a, %, 0) -> f -> (a, <).", R + "(a, %, 0) & ~(b, %, 0) -> f -> (a, <)."), token="~", expects=("!",)),
    Mistake("unbalanced parentheses: a ')' is missing", (
        R + "((a, %, 0) & (b, %, 0) -> f -> (a, <).",
        R + "!((a, %, 0) & (b, %, 0) -> f -> (a, <).",
        R + "(a, %, 0) -> f -> ((a, <) | (b, >).",
        R + "((a, %, 0) & (b, %, 0).",
    ), detail=_unclosed),
    Mistake("unbalanced parentheses: this ')' has no '('", (
        R + "(a, %, 0)) -> f -> (a, <).",
        R + "(a, %, 0) -> f -> (a, <)).",
        R + "(a, %, 0) & (b, %, 0)) -> f -> (a, <).",
        "scene s: red(size=1)).",
    ), token=r"\)"),
    # ---- atoms
    Mistake("expected a feature name after '(' in an atom such as (red, <, 2500)", (R + "(, %, 0) -> f -> (a, <).", R + "() -> f -> (a, <).", R + "(2, <, 1) -> f -> (a, <).")),
    Mistake("expected ',' after the feature, as in (red, <, 2500)", (R + "(a %, 0) -> f -> (a, <).", R + "(a) -> f -> (a, <).", R + "(a < 1) -> f -> (a, <).")),
    Mistake("expected an operator after the feature: %, ~, <, <=, =, >=, > or, for a location, x< y> and so on", (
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
    Mistake("expected ',' between two objects of the {statement}", ("scene s: red(size=1) white(size=2).", "goal g: red(size=1) white(size=2).")),
    Mistake("expected an attribute such as size=1000 inside the object's parentheses", ("scene s: red(=1).", "scene s: red(1).", "scene s: red(size=1,).")),
    Mistake("expected '=' between the attribute and its value, as in size=1000", ("scene s: red(size 1000).", "scene s: red(size).", "scene s: red(size: 1).")),
    Mistake("expected a number after '='", ("scene s: red(size=).", "scene s: red(size=big).", "scene s: red(size=,).")),
    Mistake("expected ',' between attributes or ')' to close the object", ("scene s: red(size=1 x=2).", "scene s: red(size=1.", "scene s: red(size=1 .")),
    Mistake("expected a goal name after 'goal'", ("goal : red(size=1).",)),
    Mistake("expected ':' after the goal name", ("goal g red(size=1).",)),
    Mistake("expected a whole number after 'successes'", ("goal g: red(size=1) successes failures 1.", "goal g: red(size=1) successes .")),
    Mistake("expected a whole number after 'failures'", ("goal g: red(size=1) failures .", "goal g: red(size=1) successes 1 failures .")),
    Mistake("expected 'failures N' or '.' after the successes", ("goal g: red(size=1) successes 1 successes 2.", "goal g: red(size=1) successes 1 white.")),
    # ---- sequences and advice
    Mistake("'{token}' is not an advice weight: write never, rarely or sometimes after 'advice'", (
        "advice always cliff: (c, %, 0) -> f -> (d, %).",
        "advice rarly cliff: (c, %, 0) -> f -> (d, %).",
    ), token=r"[A-Za-z_][A-Za-z0-9_]*[ \t]+[A-Za-z_][A-Za-z0-9_.]*[ \t]*:"),
    Mistake("expected an advice weight (never, rarely or sometimes) after 'advice'", (
        "advice cliff: (c, %, 0) -> f -> (d, %).",
        "advice : (c, %, 0) -> f -> (d, %).",
        "advice (c, %, 0) -> f -> (d, %).",
    )),
    Mistake("expected the advice's name after its weight", ("advice never : (c, %, 0) -> f -> (d, %).", "advice never (c, %, 0) -> f -> (d, %).")),
    Mistake("expected the {statement}'s name after '{previous}'", ("plan : s -> f -> (a, <).", "example : s -> f -> t.", "plan s -> f -> (a, <).")),
    Mistake("expected ':' after the {statement}'s name", ("plan p s -> f -> (a, <).", "advice never c (c, %, 0) -> f -> (d, %).")),
    Mistake("expected a start (a scene name, {{objects}} or a condition) after ':'", ("plan p: -> f -> (a, <).", "plan p: .", "advice never c: -> f -> (d, %).")),
    Mistake("expected '->' and an action after the start of the {statement}", (
        "plan p: s.", "plan p: s f -> (a, <).", "plan p: (a, %, 0).", "example e: {a}.",
    ), when=_before_a_step),
    Mistake("expected '->' between two steps of the {statement}", (
        "plan p: s -> f -> (a, <) f -> (b, <).", "example e: s -> f -> t g -> u.",
    ), token=NAME_THEN_ARROW, kinds=SEQUENCES, when=_after_a_step),
    Mistake("expected '->' and the next action, or '.' at the end of the {statement}", (
        "example e: s -> f -> t u.", "example e: s -> f -> {a} u.",
    ), when=_next_on_the_line),
    Mistake("expected what is expected after '->': a prediction, a scene name or {{objects}}", (
        "plan p: s -> f -> .", "plan p: s -> f -> -> g -> t.", "example e: s -> f -> .",
    ), kinds=SEQUENCES),
    Mistake("expected '}}' to close the inline scene", ("example e: s -> f -> {a(size=1).", "example e: s -> f -> {a(size=1) -> g -> t.")),
    # ---- worlds
    Mistake("expected 'step' or 'trial' after 'at'", ("at 3: flip camera.", "at : flip camera.")),
    Mistake("expected the step or trial number, as in 'at step 300:'", ("at step: flip camera.", "at step x: flip camera.", "at trial : move platform to (1, 2).")),
    Mistake("expected ':' after the step or trial number", ("at step 3 flip camera.", "at step 3.")),
    Mistake("expected what happens after ':', as in 'flip camera'", ("at step 3: .",)),
    Mistake("expected a state name after 'transition'", ("transition -> f -> b.", "transition : a -> f -> b.")),
    Mistake("expected '->' after the state", ("transition a f -> b.", "transition a.")),
    Mistake("expected a target state after '->'", ("transition a -> f -> .", "transition a -> f -> 0.5."), kinds=("transition",)),
    Mistake("expected ',' between outcomes, or '.'", ("transition a -> f -> b c.", "transition a -> f -> b 0.5 c.")),
    # ---- records
    Mistake("expected ':' after the statement's keyword and name", ("model step 3.", "world w x: y.", "model w step 3.")),
    Mistake("expected a field name after ':' or ','", ("model: .", "model: step 3, .", "model: 3.", "model: step 3,, x.")),
    Mistake("expected ',' between fields or '.' at the end", ("model: step 3 : x.",)),
    Mistake("unterminated string: the closing '\"' is missing on this line", ('model: title "abc.', 'model: title "abc'), token=r'"([^"\\\n]|\\.)*\\?$'),
)  # fmt: skip


#: the commonest mistake, also recognised without the table (see _cut_short)
MISSING_DOT = MISTAKES[0]

# ---------------------------------------------------------------------------
# the table: parser state -> mistakes seen in that state

_table: dict[int, list[tuple[str, Mistake]]] | None = None


def _state_of(e: UnexpectedInput) -> int | None:
    """The LR state the parser was in (lark gives a ParserState or a state number)."""
    st = getattr(e, "state", None)
    return getattr(st, "position", st)


def _token_type(e: UnexpectedInput) -> str:
    if isinstance(e, UnexpectedToken):
        return e.token.type
    return "<char>"


def example_failures() -> dict[str, UnexpectedInput | None]:
    """Parse every example of the table; ``None`` for an example that parses (a bad entry)."""
    from .parser import _local, get_parser

    parser = get_parser()
    out: dict[str, UnexpectedInput | None] = {}
    saved = {k: getattr(_local, k, None) for k in ("source", "text", "errors", "depth")}
    try:
        for mistake in MISTAKES:
            for ex in mistake.examples:
                _local.source, _local.text, _local.errors, _local.depth = "<example>", ex, [], {}
                try:
                    parser.parse(ex)
                except UnexpectedInput as e:
                    out[ex] = e
                    continue
                out[ex] = None
    finally:
        for k, v in saved.items():
            setattr(_local, k, v)
    return out


def _build_table() -> dict[int, list[tuple[str, Mistake]]]:
    failures = example_failures()
    table: dict[int, list[tuple[str, Mistake]]] = {}
    for mistake in MISTAKES:
        for ex in mistake.examples:
            e = failures.get(ex)
            st = _state_of(e) if e is not None else None
            if st is not None:  # an example that parses is reported by the tests
                table.setdefault(st, []).append((_token_type(e), mistake))  # type: ignore[arg-type]
    return table


def _lookup(e: UnexpectedInput, ctx: Context) -> Mistake | None:
    global _table
    for m in MISTAKES:  # mistakes recognised in any state
        if m.expects is not None and m.applies(ctx):
            return m
    if _table is None:
        _table = _build_table()
    entries = [(t, m) for t, m in _table.get(_state_of(e), []) if m.applies(ctx)]  # type: ignore[arg-type]
    if not entries:
        return None
    # the most specific entry wins: tied to the offending text, then to the statement
    # or the words, then one seen with the same token type, then any
    for t, m in entries:
        if m.token is not None:
            return m
    for t, m in entries:
        if m.kinds is not None or m.when is not None:
            return m
    ttype = _token_type(e)
    for t, m in entries:
        if t == ttype:
            return m
    return entries[0][1]


# ---------------------------------------------------------------------------
# words of the statement so far

_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z0-9_]+)*|->|\S")


def _statement_words(work: str, pos: int) -> list[str]:
    start = statement_start(work, pos)
    chunk = work[start:pos]
    lines = []
    for line in chunk.split("\n"):
        if line.lstrip().startswith("%"):
            continue
        lines.append(line.split("#", 1)[0])
    return _WORD.findall(" ".join(lines))


def _kind(words: list[str]) -> str:
    if not words:
        return "statement"
    first = words[0]
    if first in T.STATUSES:
        return "rule"
    kind = _KINDS.get(first)
    if kind is not None:
        return kind
    return "record" if re.match(r"[A-Za-z_]", first) else "statement"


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
    close = difflib.get_close_matches(
        first, list(STATEMENT_KEYWORDS) + list(T.RECORD_KEYWORDS), n=1, cutoff=0.6
    )
    if close:
        return f"unknown statement '{first}'; did you mean '{close[0]}'?"
    if len(words) >= 2 and words[1] == ":" and offending.startswith(("(", "!")):
        return f"a rule starts with 'rule': write 'rule {first}: ...'"
    return unknown_statement(first)


# ---------------------------------------------------------------------------
# characters that are not of the language

#: what people type when they copy from the paper or a word processor
CHARACTERS = {
    "∧": "'∧' is written '&'",
    "∨": "'∨' is written '|'",
    "¬": "'¬' is written '!'",
    "→": "'→' is written '->'",
    "⇒": "'⇒' is written '->'",
    "≤": "'≤' is written '<='",
    "≥": "'≥' is written '>='",
    "≠": "'≠' is not an operator; write !(feature, =, value)",
    "“": "curly quotes are not string quotes; write '\"'",
    "”": "curly quotes are not string quotes; write '\"'",
    "–": "'–' (a dash) is not '-'; write '->' for an arrow or '-' for a minus",
    "—": "'—' (a dash) is not '-'; write '->' for an arrow or '-' for a minus",
    ";": "a statement ends with '.', not ';'",
}


def _character(c: str) -> str | None:
    """A message for a character that cannot start any token here."""
    if c in CHARACTERS:
        return CHARACTERS[c]
    if c.isprintable() and c.isascii():
        return None
    code = f"U+{ord(c):04X}"
    name = unicodedata.name(c, "")
    if not c.isprintable():
        what = f"invisible character {code}" + (f" ({name.lower()})" if name else "")
        return f"unexpected {what}: the language is written in plain ASCII outside strings"
    return f"unexpected character '{c}' ({code}): the language is written in plain ASCII outside strings"


def show(text: str) -> str:
    """Text as it may be shown in a message: each invisible character as its code point (U+200B)."""
    return "".join(c if c.isprintable() else f"U+{ord(c):04X}" for c in text)


def _clip(s: str, n: int = 24) -> str:
    s = show(s.strip())
    return s if len(s) <= n else s[: n - 3] + "..."


# ---------------------------------------------------------------------------
# the fallback: expected terminals in words

_TERMINAL_WORDS = {
    "NAME": "a name",
    "OP": "an operator",
    "NUMBER": "a number",
    "STRING": "a string",
    "ATOM": "an atom such as (red, <, 2500)",
    "RULE_HEAD": "'rule'",
    "ARROW_ACTION": "'-> ACTION ->'",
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

#: terminals that open a statement: when all are expected, say "a statement"
_STATEMENT_STARTS = {"SCENE_KW", "RULE_KW", "ADVICE_KW", "GOAL_KW"}


def _as_written(expected: set[str]) -> frozenset[str]:
    """Terminal names as the text they stand for ('->', '&'); named terminals as they are."""
    from .parser import get_parser

    terms = {t.name: t for t in get_parser().terminals}
    return frozenset(
        terms[e].pattern.value if e in terms and terms[e].pattern.type == "str" else e
        for e in expected
    )


def _words_for(expected: set[str]) -> str:
    from .parser import get_parser

    names: list[str] = []
    terms = {t.name: t for t in get_parser().terminals}
    if _STATEMENT_STARTS <= expected or {"RULE_HEAD", "NAME"} <= expected:
        names.append("a statement")
        expected = {e for e in expected if e not in terms or terms[e].pattern.type != "str"}
        expected -= {"RULE_HEAD", "NAME"}
    for e in sorted(expected):
        if e in _TERMINAL_WORDS:
            names.append(_TERMINAL_WORDS[e])
        elif e in terms and terms[e].pattern.type == "str":
            names.append(f"'{terms[e].pattern.value}'")
        else:
            names.append("something else")  # never a terminal's name
    names = sorted(set(names))
    if not names:
        return "something else"
    if len(names) == 1:
        return names[0]
    return ", ".join(names[:-1]) + " or " + names[-1]


# ---------------------------------------------------------------------------
# the diagnostic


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


def _found(e: UnexpectedInput, offending: str) -> str:
    """What was found, for the message: the token, or the character."""
    if isinstance(e, UnexpectedToken):
        if e.token.type == "$END":
            return "the end of the file"
        return f"'{_clip(str(e.token.value))}'"
    return f"'{show(offending[:1])}'" if offending else "the end of the file"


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
    token = str(e.token.value) if isinstance(e, UnexpectedToken) else offending[:1]
    same_line = _end_of_previous(work, pos)[0] == _line_col(work, pos)[0]
    ctx = Context(tuple(words), offending, token, _kind(words), same_line, _as_written(expected))

    message = None
    if isinstance(e, UnexpectedCharacters) and offending:
        message = _character(offending[0])
    if message is None:
        message = _by_words(words, offending)
        if message is not None:
            line, col = _first_word(work, pos)
    mistake = None
    if message is None:
        cut = _cut_short(work, pos, expected, same_line)
        if cut is not None:
            message = MISSING_DOT.text(_context_at(work, cut))
            line, col = _end_of_previous(work, cut)
    if message is None:
        mistake = _lookup(e, ctx)
        if mistake is not None:
            message = mistake.text(ctx)
            if mistake.detail is not None:
                message += mistake.detail(ctx, work, pos)
            if mistake.at_end or (not same_line and _begins_line_statement(work, pos)):
                # a statement cut short: the caret goes where it stops, not on the next one
                line, col = _end_of_previous(work, pos)
            elif "{token}" not in mistake.message:
                message += f" (found {_found(e, offending)})"
    if message is None:
        prev = ctx.previous
        message = f"expected {_words_for(expected)}" + (f" after '{prev}'" if prev else "")
        message += f", found {_found(e, offending)}"
    return diagnostic_at(message, text, source, line, col)


def _cut_short(work: str, pos: int, expected: set[str], same_line: bool) -> int | None:
    """Where a statement without its '.' ends, when that is clearly the mistake.

    Either the error is on a later line that begins a statement and a '.' would
    have been accepted, or a line between the statement's first and the error
    begins one (the statement ran into the next). Robust where the table's
    parser states are not: a scene with three attributes ends in a state of its own.
    """
    swallowed = swallowed_statement(work, statement_start(work, pos), pos)
    if swallowed is not None:
        return swallowed
    if "DOT" in expected and (
        pos >= len(work) or (not same_line and _begins_line_statement(work, pos))
    ):
        return pos
    return None


def _context_at(work: str, pos: int) -> Context:
    words = _statement_words(work, pos)
    return Context(tuple(words), "", "", _kind(words), False)


def _begins_line_statement(work: str, pos: int) -> bool:
    return pos < len(work) and begins_statement(work, pos)


def _first_word(work: str, pos: int) -> tuple[int, int]:
    """Where the statement holding pos begins (its first non-blank, non-comment character)."""
    return _line_col(work, first_word(work, statement_start(work, pos), pos))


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
