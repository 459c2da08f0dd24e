"""Text to terms: the lark LALR parser, its transformer and the language's semantic checks.

The grammar lives in ``grammar/sbl.lark`` and is loaded once, lazily. The
transformer runs inside the parser (no parse tree is built), which keeps
parsing at several thousand rules a second.
"""

from __future__ import annotations

import re
import threading
from importlib import resources
from pathlib import Path
from typing import Any

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedInput

from . import terms as T
from .errors import Diagnostic, SblSyntaxError, diagnostic_at

_local = threading.local()
_parser: Lark | None = None
_lock = threading.Lock()

#: how many syntax errors one file may report before the parser gives up
MAX_ERRORS = 50


def grammar_text() -> str:
    return resources.files("sbl_lang").joinpath("grammar/sbl.lark").read_text(encoding="utf-8")


def get_parser() -> Lark:
    """The lark parser, built on first use."""
    global _parser
    if _parser is None:
        with _lock:
            if _parser is None:
                _parser = Lark(
                    grammar_text(),
                    parser="lalr",
                    lexer="contextual",
                    maybe_placeholders=True,
                    transformer=_Build(),
                )
    return _parser


# ---------------------------------------------------------------------------
# helpers


def _span(tok: Token) -> T.Span:
    return T.Span(_local.source, tok.line, tok.column, tok.end_line, tok.end_column)


def _merge(a: T.Span | None, b: T.Span | None) -> T.Span | None:
    if a is None:
        return b
    if b is None:
        return a
    return T.Span(a.source, a.line, a.column, b.end_line, b.end_column)


def _span_of(x: Any) -> T.Span | None:
    if isinstance(x, Token):
        return _span(x)
    return getattr(x, "span", None)


def _error(message: str, where: Any) -> None:
    """Record a semantic error at a token or a term."""
    sp = _span_of(where)
    line, col = (sp.line, sp.column) if sp else (1, 1)
    _local.errors.append(diagnostic_at(message, _local.text, _local.source, line, col))


def _number(tok: Token) -> T.Number:
    s = str(tok)
    if "." in s or "e" in s or "E" in s:
        return float(s)
    return int(s)


def _whole(tok: Token | None, what: str) -> int:
    if tok is None:
        return 0
    v = _number(tok)
    if isinstance(v, float) or v < 0:
        _error(f"{what} must be a whole number of at least 0, not {tok}", tok)
        return 0
    return v


def _simple(tok: Token, what: str) -> str:
    """A name that may not contain dots (actions, objects, scenes...)."""
    s = str(tok)
    if "." in s:
        _error(f"{what} '{s}' cannot contain '.'; dotted names are for rules and features", tok)
    return s


_OP_SUGGESTIONS = {
    "=>": ">=",
    "=<": "<=",
    "==": "=",
    "<>": "~ or !(...)",
    "!=": "!(feature, =, value)",
    "<<": "<",
    ">>": ">",
}


def _check_op(op: str, where: Any) -> str:
    if op in T.OPERATORS:
        return op
    base = op[1:] if op[0] in "xy" else op
    prefix = op[0] if op[0] in "xy" else ""
    if base in T.PRESENCE_OPS and prefix:
        _error(f"'{base}' takes no location prefix: write '{base}', not '{op}'", where)
        return base
    hint = _OP_SUGGESTIONS.get(base)
    known = "%  ~  <  <=  =  >=  >  and x/y with <, <=, =, >=, >"
    msg = f"unknown operator '{op}'"
    if hint:
        msg += f"; did you mean '{prefix}{hint}'?" if prefix and hint[0] in "<=>" else f"; did you mean '{hint}'?"
    else:
        msg += f" (operators are {known})"
    _error(msg, where)
    return "="


def _make_atom(name_tok: Token, op_tok: Token, num_tok: Token | None, span: T.Span) -> T.Atom:
    feature = str(name_tok)
    obj, _, attr = feature.partition(".")
    op = _check_op(str(op_tok), op_tok)
    if "." in attr:
        _error(f"a feature is object.attribute; '{feature}' has more than one '.'", name_tok)
    if attr:
        if op in T.PRESENCE_OPS:
            _error(
                f"presence is about an object: write ({obj}, {op}, 0), not ({feature}, {op}, ...)",
                name_tok,
            )
            attr = ""
        elif op[0] in "xy":
            _error(
                f"'{op}' reads the {op[0]} location; write ({obj}, {op}, ...), not ({feature}, {op}, ...)",
                name_tok,
            )
            attr = ""
    value = _number(num_tok) if num_tok is not None else None
    return T.Atom(obj, op, value, attr or None, span)


_ATOM_PARTS = re.compile(
    r"\([ \t]*([A-Za-z_][A-Za-z0-9_]*)(\.[A-Za-z0-9_.]+)?[ \t]*,[ \t]*([^ \t,)]+)[ \t]*(?:,[ \t]*([^ \t)]+)[ \t]*)?\)"
)


def _atom_from_token(tok: Token) -> T.Atom:
    """Split the one-token form ``(red, <, 2500)`` into its parts."""
    obj, attr, op, num = _ATOM_PARTS.match(tok).groups()
    span = T.Span(_local.source, tok.line, tok.column, tok.end_line, tok.end_column)
    if attr:
        # rare; the checked path gives the messages
        name_tok = Token("NAME", obj + attr, line=tok.line, column=tok.column + 1)
        op_tok = Token("OP", op, line=tok.line, column=tok.column)
        return _make_atom(name_tok, op_tok, None if num is None else Token("NUMBER", num), span)
    if num is None:
        return T.Atom(obj, op, None, None, span)
    value = float(num) if ("." in num or "e" in num or "E" in num) else int(num)
    return T.Atom(obj, op, value, None, span)


# ---- context checks: conditions take values, predictions do not ----------


def _condition(c: T.Clause) -> T.Clause:
    """Check a condition clause; presence atoms get the canonical value 0."""
    if isinstance(c, T.Atom):
        if c.value is None:
            if c.op in T.PRESENCE_OPS:
                return T.Atom(c.obj, c.op, 0, c.attr, c.span)
            _error(
                f"a condition atom needs a value: ({c.feature}, {c.op}, VALUE); "
                f"({c.feature}, {c.op}) is a prediction",
                c,
            )
            return c
        if c.op in T.PRESENCE_OPS and c.value != 0:
            return T.Atom(c.obj, c.op, 0, c.attr, c.span)
        return c
    if isinstance(c, T.Not):
        arg = _condition(c.arg)
        return c if arg is c.arg else T.Not(arg, c.span)
    args = tuple(_condition(a) for a in c.args)
    if all(a is b for a, b in zip(args, c.args)):
        return c
    return type(c)(args, c.span)


def _prediction(c: T.Clause) -> T.Clause:
    for a in T.atoms_of(c):
        if a.value is not None:
            _error(
                f"a prediction atom takes no value: write ({a.feature}, {a.op}), "
                f"not ({a.feature}, {a.op}, {_fmt_num(a.value)})",
                a,
            )
    return c


def _fmt_num(v: T.Number) -> str:
    from .printer import format_number

    return format_number(v)


def _seq_start(x: Any) -> Any:
    if isinstance(x, (T.Scene, T.SceneRef)):
        return x
    return _condition(x)


def _seq_item(x: Any) -> Any:
    if isinstance(x, (T.Scene, T.SceneRef)):
        return x
    return _prediction(x)


# ---------------------------------------------------------------------------
# the transformer (runs inside the parser)


class _Build(Transformer):
    # ---- documents
    def start(self, ch: list) -> T.Document:
        return T.Document(tuple(ch), _local.source)

    # ---- scenes
    def scene(self, ch: list) -> T.Scene:
        kw, name, percepts = ch
        percepts = percepts or ()
        _check_percepts(percepts, "scene")
        sc = T.Scene(_simple(name, "a scene name"), tuple(percepts), _merge(_span(kw), _span(name)))
        return sc

    def percepts(self, ch: list) -> tuple:
        return tuple(ch)

    def percept(self, ch: list) -> T.Percept:
        name = ch[0]
        attrs = [a for a in ch[1:] if a is not None]
        seen: set[str] = set()
        for key, value, tok in attrs:
            if key in seen:
                _error(f"attribute '{key}' is given twice for '{name}'", tok)
            seen.add(key)
        return T.Percept(
            _simple(name, "an object name"), tuple((k, v) for k, v, _ in attrs), _span(name)
        )

    def attr(self, ch: list) -> tuple:
        key, num = ch
        return (_simple(key, "an attribute name"), _number(num), key)

    # ---- rules
    def status(self, ch: list) -> Token:
        return ch[0]

    def rule(self, ch: list) -> T.Rule:
        status, kw, name, cond, action, pred = ch
        start = status if status is not None else kw
        return T.Rule(
            str(name),
            _condition(cond),
            _simple(action, "an action name"),
            _prediction(pred),
            str(status) if status is not None else "active",
            _merge(_span(start), _span_of(pred)),
        )

    # ---- sequences
    def seq_kind(self, ch: list) -> Token:
        return ch[0]

    def weight(self, ch: list) -> Token:
        return ch[0]

    def seq_step(self, ch: list) -> T.Step:
        action, item = ch
        return T.Step(_simple(action, "an action name"), _seq_item(item), _merge(_span(action), _span_of(item)))

    def scene_ref(self, ch: list) -> T.SceneRef:
        return T.SceneRef(_simple(ch[0], "a scene name"), _span(ch[0]))

    def inline_scene(self, ch: list) -> T.Scene:
        percepts = ch[0] or ()
        _check_percepts(percepts, "scene")
        sp = _span_of(percepts[0]) if percepts else None
        return T.Scene(None, tuple(percepts), sp)

    def sequence(self, ch: list) -> T.Sequence:
        kind, name, start, *steps = ch
        return T.Sequence(
            str(kind),
            _simple(name, "a sequence name"),
            _seq_start(start),
            tuple(steps),
            None,
            _merge(_span(kind), steps[-1].span),
        )

    def advice(self, ch: list) -> T.Sequence:
        kw, weight, name, start, *steps = ch
        return T.Sequence(
            "advice",
            str(name),
            _seq_start(start),
            tuple(steps),
            str(weight),
            _merge(_span(kw), steps[-1].span),
        )

    # ---- goals
    def goal(self, ch: list) -> T.Goal:
        kw, name, percepts, succ, fail = ch
        _check_percepts(percepts, "goal")
        return T.Goal(
            _simple(name, "a goal name"),
            tuple(percepts),
            _whole(succ, "successes"),
            _whole(fail, "failures"),
            _merge(_span(kw), _span(name)),
        )

    # ---- worlds
    def event(self, ch: list) -> T.Event:
        kw, clock, at, *words = ch
        if str(clock) not in T.EVENT_CLOCKS:
            _error(f"an event happens 'at step N' or 'at trial N', not 'at {clock}'", clock)
        return T.Event(str(clock), _whole(at, f"the {clock}"), tuple(words), _merge(_span(kw), _span_of(words[-1])))

    def transition(self, ch: list) -> T.Transition:
        kw, source, action, *outcomes = ch
        total = 0.0
        for target, p, tok in outcomes:
            if p is not None:
                if not 0.0 <= p <= 1.0:
                    _error(f"a probability is between 0 and 1, not {tok}", tok)
                total += p
        if total > 1.0 + 1e-9:
            _error(f"the probabilities of a transition add up to {total:g}, more than 1", kw)
        return T.Transition(
            _simple(source, "a state name"),
            _simple(action, "an action name"),
            tuple((t, p) for t, p, _ in outcomes),
            _merge(_span(kw), _span(action)),
        )

    def outcome(self, ch: list) -> tuple:
        name, p = ch
        return (_simple(name, "a state name"), None if p is None else float(_number(p)), p or name)

    # ---- records
    def record(self, ch: list) -> T.Record:
        kw, name, *fields = ch
        keyword = str(kw)
        if keyword not in T.RECORD_KEYWORDS:
            _error(_unknown_statement_message(keyword), kw)
        return T.Record(keyword, None if name is None else str(name), tuple(fields), _span(kw))

    def field(self, ch: list) -> T.Field:
        key, *values = ch
        return T.Field(str(key), tuple(values), _span(key))

    def number(self, ch: list) -> T.Number:
        return _number(ch[0])

    def word(self, ch: list) -> T.Word:
        return T.Word(str(ch[0]), _span(ch[0]))

    def text(self, ch: list) -> T.Text:
        raw = str(ch[0])[1:-1]
        return T.Text(_unescape(raw), _span(ch[0]))

    def vector(self, ch: list) -> T.Vector:
        return T.Vector(tuple(_number(t) for t in ch), _merge(_span(ch[0]), _span(ch[-1])))

    # ---- clauses
    def or_expr(self, ch: list) -> T.Or:
        return T.Or(tuple(ch), _merge(_span_of(ch[0]), _span_of(ch[-1])))

    def and_expr(self, ch: list) -> T.And:
        return T.And(tuple(ch), _merge(_span_of(ch[0]), _span_of(ch[-1])))

    def negation(self, ch: list) -> T.Not:
        return T.Not(ch[0], _span_of(ch[0]))

    def atom(self, ch: list) -> T.Atom:
        if len(ch) == 1:
            return _atom_from_token(ch[0])
        name, op, num = ch
        return _make_atom(name, op, num, _merge(_span(name), _span(num if num is not None else op)))


def _unescape(raw: str) -> str:
    out = []
    i = 0
    while i < len(raw):
        c = raw[i]
        if c == "\\" and i + 1 < len(raw):
            nxt = raw[i + 1]
            out.append({"n": "\n", "t": "\t"}.get(nxt, nxt))
            i += 2
        else:
            out.append(c)
            i += 1
    return "".join(out)


def _check_percepts(percepts: tuple, what: str) -> None:
    seen: set[str] = set()
    for p in percepts:
        if p.name in seen:
            _error(f"object '{p.name}' appears twice in one {what}", p)
        seen.add(p.name)


def _unknown_statement_message(word: str) -> str:
    from .friendly import unknown_statement

    return unknown_statement(word)


# ---------------------------------------------------------------------------
# document-level checks


def _check_document(doc: T.Document) -> None:
    names: dict[tuple[str, str], T.Span | None] = {}

    def claim(kind: str, name: str, term: Any, what: str) -> None:
        key = (kind, name)
        if key in names:
            first = names[key]
            where = f" (first at line {first.line})" if first else ""
            _error(f"duplicate {what} name '{name}'{where}", term)
        else:
            names[key] = term.span

    for st in doc.statements:
        if isinstance(st, T.Rule):
            claim("rule", st.name, st, "rule")
        elif isinstance(st, T.Sequence):
            if st.kind == "advice" and st.is_rule_shaped:
                claim("rule", st.name, st, "rule")
            else:
                claim("sequence", st.name, st, "sequence")
        elif isinstance(st, T.Scene):
            claim("scene", st.name or "", st, "scene")
        elif isinstance(st, T.Goal):
            claim("goal", st.name, st, "goal")


# ---------------------------------------------------------------------------
# public API


def parse_text(text: str, source: str | None = None) -> T.Document:
    """Parse a whole document; raise :class:`SblSyntaxError` listing every error found."""
    from .friendly import describe

    parser = get_parser()
    diagnostics: list[Diagnostic] = []
    work = text
    doc: T.Document | None = None
    for _ in range(MAX_ERRORS + 1):
        _local.source, _local.text, _local.errors = source, text, []
        try:
            doc = parser.parse(work)
        except UnexpectedInput as e:
            diagnostics.append(describe(e, text, work, source))
            work = _blank_statement(work, e)
            if work is None:
                break
            continue
        diagnostics.extend(_local.errors)
        break
    if doc is not None and not diagnostics:
        _local.errors = []
        _check_document(doc)
        diagnostics.extend(_local.errors)
    if diagnostics:
        diagnostics.sort(key=lambda d: (d.line, d.column))
        raise SblSyntaxError(_dedupe(diagnostics))
    assert doc is not None
    return doc


def _dedupe(ds: list[Diagnostic]) -> list[Diagnostic]:
    seen = set()
    out = []
    for d in ds:
        key = (d.line, d.column, d.message)
        if key not in seen:
            seen.add(key)
            out.append(d)
    return out


def _blank_statement(work: str, e: UnexpectedInput) -> str | None:
    """Blank out the statement holding an error (keeping newlines) so parsing can go on."""
    pos = getattr(e, "pos_in_stream", None)
    if pos is None:
        tok = getattr(e, "token", None)
        pos = getattr(tok, "start_pos", None)
    if pos is None or pos >= len(work):
        return None
    start = _statement_start(work, pos)
    end = _statement_end(work, pos)
    if end is None:
        end = len(work)
    if end <= start:
        return None
    blank = "".join(c if c == "\n" else " " for c in work[start:end])
    new = work[:start] + blank + work[end:]
    return new if new != work else None


def _is_terminator(work: str, i: int) -> bool:
    """Is work[i] a '.' that ends a statement (not inside a name or a number)?"""
    if work[i] != ".":
        return False
    nxt = work[i + 1] if i + 1 < len(work) else ""
    return not (nxt.isalnum() or nxt == "_")


def _statement_start(work: str, pos: int) -> int:
    i = pos - 1
    while i >= 0:
        if _is_terminator(work, i) and not _in_comment(work, i):
            return i + 1
        i -= 1
    return 0


def _statement_end(work: str, pos: int) -> int | None:
    i = pos
    while i < len(work):
        if _is_terminator(work, i) and not _in_comment(work, i):
            return i + 1
        i += 1
    return None


def _in_comment(work: str, i: int) -> bool:
    line_start = work.rfind("\n", 0, i) + 1
    line = work[line_start:i]
    return "#" in line or line.lstrip().startswith("%")


def loads(text: str, source: str | None = None) -> T.Document:
    """Parse text in the sbl language into a :class:`~sbl_lang.terms.Document`.

    >>> doc = loads("rule F1: (white, %, 0) -> forward -> (white, <).")
    >>> doc.rules[0].action
    'forward'
    """
    return parse_text(text, source)


def load(path: str | Path) -> T.Document:
    """Read and parse a file; unreadable files raise :class:`~sbl_lang.errors.SblInputError`."""
    from .files import read_source

    text = read_source(path)
    return parse_text(text, str(path))
