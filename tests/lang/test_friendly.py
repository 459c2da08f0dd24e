"""Friendly errors (issue 2, item 8): typical mistakes, where they are reported and in what words.

Each case is a mistake a person makes, the line and column the caret must be
on (the offending thing; for a missing '.', just after the statement's last
token), and the words the message must contain: what a person should be told.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import pytest

from sbl_lang import SblError, loads
from sbl_lang.friendly import MISTAKES, example_failures


@dataclass(frozen=True)
class Case:
    id: str
    text: str
    line: int
    column: int
    words: tuple[str, ...]


def case(id: str, text: str, line: int, column: int, *words: str) -> Case:
    return Case(id, text, line, column, words)


RULE = "rule F1: (white, %, 0) -> forward -> (white, <)"  # 47 characters

CASES = (
    # ---- statements that do not end, or do not start
    case("missing '.' before the next rule", RULE + "\nrule F2: (white, %, 0) -> forward -> (white, y>).\n", 1, 48, "missing '.'", "end of the rule"),
    case("missing '.' at the end of the file", RULE, 1, 48, "missing '.'", "rule"),
    case("missing '.' before a comment", RULE + "   # created by F1\n\nscene s3b: red.\n", 1, 48, "missing '.'"),
    case("missing '.' after a scene", "scene s3b: red(size=1000, x=80, y=30)\nscene s3c: red(size=1400).\n", 1, 38, "missing '.'", "scene"),
    case("missing '.' after a plan", "plan to_red: s3b -> forward -> (red, >)\n", 1, 40, "missing '.'", "plan"),
    case("missing '.' after a goal", "goal g1: red(size=3000) successes 3 failures 1\n", 1, 47, "missing '.'", "goal"),
    case("missing '.' after a record", "tolerance: size 50\ntolerance: x 2.\n", 1, 19, "missing '.'", "'tolerance'"),
    case("missing '.' after an event", "at step 300: flip camera\n", 1, 25, "missing '.'", "event"),
    case("';' instead of '.'", RULE + ";\n", 1, 48, "ends with '.'", "not ';'"),
    case("a rule without 'rule'", "F1: (white, %, 0) -> forward -> (white, <).\n", 1, 1, "starts with 'rule'", "rule F1:"),
    case("a statement that starts with an atom", "(white, %, 0) -> forward -> (white, <).\n", 1, 1, "statement starts with a keyword", "rule"),
    case("unknown statement keyword", "frobnicate F1: (white, %, 0) -> forward -> (white, <).\n", 1, 1, "unknown statement 'frobnicate'"),
    case("'rule' misspelt", "ruel F1: (white, %, 0) -> forward -> (white, <).\n", 1, 1, "unknown statement 'ruel'", "did you mean 'rule'"),
    case("'scene' misspelt", "scen s3b: red(size=1000).\n", 1, 1, "unknown statement 'scen'", "did you mean 'scene'"),
    case("record keyword misspelt", "tolerence: size 50.\n", 1, 1, "'tolerence'", "did you mean 'tolerance'"),
    # ---- rules
    case("status word misspelt", "rejeted rule F5.1.1: (white, %, 0) -> right -> (white, y<).\n", 1, 1, "unknown status word 'rejeted'", "did you mean 'rejected'"),
    case("status word without 'rule'", "rejected F5.1.1: (white, %, 0) -> right -> (white, y<).\n", 1, 10, "expected 'rule'", "'rejected'"),
    case("rule name missing", "rule : (white, %, 0) -> forward -> (white, <).\n", 1, 6, "expected a rule name", "'rule'"),
    case("':' missing after the rule name", "rule F1 (white, %, 0) -> forward -> (white, <).\n", 1, 9, "expected ':'", "rule name"),
    case("condition missing", "rule F1: -> forward -> (white, <).\n", 1, 10, "expected a condition"),
    case("'->' missing before the action", "rule F1: (white, %, 0) forward -> (white, <).\n", 1, 24, "expected '->'", "condition", "action"),
    case("action missing", "rule F1: (white, %, 0) -> -> (white, <).\n", 1, 27, "expected an action name after '->'"),
    case("'->' missing after the action", "rule F1: (white, %, 0) -> forward (white, <).\n", 1, 35, "expected '->'", "prediction"),
    case("prediction missing", "rule F1: (white, %, 0) -> forward -> .\n", 1, 38, "expected a prediction"),
    case("arrows typed '=>'", "rule F1: (white, %, 0) => forward => (white, <).\n", 1, 24, "'=>' is not an arrow", "'->'"),
    case("dotted action", "rule F1: (white, %, 0) -> turn.left -> (white, <).\n", 1, 27, "action name 'turn.left'", "'.'"),
    case("duplicate rule name", RULE + ".\nrule F1: (red, %, 0) -> forward -> (red, >).\n", 2, 1, "duplicate rule name 'F1'", "line 1"),
    # ---- connectives and parentheses
    case("'&&'", "rule F1: (white, %, 0) && (red, <, 2500) -> forward -> (white, <).\n", 1, 25, "'&&'", "'&'"),
    case("'||'", "rule F1: (white, %, 0) -> forward -> (white, <) || (red, >).\n", 1, 50, "'||'", "'|'"),
    case("'and' for '&'", "rule F1: (white, %, 0) and (red, <, 2500) -> forward -> (white, <).\n", 1, 24, "'and' is not a connective", "'&'"),
    case("'not' for '!'", "rule F1: not (red, <, 2500) -> forward -> (white, <).\n", 1, 10, "'not' is not a connective", "'!'"),
    case("'~' as negation", "rule F1.1.2: (white, %, 0) & ~(red, <, 2500) -> forward -> (red, >).\n", 1, 30, "'~' is the absence operator", "negation is written '!'"),
    case("clause missing after '&'", "rule F1: (white, %, 0) & -> forward -> (white, <).\n", 1, 26, "expected an atom", "after '&'"),
    case("connective missing between atoms", "rule F1: (white, %, 0) (red, <, 2500) -> forward -> (white, <).\n", 1, 24, "expected '&' or '|'"),
    case("')' missing", "rule F1.1.2: (white, %, 0) & !((red, <, 2500) -> forward -> !(white, <) & (red, >).\n", 1, 47, "unbalanced parentheses", "')' is missing", "column 31"),
    case("')' missing in the prediction", "rule F1: (white, %, 0) -> forward -> ((white, <) | (red, >).\n", 1, 60, "')' is missing", "column 38"),
    case("')' without '('", "rule F1: (white, %, 0)) -> forward -> (white, <).\n", 1, 23, "unbalanced parentheses", "')' has no '('"),
    case("the paper's '∧'", "rule F1.1.1: (white, %, 0) ∧ (red, <, 2500) -> forward -> (white, <).\n", 1, 28, "'∧'", "'&'"),
    case("the paper's '¬'", "rule F1.1.2: (white, %, 0) & ¬(red, <, 2500) -> forward -> (red, >).\n", 1, 30, "'¬'", "'!'"),
    case("an invisible character", "rule F1: (white, %, 0)\x0b -> forward -> (white, <).\n", 1, 23, "invisible character U+000B"),
    # ---- atoms
    case("feature missing", "rule F1: (, %, 0) -> forward -> (white, <).\n", 1, 11, "expected a feature name"),
    case("',' missing after the feature", "rule F1: (white %, 0) -> forward -> (white, <).\n", 1, 17, "expected ','", "after the feature"),
    case("operator missing", "rule F1: (red, 2500) -> forward -> (red, >).\n", 1, 16, "expected an operator"),
    case("',' missing before the value", "rule F1: (red, < 2500) -> forward -> (red, >).\n", 1, 18, "expected ','", "after the operator"),
    case("value missing after '<'", "rule F1: (red, <, ) -> forward -> (red, >).\n", 1, 19, "expected a number", "value"),
    case("')' missing after the value", "rule F1: (red, <, 2500 -> forward -> (red, >).\n", 1, 24, "expected ')'", "atom"),
    case("unknown operator '=>'", "rule F1: (red, =>, 2500) -> forward -> (red, >).\n", 1, 16, "unknown operator '=>'", "did you mean '>='"),
    case("unknown operator 'x>>'", "rule F1: (red, x>>, 45) -> forward -> (red, y>).\n", 1, 16, "unknown operator 'x>>'", "did you mean 'x>'"),
    case("unknown operator '=='", "rule F1: (red, ==, 2500) -> forward -> (red, >).\n", 1, 16, "unknown operator '=='", "did you mean '='"),
    case("unknown operator '!='", "rule F1: (red, !=, 2500) -> forward -> (red, >).\n", 1, 16, "'!='", "!(red, =, 2500)"),
    case("condition atom without a value", "rule F1: (red, <) -> forward -> (red, >).\n", 1, 10, "condition atom needs a value", "(red, <, VALUE)"),
    case("prediction atom with a value", "rule F1: (white, %, 0) -> forward -> (white, <, 2000).\n", 1, 38, "prediction atom takes no value", "(white, <)"),
    case("'%' with a location prefix", "rule F1: (white, x%, 0) -> forward -> (white, <).\n", 1, 18, "'%' takes no location prefix"),
    case("'~' with a location prefix", "rule F1: (white, %, 0) -> forward -> (white, y~).\n", 1, 46, "'~' takes no location prefix"),
    case("presence of an attribute", "rule F1: (red.size, %, 0) -> forward -> (red, >).\n", 1, 11, "presence is about an object", "(red, %, 0)"),
    case("location of an attribute", "rule F1: (red.size, y<, 45) -> forward -> (red, >).\n", 1, 11, "'y<' reads the y location", "(red, y<, ...)"),
    case("a number beyond floats", "rule F1: (red, <, 1e999) -> forward -> (red, >).\n", 1, 19, "1e999", "too large"),
    # ---- scenes
    case("scene name missing", "scene : red(size=1000).\n", 1, 7, "expected a scene name"),
    case("':' missing after the scene name", "scene s3b red(size=1000).\n", 1, 11, "expected ':'", "scene name"),
    case("object missing", "scene s3b: (size=1000).\n", 1, 12, "expected an object"),
    case("',' missing between objects", "scene s3b: red(size=1000) white(size=6000).\n", 1, 27, "expected ','", "objects of the scene"),
    case("attribute missing", "scene s3b: red(1000).\n", 1, 16, "expected an attribute", "size=1000"),
    case("attribute without '='", "scene s3b: red(size 1000).\n", 1, 21, "expected '='", "size=1000"),
    case("attribute value missing", "scene s3b: red(size=).\n", 1, 21, "expected a number after '='"),
    case("',' missing between attributes", "scene s3b: red(size=1000 x=80).\n", 1, 26, "expected ','", "between attributes"),
    case("duplicate object in a scene", "scene s3b: red(size=1000), red(size=1400).\n", 1, 28, "object 'red' appears twice"),
    case("duplicate attribute", "scene s3b: red(size=1000, size=1400).\n", 1, 27, "attribute 'size' is given twice"),
    # ---- goals
    case("goal name missing", "goal : red(size=3000).\n", 1, 6, "expected a goal name"),
    case("':' missing after the goal name", "goal g1 red(size=3000).\n", 1, 9, "expected ':'", "goal name"),
    case("goal count missing", "goal g1: red(size=3000) successes failures 1.\n", 1, 35, "expected a whole number after 'successes'"),
    case("failures count missing", "goal g1: red(size=3000) successes 3 failures .\n", 1, 46, "expected a whole number after 'failures'"),
    case("negative goal count", "goal g1: red(size=3000) successes -1 failures 0.\n", 1, 35, "successes", "whole number"),
    case("fractional goal count", "goal g1: red(size=3000) successes 3 failures 0.5.\n", 1, 46, "failures", "whole number"),
    case("counts twice", "goal g1: red(size=3000) successes 3 successes 4.\n", 1, 37, "expected 'failures N' or '.'"),
    # ---- advice and sequences
    case("advice weight missing", "advice cliff: (cliff, %, 0) -> forward -> (destruction, %).\n", 1, 8, "advice weight", "never, rarely or sometimes"),
    case("advice weight unknown", "advice always cliff: (cliff, %, 0) -> forward -> (destruction, %).\n", 1, 8, "'always' is not an advice weight", "never, rarely or sometimes"),
    case("advice name missing", "advice never : (cliff, %, 0) -> forward -> (destruction, %).\n", 1, 14, "expected the advice's name"),
    case("plan name missing", "plan : s3b -> forward -> (red, >).\n", 1, 6, "expected the plan's name"),
    case("':' missing after the plan's name", "plan to_red s3b -> forward -> (red, >).\n", 1, 13, "expected ':'", "plan's name"),
    case("sequence start missing", "plan to_red: -> forward -> (red, >).\n", 1, 14, "expected a start"),
    case("'->' missing after the start", "example fig3: s3b forward -> s3c.\n", 1, 19, "expected '->'", "after the start of the example"),
    case("'->' missing after a step's action", "example fig3: s3b -> forward s3c.\n", 1, 30, "expected '->'", "after the action"),
    case("expectation missing", "plan to_red: s3b -> forward -> .\n", 1, 32, "a prediction, a scene name or {objects}"),
    case("'->' missing between steps", "plan to_red: s3b -> forward -> (red, >) forward -> (white, ~).\n", 1, 41, "expected '->' between two steps", "plan"),
    case("two scenes in a row", "example fig3: s3b -> forward -> s3c s4a.\n", 1, 37, "expected '->' and the next action", "'.'"),
    case("inline scene not closed", "example fig3: {red(size=1000) -> forward -> s3c.\n", 1, 31, "'}'", "inline scene"),
    # ---- events and transitions
    case("event without a step number", "at step: flip camera.\n", 1, 8, "step or trial number"),
    case("event with an unknown clock", "at stpe 300: flip camera.\n", 1, 4, "'at step N' or 'at trial N'"),
    case("event without a clock", "at 300: flip camera.\n", 1, 4, "expected 'step' or 'trial'"),
    case("':' missing after the step number", "at step 300 flip camera.\n", 1, 13, "expected ':'", "step or trial number"),
    case("event with nothing happening", "at step 300: .\n", 1, 14, "expected what happens"),
    case("transition without a source", "transition -> forward -> s4b.\n", 1, 12, "expected a state name"),
    case("transition without '->'", "transition s4a forward -> s4b.\n", 1, 16, "expected '->'", "state"),
    case("transition without target", "transition s4a -> forward -> .\n", 1, 30, "expected a target state"),
    case("transition without the second '->'", "transition s4a -> forward s4b.\n", 1, 27, "expected '->'", "target state"),
    case("transition outcomes without ','", "transition s4a -> forward -> s4b 0.9 s4c 0.1.\n", 1, 38, "expected ','", "outcomes"),
    case("transition probability above 1", "transition s4a -> forward -> s4b 1.5.\n", 1, 34, "probability", "between 0 and 1"),
    # ---- records
    case("record without ':'", "tolerance size 50.\n", 1, 16, "expected ':'"),
    case("record field missing", "tolerance: size 50, .\n", 1, 21, "expected a field name"),
    case("record fields without ','", "tolerance: size 50 : x 2.\n", 1, 20, "expected ','", "between fields"),
    case("unterminated string", 'world maze: title "Water maze, size (48, 48).\n', 1, 19, "unterminated string", "'\"'"),
)  # fmt: skip


def _first_diagnostic(text: str):
    with pytest.raises(SblError) as info:
        loads(text, source="mistake.sbl")
    return info.value.diagnostics[0]


@pytest.mark.parametrize("c", CASES, ids=[c.id for c in CASES])
def test_each_typical_mistake_gets_its_message_at_its_place(c: Case) -> None:
    d = _first_diagnostic(c.text)
    assert (d.line, d.column) == (c.line, c.column), d.format()
    for w in c.words:
        assert w in d.message, d.format()
    lines = d.format().split("\n")
    assert lines[0] == f"mistake.sbl:{c.line}:{c.column}: error: {d.message}"
    assert lines[1] == "    " + c.text.split("\n")[c.line - 1].replace("\x0b", "?")
    assert lines[2] == "    " + " " * (c.column - 1) + "^"


def test_there_are_at_least_thirty_typical_mistakes() -> None:
    assert len(CASES) >= 30
    assert len({c.id for c in CASES}) == len(CASES)


def _messages_of_cases() -> list[str]:
    return [_first_diagnostic(c.text).message for c in CASES]


def test_every_entry_of_the_mistakes_table_is_exercised_by_a_case() -> None:
    messages = _messages_of_cases()
    unexercised = [m.message for m in MISTAKES if not any(m.matches(msg) for msg in messages)]
    assert not unexercised


def test_every_example_of_the_table_fails_and_gets_its_own_message() -> None:
    """The table is consistent: its examples do not parse and are matched back to their entry."""
    failures = example_failures()
    for m in MISTAKES:
        for ex in m.examples:
            assert failures[ex] is not None, f"example parses: {ex!r}"
            d = _first_diagnostic(ex)
            assert m.matches(d.message), (ex, d.message, m.message)


TERMINAL_NAME = re.compile(
    r"\b(?:[A-Z]+_[A-Z_]+|__ANON_\d+|NAME|OP|NUMBER|STRING|ATOM|LPAR|RPAR|COMMA|COLON|DOT|LBRACE|RBRACE|VBAR|BANG|AMPERSAND|EQUAL)\b|\$END"
)


def test_no_message_shows_a_lark_terminal_name() -> None:
    messages = _messages_of_cases() + [
        _first_diagnostic(ex).message for m in MISTAKES for ex in m.examples
    ]
    fallback = [  # not in the table: the expected terminals in words
        "model: x (1, a).",
        "model: x (1, 2.",
        "at step 3: x (a, <) (.",
        "transition a -> f -> b, .",
        "example e: s -> f -> {a, }.",
        "world w: size (48, 48, ).",
    ]
    for text in fallback:
        msg = _first_diagnostic(text).message
        assert msg.startswith("expected ") and ", found " in msg, msg
        messages.append(msg)
    for msg in messages:
        assert not TERMINAL_NAME.search(msg), msg


def test_a_long_line_is_shown_around_the_caret() -> None:
    text = "rule F1: " + " & ".join(["(white, %, 0)"] * 40) + " forward -> (white, <).\n"
    d = _first_diagnostic(text)
    _, shown, caret = d.format().split("\n")
    assert len(shown) < 120 and shown.lstrip().startswith("...")
    assert shown[caret.index("^") :].startswith("forward")
