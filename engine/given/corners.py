"""Corners as landmarks: where two walls' colours meet in the view.

The map of views (engine/given/localise.py) says where a view was seen, so it
says nothing of a pose where the agent has never been: a new start it was never
put at is a pose like that. A rat in the water maze steers by distal cues; in a
box of uniquely coloured walls (the paper's arena) the distal cues are the
corners. Where two walls' colours meet in the image is a corner, and the
column it is at gives the corner's bearing from the heading. A bearing, unlike
a view, can be predicted at any pose once the corner's position is known:

- **the observation**: the wall blobs of a view, left to right by their centroid
  (a colour seen in nearly every view is the floor, not a wall: ``background``).
  In a closed box every column shows a wall, so the leftmost blob begins at the
  image's left edge and the rightmost ends at its right edge. A blob of fairly
  even height has its centroid halfway across it, so the leftmost blob ends at
  twice its centroid's column, and the rightmost begins as far left of the
  right edge. Two blobs give the one corner between them twice (the mean is
  taken), three give the two corners on either side of the middle one. The
  column becomes a bearing through the camera's lens (image width and focal
  length in pixels: ``world.lens``, the camera's design, as ``world.motions``
  is the motors'). In the built-in arena, at 400 random poses, the bearing so
  found is a median of 1.1 degrees from the true one (``benchmarks`` has no
  script for it; the check is in tests/agent/test_slam.py);
- **the map**: where each corner (the ordered pair of colours, left and right) is,
  is solved with every pose of the agent's life (engine/given/slam.py);
- **fresh guesses** (``draw``): at a view that shows a known corner, guesses at
  random distances and directions from it, each facing so that it sees the
  corner where the view does (sensor resetting, as from the map of views, but
  at poses never visited too).

Nothing here reads the world's pose. All randomness is the caller's generator.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

from sbl_lang.terms import Scene

#: a corner: the colour on its left in the view, and the colour on its right
Key = tuple[str, str]


@dataclass(frozen=True)
class Lens:
    """The camera's design: image width and focal length, in pixels; and, where the world
    says so, the image's rows, how far (pixels) the optical axis lies above the image's
    centre (a camera tilted down by a shift lens: focal times the tangent of the tilt), the
    camera's height above the floor and how far ahead of the robot's centre it sits (inches).
    With those the floor a view shows can be predicted from the walls (``floor_rows``); 0
    rows: not known."""

    width: int
    focal: float
    rows: int = 0
    shift: float = 0.0
    height: float = 0.0
    mount: float = 0.0

    def bearing(self, column: float) -> float:
        """The bearing (radians, left of the heading positive) of a pixel column."""
        return -math.atan2(column + 0.5 - self.width / 2, self.focal)

    @property
    def sees_floor(self) -> bool:
        return self.rows > 0 and self.height > 0

    def floor_rows(self, column: np.ndarray, distance: np.ndarray) -> np.ndarray:
        """How many rows of a column show the floor when the column's ray meets a wall
        ``distance`` inches away (horizontally): the rows whose ray falls by the camera's
        height before it gets there."""
        u = column + 0.5 - self.width / 2
        with np.errstate(divide="ignore"):
            first = self.height * np.sqrt(self.focal ** 2 + u * u) / distance - self.shift + self.rows / 2 - 0.5
        return np.clip(self.rows - (np.floor(first) + 1.0), 0.0, self.rows)


def _blobs(scene: Scene, background: Iterable[str] = ()) -> list[tuple[float, float, str]]:
    """The blobs of a view, left to right: (centroid column, centroid row, colour)."""
    skip = set(background)
    out = []
    for p in scene.percepts:
        if p.name in skip:
            continue
        attrs = dict(p.attrs)
        x, y = attrs.get("x"), attrs.get("y")
        if isinstance(x, (int, float)) and isinstance(y, (int, float)) and "size" in attrs:
            out.append((float(x), float(y), p.name))
    return sorted(out)


def observe(scene: Scene, lens: Lens, background: Iterable[str] = ()) -> dict[Key, float]:
    """The corners a view shows, each with its bearing (radians)."""
    row = [(x, c) for x, _, c in _blobs(scene, background)]  # the wall blobs, left to right
    if len(row) < 2 or len({c for _, c in row}) < len(row):
        return {}
    left = 2.0 * row[0][0]
    right = 2.0 * row[-1][0] - lens.width
    if len(row) == 2:
        return {(row[0][1], row[1][1]): lens.bearing((left + right) / 2)}
    return {(row[0][1], row[1][1]): lens.bearing(left), (row[-2][1], row[-1][1]): lens.bearing(right)}


@dataclass
class Floor:
    """Which colour is the floor: of the colours in at least ``share`` of the views, the one
    whose centroid lies lowest in the image on average (the walls stand above it)."""

    share: float = 0.3
    views: int = 0
    #: per colour: the views it was in, and the sum of its centroid's rows
    colours: dict[str, int] = field(default_factory=dict)
    rows: dict[str, float] = field(default_factory=dict)

    def count(self, scene: Scene) -> None:
        """One more view: which colours were in it, and where."""
        self.views += 1
        for _, y, c in _blobs(scene):
            self.colours[c] = self.colours.get(c, 0) + 1
            self.rows[c] = self.rows.get(c, 0.0) + y

    def colour(self) -> set[str]:
        """The floor's colour (every colour while there are too few views to tell)."""
        if self.views < 10:
            return set(self.colours)
        common = [c for c, n in self.colours.items() if n >= self.share * self.views]
        if not common:
            return set()
        return {max(common, key=lambda c: (self.rows[c] / self.colours[c], c))}


def draw(rng: np.random.Generator, seen: Mapping[Key, float], known: Mapping[Key, tuple[float, float]],
         k: int, reach: float, heading_noise: float) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """``k`` guesses that see a known corner where the view does: at a random distance (up
    to ``reach``) and direction from it, facing so; inside the corners' bounding box when
    three or more are known. None when the view shows no known corner."""
    keys = [key for key in seen if key in known]
    if not keys or k <= 0:
        return None
    pts = np.array(list(known.values()))
    box = (pts.min(axis=0), pts.max(axis=0)) if len(pts) >= 3 else None
    xs, ys, hs = [], [], []
    need = k
    for _ in range(16):
        m = 8 * need + 32
        pick = rng.integers(len(keys), size=m)
        c = np.array([known[keys[i]] for i in pick])
        b = np.array([seen[keys[i]] for i in pick])
        r = reach * np.sqrt(rng.random(m))
        phi = rng.random(m) * 2 * math.pi  # direction from the guess to the corner
        x = c[:, 0] - r * np.cos(phi)
        y = c[:, 1] - r * np.sin(phi)
        h = phi - b + heading_noise * rng.standard_normal(m)
        if box is not None:
            ok = (x > box[0][0]) & (x < box[1][0]) & (y > box[0][1]) & (y < box[1][1])
            x, y, h = x[ok], y[ok], h[ok]
        xs.append(x[:need])
        ys.append(y[:need])
        hs.append(h[:need])
        need -= len(xs[-1])
        if need <= 0:
            break
    x, y, h = np.concatenate(xs), np.concatenate(ys), np.concatenate(hs)
    if len(x) < k:
        return None
    return x, y, h


def likelihood(x: np.ndarray, y: np.ndarray, h: np.ndarray, seen: Mapping[Key, float],
               known: Mapping[Key, tuple[float, float]], sigma: float) -> np.ndarray | None:
    """How well each guess (x, y, heading) explains the bearings seen to the known corners:
    the product over those corners of a normal density of the bearing's error (``sigma``
    radians), each floored at a thousandth of its best so that one misread corner does not
    rule a guess out; None when the view shows no known corner."""
    like = None
    for key, bearing in seen.items():
        if key not in known:
            continue
        cx, cy = known[key]
        e = np.angle(np.exp(1j * (np.arctan2(cy - y, cx - x) - h - bearing)))
        g = np.exp(-0.5 * e * e / (sigma * sigma))
        g = g + 1e-3 * g.max() + 1e-12
        like = g if like is None else like * g
    return like


def box(known: Mapping[Key, tuple[float, float]]) -> np.ndarray | None:
    """The walls between the known corners, as segments ``(n, 4)``: x0, y0, x1, y1.

    Facing a corner from inside, the colour on its right is the wall that runs on to the
    next corner, the one that has that colour on its left. Of the closed rounds of three or
    more corners so linked (a corner that is none, such as a sliver of another colour at a
    wall's edge, adds a round of its own), the one that encloses the most area; None when
    there is none (a wall never seen at both its ends)."""
    import networkx as nx

    g = nx.DiGraph()
    g.add_nodes_from(known)
    g.add_edges_from((a, b) for a in known for b in known if a != b and a[1] == b[0])
    best, area = None, 0.0
    for cycle in nx.simple_cycles(g, length_bound=8):
        if len(cycle) < 3:
            continue
        pts = np.array([known[k] for k in cycle])
        x, y = pts[:, 0], pts[:, 1]
        a = 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))
        if a > area:
            best, area = pts, a
    if best is None:
        return None
    return np.hstack([best, np.roll(best, -1, axis=0)])


#: the columns whose floor is predicted (every eighth, from the fourth)
FLOOR_STEP = 8


def floor_seen(scene: Scene, colour: str) -> float:
    """The floor's share of a view's pixels that lie below the others: its blob's size (0
    when the view shows no floor)."""
    for p in scene.percepts:
        if p.name == colour:
            size = dict(p.attrs).get("size")
            if isinstance(size, (int, float)):
                return float(size)
    return 0.0


def floor_predicted(x: np.ndarray, y: np.ndarray, h: np.ndarray, walls: np.ndarray, lens: Lens) -> np.ndarray:
    """The floor each pose (x, y, heading) would show, as mean rows per column: every eighth
    column's ray is cast to the walls and the rows of floor below the wall it meets counted
    (``Lens.floor_rows``; a ray that meets no wall sees floor up to the horizon)."""
    cols = np.arange(FLOOR_STEP // 2, lens.width, FLOOR_STEP, dtype=np.float64)
    ang = h[:, None] + np.array([lens.bearing(c) for c in cols])[None, :]  # (N, K)
    dx, dy = np.cos(ang)[:, :, None], np.sin(ang)[:, :, None]
    px, py = walls[:, 0][None, None, :], walls[:, 1][None, None, :]
    ex, ey = (walls[:, 2] - walls[:, 0])[None, None, :], (walls[:, 3] - walls[:, 1])[None, None, :]
    ox, oy = x + lens.mount * np.cos(h), y + lens.mount * np.sin(h)  # the camera, not the centre
    wx, wy = px - ox[:, None, None], py - oy[:, None, None]
    denom = dx * ey - dy * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (wx * ey - wy * ex) / denom
        s = (wx * dy - wy * dx) / denom
    ok = (np.abs(denom) > 1e-12) & (t > 1e-9) & (s >= -0.02) & (s <= 1.02)
    d = np.where(ok, t, np.inf).min(axis=2)  # (N, K)
    return lens.floor_rows(cols[None, :], d).mean(axis=1)


def floor_likelihood(x: np.ndarray, y: np.ndarray, h: np.ndarray, size: float, walls: np.ndarray,
                     lens: Lens, sigma: float) -> np.ndarray:
    """How well each guess explains how much floor the view shows (``size`` pixels): the mean
    rows per column it predicts (``floor_predicted``) against the view's, by a normal density
    of ``sigma`` rows floored at a thousandth of its best."""
    e = (floor_predicted(x, y, h, walls, lens) - size / lens.width) / sigma
    g = np.exp(-0.5 * e * e)
    return g + 1e-3 * g.max() + 1e-12
