"""Error recovery is linear in the input (issue 37, D9).

Recovery looks for the '.'s that end statements; it used to ask of each '.' whether it
was in a comment by reading its line again, so a comment line full of '.'s cost the
square of its length (160 KB: 2.1 s, 1 MB: over 120 s). ``benchmarks/parse_scaling.py``
prints the time per KB from 1 KB to 1 MB; this is its fast check.
"""

from __future__ import annotations

import time

import pytest

from sbl_lang import SblSyntaxError, loads
from sbl_lang.recovery import statement_end, statement_start

BROKEN = "rule X: (a, %, 0) -> f (a, <).\n"


def pathological(size: int) -> str:
    """A '%' comment of '.'s, a broken rule, a rule with a '#' comment of '. ' after it, a
    second broken rule: recovery scans back over the first comment and on over the second."""
    half = size // 2
    return ("% " + "." * half + "\n" + BROKEN
            + "rule F0: (a, %, 0) -> f -> (a, <). # " + ". " * (half // 2) + "\n" + BROKEN)


def seconds(text: str, repeat: int = 5) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.process_time()  # the CPU this process spent: a loaded machine slows the
        with pytest.raises(SblSyntaxError) as e:  # clock, not the work
            loads(text, "p.sbl")
        best = min(best, time.process_time() - t0)
    assert [(d.line, d.column) for d in e.value.diagnostics] == [(2, 24), (4, 24)]
    return best


def test_recovery_over_comments_full_of_dots_is_linear() -> None:
    loads("scene warm: up.")  # the parser is built outside the timing
    # The growth, not the speed (benchmarks/parse_scaling.py prints that): 4x the text costs
    # about 4x the work when linear, 16x when quadratic (before the fix, 320 KB took ~10 s).
    small, large = seconds(pathological(80 * 1024)), seconds(pathological(320 * 1024))
    assert large / small < 8, (small, large)


@pytest.mark.parametrize("work, pos, start, end", [
    ("a. b. c.", 4, 2, 5),
    ("a. % x.\nb.", 9, 7, 10),  # a "%" not first on its line is an operator
    ("% a. b.\nc.", 9, 0, 10),
    ("a. # b. c.\nd.", 12, 2, 13),
    ("a.b c.", 5, 0, 6),  # a '.' inside a name ends nothing
    ("a. b # c.\n", 4, 2, None),
])
def test_statement_boundaries_skip_comments(
    work: str, pos: int, start: int, end: int | None
) -> None:
    assert statement_start(work, pos) == start
    assert statement_end(work, pos) == end
