"""W9: the oracle, on poses where the fewest actions to the platform are known."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from worlds import load_world
from worlds.arena import ArenaWorld
from worlds.events import command
from worlds.oracle import ArenaOracle
from worlds.spec import CameraSpec, PlatformSpec

from .helpers import quiet_spec


def arena(platform: PlatformSpec | None, pose=(24.0, 6.0, 90.0), **spec) -> ArenaWorld:
    w = ArenaWorld(replace(quiet_spec(), platform=platform, **spec))
    w.reset(seed=0)
    w.set_pose(pose)
    return w


def test_on_the_platform_the_answer_is_zero():
    assert arena(PlatformSpec((24, 8), (4, 4))).oracle() == 0


@pytest.mark.parametrize("k", [1, 2, 3, 4, 5])
def test_a_platform_k_forwards_straight_ahead_is_k_actions_away(k):
    """From (24, 6) facing north, k forwards bring the disc's front to 6k + 8.5.

    The platform starts at 6k + 7.5: k forwards cover it by an inch, and k - 1
    actions cannot, for no action moves more than 6 inches (forward) and the
    disc would reach only 6k + 2.5.
    """
    bottom = 6 * k + 7.5
    w = arena(PlatformSpec((24.0, bottom + 2.0), (4.0, 4.0)))
    assert w.oracle() == k
    for _ in range(k):
        w.act("forward")
    assert w.goal


def test_a_platform_just_behind_is_one_backward_away():
    w = arena(PlatformSpec((24.0, 12.0), (4.0, 4.0)), pose=(24.0, 20.0, 90.0))  # disc from 17.5 up
    assert w.oracle() == 1
    w.act("backward")
    assert w.goal


def test_a_platform_to_the_side_is_two_turns_and_a_forward_away():
    """From (24, 24) facing north, the platform spans x 31-37, y 21-27.

    Two rights and a forward end at (29.2, 27), 1.8 inches from its corner. In two
    actions the robot can only reach (24, 16..36) or (24 +- 3, 29.2), all more than
    2.5 inches (its radius) from the platform.
    """
    w = arena(PlatformSpec((34.0, 24.0), (6.0, 6.0)), pose=(24.0, 24.0, 90.0))
    assert w.oracle() == 3
    for a in ("right", "right", "forward"):
        w.act(a)
    assert w.goal


def test_without_a_way_to_move_or_a_platform_there_is_no_answer():
    w = arena(PlatformSpec((34.0, 34.0), (6.0, 6.0)))
    w.apply(command("remove action forward"))
    w.apply(command("remove action backward"))
    assert w.oracle() is None
    assert arena(None).oracle() is None


def test_swapping_actions_does_not_change_the_answer():
    w = arena(PlatformSpec((24.0, 27.5), (4.0, 4.0)))  # k = 3 above
    w.apply(command("swap forward left"))
    assert w.oracle() == 3


def test_the_default_maze_from_its_first_start():
    """From (10, 10) facing north to the platform at (31..37, 31..37).

    Lower bound 6: the platform is 29.7 - 2.5 = 27.2 inches away, more than four
    forwards, and heading north the robot never reaches it (x stays 10), so a
    turn is needed too. Upper bound 7: right, 3 forwards, right, 2 forwards.
    """
    w = load_world(None)
    w.reset(seed=0)
    quiet = ArenaWorld(replace(w.spec, robot=replace(w.spec.robot, noise=0.0, slip=0.0)))
    quiet.reset(seed=0)
    for a in ("right", "forward", "forward", "forward", "right", "forward", "forward"):
        quiet.act(a)
    assert quiet.goal
    assert 6 <= w.oracle() <= 7


def test_free_moves_match_pymunk_and_moves_at_walls_are_driven_in_pymunk():
    spec = replace(
        quiet_spec(), platform=PlatformSpec((34.0, 34.0)), camera=CameraSpec(enabled=False)
    )
    oracle = ArenaOracle(spec)
    w = ArenaWorld(spec)
    w.reset(seed=0)
    rng = np.random.default_rng(4)
    for _ in range(30):
        pose = (rng.uniform(3, 45), rng.uniform(3, 45), rng.uniform(0, 360))
        for action in ("forward", "backward", "left", "right"):
            oracle.simulated = 0
            predicted = oracle.move(pose, action)
            w.set_pose(pose)
            w.act(action)
            assert predicted[:2] == pytest.approx(w.pose[:2], abs=1e-6)
            assert (predicted[2] - w.pose[2] + 180) % 360 - 180 == pytest.approx(0, abs=1e-6)
    oracle.simulated = 0
    oracle.move((24.0, 44.0, 90.0), "forward")  # into the north wall
    assert oracle.simulated == 1


def test_a_simulated_move_depends_on_the_pose_alone():
    oracle = ArenaOracle(quiet_spec())
    first = oracle.move((20.0, 2.5, 200.0), "forward")  # pressed into the south wall
    oracle.move((24.0, 2.5, 200.0), "forward")
    assert oracle.move((20.0, 2.5, 200.0), "forward") == first


def test_an_answer_is_kept_per_pose_platform_and_actions():
    """A second search from the same pose to the same platform is the first's answer,
    without driving; another platform or another set of actions is searched anew."""
    spec = replace(quiet_spec(), camera=CameraSpec(enabled=False))
    oracle = ArenaOracle(spec)
    actions = ("forward", "backward", "left", "right")
    near, far = PlatformSpec((24.0, 20.0), (4.0, 4.0)), PlatformSpec((40.0, 40.0), (4.0, 4.0))
    pose = (24.0, 6.0, 90.0)
    first = oracle.fewest(pose, near, actions)
    assert first == ArenaOracle(spec).fewest(pose, near, actions) == 2
    assert oracle.fewest(pose, near, actions) == first
    wall = (24.0, 3.0, 270.0)  # facing the south wall: the search drives moves in pymunk
    assert oracle.fewest(wall, far, actions) is not None
    assert oracle.simulated > 0
    oracle.fewest(wall, far, actions)
    assert oracle.simulated == 0
    assert oracle.fewest(pose, far, actions) == ArenaOracle(spec).fewest(pose, far, actions)
    assert oracle.fewest(pose, far, actions) > first
    # without backward and right, the same platform needs no fewer actions
    assert oracle.fewest(pose, near, ("forward", "left")) == 2
