"""Canonical text that keeps a file's comments: what ``sbl fmt`` prints and writes.

Terms carry no comments (they are not part of the language's meaning), so
``dumps`` cannot keep them. ``format_text`` puts them back around the
canonical statements:

- a comment on lines of its own stays on a line of its own, in its place;
- a ``#`` comment after the end of a statement stays after it, on its line;
- a comment inside a statement that spans lines goes just before it;
- a run of blank lines between two items becomes one blank line.

The comments are found by lark's own lexer (the grammar's ``PERCENT_COMMENT``
and ``HASH_COMMENT``), so a ``%`` operator or a ``#`` inside a string is never
taken for one. The result is a fixed point: formatting it again changes nothing.
"""

from __future__ import annotations

import threading
from typing import NamedTuple

from lark import Lark, Token

from .parser import grammar_text, loads
from .printer import format_statement

_local = threading.local()
_lexer: Lark | None = None
_lock = threading.Lock()


class Comment(NamedTuple):
    line: int
    text: str
    own_line: bool  # nothing but blanks before it on its line


def _grab(tok: Token) -> Token:
    _local.tokens.append(tok)
    return tok


def _comment_parser() -> Lark:
    global _lexer
    if _lexer is None:
        with _lock:
            if _lexer is None:
                _lexer = Lark(grammar_text(), parser="lalr", lexer="contextual",
                              lexer_callbacks={"PERCENT_COMMENT": _grab, "HASH_COMMENT": _grab})
    return _lexer


def comments(text: str) -> list[Comment]:
    """The comments of a text that parses, in order."""
    _local.tokens = []
    _comment_parser().parse(text)
    lines = text.split("\n")
    out = []
    for tok in _local.tokens:
        value, line = str(tok), tok.line
        if tok.type == "PERCENT_COMMENT":
            if value.startswith("\n"):  # the token takes the newline that opens its line
                value, line = value[1:], line + 1
            out.append(Comment(line, value.strip(), True))
        else:
            before = lines[line - 1][: tok.column - 1]
            out.append(Comment(line, value.rstrip(), before.strip() == ""))
    _local.tokens = []
    return out


def format_text(text: str, source: str | None = None) -> str:
    """The canonical text of a document with its comments kept (see the module's doc)."""
    doc = loads(text, source)
    lines = text.split("\n")
    # items: (sort key, first line, last line, text); a statement's trailing comment joins it
    items: list[tuple[tuple[int, int, int], int, int, str]] = []
    ends: dict[int, int] = {}  # end line -> index into items of the last statement ending there
    spans = []
    for k, st in enumerate(doc.statements):
        sp = st.span
        if sp is None:  # pragma: no cover - the parser gives every statement a span
            raise ValueError("a statement without a position cannot be laid out")
        spans.append((sp.line, sp.end_line))
        items.append(((sp.line, 1, k), sp.line, sp.end_line, format_statement(st)))
        ends[sp.end_line] = len(items) - 1
    starts = sorted(spans)
    for n, c in enumerate(comments(text)):
        inside = next(((a, b) for a, b in starts if a <= c.line <= b), None)
        if not c.own_line and inside is not None and c.line == inside[1] and c.line in ends:
            key, first, last, body = items[ends[c.line]]
            items[ends[c.line]] = (key, first, last, f"{body}  {c.text}")
        elif inside is not None:  # inside a statement that spans lines: just before it
            items.append(((inside[0], 0, n), inside[0], inside[0], c.text))
        else:
            items.append(((c.line, 0, n), c.line, c.line, c.text))
    items.sort(key=lambda it: it[0])
    out: list[str] = []
    prev_last = 0
    for _, first, last, body in items:
        if out and any(not ln.strip() for ln in lines[prev_last:first - 1]):
            out.append("")
        out.append(body)
        prev_last = max(prev_last, last)
    return "".join(ln + "\n" for ln in out)
