"""Located errors: ``FILE:LINE:COL: error: MESSAGE``, the line, a caret.

Every mistake in a user's file, syntactic or semantic, is one of these; the
command-line tools print them and exit 2, never a Python traceback.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Diagnostic:
    """One located message about a file, printed the way compilers do (editors jump to it).

    >>> print(Diagnostic("missing '.' at the end of the rule", "r.sbl", 1, 19, "rule F1: (a, %, 0)"))
    r.sbl:1:19: error: missing '.' at the end of the rule
        rule F1: (a, %, 0)
                          ^
    """

    message: str
    source: str | None
    line: int
    column: int
    text_line: str = ""
    severity: str = "error"

    def format(self) -> str:
        where = f"{self.source or '<string>'}:{self.line}:{self.column}"
        out = f"{where}: {self.severity}: {self.message}"
        if self.text_line.strip():
            shown, caret = _excerpt(self.text_line, self.column)
            out += f"\n    {shown}\n    {caret}"
        return out

    def __str__(self) -> str:
        return self.format()


class SblError(Exception):
    """Base of every error about a user's input. ``str()`` is ready to print."""

    def __init__(self, diagnostics: list[Diagnostic] | Diagnostic):
        if isinstance(diagnostics, Diagnostic):
            diagnostics = [diagnostics]
        if not diagnostics:
            raise ValueError("an SblError needs at least one diagnostic")
        self.diagnostics: list[Diagnostic] = list(diagnostics)
        super().__init__(self.diagnostics[0].format())

    @property
    def first(self) -> Diagnostic:
        return self.diagnostics[0]

    @property
    def message(self) -> str:
        return self.first.message

    @property
    def line(self) -> int:
        return self.first.line

    @property
    def column(self) -> int:
        return self.first.column

    @property
    def source(self) -> str | None:
        return self.first.source

    def format_all(self) -> str:
        return "\n".join(d.format() for d in self.diagnostics)


class SblSyntaxError(SblError):
    """A file that is not in the language (syntax, or a semantic rule of the language)."""


class SblInputError(SblError):
    """A file that cannot be read at all: missing, a directory, binary, empty."""


#: the widest excerpt of a line a diagnostic shows
WIDTH = 100


def _excerpt(text_line: str, column: int) -> tuple[str, str]:
    """The line as shown under a message, and its caret line.

    One character a column, as lark counts them: a tab shows as a blank and an
    invisible character as '?', so the caret stays under the offending thing;
    a long line shows a window around the column.
    """
    shown = "".join(
        c if c.isprintable() else " " if c == "\t" else "?" for c in text_line.rstrip("\r\n")
    )
    at = max(column - 1, 0)
    if len(shown) > WIDTH:
        first = max(0, min(at - WIDTH // 2, len(shown) - WIDTH))
        window = shown[first : first + WIDTH]
        left = "..." if first > 0 else ""
        right = "..." if first + WIDTH < len(shown) else ""
        shown, at = left + window + right, at - first + len(left)
    return shown, " " * at + "^"


def line_of(text: str, line: int) -> str:
    """The text of a 1-based line, or '' when out of range.

    Lines are split at '\\n' only, as lark counts them (``str.splitlines`` would
    also split at form feeds and Unicode separators and shift the line numbers).
    """
    lines = text.split("\n")
    if 1 <= line <= len(lines):
        return lines[line - 1]
    return ""


def diagnostic_at(
    message: str, text: str, source: str | None, line: int, column: int
) -> Diagnostic:
    return Diagnostic(message, source, line, column, line_of(text, line))
