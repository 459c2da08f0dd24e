"""Reading world files: located errors and typed reading of record fields.

World files are ordinary documents of the language (records, scenes,
transitions, ``at`` events). A mistake the grammar cannot see (an unknown
colour, a platform outside the box, an unknown action in an event) is
reported like a syntax error: ``FILE:LINE:COL: error: MESSAGE``, the line and
a caret, from the span of the offending term.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from importlib import resources
from pathlib import Path
from typing import Any

import sbl_lang
from sbl_lang.errors import Diagnostic, SblSyntaxError, diagnostic_at
from sbl_lang.terms import Document, Field, Record, Span, Text, Vector, Word

from .events import finite, suggest

#: the built-in default world, shipped as package data
DEFAULT_WORLD = "water_maze.sbl"


class Source:
    """A world file's text and name, to locate messages; collects them and raises once."""

    def __init__(self, text: str, name: str | None):
        self.text = text
        self.name = name
        self.errors: list[Diagnostic] = []

    def error(self, message: str, where: Any) -> None:
        span: Span | None = getattr(where, "span", None)
        line, col = (span.line, span.column) if span is not None else (1, 1)
        self.errors.append(diagnostic_at(message, self.text, self.name, line, col))

    def fail(self, message: str, where: Any) -> SblSyntaxError:
        """The error to raise now, with every error recorded so far."""
        self.error(message, where)
        return self._collected()

    def raise_errors(self) -> None:
        """Raise every error recorded so far, if any."""
        if self.errors:
            raise self._collected()

    def _collected(self) -> SblSyntaxError:
        errors = sorted(self.errors, key=lambda d: (d.line, d.column))
        self.errors = []
        return SblSyntaxError(errors)


class Bad(Exception):
    """A field that cannot be read; the reader records it and goes on with the default."""


def read_document(path: str | Path | None) -> tuple[Document, Source]:
    """Parse a world file (None: the built-in default); the language's errors are already located."""
    if path is None:
        text = resources.files("worlds").joinpath("data", DEFAULT_WORLD).read_text(encoding="utf-8")
        name = f"<built-in {DEFAULT_WORLD}>"
        return sbl_lang.loads(text, name), Source(text, name)
    text = sbl_lang.read_source(path)
    return sbl_lang.loads(text, str(path)), Source(text, str(path))


def world_kind(doc: Document, src: Source) -> tuple[str, str, Record]:
    """The world's name and kind (``arena`` or ``scripted``) from its ``world`` record."""
    worlds = doc.records("world")
    if not worlds:
        first = doc.statements[0] if doc.statements else None
        raise src.fail(
            "a world file needs a header: 'world NAME: arena.' or 'world NAME: scripted.'", first
        )
    header = worlds[0]
    for extra in worlds[1:]:
        src.error(f"a second 'world' record (the first is at line {header.span.line})", extra)
    kinds = [f for f in header.fields if f.key in ("arena", "scripted")]
    if len(kinds) != 1 or kinds[0].values:
        raise src.fail(
            "the 'world' record says what the world is: 'world NAME: arena.' or "
            "'world NAME: scripted.'",
            header,
        )
    return header.name or "world", kinds[0].key, header


def check_keys(record: Record, keys: Iterable[str], src: Source) -> dict[str, Field]:
    """The record's fields by key; unknown or repeated keys are errors."""
    keys = tuple(keys)
    out: dict[str, Field] = {}
    what = f"'{record.keyword}' record"
    for f in record.fields:
        if f.key not in keys:
            src.error(
                f"unknown key '{f.key}' in a {what}{suggest(f.key, keys)} (keys: {', '.join(keys)})",
                f,
            )
        elif f.key in out:
            src.error(f"'{f.key}' is given twice in this {what}", f)
        else:
            out[f.key] = f
    return out


def named_records(doc: Document, keyword: str, src: Source, unnamed: str) -> Iterator[Record]:
    """The ``keyword`` records, each name once: an unnamed one or a second of a name is an error.

    ``unnamed`` is the message for a record without a name (say how to name it).
    """
    seen: dict[str, Record] = {}
    for rec in doc.records(keyword):
        if rec.name is None:
            src.error(unnamed, rec)
            continue
        if rec.name in seen:
            first = seen[rec.name].span
            src.error(f"{keyword} '{rec.name}' is described twice (first at line {first.line})", rec)
            continue
        seen[rec.name] = rec
        yield rec


def only_one(records: tuple[Record, ...], src: Source) -> Record | None:
    for extra in records[1:]:
        src.error(
            f"a second '{extra.keyword}' record (the first is at line {records[0].span.line})",
            extra,
        )
    return records[0] if records else None


# ---- typed values of one field: each records an error and raises Bad


def _where(f: Field, k: int = 0) -> Any:
    if k < len(f.values) and getattr(f.values[k], "span", None) is not None:
        return f.values[k]
    return f


def number(
    f: Field, src: Source, *, low: float | None = None, high: float | None = None,
    above: float | None = None, whole: bool = False,
) -> float:  # fmt: skip
    if (
        len(f.values) != 1
        or isinstance(f.values[0], bool)
        or not isinstance(f.values[0], (int, float))
    ):
        src.error(f"'{f.key}' takes one number", _where(f))
        raise Bad
    v = f.values[0]
    if not finite(v):
        src.error(f"'{f.key}' must be a finite number", _where(f))
        raise Bad
    _range(v, f, src, low, high, above, whole)
    return float(v)


def _range(
    v: float, f: Field, src: Source, low: float | None, high: float | None,
    above: float | None, whole: bool, what: str | None = None,
) -> None:  # fmt: skip
    what = what or f"'{f.key}'"
    if whole and not float(v).is_integer():
        src.error(f"{what} must be a whole number, not {v:g}", f)
        raise Bad
    if low is not None and v < low:
        src.error(f"{what} must be at least {low:g}, not {v:g}", f)
        raise Bad
    if high is not None and v > high:
        src.error(f"{what} must be at most {high:g}, not {v:g}", f)
        raise Bad
    if above is not None and v <= above:
        src.error(f"{what} must be more than {above:g}, not {v:g}", f)
        raise Bad


def numbers(f: Field, n: int, src: Source) -> tuple[float, ...]:
    vals = f.values
    if len(vals) != n or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in vals):
        src.error(f"'{f.key}' takes {n} numbers", _where(f))
        raise Bad
    if not all(map(finite, vals)):
        src.error(f"'{f.key}' must be a finite number", _where(f))
        raise Bad
    return tuple(float(v) for v in vals)


def vector(f: Field, n: int, src: Source, what: str) -> tuple[float, ...]:
    if len(f.values) != 1 or not isinstance(f.values[0], Vector) or len(f.values[0].items) != n:
        src.error(f"'{f.key}' takes {what}", _where(f))
        raise Bad
    if not all(map(finite, f.values[0].items)):
        src.error(f"'{f.key}' takes {what}, finite numbers", _where(f))
        raise Bad
    return tuple(float(x) for x in f.values[0].items)


def word(f: Field, src: Source, choices: tuple[str, ...], what: str) -> str:
    if len(f.values) != 1 or not isinstance(f.values[0], Word):
        src.error(f"'{f.key}' takes {what}, one of {', '.join(choices)}", _where(f))
        raise Bad
    w = f.values[0].name
    if w not in choices:
        src.error(
            f"unknown {what} '{w}'{suggest(w, choices)} ({what}s: {', '.join(choices)})",
            f.values[0],
        )
        raise Bad
    return w


def text(f: Field, src: Source) -> str:
    if len(f.values) != 1 or not isinstance(f.values[0], Text):
        src.error(f"'{f.key}' takes a quoted text", _where(f))
        raise Bad
    return f.values[0].value


def flag(f: Field, src: Source) -> bool:
    if f.values:
        src.error(f"'{f.key}' takes no value", _where(f))
        raise Bad
    return True
