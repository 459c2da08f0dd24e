"""Semantic errors, and files with many errors (issue 2, items 8 and 9).

Semantic errors are reported like syntax errors (``FILE:LINE:COL: error: ...``,
the line, a caret); a file with several errors reports every one, in order,
including those after a statement that does not parse.
"""

from __future__ import annotations

import pytest

from sbl_lang import SblError, SblSyntaxError, loads
from sbl_lang.parser import MAX_DEPTH, MAX_ERRORS


def errors_of(text: str) -> list[tuple[int, int, str]]:
    with pytest.raises(SblSyntaxError) as info:
        loads(text, source="f.sbl")
    return [(d.line, d.column, d.message) for d in info.value.diagnostics]


def test_semantic_errors_are_located_and_formatted_like_syntax_errors() -> None:
    with pytest.raises(SblError) as info:
        loads("rule F1: (white, %, 0) -> forward -> (white, <, 2000).\n", source="rules.sbl")
    assert str(info.value) == (
        "rules.sbl:1:38: error: a prediction atom takes no value: write (white, <), not (white, <, 2000)\n"
        "    rule F1: (white, %, 0) -> forward -> (white, <, 2000).\n"
        "                                         ^"
    )


MANY = """\
% a file with one mistake of each sort, every one of which must be reported
rule F1: (white, %, 0) -> forward -> (white, <).
rule F2: (white, %, 0) -> forward -> (white, y>)
rule F3: (red, <) -> forward -> (red, >, 3).
rule F1: (red, %, 0) -> forward -> (red, y>).
scene s3b: red(size=1000), red(size=1400).
scene s3b: white.
rule F4: (red, x%, 0) => forward -> (red, >).
goal g1: red(size=3000) successes -1.
tolerence: size 50.
advice never F3: (cliff, %, 0) -> forward -> (destruction, %).
rule F5: (red, %, 0) -> forward -> (red, >)
"""


def test_every_error_of_a_file_is_reported_in_order() -> None:
    found = errors_of(MANY)
    assert [(line, col) for line, col, _ in found] == [
        (3, 49),
        (4, 10),
        (4, 33),
        (5, 1),
        (6, 28),
        (7, 1),
        (8, 23),
        (9, 35),
        (10, 1),
        (11, 1),
        (12, 44),
    ]
    words = ["missing '.'", "needs a value", "takes no value", "duplicate rule name 'F1'",
             "appears twice", "duplicate scene name 's3b'", "'=>' is not an arrow",
             "whole number", "unknown statement 'tolerence'", "duplicate rule name 'F3'",
             "missing '.'"]  # fmt: skip
    for (_, _, message), w in zip(found, words):
        assert w in message


def test_statements_after_a_broken_one_are_still_checked() -> None:
    text = "rule F1: (a, %, 0) -> f\nrule F2: (a, <) -> f -> (a, <).\nrule F3: (a, %, 0) -> f -> (a, <, 1).\n"
    assert [(line, col) for line, col, _ in errors_of(text)] == [(1, 24), (2, 10), (3, 28)]


def test_a_broken_record_does_not_hide_the_next_statement() -> None:
    text = "model: step 3\nrule F1: (a, <) -> f -> (a, <).\n"
    found = errors_of(text)
    assert [(line, col) for line, col, _ in found] == [(1, 14), (2, 10)]
    assert "missing '.'" in found[0][2]


def test_duplicate_names_are_per_kind() -> None:
    ok = "rule s: (a, %, 0) -> f -> (a, <).\nscene s: a.\ngoal s: a.\nplan s: s -> f -> (a, <).\n"
    assert len(loads(ok)) == 4
    assert "duplicate goal name 'g'" in errors_of("goal g: a.\ngoal g: b.\n")[0][2]
    assert (
        "duplicate sequence name 'p'"
        in errors_of("plan p: s -> f -> t.\nexample p: s -> f -> t.\n")[0][2]
    )
    # rule-shaped advice is a rule: its name may not clash with a rule's
    assert (
        "duplicate rule name 'c'"
        in errors_of(
            "rule c: (a, %, 0) -> f -> (a, <).\nadvice never c: (a, %, 0) -> f -> (b, %).\n"
        )[0][2]
    )


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("plan p: (a, <) -> f -> (a, <).", "condition atom needs a value"),
        ("example e: s -> f -> (a, <, 1).", "prediction atom takes no value"),
        ("advice never c: (a, %, 0) -> f -> (b, %, 1).", "prediction atom takes no value"),
        ("scene s.t: a.", "scene name 's.t' cannot contain '.'"),
        ("scene s: red.x(size=1).", "object name 'red.x'"),
        ("transition a -> f -> b 0.7, c 0.6.", "add up to 1.3"),
        ("model: x " + "7" * 5000 + ".", "too many digits"),
        # issue 37 D1: an integer beyond a float's range, where a float is wanted or not
        ("transition a -> f -> b 1" + "0" * 400 + ".", "is too large"),
        ("scene s: red(size=-1" + "0" * 400 + ").", "is too large"),
        ("rule R: (a, <, 1" + "0" * 400 + ") -> f -> (a, <).", "is too large"),
        ("at step 2.5: flip camera.", "whole number"),
        ("rule R: (a.b.c, <, 1) -> f -> (a, <).", "more than one '.'"),
        (
            "rule R: " + "!" * (MAX_DEPTH + 1) + "(a, %, 0) -> f -> (a, <).",
            f"nested more than {MAX_DEPTH} deep",
        ),
    ],
)
def test_semantic_rules_of_the_language(text: str, words: str) -> None:
    found = errors_of(text)
    assert any(words in m for _, _, m in found), found


def test_nesting_up_to_the_limit_is_fine() -> None:
    rule = loads("rule R: " + "!" * (MAX_DEPTH - 1) + "(a, %, 0) -> f -> (a, <).").rules[0]
    depth = 0
    c = rule.condition
    while not hasattr(c, "obj"):
        c, depth = c.arg, depth + 1
    assert depth == MAX_DEPTH - 1


def test_too_many_errors_stop_with_a_note() -> None:
    text = "".join(f"rule F{i}: (a, %, 0) => f -> (a, <).\n" for i in range(MAX_ERRORS + 10))
    found = errors_of(text)
    assert len(found) == MAX_ERRORS + 1
    assert found[-1][2].startswith(f"stopped after {MAX_ERRORS} syntax errors")


def test_line_numbers_count_newlines_only() -> None:
    """A form feed or a carriage return inside a line does not shift the line shown."""
    text = "rule F1: (a, %, 0) -> f -> (a, <).\x0c\r\nrule F2: (a, %, 0) => f -> (a, <).\n"
    ((line, col, _),) = errors_of(text)
    with pytest.raises(SblError) as info:
        loads(text)
    assert (line, col) == (2, 20)
    assert info.value.first.text_line.startswith("rule F2")


@pytest.mark.parametrize(
    "text",
    [
        "scene s: red(size=\u0663).",  # ARABIC-INDIC DIGIT THREE
        "rule R: (a, <, \u0663) -> f -> (a, <).",
        "rule R: (a, <, 1\uff10) -> f -> (a, <).",  # FULLWIDTH DIGIT ZERO
        "transition a -> f -> b 0.\u0665.",
    ],
)
def test_only_ascii_digits_make_numbers(text: str) -> None:
    """issue 37: Python's int() and the regex \\d read any Unicode digit; the language does not."""
    found = errors_of(text)
    assert found and all(line == 1 for line, _, _ in found), found


def test_the_largest_float_is_still_a_number() -> None:
    big = int(1.7976931348623157e308)
    assert loads(f"scene s: red(size={big}).").scenes["s"].percepts[0].attrs == (("size", big),)
