"""Every ``sbl`` block of docs/worlds.md is in the language; the world blocks load as worlds."""

from __future__ import annotations

import re

import pytest

import sbl_lang
from worlds import load_world

from .helpers import ROOT

DOC = ROOT / "docs" / "worlds.md"
BLOCKS = re.findall(r"```sbl\n(.*?)```", DOC.read_text(encoding="utf-8"), flags=re.DOTALL)


def test_the_page_has_examples():
    assert len(BLOCKS) >= 12


@pytest.mark.parametrize("k", range(len(BLOCKS)))
def test_every_block_parses_and_world_blocks_load(k, tmp_path):
    text = BLOCKS[k]
    doc = sbl_lang.loads(text, f"docs/worlds.md block {k}")
    assert len(doc) > 0
    if text.lstrip().startswith("world "):
        path = tmp_path / "w.sbl"
        path.write_text(text, encoding="utf-8")
        w = load_world(path)
        w.reset(seed=0)
        w.act(w.actions[0])


def test_the_water_maze_on_the_page_is_the_example_file():
    (block,) = [b for b in BLOCKS if b.startswith("world water_maze: arena")]
    example = sbl_lang.load(ROOT / "examples" / "worlds" / "water_maze.sbl")
    assert sbl_lang.loads(block) == example
