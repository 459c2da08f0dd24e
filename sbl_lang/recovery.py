"""Where statements begin and end in raw text: error recovery and error messages.

The parser reports every error of a file by blanking the statement that holds
an error and parsing on. That needs the statement's extent without a parse:
from the end of the previous statement (a '.' not inside a name, a number or a
comment) to its own '.', but no further than the next line that clearly begins
a statement, so that a missing '.' does not take the next statement down with
it. The friendly messages use the same boundaries to read the statement's words.
"""

from __future__ import annotations

import re

from lark.exceptions import UnexpectedInput

from . import terms as T

_STATEMENT_WORDS = frozenset(
    ("active", "rejected", "trace", "abstract", "rule", "scene", "advice", "plan",
     "exploration", "experiment", "example", "goal", "transition", "at")
)  # fmt: skip

#: a line that begins a statement: a keyword and a name, or a record keyword and ':'
_STATEMENT_LINE = re.compile(
    r"[ \t]*(?:(?:active|rejected|trace|abstract)[ \t]+rule\b"
    r"|(?:rule|scene|advice|plan|exploration|experiment|example|goal|transition)[ \t]+[A-Za-z_]"
    r"|at[ \t]+(?:step|trial)\b"
    r"|[A-Za-z_][A-Za-z0-9_]*(?:[ \t]+[A-Za-z_][A-Za-z0-9_.]*)?[ \t]*:)"
)


def error_position(work: str, e: UnexpectedInput) -> int | None:
    """The offset of a lark error in the text (its length for an unexpected end)."""
    tok = getattr(e, "token", None)
    if tok is not None and tok.type == "$END":
        return len(work)
    pos = getattr(e, "pos_in_stream", None)
    if pos is None:
        pos = getattr(tok, "start_pos", None)
    return None if pos is None else min(pos, len(work))


def broken_statement(work: str, e: UnexpectedInput) -> tuple[int, int] | None:
    """``(start, end)`` of the statement holding the error, or None when nothing can be blanked."""
    pos = error_position(work, e)
    if pos is None:
        return None
    start = statement_start(work, pos)
    swallowed = swallowed_statement(work, start, pos)
    if swallowed is not None:
        end = swallowed  # this statement lacks its '.' and ran into the next one
    elif pos > start and begins_statement(work, pos):
        end = pos  # the error is the next statement's first word: this one lacks its '.'
    else:
        found = statement_end(work, pos)
        end = len(work) if found is None else found
        nxt = _next_statement_line(work, pos, end)
        if nxt is not None:
            end = nxt
    if end <= start or not work[start:end].strip():
        return None
    return start, end


def blank(work: str, start: int, end: int) -> str:
    """work with [start, end) turned into blanks, newlines kept (positions do not move)."""
    gap = work[start:end]
    return work[:start] + "".join(c if c == "\n" else " " for c in gap) + work[end:]


def skip_to(work: str, end: int) -> str:
    """work from end on, after newlines and blanks that keep every line and column in place.

    Cheaper than blanking what comes before: the lexer skips a run of newlines
    much faster than a long run of blanks.
    """
    head_newlines = work.count("\n", 0, end)
    column = end - (work.rfind("\n", 0, end) + 1)
    return "\n" * head_newlines + " " * column + work[end:]


def first_word(work: str, start: int, pos: int) -> int:
    """The first character from start that is neither blank nor in a comment (at most pos)."""
    i = start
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
    return min(i, pos)


def swallowed_statement(work: str, start: int, pos: int) -> int | None:
    """A line after the first of the statement at start, up to pos, that begins a statement.

    Record fields hold bare words, so ``tolerance: size 50`` followed by
    ``tolerance: x 2.`` fails only at the second ':': the first statement lacks
    its '.' and ran into the next, which begins on that line.
    """
    first = first_word(work, start, pos)
    return _next_statement_line(work, first, pos)


def begins_statement(work: str, pos: int) -> bool:
    """Is pos the first word of a line that begins a statement?"""
    line_start = work.rfind("\n", 0, pos) + 1
    if work[line_start:pos].strip():
        return False
    m = _STATEMENT_LINE.match(work, line_start)
    return m is not None and _first_is_keyword(m.group(0))


def _first_is_keyword(head: str) -> bool:
    parts = head.split()
    word = parts[0].rstrip(":") if parts else ""
    return word in _STATEMENT_WORDS or word in T.RECORD_KEYWORDS


def _next_statement_line(work: str, pos: int, end: int) -> int | None:
    """The start of the first line after pos (and before end) that begins a statement."""
    i = work.find("\n", pos)
    while 0 <= i < end:
        m = _STATEMENT_LINE.match(work, i + 1)
        if m is not None and _first_is_keyword(m.group(0)):
            return i + 1
        i = work.find("\n", i + 1)
    return None


def _is_terminator(work: str, i: int) -> bool:
    """Is work[i] a '.' that ends a statement (not inside a name or a number)?"""
    nxt = work[i + 1] if i + 1 < len(work) else ""
    return not (nxt.isalnum() or nxt == "_")


def statement_start(work: str, pos: int) -> int:
    """Just after the '.' that ends the statement before pos (0 for the first).

    Line by line backwards, each line's comment found once: linear in what it passes over,
    however many '.'s a comment holds.
    """
    hi = pos
    while True:
        line_start = work.rfind("\n", 0, hi) + 1
        limit = min(hi, _comment_start(work, line_start, hi))
        i = work.rfind(".", line_start, limit)
        while i >= 0:
            if _is_terminator(work, i):
                return i + 1
            i = work.rfind(".", line_start, i)
        if line_start == 0:
            return 0
        hi = line_start - 1  # the line before, without its newline


def statement_end(work: str, pos: int) -> int | None:
    """Just after the '.' that ends the statement holding pos, if there is one (linear too)."""
    lo = pos
    line_start = work.rfind("\n", 0, pos) + 1
    while lo <= len(work):
        line_end = work.find("\n", lo)
        if line_end < 0:
            line_end = len(work)
        limit = min(line_end, _comment_start(work, line_start, line_end))
        i = work.find(".", lo, limit)
        while i >= 0:
            if _is_terminator(work, i):
                return i + 1
            i = work.find(".", i + 1, limit)
        lo = line_start = line_end + 1
    return None


#: a line whose first character that is not blank is '%': a comment line
_PERCENT_LINE = re.compile(r"[^\S\n]*%")


def _comment_start(work: str, line_start: int, end: int) -> int:
    """Where a comment begins on the line from line_start, looking no further than end (end
    when none does): a '%' as the line's first character that is not blank, or a '#'."""
    m = _PERCENT_LINE.match(work, line_start, end)
    if m is not None:
        return m.end() - 1
    hash_at = work.find("#", line_start, end)
    return end if hash_at < 0 else hash_at
