"""W6: the hidden platform, its goal signal, and the overhead view for people."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from worlds.colours import BY_NAME, PLATFORM_RGB
from worlds.overhead import MARGIN, SCALE, TRAJECTORY_RGB
from worlds.platform import covers
from worlds.spec import PlatformSpec

from .helpers import quiet_spec, world

PLATFORM = PlatformSpec((34.0, 34.0), (6.0, 6.0))  # x and y from 31 to 37


@pytest.mark.parametrize(
    "x,y,on",
    [
        (34, 34, True),  # centre
        (28.6, 34, True),  # the disc (radius 2.5) reaches x = 31.1
        (28.4, 34, False),  # reaches 30.9
        (34, 39.4, True),  # reaches y = 36.9
        (29.3, 29.3, True),  # the corner (31, 31) is 2.40 away
        (29.1, 29.1, False),  # the corner is 2.69 away
    ],
)
def test_the_robot_is_on_the_platform_when_its_disc_covers_any_of_it(x, y, on):
    assert covers(x, y, 2.5, PLATFORM) is on
    assert covers(x, y, 2.5, None) is False


def test_the_goal_signal_is_not_a_percept_and_the_platform_is_invisible():
    with_platform = world(replace(quiet_spec(), platform=PLATFORM))
    without = world(quiet_spec())
    for pose in [(34, 34, 90), (34, 20, 90), (20, 34, 0)]:
        a, b = with_platform.set_pose(pose), without.set_pose(pose)
        assert a == b
        assert np.array_equal(with_platform.render("camera"), without.render("camera"))
    assert with_platform.set_pose((34, 34, 0)) is not None and with_platform.goal
    assert not without.goal


def px(x: float, y: float) -> tuple[int, int]:
    """Row and column of an arena point in the overhead image (north up)."""
    return (MARGIN + round((48 - y) * SCALE), MARGIN + round(x * SCALE))


def test_the_overhead_view_shows_walls_platform_and_the_trajectory():
    w = world(replace(quiet_spec(), platform=PLATFORM))
    w.set_pose((10.0, 10.0, 90.0))
    for _ in range(3):
        w.act("forward")  # up the west side to y = 28
    img = w.render("overhead")
    assert (
        img.shape == (48 * SCALE + 2 * MARGIN, 48 * SCALE + 2 * MARGIN, 3) and img.dtype == np.uint8
    )
    assert tuple(img[px(34, 34)]) == PLATFORM_RGB
    assert tuple(img[px(24, 48.5)]) == BY_NAME["red"].rgb
    assert tuple(img[px(48.5, 24)]) == BY_NAME["green"].rgb
    assert tuple(img[px(24, -0.5)]) == BY_NAME["blue"].rgb
    assert tuple(img[px(-0.5, 24)]) == BY_NAME["yellow"].rgb
    assert tuple(img[px(40, 10)]) == BY_NAME["white"].rgb
    for y in (12.0, 16.0, 20.0):  # the path, under neither the start ring nor the robot
        assert tuple(img[px(10.0, y)]) == TRAJECTORY_RGB
    assert tuple(img[px(20.0, 16.0)]) != TRAJECTORY_RGB
    w.next_trial()
    again = w.render("overhead")
    assert tuple(again[px(10.0, 20.0)]) != TRAJECTORY_RGB  # a new trial, a new trajectory
