"""The overhead view for people (the paper's overhead camera): walls, platform, trajectory.

North is up. The hidden platform is drawn grey (the robot never sees it), where it
was before it moved as a dashed outline, the trajectory of the current trial as a
dark line sampled every half second of simulated time, its start as a ring, the
moment the goal was reached as a star, the path after it (the random actions that
gather goal scenes, §5.3) in orange, the robot as a disc with a line along its
heading and two thin lines bounding what the camera sees. A key along the bottom
says what the marks are.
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
AFTER_RGB = (230, 120, 20)  # the path after the goal moment
GOAL_RGB = (200, 30, 30)  # the goal moment
OLD_PLATFORM_RGB = (120, 60, 170)  # a colour nothing else in the picture has
KEY_RGB = (235, 235, 235)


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
    goal_at: tuple[int, int] | None = None,
    old_platforms: Sequence[PlatformSpec] = (),
    moved_at: Sequence[int] = (),
) -> np.ndarray:
    """An RGB image of the arena seen from above. ``trajectory`` is a list of polylines;
    ``goal_at`` (polyline, point) is where the goal was first reached: the path up to it is
    drawn dark, after it orange. ``old_platforms`` are where the platform was before."""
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
    for old in old_platforms:
        x0, y0, x1, y1 = old.rect
        _dashed_rect(img, fr.px(x0, y1), fr.px(x1, y0), OLD_PLATFORM_RGB)
    before, after = _split(trajectory, goal_at)
    for lines, rgb, width in ((before, TRAJECTORY_RGB, 2), (after, AFTER_RGB, 2)):
        for line in lines:
            if len(line) >= 2:
                pts = np.array([fr.px(x, y) for x, y in line], dtype=np.int32).reshape(-1, 1, 2)
                cv2.polylines(img, [pts], False, rgb, thickness=width, lineType=cv2.LINE_AA)
    if trajectory and trajectory[0]:
        cv2.circle(
            img, fr.px(*trajectory[0][0]), max(3, scale // 2), TRAJECTORY_RGB, 2, cv2.LINE_AA
        )
    if goal_at is not None and before and before[-1]:
        cv2.drawMarker(img, fr.px(*before[-1][-1]), GOAL_RGB, cv2.MARKER_STAR, max(12, scale * 2),
                       2, cv2.LINE_AA)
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
        _text(img, caption, (6, 16), 0.45, KEY_RGB)
    moved = f" (moved at trial {', '.join(map(str, moved_at))})" if moved_at else ""
    _key(img, goal_at is not None and bool(after), moved if old_platforms else None)
    return img


def _text(img: np.ndarray, text: str, at: tuple[int, int], scale: float, rgb) -> None:
    """Text that fits the image's width: a smaller font, then cut, rather than overflow."""
    font = cv2.FONT_HERSHEY_SIMPLEX
    room = img.shape[1] - at[0] - 4
    while scale > 0.3 and cv2.getTextSize(text, font, scale, 1)[0][0] > room:
        scale -= 0.03
    while len(text) > 4 and cv2.getTextSize(text, font, scale, 1)[0][0] > room:
        text = text[:-4] + "..."
    cv2.putText(img, text, at, font, scale, rgb, 1, cv2.LINE_AA)


def _split(trajectory: Sequence[Sequence[tuple[float, float]]], goal_at: tuple[int, int] | None):
    """The polylines up to the goal moment, and after it (sharing the goal's point)."""
    lines = [list(line) for line in trajectory]
    if goal_at is None:
        return lines, []
    li, pi = goal_at
    if li >= len(lines):
        return lines, []
    before = lines[:li] + [lines[li][:pi]]
    after = [lines[li][max(pi - 1, 0):]] + lines[li + 1:]
    return before, after


def _dashed_rect(img: np.ndarray, p0: tuple[int, int], p1: tuple[int, int], rgb, dash: int = 6) -> None:
    (x0, y0), (x1, y1) = p0, p1
    for (ax, ay), (bx, by) in (((x0, y0), (x1, y0)), ((x1, y0), (x1, y1)),
                               ((x1, y1), (x0, y1)), ((x0, y1), (x0, y0))):
        n = max(1, int(math.hypot(bx - ax, by - ay) // dash))
        for k in range(0, n, 2):
            s, e = k / n, min(k + 1, n) / n
            cv2.line(img, (round(ax + (bx - ax) * s), round(ay + (by - ay) * s)),
                     (round(ax + (bx - ax) * e), round(ay + (by - ay) * e)), rgb, 2, cv2.LINE_AA)


def _key(img: np.ndarray, after: bool, old: str | None) -> None:
    """What the marks are, along the bottom margin (``old``: the moved platform's note)."""
    h = img.shape[0]
    y = h - 10
    x = 6
    items = [("path", TRAJECTORY_RGB, "line")]
    if after:
        items += [("goal reached", GOAL_RGB, "star"), ("after the goal (random)", AFTER_RGB, "line")]
    if old is not None:
        items.append(("platform before" + old, OLD_PLATFORM_RGB, "dash"))
    font = cv2.FONT_HERSHEY_SIMPLEX
    for text, rgb, mark in items:
        if mark == "star":
            cv2.drawMarker(img, (x + 8, y - 4), rgb, cv2.MARKER_STAR, 10, 1, cv2.LINE_AA)
        elif mark == "dash":
            cv2.line(img, (x, y - 4), (x + 5, y - 4), rgb, 2)
            cv2.line(img, (x + 10, y - 4), (x + 15, y - 4), rgb, 2)
        else:
            cv2.line(img, (x, y - 4), (x + 16, y - 4), rgb, 2, cv2.LINE_AA)
        x += 20
        _text(img, text, (x, y), 0.38, KEY_RGB)
        (tw, _), _ = cv2.getTextSize(text, font, 0.38, 1)
        x += tw + 14
