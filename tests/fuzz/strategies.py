"""What the fuzz suite feeds the readers: mutations of every example file and saved model.

A text from a corpus (the example files, the worlds, saved models) has one to four of
its characters or tokens deleted, inserted, swapped or duplicated; the tokens inserted
are the language's words and numbers at the edges of what a float holds.
"""

from __future__ import annotations

import functools
from pathlib import Path

from hypothesis import strategies as st

from tests.lang.test_fuzz import TOKENS
from tests.lang.test_fuzz import mutate as _mutate

ROOT = Path(__file__).resolve().parents[2]

#: the words of saved models and world files, and numbers a reader must refuse or bound
MORE_TOKENS = (
    "purged", "lineage", "pair", "info", "surprise", "relevance", "features", "action",
    "tolerance", "format", "fail_limit", "max_causes", "default_tolerance", "revise_advice",
    "base", "why", "born", "origin", "parent", "op", "split", "refine", "was", "reason",
    "sibling", "stem", "p0", "cause", "px", "yes", "no", "seen", "changed", "streak",
    "irrelevant", "relevant", "world", "arena", "scripted", "robot", "noise", "camera",
    "platform", "start", "wall", "size", "at trial 2:", "at step 3:", "flip camera",
    "move platform", "transition", "->", "objects", "1e308", "1e309", "-1e309", "nan", "inf",
    "-0", "0.0", "-1", "4294967297", "9" * 400, "1" + "0" * 320 + ".", "0.1", "٣", "１",
)  # fmt: skip

ALL_TOKENS = TOKENS + MORE_TOKENS


def example_files(*folders: str) -> list[str]:
    paths: list[Path] = []
    for folder in folders:
        paths += sorted((ROOT / folder).glob("**/*.sbl"))
    return [p.read_text(encoding="utf-8") for p in paths]


@functools.cache
def world_files() -> tuple[str, ...]:
    return tuple(example_files("examples/worlds", "worlds/data"))


@functools.cache
def saved_models() -> tuple[str, ...]:
    """Saved models of every kind of record: the paper's walkthrough (pairs, lineage, a
    surprise) and a short corridor life (purged rules, relevance flags, goals)."""
    from engine import Learner
    from engine.agent import Agent, AgentConfig
    from engine.experiments import run
    from tests.engine.test_persist import walkthrough
    from worlds import load_world

    world = load_world(str(ROOT / "examples" / "worlds" / "corridor.sbl"))
    world.reset(seed=2)
    agent = Agent(world, config=AgentConfig(seed=2))
    run(agent, world, steps=40)
    return (walkthrough().dumps(), agent.learner.dumps(), Learner().dumps())


def mutate(draw: st.DrawFn, text: str, tokens: tuple[str, ...] = ALL_TOKENS) -> str:
    """The language's mutations (tests/lang/test_fuzz.py), with these readers' words too."""
    return _mutate(draw, text, tokens)


@st.composite
def mutations(draw: st.DrawFn, corpus: tuple[str, ...]) -> str:
    """A text of ``corpus``, mutated."""
    return mutate(draw, draw(st.sampled_from(corpus)))
