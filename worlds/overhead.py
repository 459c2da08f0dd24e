"""The overhead view for people (the paper's overhead camera): walls, platform, trajectory.

North is up. The hidden platform is drawn grey (the robot never sees it), the
trajectory of the current trial as a dark line sampled every half second of
simulated time, its start as a ring, the robot as a disc with a line along its
heading and two thin lines bounding what the camera sees.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np

from .colours import BY_NAME, PLATFORM_RGB
from .spec import ArenaSpec, PlatformSpec, Pose

SCALE = 10  # pixels per inch
MARGIN = 30  # pixels around the box, for the walls and the caption
WALL_SHOWN = 1.0  # inches of each box wall drawn outside the box
OUTSIDE_RGB = (70, 70, 70)
TRAJECTORY_RGB = (20, 20, 90)
ROBOT_RGB = (40, 40, 40)
FOV_RGB = (120, 120, 160)


class _Frame:
    def __init__(self, spec: ArenaSpec, scale: int):
        self.depth = spec.size[1]
        self.scale = scale
        self.w = round(spec.size[0] * scale) + 2 * MARGIN
        self.h = round(spec.size[1] * scale) + 2 * MARGIN

    def px(self, x: float, y: float) -> tuple[int, int]:
        return (
            round(MARGIN + x * self.scale),
            round(MARGIN + (self.depth - y) * self.scale),
        )


def draw_overhead(
    spec: ArenaSpec,
    pose: Pose,
    platform: PlatformSpec | None,
    trajectory: Sequence[Sequence[tuple[float, float]]],
    caption: str = "",
    scale: int = SCALE,
) -> np.ndarray:
    """An RGB image of the arena seen from above. ``trajectory`` is a list of polylines."""
    fr = _Frame(spec, scale)
    img = np.empty((fr.h, fr.w, 3), dtype=np.uint8)
    img[:] = OUTSIDE_RGB
    w, d = spec.size
    cv2.rectangle(img, fr.px(0, d), fr.px(w, 0), BY_NAME[spec.floor].rgb, thickness=-1)
    for wall in spec.walls:
        x0, y0, x1, y1 = wall.rect
        if wall.side is not None:  # only a band of the box walls, just outside the box
            x0, y0 = max(x0, -WALL_SHOWN), max(y0, -WALL_SHOWN)
            x1, y1 = min(x1, w + WALL_SHOWN), min(y1, d + WALL_SHOWN)
        cv2.rectangle(img, fr.px(x0, y1), fr.px(x1, y0), BY_NAME[wall.colour].rgb, thickness=-1)
    if platform is not None:
        x0, y0, x1, y1 = platform.rect
        cv2.rectangle(img, fr.px(x0, y1), fr.px(x1, y0), PLATFORM_RGB, thickness=-1)
        cv2.rectangle(img, fr.px(x0, y1), fr.px(x1, y0), (90, 90, 90), thickness=1)
    for line in trajectory:
        if len(line) >= 2:
            pts = np.array([fr.px(x, y) for x, y in line], dtype=np.int32).reshape(-1, 1, 2)
            cv2.polylines(img, [pts], False, TRAJECTORY_RGB, thickness=2, lineType=cv2.LINE_AA)
    if trajectory and trajectory[0]:
        cv2.circle(
            img, fr.px(*trajectory[0][0]), max(3, scale // 2), TRAJECTORY_RGB, 2, cv2.LINE_AA
        )
    x, y, heading = pose
    r = spec.robot.radius
    a = math.radians(heading)
    half = math.radians(spec.camera.fov) / 2
    reach = max(w, d) * 0.25
    for side in (-half, half):
        end = (x + reach * math.cos(a + side), y + reach * math.sin(a + side))
        cv2.line(img, fr.px(x, y), fr.px(*end), FOV_RGB, 1, cv2.LINE_AA)
    cv2.circle(img, fr.px(x, y), round(r * scale), ROBOT_RGB, 2, cv2.LINE_AA)
    tip = (x + r * 1.4 * math.cos(a), y + r * 1.4 * math.sin(a))
    cv2.line(img, fr.px(x, y), fr.px(*tip), ROBOT_RGB, 2, cv2.LINE_AA)
    if caption:
        cv2.putText(img, caption, (6, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (235, 235, 235), 1,
                    cv2.LINE_AA)  # fmt: skip
    return img
