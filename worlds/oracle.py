"""The oracle (W9): the fewest nominal actions from a pose to the platform.

A breadth-first search over the noise-free dynamics of the arena's own physics.
Poses are told apart by cells (``cell`` inches, ``heading_bin`` degrees, laid
out from the start pose so that the noise-free lattice of the start's own
headings and steps falls on cell centres); each cell is expanded once, from the
first pose that reached it. A move that keeps the robot clear of every wall is
computed from the motion pymunk gives in free space (measured once, by driving
each action in an empty space: in free space pymunk's motion does not depend on
where it starts); a move that touches or may touch a wall is driven in pymunk,
noise-free, from its exact pose. The answer is the search depth at which a pose
first covers the platform: the physical limit for actions per trial.

The search depends on the pose, the platform and the actions alone (the walls are
the oracle's spec's, which an arena never changes), so each answer is kept: a run's
trials from one start to one platform search once (E5's nine trials, three starts,
search three times instead of nine; the search was two thirds of a run's time). The
answers are kept for the process too, by the arena's spec (walls, robot, camera: all
the search reads), so that the runs of a benchmark or a test over many seeds, each with
a world of its own, search each start and platform once (at most ``KEPT`` answers).
"""

from __future__ import annotations

import math
from dataclasses import replace

from .physics import ArenaPhysics
from .platform import covers
from .spec import ArenaSpec, PlatformSpec, Pose

#: how close to a wall a free move may come before pymunk must drive it (inches)
CLEARANCE = 0.05
#: answers kept for the process, across worlds (the oldest go first beyond this many)
KEPT = 4096
_ANSWERS: dict[tuple, int | None] = {}


class ArenaOracle:
    """Fewest-action search in one arena, in noise-free pymunk spaces of its own."""

    def __init__(
        self,
        spec: ArenaSpec,
        cell: float = 1.0,
        heading_bin: float = 10.0,
        max_depth: int = 60,
    ):
        self.spec = spec
        self.cell = cell
        self.heading_bin = heading_bin
        self.bins = max(1, round(360.0 / heading_bin))
        self.max_depth = max_depth
        self.radius = spec.robot.radius
        self.inner = [w.rect for w in spec.walls if w.side is None]
        self.free = self._free_motions()
        self.simulated = 0  # moves driven in pymunk by the last search (0 when it was kept)
        self._answers: dict[tuple[Pose, PlatformSpec, tuple[str, ...]], int | None] = {}

    def _free_motions(self) -> dict[str, tuple[float, float, float]]:
        """Each action's motion in free space, in the robot's frame: ahead, leftward, turn."""
        w, d = self.spec.size
        empty = replace(
            self.spec, walls=(), robot=replace(self.spec.robot, start=(w / 2, d / 2, 0.0))
        )
        phys = ArenaPhysics(empty)
        out = {}
        for action in phys.motions:
            phys.set_pose((0.0, 0.0, 0.0))
            phys.drive(action, None)
            x, y, h = phys.pose
            turn = (h + 180.0) % 360.0 - 180.0
            out[action] = (x, y, turn)
        return out

    def fewest(self, pose: Pose, platform: PlatformSpec, actions: tuple[str, ...]) -> int | None:
        """The depth of the shallowest pose covering ``platform``; None if none within max_depth."""
        key = (tuple(pose), platform, tuple(actions))
        self.simulated = 0
        if key not in self._answers:
            shared = (self.spec, self.cell, self.heading_bin, self.max_depth, *key)
            if shared not in _ANSWERS:
                if len(_ANSWERS) >= KEPT:
                    del _ANSWERS[next(iter(_ANSWERS))]
                _ANSWERS[shared] = self._search(pose, platform, actions)
            self._answers[key] = _ANSWERS[shared]
        return self._answers[key]

    def _search(self, pose: Pose, platform: PlatformSpec, actions: tuple[str, ...]) -> int | None:
        r = self.radius
        if covers(pose[0], pose[1], r, platform):
            return 0
        seen = {self._key(pose, pose)}
        frontier = [pose]
        for depth in range(1, self.max_depth + 1):
            nxt = []
            for p in frontier:
                for a in actions:
                    q = self.move(p, a)
                    if covers(q[0], q[1], r, platform):
                        return depth
                    k = self._key(q, pose)
                    if k not in seen:
                        seen.add(k)
                        nxt.append(q)
            if not nxt:
                return None
            frontier = nxt
        return None

    def _key(self, q: Pose, origin: Pose) -> tuple[int, int, int]:
        c = self.cell
        turn = (q[2] - origin[2]) / self.heading_bin
        return (
            round((q[0] - origin[0]) / c),
            round((q[1] - origin[1]) / c),
            round(turn) % self.bins,
        )

    def move(self, p: Pose, action: str) -> Pose:
        """The noise-free result of one action from a pose."""
        ahead, left, turn = self.free[action]
        x, y, h = p
        a = math.radians(h)
        c, s = math.cos(a), math.sin(a)
        qx, qy = x + c * ahead - s * left, y + s * ahead + c * left
        if self._clear(x, y, qx, qy):
            return (qx, qy, (h + turn) % 360.0)
        self.simulated += 1
        physics = ArenaPhysics(self.spec)  # fresh, so the answer depends on the pose alone
        physics.set_pose(p)
        physics.drive(action, None)
        return physics.pose

    def _clear(self, x: float, y: float, qx: float, qy: float) -> bool:
        """Does the disc stay CLEARANCE away from every wall moving straight from (x,y) to (qx,qy)?"""
        m = self.radius + CLEARANCE
        w, d = self.spec.size
        for px, py in ((x, y), (qx, qy)):  # the box is convex: both ends inside is enough
            if not (m <= px <= w - m and m <= py <= d - m):
                return False
        for rect in self.inner:
            if _segment_rect_distance(x, y, qx, qy, rect) < m:
                return False
        return True


def _segment_rect_distance(
    x0: float, y0: float, x1: float, y1: float, rect: tuple[float, float, float, float]
) -> float:
    """Distance between a segment and an axis-aligned rectangle (0 when they meet)."""
    rx0, ry0, rx1, ry1 = rect
    if rx0 <= x0 <= rx1 and ry0 <= y0 <= ry1:
        return 0.0
    corners = [(rx0, ry0), (rx1, ry0), (rx1, ry1), (rx0, ry1)]
    best = math.inf
    for i in range(4):
        ax, ay = corners[i]
        bx, by = corners[(i + 1) % 4]
        if _segments_cross(x0, y0, x1, y1, ax, ay, bx, by):
            return 0.0
        best = min(
            best,
            _point_segment(x0, y0, ax, ay, bx, by),
            _point_segment(x1, y1, ax, ay, bx, by),
            _point_segment(ax, ay, x0, y0, x1, y1),
        )
    return best


def _point_segment(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    dx, dy = bx - ax, by - ay
    n = dx * dx + dy * dy
    t = 0.0 if n == 0 else max(0.0, min(1.0, ((px - ax) * dx + (py - ay) * dy) / n))
    return math.hypot(px - (ax + t * dx), py - (ay + t * dy))


def _segments_cross(
    ax: float, ay: float, bx: float, by: float, cx: float, cy: float, dx: float, dy: float
) -> bool:
    def orient(px: float, py: float, qx: float, qy: float, rx: float, ry: float) -> float:
        return (qx - px) * (ry - py) - (qy - py) * (rx - px)

    o1, o2 = orient(ax, ay, bx, by, cx, cy), orient(ax, ay, bx, by, dx, dy)
    o3, o4 = orient(cx, cy, dx, dy, ax, ay), orient(cx, cy, dx, dy, bx, by)
    return (o1 * o2 < 0) and (o3 * o4 < 0)
