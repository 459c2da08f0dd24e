"""No traceback for any input (issue 2, item 9).

Random text, soups of the language's tokens and mutated example files go to
``loads``; the only acceptable outcomes are a Document (which must then print
and re-parse to itself, so that ``sbl fmt`` cannot fail on it either) or an
``SblError`` whose diagnostics are well formed and in words.
"""

from __future__ import annotations

import re
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from sbl_lang import SblError, dumps, loads
from sbl_lang.terms import Document

from .test_roundtrip import SPEC_2

ROOT = Path(__file__).resolve().parents[2]

#: the characters of the language, and some that are not
LANGUAGE_CHARS = list('()->&|!%~#.,:={}"<>xy0123456789 \n\t_.+-eE') + list("abrulescenF")
OTHER_CHARS = list("∧∨¬→;\\\r\x00\x0b\u00a0é'`@$^*[]?/")

#: the words and pieces of the language
TOKENS = (
    "rule", "scene", "advice", "plan", "exploration", "experiment", "example", "goal",
    "at", "step", "trial", "transition", "active", "rejected", "trace", "abstract",
    "never", "rarely", "sometimes", "successes", "failures", "model", "tolerance",
    "world", "F1", "F1.1.2", "F3.1.X", "red", "white", "red.size", "forward", "s3b",
    "(white, %, 0)", "(red, <, 2500)", "(white, <)", "(red, y>)", "(red, x%, 0)",
    "->", "-> forward ->", "&", "|", "!", "(", ")", "{", "}", ",", ":", ".", "=",
    "%", "~", "<", "<=", "x<", "y>=", "=>", "==", "x>>", "0", "2500", "-1", "1e999",
    "0.5", '"text"', '"open', "# comment", "\n% comment\n", "\n", " ",
    "9" * 5000, "!" * 300, "(" * 300,
)  # fmt: skip

#: lark terminal names, which must never reach a user
TERMINAL_NAME = re.compile(
    r"\b(?:[A-Z]+_[A-Z_]*|__ANON_\d+|NAME|OP|NUMBER|STRING|ATOM|LPAR|RPAR|COMMA|COLON|DOT)\b|\$END"
)


def _corpus() -> list[str]:
    files = sorted((ROOT / "examples").glob("**/*.sbl"))
    texts = [p.read_text(encoding="utf-8") for p in files]
    return texts + [SPEC_2]


CORPUS = _corpus()


def _without_quotes(message: str) -> str:
    """A message without the user's text it quotes (that may be anything)."""
    return re.sub(r"'[^']*'", "''", message)


def check_no_traceback(text: str) -> None:
    try:
        doc = loads(text, source="fuzz.sbl")
    except SblError as e:
        assert e.diagnostics
        for d in e.diagnostics:
            assert d.source == "fuzz.sbl"
            assert d.line >= 1 and d.column >= 1
            assert d.message and "\n" not in d.message
            assert not TERMINAL_NAME.search(_without_quotes(d.message)), d.message
            assert d.format().startswith(f"fuzz.sbl:{d.line}:{d.column}: error: ")
        e.format_all()
        return
    assert isinstance(doc, Document)
    text2 = dumps(doc)
    assert loads(text2) == doc, text2
    assert dumps(loads(text2)) == text2


@settings(max_examples=300)
@given(st.text(alphabet=st.sampled_from(LANGUAGE_CHARS + OTHER_CHARS), max_size=120))
def test_random_text_in_the_alphabet_of_the_language(text: str) -> None:
    check_no_traceback(text)


@settings(max_examples=150)
@given(st.text(max_size=80))
def test_random_unicode_text(text: str) -> None:
    check_no_traceback(text)


@settings(max_examples=300)
@given(st.lists(st.sampled_from(TOKENS), max_size=30).map(" ".join))
def test_soups_of_the_languages_tokens(text: str) -> None:
    check_no_traceback(text)


_PIECES = re.compile(r"\([^()\n]*\)|->|[A-Za-z_][A-Za-z0-9_.]*|\S|\s+")


def mutate(draw: st.DrawFn, text: str, tokens: tuple[str, ...] = TOKENS) -> str:
    """``text`` with a few characters or tokens deleted, inserted, swapped or duplicated
    (tests/fuzz mutates the other readers' texts with it too)."""
    for _ in range(draw(st.integers(min_value=1, max_value=4))):
        by_token = draw(st.booleans())
        units = _PIECES.findall(text) if by_token else list(text)
        if not units:
            break
        i = draw(st.integers(min_value=0, max_value=len(units) - 1))
        op = draw(st.sampled_from(["delete", "insert", "swap", "duplicate"]))
        if op == "delete":
            del units[i]
        elif op == "insert":
            units.insert(i, draw(st.sampled_from(tokens if by_token else LANGUAGE_CHARS + OTHER_CHARS)))
        elif op == "swap":
            j = draw(st.integers(min_value=0, max_value=len(units) - 1))
            units[i], units[j] = units[j], units[i]
        else:
            units.insert(i, units[i])
        text = "".join(units)
    return text


@st.composite
def mutated_files(draw: st.DrawFn) -> str:
    """An example file with a few characters or tokens deleted, inserted, swapped or duplicated."""
    return mutate(draw, draw(st.sampled_from(CORPUS)))


@settings(max_examples=250)
@given(mutated_files())
def test_mutated_example_files(text: str) -> None:
    check_no_traceback(text)


def test_the_corpus_holds_the_example_files() -> None:
    assert len(CORPUS) >= 3  # examples/paper/rules.sbl, scenes.sbl and SPEC §2


def test_inputs_that_once_crashed() -> None:
    """Each of these ended in a Python exception before it was fixed."""
    for text in (
        "model: x " + "9" * 5000 + ".",  # int() refuses more than 4300 digits
        "rule F: (a, <, 1e999) -> f -> (a, <).",  # inf parsed, then unprintable
        "scene s: red(size=1e999).",
        "model: v (1, 1e400).",
        "rule F: " + "!" * 5000 + "(a, %, 0) -> f -> (a, <).",  # RecursionError
        "rule F: " + "(a, %, 0) & (" * 400 + "(a, %, 0)" + ")" * 400 + " -> f -> (a, <).",
        "rule F: (a, x%, 0) -> f -> (a, <).",  # the fast path accepted 'x%'
        "\x0b",
    ):
        try:
            loads(text)
        except SblError:
            continue
        raise AssertionError(f"accepted: {text[:60]!r}")
