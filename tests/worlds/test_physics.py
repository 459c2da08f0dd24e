"""W1: the robot's motion in pymunk — nominal magnitudes, walls, noise, never leaving the box."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from worlds.physics import COLLISION_SLOP, ArenaPhysics
from worlds.spec import MOTIONS, ArenaSpec, RobotSpec, Wall

from .helpers import angle_diff, heading_vector, quiet_spec

BOX = 48.0
R = RobotSpec().radius


def physics(spec: ArenaSpec | None = None) -> ArenaPhysics:
    return ArenaPhysics(spec if spec is not None else quiet_spec())


@pytest.mark.parametrize("heading", [0.0, 37.0, 90.0, 200.0, 315.0])
def test_forward_and_backward_move_their_nominal_distance_along_the_heading(heading):
    ph = physics()
    for action, distance in (("forward", 6.0), ("backward", -4.0)):
        ph.set_pose((24.0, 24.0, heading))
        ph.drive(action, None)
        x, y, h = ph.pose
        ux, uy = heading_vector(heading)
        assert (x - 24.0) * ux + (y - 24.0) * uy == pytest.approx(distance, abs=1e-6)
        assert -(x - 24.0) * uy + (y - 24.0) * ux == pytest.approx(0.0, abs=1e-6)
        assert angle_diff(h, heading) == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize(
    "action,turn", [("left", 30.0), ("right", -30.0), ("large_left", 60.0), ("large_right", -60.0)]
)
def test_turns_rotate_in_place_by_their_nominal_angle_counter_clockwise_positive(action, turn):
    ph = physics()
    ph.set_pose((20.0, 30.0, 80.0))
    ph.drive(action, None)
    x, y, h = ph.pose
    assert (x, y) == pytest.approx((20.0, 30.0), abs=1e-6)
    assert angle_diff(h, 80.0) == pytest.approx(turn, abs=1e-6)


def test_a_wall_stops_the_robot_at_its_radius():
    ph = physics()
    ph.set_pose((24.0, 44.0, 90.0))  # 4 inches from the north wall, 1.5 from touching it
    ph.drive("forward", None)
    x, y, _ = ph.pose
    assert y == pytest.approx(BOX - R, abs=2 * COLLISION_SLOP)
    assert x == pytest.approx(24.0, abs=1e-3)


def test_an_inner_wall_stops_the_robot_too():
    spec = replace(
        quiet_spec(), walls=quiet_spec().walls + (Wall("pillar", "magenta", 1.0, (20, 30, 28, 32)),)
    )
    ph = physics(spec)
    ph.set_pose((24.0, 24.0, 90.0))  # 6 inches below the pillar's south face (y = 30)
    ph.drive("forward", None)
    assert ph.pose[1] == pytest.approx(30.0 - R, abs=2 * COLLISION_SLOP)


def test_noise_makes_actions_vary_and_forward_backward_not_reversible():
    ph = physics(ArenaSpec())  # the default noise and slippage
    rng = np.random.default_rng(3)
    ends = []
    for _ in range(200):
        ph.set_pose((24.0, 24.0, 90.0))
        ph.drive("forward", rng)
        ends.append(ph.pose)
    ahead = np.array([p[1] - 24.0 for p in ends])
    side = np.array([p[0] - 24.0 for p in ends])
    turn = np.array([angle_diff(p[2], 90.0) for p in ends])
    # magnitude noise 5% of 6 inches; sideways skid 5% of 6 inches; heading drift 5% of 30 degrees
    assert ahead.mean() == pytest.approx(6.0, abs=0.06)
    assert 0.2 < ahead.std() < 0.45
    assert 0.1 < side.std() < 0.6
    assert 0.8 < turn.std() < 2.5
    ph.set_pose((24.0, 24.0, 90.0))
    ph.drive("forward", rng)
    ph.drive("backward", rng)
    x, y, _ = ph.pose
    assert math.hypot(x - 24.0, y - 24.0) > 1.0  # backward is shorter and both are noisy


def test_the_robot_never_leaves_the_box_in_10000_random_actions():
    """Random actions, with long runs of pressing into walls and corners, never get the disc out."""
    spec = ArenaSpec(robot=RobotSpec(noise=0.2, slip=0.2))
    ph = physics(spec)
    ph.set_pose((24.0, 24.0, 0.0))
    rng = np.random.default_rng(11)
    corners = [(0.0, 0.0), (BOX, 0.0), (BOX, BOX), (0.0, BOX)]
    worst = 0.0
    n = 0
    while n < 10_000:
        if rng.random() < 0.05:
            # aim at a corner (or a wall) and push into it, forwards or backwards, many times
            cx, cy = corners[rng.integers(4)]
            x, y, _ = ph.pose
            aim = math.degrees(math.atan2(cy - y, cx - x)) + rng.uniform(-20, 20)
            back = rng.random() < 0.3
            ph.set_pose((x, y, aim + (180.0 if back else 0.0)))
            for _ in range(int(rng.integers(5, 25))):
                ph.drive("backward" if back else "forward", rng)
                n += 1
                worst = max(worst, _outside(ph.pose))
        else:
            ph.drive(MOTIONS[rng.integers(len(MOTIONS))], rng)
            n += 1
            worst = max(worst, _outside(ph.pose))
    assert worst <= 2 * COLLISION_SLOP, f"the robot sank {worst:.4f} inches into a wall"


def _outside(pose) -> float:
    """How far the robot's disc reaches beyond the box's inner faces (0 when inside)."""
    x, y, _ = pose
    return max(0.0, R - x, R - y, x + R - BOX, y + R - BOX)


def test_trajectory_samples_every_half_second():
    ph = physics()
    ph.set_pose((24.0, 10.0, 90.0))
    line = []
    ph.drive("forward", None, line)
    assert len(line) == 11  # 10 samples in 5 seconds and the resting point
    ys = [p[1] for p in line]
    assert ys == sorted(ys)
    # half a second at 1.2 inches/s; the robot lags the motors by one physics sub-step (0.02")
    assert ys[0] == pytest.approx(10.6, abs=0.025)
    assert ys[-1] == pytest.approx(16.0, abs=1e-6)
