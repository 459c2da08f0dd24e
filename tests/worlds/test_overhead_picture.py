"""The trial pictures (issue 36, item 4): the goal moment marked, the actions after it drawn
apart, a caption that counts as trials.csv does, and the platform's old place after a move."""

from __future__ import annotations

import numpy as np

import sbl_lang
from worlds import load_world
from worlds.overhead import AFTER_RGB, GOAL_RGB, OLD_PLATFORM_RGB


def _count(img: np.ndarray, rgb) -> int:
    return int(np.all(img == np.array(rgb, dtype=np.uint8), axis=-1).sum())


def _world():
    w = load_world(None)
    w.reset(seed=1)
    return w


def test_the_caption_counts_the_actions_to_the_platform_and_after() -> None:
    w = _world()
    w.act("left")
    w.act("right")
    assert w._caption().endswith("trial 1: 2 actions, platform not reached")
    before = w.render("overhead")
    assert _count(before, AFTER_RGB) == 0 and _count(before, GOAL_RGB) == 0
    w.set_pose((34, 28, 90))  # just south of the platform, facing it
    w.act("forward")
    assert w.goal
    for _ in range(3):
        w.act("backward")
    # what trials.csv says of this trial: 3 actions to the platform; then the rest
    assert w._caption().endswith("trial 1: 3 actions to the platform, then 3 more")
    img = w.render("overhead")
    assert _count(img, AFTER_RGB) > 20  # the path after the goal, apart
    assert _count(img, GOAL_RGB) > 5  # the goal moment's star
    w.next_trial()
    assert w._caption().endswith("trial 2: 0 actions, platform not reached")


def test_a_moved_platform_shows_where_it_was() -> None:
    w = _world()
    plain = w.render("overhead")
    w.apply(sbl_lang.loads("at step 0: move platform to (12, 36).").statements[0])
    moved = w.render("overhead")
    assert _count(plain, OLD_PLATFORM_RGB) == 0
    assert _count(moved, OLD_PLATFORM_RGB) > 40  # the dashed outline of the old place
    assert w.platform.centre == (12.0, 36.0)
