"""Where am I? A particle filter over poses in the agent's own map of its views.

The agent's places (engine/agent/places.py) tell views apart but not poses: a
wall filling the view looks the same from a whole line of poses. Path
integration (the nominal motion of each commanded action, the robot's
efference copy) tells poses apart but drifts. Together they localise, as
Monte Carlo localisation does (Dellaert, Fox, Burgard and Thrun 1999):

- the *map* remembers, for each place, the poses (in the agent's one frame,
  the first start's) at which it was seen, each with how uncertain that pose
  was; it is built as the agent lives, from its own estimates;
- the *particles* are guesses of the pose now; each action moves every
  particle by the commanded motion with noise; each view weighs every particle
  by how close it is to the poses where that view's place was seen before
  (a kernel density, so a look-alike seen at several poses supports all of
  them, and the history of views and motions picks among them);
- a view whose place is not in the map yet weighs nothing, or (an option of
  engine/given/homing.py, which chooses them) the poses of the mapped places it
  looks most like, with a wider kernel;
- a few particles are drawn afresh each view from the poses where this place
  was seen (sensor resetting; Lenser and Veloso 2000), so a start the agent
  has never been put at, or a wrong guess, is recovered from.

Nothing here reads the world's pose. All randomness comes from the agent's
generator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
class LocaliseConfig:
    """``particles``: how many; ``scale``, ``drift`` (degrees) and ``side``
    (inches): the motion noise the filter assumes, per action (wider than the
    motors', so it does not trust its own sums too much); ``kernel`` (inches)
    and ``kernel_heading`` (degrees): how far from a remembered pose a view still
    supports a guess; ``fresh``: the share of particles drawn afresh at each
    view; ``records``: poses remembered per place (the latest); ``recent``: how
    many actions old a pose in the map must be to weigh the guesses (the newest
    are the filter's own echo)."""

    particles: int = 600
    scale: float = 0.08
    drift: float = 3.0
    side: float = 0.5
    kernel: float = 4.0
    kernel_heading: float = 15.0
    fresh: float = 0.02
    records: int = 40
    recent: int = 20


@dataclass
class ViewMap:
    """For each place, the poses it was seen at: rows of x, y, heading (radians), variance, the
    step it was seen at (the filter does not weigh its guesses by what it has just put in), and
    the node of the metric map it was seen at (engine/given/slam.py; -1: none), through which
    the map's solution moves the pose."""

    records: dict[int, np.ndarray] = field(default_factory=dict)
    keep: int = 40

    def add(self, place: int, x: float, y: float, h: float, var: float, step: int = 0, node: int = -1) -> None:
        row = np.array([[x, y, h, var, float(step), float(node)]])
        old = self.records.get(place)
        rows = row if old is None else np.vstack([old, row])[-self.keep:]
        self.records[place] = rows


@dataclass
class ParticleFilter:
    """Pose guesses (x, y, heading) with weights, in the agent's frame."""

    rng: np.random.Generator
    config: LocaliseConfig = field(default_factory=LocaliseConfig)
    x: np.ndarray = field(default_factory=lambda: np.zeros(0))
    y: np.ndarray = field(default_factory=lambda: np.zeros(0))
    h: np.ndarray = field(default_factory=lambda: np.zeros(0))
    w: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def at(self, pose: tuple[float, float, float], spread: float = 0.5, heading_spread: float = 2.0) -> None:
        """Start from a known pose (a start the agent has been put at before)."""
        n = self.config.particles
        self.x = pose[0] + spread * self.rng.standard_normal(n)
        self.y = pose[1] + spread * self.rng.standard_normal(n)
        self.h = pose[2] + math.radians(heading_spread) * self.rng.standard_normal(n)
        self.w = np.full(n, 1.0 / n)

    def anywhere(self, view_map: ViewMap, place: int | None) -> None:
        """Start lost: guesses drawn from the poses where this view (else any view) was seen."""
        rows = view_map.records.get(place) if place is not None else None
        if rows is None or not len(rows):
            rows = np.vstack(list(view_map.records.values())) if view_map.records else np.zeros((1, 6))
        self._draw(rows, np.arange(self.config.particles))
        self.w = np.full(self.config.particles, 1.0 / self.config.particles)

    def _draw(self, rows: np.ndarray, idx: np.ndarray) -> None:
        c = self.config
        pick = rows[self.rng.integers(len(rows), size=len(idx))]
        k = len(idx)
        if not len(self.x):
            self.x, self.y, self.h = np.zeros(c.particles), np.zeros(c.particles), np.zeros(c.particles)
        self.x[idx] = pick[:, 0] + c.kernel * self.rng.standard_normal(k)
        self.y[idx] = pick[:, 1] + c.kernel * self.rng.standard_normal(k)
        self.h[idx] = pick[:, 2] + math.radians(c.kernel_heading) * self.rng.standard_normal(k)

    def move(self, ahead: float, turn: float, blocked: bool) -> None:
        """Every guess moves by the commanded motion, with noise."""
        c, n = self.config, len(self.x)
        if not n:
            return
        e = self.rng.standard_normal((3, n))
        scale = 1.0 + c.scale * e[0]
        self.h = self.h + math.radians(turn) * scale + math.radians(c.drift) * e[1]
        if ahead and not blocked:
            d = ahead * scale
            side = c.side * e[2]
            cos, sin = np.cos(self.h), np.sin(self.h)
            self.x = self.x + d * cos - side * sin
            self.y = self.y + d * sin + side * cos

    def see(self, view_map: ViewMap, place: int | None, before: float = math.inf) -> None:
        """Weigh the guesses by where this view's place was seen before step ``before``;
        resample when few count."""
        rows = view_map.records.get(place) if place is not None else None
        self.see_rows(rows, before)

    def see_rows(self, rows: np.ndarray | None, before: float = math.inf, widen: float = 0.0) -> None:
        """Weigh the guesses by map rows (x, y, heading, variance, step) seen before step
        ``before``, each row's variance widened by ``widen`` square inches; resample when few
        count."""
        if rows is not None:
            rows = rows[rows[:, 4] < before]
        if rows is None or not len(rows) or not len(self.x):
            return
        c = self.config
        var = rows[:, 3][None, :] + widen + c.kernel ** 2
        d2 = (self.x[:, None] - rows[:, 0][None, :]) ** 2 + (self.y[:, None] - rows[:, 1][None, :]) ** 2
        dh = np.angle(np.exp(1j * (self.h[:, None] - rows[:, 2][None, :])))
        kh = math.radians(c.kernel_heading) ** 2
        dens = (np.exp(-0.5 * d2 / var - 0.5 * dh * dh / kh) / var).mean(axis=1)
        floor = 1e-3 * dens.max() + 1e-12
        w = self.w * (dens + floor)
        total = w.sum()
        self.w = w / total if total > 0 else np.full(len(w), 1.0 / len(w))
        if 1.0 / float((self.w ** 2).sum()) < len(self.w) / 2:
            self._resample()
        k = round(c.fresh * len(self.x))
        if k:
            idx = self.rng.choice(len(self.x), size=k, replace=False)
            self._draw(rows, idx)
            self.w[idx] = 1.0 / len(self.x)
            self.w /= self.w.sum()

    def weigh(self, like: np.ndarray) -> None:
        """Weigh the guesses by a likelihood of each (the corners seen); resample when few count."""
        if not len(self.x) or len(like) != len(self.x):
            return
        w = self.w * like
        total = float(w.sum())
        if not total > 0:
            return
        self.w = w / total
        if 1.0 / float((self.w ** 2).sum()) < len(self.w) / 2:
            self._resample()

    def put(self, idx: np.ndarray, x: np.ndarray, y: np.ndarray, h: np.ndarray) -> None:
        """Replace the guesses ``idx`` by these (fresh ones), each with an even share of weight."""
        if not len(self.x):
            return
        self.x[idx], self.y[idx], self.h[idx] = x, y, h
        self.w[idx] = 1.0 / len(self.x)
        self.w /= self.w.sum()

    def near(self, point: tuple[float, float], variance: float) -> None:
        """Weigh the guesses by how near they are to a point the robot is known to be near
        (where the goal signal came before), unless none is (the goal moved)."""
        if not len(self.x):
            return
        d2 = (self.x - point[0]) ** 2 + (self.y - point[1]) ** 2
        like = np.exp(-0.5 * d2 / variance)
        if float(self.w @ like) < 1e-3:
            return
        self.weigh(like + 1e-3)

    def _resample(self) -> None:
        n = len(self.w)
        positions = (self.rng.random() + np.arange(n)) / n
        idx = np.minimum(np.searchsorted(np.cumsum(self.w), positions), n - 1)
        self.x, self.y, self.h = self.x[idx], self.y[idx], self.h[idx]
        self.w = np.full(n, 1.0 / n)

    def mode(self, radius: float, heading: float) -> tuple[float, float, float, float]:
        """The likeliest pose and how much weight lies near it: the weighted mean of the guesses
        within ``radius`` inches and ``heading`` degrees of the heaviest guess, and their weight."""
        i = int(np.argmax(self.w))
        d2 = (self.x - self.x[i]) ** 2 + (self.y - self.y[i]) ** 2
        dh = np.abs(np.angle(np.exp(1j * (self.h - self.h[i]))))
        near = (d2 <= radius * radius) & (dh <= math.radians(heading))
        w = self.w * near
        mass = float(w.sum())
        w = w / mass
        z = complex(w @ np.exp(1j * self.h))
        return float(w @ self.x), float(w @ self.y), math.atan2(z.imag, z.real), mass

    def estimate(self) -> tuple[float, float, float, float, float]:
        """The weighted mean pose (x, y, heading in radians) and its spread (inches, degrees)."""
        w = self.w
        mx, my = float(w @ self.x), float(w @ self.y)
        z = complex(w @ np.exp(1j * self.h))
        mh = math.atan2(z.imag, z.real)
        spread = math.sqrt(float(w @ ((self.x - mx) ** 2 + (self.y - my) ** 2)))
        r = min(abs(z), 1.0)
        heading_spread = math.degrees(math.sqrt(max(0.0, -2.0 * math.log(max(r, 1e-12)))))
        return mx, my, mh, spread, heading_spread
