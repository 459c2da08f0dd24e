"""W3, W4: the IR range along the camera axis; constant and random sensors."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from worlds.arena import ArenaWorld
from worlds.events import command
from worlds.spec import ArenaSpec, CameraSpec, SensorSpec

from .helpers import facing, quiet_spec
from .helpers import world as _world

BLIND = CameraSpec(noise=0.0, enabled=False)  # these tests read the IR only: no mean shift


def world(spec: ArenaSpec | None = None) -> ArenaWorld:
    return _world(spec if spec is not None else replace(quiet_spec(), camera=BLIND))


REFLECTANCE = {
    "north": 1.0,
    "east": 0.9,
    "south": 0.8,
    "west": 0.7,
}  # spec.DEFAULT_SIDE_REFLECTANCE


def reading(w: ArenaWorld, pose) -> int:
    return w.set_pose(pose).get("range").get("value")


def model(d: float, reflectance: float) -> int:
    """The documented IR model: 150 beyond 10", 150 + 1000 r (1/(d+1) - 1/11) closer."""
    return round(150 + (1000 * reflectance * (1 / (d + 1) - 1 / 11) if d < 10 else 0))


def test_the_ir_reading_grows_as_the_wall_gets_closer():
    w = world()
    for wall in REFLECTANCE:
        values = [reading(w, facing(wall, d)) for d in (9.5, 8, 6.5, 5, 4, 3, 2.6)]
        assert values == sorted(values) and len(set(values)) == len(values), (wall, values)


def test_the_ir_reading_is_constant_beyond_about_10_inches():
    w = world()
    for wall in REFLECTANCE:
        assert {reading(w, facing(wall, d)) for d in (10.5, 13, 20, 33, 45)} == {150}
    assert reading(w, facing("north", 9.0)) > 150


@pytest.mark.parametrize("wall", list(REFLECTANCE))
def test_each_wall_reflects_differently(wall):
    w = world()
    for d in (3.0, 5.0, 8.0):
        assert reading(w, facing(wall, d)) == model(d, REFLECTANCE[wall])
    at5 = {v: reading(w, facing(v, 5.0)) for v in REFLECTANCE}
    assert len(set(at5.values())) == 4
    assert sorted(at5, key=at5.get) == sorted(REFLECTANCE, key=REFLECTANCE.get)


def test_the_ir_looks_along_the_camera_axis():
    w = world()
    # 5 inches below the north wall, turned 40 degrees off it: the ray meets it 5/cos(40) away
    for turn in (-40.0, 25.0):
        d = 5.0 / math.cos(math.radians(turn))
        assert reading(w, (24.0, 43.0, 90.0 + turn)) == model(d, 1.0)


def test_the_ir_is_noisy():
    w = ArenaWorld(
        replace(quiet_spec(), camera=BLIND, sensors=(SensorSpec("range", "ir", noise=2.0),))
    )
    w.reset(seed=5)
    values = np.array([reading(w, facing("east", 5.0)) for _ in range(300)])
    assert values.mean() == pytest.approx(model(5.0, 0.9), abs=0.4)
    assert values.std() == pytest.approx(2.0, rel=0.2)


def test_constant_and_random_sensors_any_number():
    sensors = (
        SensorSpec("range", "ir", noise=0.0),
        SensorSpec("c1", "constant", value=5),
        SensorSpec("c2", "constant", value=2.5),
        SensorSpec("r1", "random", low=0, high=100),
        SensorSpec("r2", "random", low=-1, high=1.5),
    )
    w = ArenaWorld(replace(quiet_spec(), camera=BLIND, sensors=sensors))
    w.reset(seed=9)
    r1, r2 = [], []
    for _ in range(400):
        s = w.act("left")
        assert s.get("c1").attrs == (("value", 5),) and s.get("c2").attrs == (("value", 2.5),)
        r1.append(s.get("r1").get("value"))
        r2.append(s.get("r2").get("value"))
    assert all(isinstance(v, int) and 0 <= v <= 100 for v in r1)
    assert min(r1) <= 5 and max(r1) >= 95 and 40 < np.mean(r1) < 60
    assert all(-1 <= v <= 1.5 for v in r2) and len(set(r2)) > 300
    assert s.objects == ("range", "c1", "c2", "r1", "r2")


def test_sensors_can_be_added_at_runtime():
    w = world()
    w.apply(command("add sensor c9 constant 7"))
    w.apply(command("add sensor r9 random 10 20"))
    s = w.act("left")
    assert s.get("c9").get("value") == 7 and 10 <= s.get("r9").get("value") <= 20
