"""docs/language.md: every ``sbl`` example parses, the Python example runs (issue 2, item 10).

The reference promises one runnable example per statement; the tests also
check that the examples, taken together, show every statement, status, weight,
sequence kind and operator, so a section cannot silently lose its example.
"""

from __future__ import annotations

import doctest
import re
from pathlib import Path

import pytest

from sbl_lang import loads
from sbl_lang import terms as T

DOC = Path(__file__).resolve().parents[2] / "docs" / "language.md"
BLOCKS = re.findall(
    r"^```sbl\n(.*?)^```", DOC.read_text(encoding="utf-8"), re.MULTILINE | re.DOTALL
)


def test_the_reference_has_sbl_examples() -> None:
    assert len(BLOCKS) >= 12


@pytest.mark.parametrize("block", BLOCKS, ids=[f"block{i + 1}" for i in range(len(BLOCKS))])
def test_every_sbl_example_parses(block: str) -> None:
    assert len(loads(block, source="docs/language.md")) > 0


def test_the_examples_show_every_statement_and_word_of_the_language() -> None:
    statements = [s for b in BLOCKS for s in loads(b)]
    kinds = {type(s) for s in statements}
    assert {T.Scene, T.Rule, T.Sequence, T.Goal, T.Event, T.Transition, T.Record} <= kinds
    rules = [s for s in statements if isinstance(s, T.Rule)]
    assert {r.status for r in rules} == set(T.STATUSES)
    seqs = [s for s in statements if isinstance(s, T.Sequence)]
    assert {s.kind for s in seqs} == set(T.SEQUENCE_KINDS)
    assert {s.weight for s in seqs if s.kind == "advice"} == set(T.WEIGHTS)
    assert any(isinstance(st.expect, T.Scene) for s in seqs for st in s.steps)  # inline scenes
    ops = {a.op for r in rules for c in (r.condition, r.prediction) for a in T.atoms_of(c)}
    missing = set(T.OPERATORS) - ops - {"x<=", "x=", "x>=", "y<=", "y=", "y>="}
    assert not missing  # each base operator and each location axis appear
    assert {s.clock for s in statements if isinstance(s, T.Event)} == set(T.EVENT_CLOCKS)


def test_the_python_example_runs() -> None:
    result = doctest.testfile(
        str(DOC), module_relative=False, optionflags=doctest.NORMALIZE_WHITESPACE
    )
    assert result.attempted >= 8
    assert result.failed == 0
