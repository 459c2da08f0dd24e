"""Text to terms: the lark LALR parser, its transformer and the language's semantic checks.

The grammar lives in ``grammar/sbl.lark`` and is loaded once, lazily. The
transformer runs inside the parser (no parse tree is built), which keeps
parsing at several thousand rules a second.
"""

from __future__ import annotations

import math
import sys
import threading
from importlib import resources
from pathlib import Path
from typing import Any

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedInput

from . import terms as T
from .errors import Diagnostic, SblSyntaxError, diagnostic_at
from .recovery import blank, broken_statement, skip_to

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
    return _number_text(str(tok), tok)


def _number_text(s: str, where: Any) -> T.Number:
    """A number of the language: finite, and short enough for Python to convert."""
    v = _convert(s)
    if v is not None:
        return v
    if "." in s or "e" in s or "E" in s or len(s.lstrip("+-")) <= _MAX_DIGITS:
        _error(
            f"the number {_clip(s)} is too large (numbers must be finite, "
            f"at most {_LARGEST_TEXT} in size)",
            where,
        )
    else:
        _error(f"the number {_clip(s)} has too many digits ({len(s)})", where)
    return 0


#: the largest integer the language takes: the largest float, so that every number of the
#: language is also a float (a probability, a tolerance, a percept the engine measures)
_LARGEST = int(sys.float_info.max)
_LARGEST_TEXT = f"{sys.float_info.max:.2g}"
#: more digits than Python converts (sys.get_int_max_str_digits)
_MAX_DIGITS = 4300


def _convert(s: str) -> T.Number | None:
    """The value of a NUMBER, or None when it is beyond a float or has too many digits."""
    if "." in s or "e" in s or "E" in s:
        v = float(s)
        return None if math.isinf(v) else v
    try:
        n = int(s)
    except ValueError:
        return None
    return n if -_LARGEST <= n <= _LARGEST else None


def _clip(s: str, n: int = 24) -> str:
    return s if len(s) <= n else s[: n - 3] + "..."


def _whole(tok: Token | None, what: str) -> int:
    if tok is None:
        return 0
    v = _number(tok)
    if isinstance(v, float) or v < 0:
        _error(f"{what} must be a whole number of at least 0, not {tok}", tok)
        return 0
    return v


def _action(tok: Token) -> str:
    """The action of ``-> NAME ->``, from its NAME or from the one-token ARROW_ACTION."""
    if tok.type != "ARROW_ACTION":
        return _simple(tok, "an action name")
    s = tok.value[2:].rstrip()[:-2].strip()
    if "." in s:
        _simple(_action_name_token(tok, s), "an action name")
    return s


def _action_name_token(tok: Token, name: str) -> Token:
    """The NAME inside an ARROW_ACTION token, with its own position."""
    return Token(
        "NAME",
        name,
        line=tok.line,
        column=tok.column + tok.value.index(name, 2),
        end_line=tok.line,
        end_column=tok.column + tok.value.index(name, 2) + len(name),
    )


def _action_span(tok: Token) -> T.Span:
    if tok.type != "ARROW_ACTION":
        return _span(tok)
    s = tok.value[2:].rstrip()[:-2].strip()
    return _span(_action_name_token(tok, s))


def _simple(tok: Token, what: str) -> str:
    """A name that may not contain dots (actions, objects, scenes...)."""
    s = str(tok)
    if "." in s:
        _error(f"{what} '{s}' cannot contain '.'; dotted names are for rules and features", tok)
    return s


#: near misses the OP terminal accepts so that they can be named (SPEC §1 has none of them)
_OP_SUGGESTIONS = {"=>": ">=", "=<": "<=", "==": "=", "<<": "<", ">>": ">"}


def _check_op(op: str, where: Any, feature: str = "feature", value: Token | None = None) -> str:
    if op in T.OPERATORS:
        return op
    base = op[1:] if op[0] in "xy" else op
    prefix = op[0] if op[0] in "xy" else ""
    if base in T.PRESENCE_OPS and prefix:
        _error(
            f"'{base}' takes no location prefix: presence is about the whole object, "
            f"write '{base}', not '{op}'",
            where,
        )
        return base
    if base in ("!=", "<>"):
        shown = str(value) if value is not None else "VALUE"
        msg = (
            f"unknown operator '{op}'; 'not equal' is a negation: "
            f"write !({feature}, {prefix}=, {shown})"
        )
    else:
        hint = _OP_SUGGESTIONS.get(base)
        msg = f"unknown operator '{op}'" + (
            f"; did you mean '{prefix}{hint}'?"
            if hint
            else " (the operators are %, ~, <, <=, =, >=, > and, for locations, x< y>= ...)"
        )
    _error(msg, where)
    return "="


def _make_atom(name_tok: Token, op_tok: Token, num_tok: Token | None, span: T.Span) -> T.Atom:
    feature = str(name_tok)
    obj, _, attr = feature.partition(".")
    op = _check_op(str(op_tok), op_tok, feature, num_tok)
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


def _atom_from_token(tok: Token) -> T.Atom:
    """Split the one-token form ``(red, <, 2500)`` into its parts (the lexer checked its shape)."""
    text = tok.value
    parts = text.rstrip()[1:-1].split(",")
    feature, op = parts[0].strip(), parts[1].strip()
    span = T.Span(_local.source, tok.line, tok.column, tok.end_line, tok.end_column)
    if "." in feature:
        # rare; the checked path gives the messages, at the feature's and the operator's place
        at_op = text.index(op, text.index(","))
        name_tok = Token("NAME", feature, line=tok.line, column=tok.column + text.index(feature))
        op_tok = Token("OP", op, line=tok.line, column=tok.column + at_op)
        num_tok = None
        if len(parts) == 3:
            num = parts[2].strip()
            num_tok = Token(
                "NUMBER", num, line=tok.line, column=tok.column + text.index(num, at_op + len(op))
            )
        return _make_atom(name_tok, op_tok, num_tok, span)
    if len(parts) == 2:
        return T.Atom(feature, op, None, None, span)
    num = parts[2].strip()
    value = _convert(num)
    if value is None:  # reported at the number itself
        at = tok.column + text.rindex(num)
        value = _number_text(num, Token("NUMBER", num, line=tok.line, column=at))
    return T.Atom(feature, op, value, None, span)


# ---- nesting depth ------------------------------------------------------
#
# The parser itself is a loop, but the checks, the printer, equality and hashing
# of terms all recurse: a clause nested thousands deep ('!!!!...(a, %, 0)', or
# parentheses within parentheses) would end in a RecursionError. No person
# writes a clause a hundred deep, so deeper ones are a located error.

#: how deep Not/And/Or may nest in one clause
MAX_DEPTH = 100


def _nested(node: T.Clause, children: Any) -> T.Clause:
    """Record the depth of a new Not/And/Or; past MAX_DEPTH, report and flatten it."""
    depths = _local.depth
    d = 0
    for c in children:
        if type(c) is not T.Atom:  # an atom is depth 0
            d = max(d, depths.get(id(c), 0))
    d += 1
    if d <= MAX_DEPTH:
        depths[id(node)] = d
        return node
    if d == MAX_DEPTH + 1:
        _error(f"this clause is nested more than {MAX_DEPTH} deep", node)
    # a shallow stand-in: the document is in error anyway, and the rest must not recurse
    stand_in = T.Atom("_", "%", None, None, node.span)
    depths[id(stand_in)] = MAX_DEPTH + 1
    return stand_in


# ---- context checks: conditions take values, predictions do not ----------


_PRESENCE = frozenset(T.PRESENCE_OPS)


def _condition(c: Any) -> T.Clause:
    """Check a condition clause; presence atoms get the canonical value 0.

    Runs for every rule, so it returns the clause itself when nothing changes.
    """
    kind = type(c)
    if kind is T.Atom:
        v = c.value
        if v is None:
            if c.op in _PRESENCE:
                return T.Atom(c.obj, c.op, 0, c.attr, c.span)
            _error(
                f"a condition atom needs a value: ({c.feature}, {c.op}, VALUE); "
                f"({c.feature}, {c.op}) is a prediction",
                c,
            )
            return c
        if v != 0 and c.op in _PRESENCE:
            return T.Atom(c.obj, c.op, 0, c.attr, c.span)
        return c
    if kind is T.Not:
        arg = _condition(c.arg)
        return c if arg is c.arg else T.Not(arg, c.span)
    old = c.args
    new = tuple(map(_condition, old))
    for a, b in zip(new, old):
        if a is not b:
            return kind(new, c.span)
    return c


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
        status, head = ch[0], ch[1]
        if head.type == "RULE_HEAD":  # 'rule F1:' as one token
            name = head.value[4:].split(":", 1)[0].strip()
            cond, action, pred = ch[2], ch[3], ch[4]
        else:
            name, cond, action, pred = str(ch[2]), ch[3], ch[4], ch[5]
        start = status if status is not None else head
        return T.Rule(
            name,
            _condition(cond),
            _action(action),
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
        return T.Step(
            _action(action), _seq_item(item), _merge(_action_span(action), _span_of(item))
        )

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
        return T.Event(
            str(clock),
            _whole(at, f"the {clock}"),
            tuple(words),
            _merge(_span(kw), _span_of(words[-1])),
        )

    def transition(self, ch: list) -> T.Transition:
        kw, source, action, *outcomes = ch
        total, out_of_range = 0.0, False
        for target, p, tok in outcomes:
            if p is not None:
                if not 0.0 <= p <= 1.0:
                    _error(f"a probability is between 0 and 1, not {tok}", tok)
                    out_of_range = True
                total += p
                if total > 1.0 + 1e-9 and not out_of_range:
                    _error(
                        f"the probabilities of this transition add up to {total:g}, more than 1",
                        tok,
                    )
                    out_of_range = True
        return T.Transition(
            _simple(source, "a state name"),
            _action(action),
            tuple((t, p) for t, p, _ in outcomes),
            _merge(_span(kw), _action_span(action)),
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
    def or_expr(self, ch: list) -> T.Clause:
        return _nested(T.Or(tuple(ch), _merge(_span_of(ch[0]), _span_of(ch[-1]))), ch)

    def and_expr(self, ch: list) -> T.Clause:
        return _nested(T.And(tuple(ch), _merge(_span_of(ch[0]), _span_of(ch[-1]))), ch)

    def negation(self, ch: list) -> T.Clause:
        return _nested(T.Not(ch[0], _span_of(ch[0])), ch)

    def fast_atom(self, ch: list) -> T.Atom:
        return _atom_from_token(ch[0])

    def atom(self, ch: list) -> T.Atom:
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
    """Parse a whole document; raise :class:`SblSyntaxError` listing every error found.

    After a syntax error the broken statement is blanked (newlines kept, so
    positions stay) and parsing goes on. The statements before it are parsed
    once more on their own and then dropped from the text, so that each further
    error costs a parse of the next stretch of the file, not of all of it.
    """
    from .friendly import describe

    parser = get_parser()
    diagnostics: list[Diagnostic] = []
    semantic: list[Diagnostic] = []
    statements: list[T.Statement] = []
    work = text
    for attempt in range(MAX_ERRORS + 1):
        if attempt == MAX_ERRORS:
            last = diagnostics[-1]
            diagnostics.append(
                Diagnostic(
                    f"stopped after {MAX_ERRORS} syntax errors; the rest of the file is not checked",
                    source,
                    last.line,
                    last.column,
                )
            )
            break
        _reset(source, text)
        try:
            doc = parser.parse(work)
        except UnexpectedInput as e:
            diagnostics.append(describe(e, text, work, source))
            region = broken_statement(work, e)
            if region is None:
                break
            start, end = region
            before = _parse_quietly(parser, work[:start], source, text)
            if before is not None:
                statements.extend(before.statements)
                semantic.extend(_local.errors)
                work = skip_to(work, end)
            else:  # the prefix does not stand alone (a '.' in a string misled us)
                work = blank(work, start, end)
            continue
        statements.extend(doc.statements)
        semantic.extend(_local.errors)
        break
    _reset(source, text)
    whole = T.Document(tuple(statements), source)
    _check_document(whole)
    diagnostics.extend(semantic)
    diagnostics.extend(_local.errors)
    _local.depth = {}
    if diagnostics:
        diagnostics.sort(key=lambda d: (d.line, d.column))
        raise SblSyntaxError(_dedupe(diagnostics))
    return whole


def _reset(source: str | None, text: str) -> None:
    _local.source, _local.text, _local.errors, _local.depth = source, text, [], {}


def _parse_quietly(parser: Lark, work: str, source: str | None, text: str) -> T.Document | None:
    """Parse the statements before a broken one; their semantic errors stay in _local.errors."""
    _reset(source, text)
    try:
        return parser.parse(work)
    except UnexpectedInput:
        return None


def _dedupe(ds: list[Diagnostic]) -> list[Diagnostic]:
    seen = set()
    out = []
    for d in ds:
        key = (d.line, d.column, d.message)
        if key not in seen:
            seen.add(key)
            out.append(d)
    return out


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
