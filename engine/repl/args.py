"""Command lines split into words that remember their column, for errors that point at them.

``:rules action=forwad`` should say *where* the mistake is, like the language's
own messages do: every word keeps its 1-based column. A ``{...}`` group (an
inline scene) and a ``"quoted file name"`` are one word each.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass


class CommandError(Exception):
    """A command that cannot be done as asked; ``column`` is where on the line (1-based)."""

    def __init__(self, message: str, column: int = 1) -> None:
        super().__init__(message)
        self.message = message
        self.column = column


@dataclass(frozen=True)
class Word:
    text: str
    column: int  # 1-based column of the word's first character on the input line


def split(line: str, start: int = 0) -> list[Word]:
    """Words of ``line[start:]``; braces and double quotes group, unbalanced ones are errors."""
    out: list[Word] = []
    i, n = start, len(line)
    while i < n:
        c = line[i]
        if c.isspace():
            i += 1
            continue
        j = i
        if c == "{":
            depth = 0
            while j < n:
                if line[j] == "{":
                    depth += 1
                elif line[j] == "}":
                    depth -= 1
                    if depth == 0:
                        break
                j += 1
            if j >= n:
                raise CommandError("this '{' is not closed by a '}'", i + 1)
            out.append(Word(line[i:j + 1], i + 1))
            i = j + 1
            continue
        if c == '"':
            j = line.find('"', i + 1)
            if j < 0:
                raise CommandError("this '\"' is not closed", i + 1)
            out.append(Word(line[i + 1:j], i + 1))
            i = j + 1
            continue
        while j < n and not line[j].isspace():
            j += 1
        out.append(Word(line[i:j], i + 1))
        i = j
    return out


def suggest(word: str, choices: Iterable[str], n: int = 3) -> list[str]:
    """Close matches, case-insensitive first."""
    pool = list(dict.fromkeys(choices))
    folded = {c.lower(): c for c in pool}
    if word.lower() in folded and folded[word.lower()] != word:
        return [folded[word.lower()]]
    found = difflib.get_close_matches(word.lower(), list(folded), n=n, cutoff=0.6)
    return [folded[m] for m in found]


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    close = suggest(word, choices)
    return f"; did you mean {' or '.join(close)}?" if close else ""


def options(words: list[Word], keys: tuple[str, ...]) -> dict[str, Word]:
    """``key=value`` filters; an unknown key, a repeated one or a bare word is an error."""
    out: dict[str, Word] = {}
    for w in words:
        key, sep, value = w.text.partition("=")
        if not sep or not key:
            raise CommandError(f"expected KEY=VALUE with KEY one of {', '.join(keys)}, not "
                               f"'{w.text}'", w.column)
        if key not in keys:
            raise CommandError(f"unknown filter '{key}'{did_you_mean(key, keys)} (filters: "
                               f"{', '.join(k + '=' for k in keys)})", w.column)
        if key in out:
            raise CommandError(f"'{key}=' is given twice", w.column)
        if not value:
            raise CommandError(f"'{key}=' needs a value", w.column + len(key) + 1)
        out[key] = Word(value, w.column + len(key) + 1)
    return out
