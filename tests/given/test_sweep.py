"""The sweep after a goal moved: lanes from wall to wall on the commanded motion.

The expectations come from the geometry: in an empty square box a robot that
drives until blocked, turns a quarter, shifts two drives and turns another
quarter the same way covers the box lane by lane, so a small goal anywhere in
it is met, and sooner than by wandering.
"""

from __future__ import annotations

import math

import numpy as np

from engine.given.sweep import Sweep

MOTIONS = {"forward": (6.0, 0.0), "backward": (-4.0, 0.0), "left": (0.0, 30.0), "right": (0.0, -30.0)}


def test_a_lane_ends_when_a_drive_is_blocked_then_a_quarter_turn_a_shift_and_a_quarter_turn():
    sw = Sweep(MOTIONS)
    allowed = lambda a: True
    got = [sw.next(False, allowed) for _ in range(3)]
    assert got == ["forward"] * 3
    got = [sw.next(True, allowed)] + [sw.next(False, allowed) for _ in range(7)]
    # blocked: three 30-degree turns left, two drives across, three more turns left
    assert got == ["left"] * 3 + ["forward"] * 2 + ["left"] * 3
    assert sw.next(False, allowed) == "forward"  # the next lane, back the other way
    # the next lane ends at the wall too; the lanes stack on the same side, so now it turns right
    got = [sw.next(True, allowed)] + [sw.next(False, allowed) for _ in range(7)]
    assert got == ["right"] * 3 + ["forward"] * 2 + ["right"] * 3


def test_a_blocked_shift_turns_the_stacking_round():
    sw = Sweep(MOTIONS)
    allowed = lambda a: True
    sw.next(False, allowed)
    got = [sw.next(True, allowed) for _ in range(4)]  # lane blocked: 3 turns, the first shift drive
    assert got == ["left"] * 3 + ["forward"]
    # the shift is blocked (the far wall): a quarter turn the same way, then a lane
    got = [sw.next(True, allowed)] + [sw.next(False, allowed) for _ in range(3)]
    assert got == ["left"] * 3 + ["forward"]
    # lanes now stack the other way: the next lane's end turns left again, not right
    assert sw.next(True, allowed) == "left"


def test_advice_is_obeyed_and_a_forbidden_drive_stops_the_sweep():
    sw = Sweep(MOTIONS)
    assert sw.next(False, lambda a: a != "forward") is None
    sw = Sweep(MOTIONS)
    sw.next(False, lambda a: True)
    assert sw.next(True, lambda a: a != "left") is None


def _drive(x: float, y: float, h: float, ahead: float, size: float, margin: float) -> tuple[float, float]:
    """A drive of ``ahead`` inches at heading ``h``; a wall stops the part of it that goes into
    the wall, and the robot slides along it."""
    lo, hi = margin, size - margin
    return (min(max(x + ahead * math.cos(h), lo), hi), min(max(y + ahead * math.sin(h), lo), hi))


def _box_search(start: tuple[float, float, float], goal: tuple[float, float], size: float = 48.0,
                margin: float = 2.5, limit: int = 400) -> int | None:
    """Actions until a robot sweeping an empty box from ``start`` comes within 5.5 inches of
    ``goal`` (a 6-inch platform covered by a 2.5-inch robot), driving the commanded motion
    exactly and stopping at the walls; None if it never does."""
    sw = Sweep(MOTIONS)
    x, y, h = start
    blocked = False
    for i in range(limit):
        a = sw.next(blocked, lambda a: True)
        ahead, turn = MOTIONS[a]
        h += math.radians(turn)
        nx, ny = _drive(x, y, h, ahead, size, margin)
        blocked = ahead > 0 and math.hypot(nx - x, ny - y) < 0.5
        x, y = nx, ny
        if max(abs(x - goal[0]), abs(y - goal[1])) <= 5.5:
            return i + 1
    return None


def test_the_sweep_covers_a_box_from_any_start_faster_than_wandering():
    rng = np.random.default_rng(1)
    swept, wandered = [], []
    for _ in range(60):
        # lanes square to the walls (a start facing a wall squarely, as the arena's do), a few
        # degrees off, as a turn's noise leaves them
        heading = math.radians(90 * int(rng.integers(4)) + rng.normal(0, 3))
        start = (rng.uniform(6, 42), rng.uniform(6, 42), heading)
        goal = (rng.uniform(4, 44), rng.uniform(4, 44))
        n = _box_search(start, goal)
        swept.append(400 if n is None else n)
        # wandering: uniformly random actions, same box, same goal
        x, y, h = start
        for i in range(400):
            ahead, turn = MOTIONS[("forward", "backward", "left", "right")[int(rng.integers(4))]]
            h += math.radians(turn)
            x, y = _drive(x, y, h, ahead, 48.0, 2.5)
            if max(abs(x - goal[0]), abs(y - goal[1])) <= 5.5:
                break
        wandered.append(i + 1)
    found = sum(n < 400 for n in swept)
    assert found >= 57  # lanes 12 inches apart leave no gap wider than the 11-inch catch
    assert np.median(swept) < np.median(wandered) / 2
