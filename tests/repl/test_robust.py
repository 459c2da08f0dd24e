"""No input gives a traceback (house rule; issue 6, item 5): lines of commands and language
pieces in any order, and any text, end in results or one located error, and the session goes on.
"""

from __future__ import annotations

import re

from hypothesis import given, settings
from hypothesis import strategies as st

from engine import Learner

from .helpers import WALKTHROUGH, run

#: the walkthrough up to Fig. 4 (steps 1-3): rules of every kind but cheap to rebuild
SMALL = run(WALKTHROUGH.read_text().split("% Fig. 5")[0]).session.learner.dumps()

COMMANDS = [":rules", ":show", ":explain", ":why", ":predict", ":relevance", ":goals", ":plan",
            ":graph", ":help", ":load", ":step", ":run", ":fault", ":quit", ":", ":nope", ":scene"]
PIECES = ["F1", "F1.1.1", "F3.1.X", "f1", "forward", "left", "s3b", "s4a", "{red(size=1)}",
          "{white, red(size=2500)}", "{", "}", "{}", "action=", "action=forward", "status=trace",
          "feature=white.size", "status=x", "=", "(", ")", "rule", "scene", "goal", "advice",
          "never", "example", "plan", ":", "->", "%", "~", "<", ".", ",", "&", "|", "!",
          "(white, %, 0)", "(red, <)", "(red, <, 2500)", "x1:", '"', "#", "1e999", "-1", "0",
          "from", "--out", "g1", "red(size=3000)", "tolerance:", "size", "50"]

line = st.one_of(
    st.builds(lambda c, ws: " ".join([c] + ws), st.sampled_from(COMMANDS),
              st.lists(st.sampled_from(PIECES), max_size=4)),
    st.lists(st.sampled_from(PIECES), min_size=1, max_size=10).map(" ".join),
    st.text(max_size=30),
)


@settings(max_examples=120)
@given(st.lists(line, min_size=1, max_size=6))
def test_any_lines_give_results_or_located_errors(lines: list[str]) -> None:
    learner = Learner.loads(SMALL)
    text = "\n".join(ln.replace("\r", " ").replace("\n", " ") for ln in lines)
    t = run(text + "\n:rules status=abstract", learner)
    assert "internal error" not in t.err, t.err
    assert "Traceback" not in t.err + t.out
    for err in re.findall(r"^\S.*error: .*$", t.err, re.MULTILINE):
        assert re.match(r"^[^:\s]+(:\d+){2}: error: \S", err), err  # FILE:LINE:COL: error: ...
    if not t.session.quit:  # the session went on: the last command ran
        assert t.out.rstrip().endswith("abstract") or t.session.learner is not learner


def test_a_statement_the_parser_fails_on_is_one_message(monkeypatch) -> None:
    """issue 37 D2: statements were parsed outside the error guard, so an exception of the
    parser other than SblError (an OverflowError on a 401-digit probability) ended the REPL."""
    import sbl_lang

    def broken(text, source=None):
        raise OverflowError("int too large to convert to float")

    monkeypatch.setattr(sbl_lang, "loads", broken)
    t = run("rule F9: (a, %, 0) -> f -> (a, <).\n:help")
    assert t.failures == 1 and "internal error (OverflowError" in t.err, t.err
    assert ":rules" in t.out  # the session went on to the next line
    assert t.session.pending == []


def test_a_huge_probability_is_a_located_error_and_the_session_goes_on() -> None:
    t = run("transition a -> f -> b 1" + "0" * 400 + ".\n:help")
    assert t.failures == 1 and "<repl>:1:24: error: the number 1000" in t.err, t.err
    assert ":rules" in t.out
