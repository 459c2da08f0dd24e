"""Small helpers shared by the world tests."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

from worlds.arena import ArenaWorld
from worlds.spec import ArenaSpec, CameraSpec, RobotSpec, SensorSpec

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "worlds"


def quiet_spec(**changes) -> ArenaSpec:
    """The paper's box with no noise anywhere (camera, IR, motion)."""
    spec = ArenaSpec(
        robot=RobotSpec(noise=0.0, slip=0.0),
        camera=CameraSpec(noise=0.0),
        sensors=(SensorSpec("range", "ir", noise=0.0),),
    )
    return replace(spec, **changes)


def world(spec: ArenaSpec | None = None, seed: int = 0) -> ArenaWorld:
    w = ArenaWorld(spec if spec is not None else quiet_spec())
    w.reset(seed=seed)
    return w


def angle_diff(a: float, b: float) -> float:
    """a - b in degrees, in (-180, 180]."""
    d = (a - b) % 360.0
    return d - 360.0 if d > 180.0 else d


def facing(wall: str, distance: float, along: float = 24.0) -> tuple[float, float, float]:
    """A pose ``distance`` inches from a wall of the 48" box, facing it squarely."""
    return {
        "north": (along, 48.0 - distance, 90.0),
        "south": (along, distance, 270.0),
        "east": (48.0 - distance, along, 0.0),
        "west": (distance, along, 180.0),
    }[wall]


def heading_vector(h: float) -> tuple[float, float]:
    return (math.cos(math.radians(h)), math.sin(math.radians(h)))
