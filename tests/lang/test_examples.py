"""Every file under examples/ parses, round-trips and is a fixed point of fmt (issue 2, item 6).

The files are globbed when the tests are collected, so files other developers
add are covered without touching this module.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from sbl_lang import dumps, load, loads

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples").glob("**/*.sbl"))


def test_the_examples_are_there() -> None:
    names = {p.relative_to(ROOT).as_posix() for p in EXAMPLES}
    assert {"examples/paper/rules.sbl", "examples/paper/scenes.sbl"} <= names


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.relative_to(ROOT).as_posix() for p in EXAMPLES])
def test_example_round_trips_and_fmt_is_idempotent(path: Path) -> None:
    doc = load(path)
    assert len(doc) > 0
    once = dumps(doc)
    again = loads(once)
    assert again == doc
    assert dumps(again) == once


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.relative_to(ROOT).as_posix() for p in EXAMPLES])
def test_fmt_keeps_every_comment_of_an_example_and_is_a_fixed_point(path: Path) -> None:
    from sbl_lang.layout import comments, format_text

    text = path.read_text(encoding="utf-8")
    once = format_text(text, str(path))
    assert loads(once) == loads(text)
    assert format_text(once) == once
    assert [c.text for c in comments(once)] == [c.text for c in comments(text)]
