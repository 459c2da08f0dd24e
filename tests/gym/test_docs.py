"""The Python blocks of docs/gymnasium.md run as written (the page's own text, not a user's)."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "gymnasium.md"
BLOCKS = re.findall(r"```python\n(.*?)```", DOC.read_text(encoding="utf-8"), flags=re.DOTALL)


def test_the_page_has_both_directions():
    assert len(BLOCKS) == 2
    assert "gym.make(\"sbl/GridMaze-v0\")" in BLOCKS[0] and "GymWorld(" in BLOCKS[1]


@pytest.mark.parametrize("k", range(len(BLOCKS)))
def test_every_block_runs(k):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(BLOCKS[k], f"docs/gymnasium.md block {k}", "exec"), {})  # noqa: S102 - our page
    lines = out.getvalue().splitlines()
    assert lines
    if k == 1:  # the agent learns FrozenLake's way: the last trials reach the goal in 6 (the oracle)
        last = [line.split() for line in lines[-3:]]
        assert all(parts[2] == "True" and int(parts[1]) <= 8 for parts in last)
