"""Properties over random histories of actions and events (hypothesis)."""

from __future__ import annotations

from dataclasses import replace

from hypothesis import given, settings
from hypothesis import strategies as st

import sbl_lang
from worlds import load_world
from worlds.arena import ArenaWorld
from worlds.events import EventError, command
from worlds.spec import CameraSpec

from .helpers import EXAMPLES, quiet_spec

SCRIPTED_EVENTS = [
    "flip camera", "swap forward backward", "swap left right", "add action left",
    "remove action left", "remove action forward", "add action forward", "add sensor c7 constant 2",
    "add sensor r7 random 0 9", "remove sensor c7", "remove sensor range", "add sensor range",
    "remove sensor camera", "add sensor camera", "drop sensor range for 2", "move robot to s4a",
    "move start to s5b", "move goal to s5c", "remove sensor white", "add sensor white",
]  # fmt: skip
ARENA_EVENTS = [
    "flip camera", "swap forward backward", "swap left right", "add action large_left",
    "remove action large_left", "remove action forward", "add action forward",
    "add sensor c7 constant 2", "remove sensor c7", "remove sensor range", "add sensor range",
    "drop sensor range for 2", "move robot to (40, 40, 225)", "move platform to (10, 10)",
    "move start to (24, 24, 0)", "move robot to (1, 1, 0)", "add sensor range ir",
]  # fmt: skip


def history(events, actions):
    step = st.one_of(
        st.tuples(st.just("event"), st.sampled_from(events)),
        st.tuples(st.just("act"), st.sampled_from(actions)),
        st.tuples(st.just("trial"), st.just("")),
    )
    return st.lists(step, max_size=25)


def play(world, steps, seed: int) -> list[tuple[str, str]]:
    """What a person would record: the first scene, then each step's scene (or its refusal)
    and the state after it."""
    out = [(sbl_lang.dumps(world.reset(seed=seed).renamed("t")), world.describe_state())]
    for kind, what in steps:
        try:
            if kind == "event":
                world.apply(command(what, at=world.step))
                record = f"ok {what}"
            elif kind == "trial":
                record = sbl_lang.dumps(world.next_trial().renamed("t"))
            else:
                record = sbl_lang.dumps(world.act(what).renamed("t"))
        except (EventError, ValueError) as e:  # refused: an action not available, a bad event
            record = f"refused {what}: {type(e).__name__}"
        out.append((record, world.describe_state()))
    return out


def accepted(steps, record):
    """The steps that were not refused, and the record without the refusals."""
    kept = [s for s, (rec, _) in zip(steps, record[1:]) if not rec.startswith("refused")]
    return kept, [r for r in record if not r[0].startswith("refused")]


@settings(max_examples=60)
@given(history(SCRIPTED_EVENTS, ["forward", "backward", "left", "right"]), st.integers(0, 3))
def test_scripted_histories_replay_identically_and_refusals_change_nothing(steps, seed):
    a = play(load_world(EXAMPLES / "walkthrough.sbl"), steps, seed)
    assert a == play(load_world(EXAMPLES / "walkthrough.sbl"), steps, seed)
    # dropping every refused step gives the same scenes: a refusal changed nothing
    kept, rest = accepted(steps, a)
    assert play(load_world(EXAMPLES / "walkthrough.sbl"), kept, seed) == rest


BLIND = replace(quiet_spec(), camera=CameraSpec(noise=0.0, enabled=False))


@settings(max_examples=25)
@given(history(ARENA_EVENTS, ["forward", "backward", "left", "right", "large_left"]))
def test_arena_histories_replay_identically_and_stay_in_the_box(steps):
    w = ArenaWorld(BLIND)
    a = play(w, steps, 0)
    x, y, _ = w.pose
    r = w.spec.robot.radius
    assert r - 0.01 <= x <= 48 - r + 0.01 and r - 0.01 <= y <= 48 - r + 0.01
    assert a == play(ArenaWorld(BLIND), steps, 0)
    kept, rest = accepted(steps, a)
    assert play(ArenaWorld(BLIND), kept, 0) == rest
