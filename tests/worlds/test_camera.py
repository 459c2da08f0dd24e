"""W2: the rendered camera and what vision makes of it, checked against the arena's geometry."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from worlds.arena import ArenaWorld
from worlds.camera import Camera
from worlds.spec import ArenaSpec, CameraSpec

from .helpers import facing, quiet_spec, world

WALL_COLOUR = {"north": "red", "east": "green", "south": "blue", "west": "yellow"}
CORNERS = {  # each wall from its first to its second corner, counter-clockwise seen from inside
    "north": ((48.0, 48.0), (0.0, 48.0)),
    "west": ((0.0, 48.0), (0.0, 0.0)),
    "south": ((0.0, 0.0), (48.0, 0.0)),
    "east": ((48.0, 0.0), (48.0, 48.0)),
}


def columns_on_walls(x: float, y: float, heading: float, cam: CameraSpec) -> dict[str, int]:
    """How many image columns look at each wall, from the pinhole geometry alone.

    Column c looks at azimuth heading - atan((c + 0.5 - W/2) / f); inside a convex
    box a wall is what a column sees when that azimuth lies between the wall's corners.
    """
    f = cam.focal
    azimuths = heading - np.degrees(np.arctan((np.arange(cam.width) + 0.5 - cam.width / 2) / f))
    out = {}
    for wall, (a, b) in CORNERS.items():
        start = math.degrees(math.atan2(a[1] - y, a[0] - x))
        end = math.degrees(math.atan2(b[1] - y, b[0] - x))
        span = (end - start) % 360.0
        out[WALL_COLOUR[wall]] = int(np.sum((azimuths - start) % 360.0 <= span))
    return out


def walls_seen(scene) -> set[str]:
    return {p.name for p in scene.percepts if p.name in WALL_COLOUR.values()}


def test_perceived_colours_agree_with_the_walls_in_view_in_at_least_98_percent_of_200_poses():
    """A wall filling 4 or more columns (1.5 degrees) is in view, one filling none is not.

    Slivers of 1-3 columns at the edge of the image may go either way: mean shift
    merges them into their neighbours.
    """
    w = ArenaWorld(ArenaSpec())  # the default noise: pixels, motion and IR
    w.reset(seed=7)
    rng = np.random.default_rng(2024)
    r = w.spec.robot.radius
    agree = 0
    false_colours = 0
    n = 240
    for _ in range(n):
        x, y, h = rng.uniform(r, 48 - r), rng.uniform(r, 48 - r), rng.uniform(0, 360)
        seen = walls_seen(w.set_pose((x, y, h)))
        cols = columns_on_walls(x, y, h, w.spec.camera)
        must = {c for c, k in cols.items() if k >= 4}
        never = {c for c, k in cols.items() if k == 0}
        false_colours += len(seen & never)
        if must <= seen and not (seen & never):
            agree += 1
    assert agree / n >= 0.98
    assert false_colours <= 0.01 * n


def test_a_wall_grows_as_the_robot_approaches_it():
    w = world()
    for wall, colour in WALL_COLOUR.items():
        sizes = []
        for d in (40, 30, 22, 16, 12, 9, 7, 5):
            sizes.append(w.set_pose(facing(wall, d)).get(colour).get("size"))
        assert sizes == sorted(sizes) and len(set(sizes)) == len(sizes), (wall, sizes)
        # close up the wall fills the whole image
        assert w.set_pose(facing(wall, 3)).get(colour).get("size") == 160 * 120


def test_approaching_at_an_angle_a_wall_grows_too():
    w = world()
    sizes = [w.set_pose((10 + k * 4, 10 + k * 4, 45.0)).get("red").get("size") for k in range(6)]
    assert sizes == sorted(sizes) and len(set(sizes)) == len(sizes)


@pytest.mark.parametrize("pose", [(40.0, 30.0, 60.0), (10.0, 12.0, 130.0), (30.0, 20.0, 300.0)])
def test_turning_left_moves_blobs_right_and_turning_right_moves_them_left(pose):
    w = world()
    before = w.set_pose(pose)
    after_left = w.act("left")
    w.set_pose(pose)
    after_right = w.act("right")
    moved = 0
    for p in before.percepts:
        if p.name not in WALL_COLOUR.values():
            continue
        left, right = after_left.get(p.name), after_right.get(p.name)
        if left is not None and p.get("size") < 160 * 120 * 0.9:
            assert left.get("x") > p.get("x"), (p, left)
            moved += 1
        if right is not None and p.get("size") < 160 * 120 * 0.9:
            assert right.get("x") < p.get("x"), (p, right)
            moved += 1
    assert moved >= 2


@pytest.mark.parametrize("wall", list(WALL_COLOUR))
def test_the_floor_is_seen_at_12_inches_from_a_wall_and_not_at_4(wall):
    w = world()
    assert "white" in w.set_pose(facing(wall, 12))
    assert "white" not in w.set_pose(facing(wall, 4))


def test_the_floor_leaves_the_image_at_about_6_inches():
    w = world()
    assert "white" in w.set_pose(facing("north", 6.6))
    assert "white" not in w.set_pose(facing("north", 5.4))
    spec = replace(quiet_spec(), camera=CameraSpec(noise=0.0, floor_edge=10.0))
    w = world(spec)
    assert "white" in w.set_pose(facing("north", 11.0))
    assert "white" not in w.set_pose(facing("north", 9.0))


def test_the_image_is_rgb_uint8_of_the_configured_size():
    for res in ((160, 120), (320, 240), (64, 48)):
        cam = Camera(replace(quiet_spec(), camera=CameraSpec(resolution=res, noise=0.0)))
        img = cam.render(24, 24, 90)
        assert img.shape == (res[1], res[0], 3) and img.dtype == np.uint8


def test_pixel_noise_is_configurable():
    quiet = Camera(quiet_spec())
    a, b = quiet.render(20, 20, 30), quiet.render(20, 20, 30)
    assert np.array_equal(a, b)
    for sigma in (3.0, 10.0):
        noisy = Camera(replace(quiet_spec(), camera=CameraSpec(noise=sigma)))
        rng = np.random.default_rng(0)
        bank = noisy.noise_bank(rng)
        img = noisy.render(20, 20, 30, bank.frame(rng))
        diff = img.astype(float) - a.astype(float)
        inside = (a > 3 * sigma) & (a < 255 - 3 * sigma)  # not clipped
        assert diff[inside].std() == pytest.approx(sigma, rel=0.1)
        assert abs(diff[inside].mean()) < 0.2 * sigma
    assert Camera(quiet_spec()).noise_bank(np.random.default_rng(0)) is None


def test_the_flipped_camera_shows_the_image_rotated_and_percepts_mirrored():
    w = world()
    pose = (30.0, 14.0, 70.0)
    straight = w.set_pose(pose)
    img = w.render("camera").copy()
    from worlds.events import command

    w.apply(command("flip camera"))
    flipped = w.set_pose(pose)
    assert np.array_equal(w.render("camera"), img[::-1, ::-1])
    assert straight.objects and set(straight.objects) == set(flipped.objects)
    for p in straight.percepts:
        q = flipped.get(p.name)
        if "x" in dict(p.attrs):
            assert q.get("x") == pytest.approx(159 - p.get("x"), abs=2)
            assert q.get("y") == pytest.approx(119 - p.get("y"), abs=2)
            assert q.get("size") == pytest.approx(p.get("size"), rel=0.03)
        else:
            assert q == p  # the IR sensor is not the camera


def test_nothing_is_perceived_with_the_camera_off_but_the_ir_remains():
    spec = replace(quiet_spec(), camera=CameraSpec(noise=0.0, enabled=False))
    scene = world(spec).scene
    assert scene.objects == ("range",)
