"""A map that stays metric: every pose of the agent's life, the corners and the goal, solved together.

The particle filter (engine/given/localise.py) places each view by its pose at
the time, and that pose is the commanded motion summed with its errors, set
right only where a view was seen before: the agent's frame bends
(docs/notes/agent-log.md, "How far off the map is"), and a map of views says nothing
of a pose never visited. GraphSLAM (Thrun and Montemerlo 2006) keeps what was
observed instead of what was concluded from it, and solves for every pose at
once. At the end of each trial this solves, by least squares:

- **the motions**: between two poses of a trial, the motion the action
  commanded (``ahead`` inches along the new heading, ``turn`` degrees; a drive
  the blocked test caught moves nothing), with errors of ``scale`` of the motion
  (at least ``ahead_floor`` inches), ``side`` inches aside and ``drift``
  degrees. A drive from or to a pose within ``wall`` inches of a wall, or just
  before one (the walls are the lines between the solved corners that share a
  colour), has ``loose`` inches either way instead: there the robot slides
  along the wall;
- **the corners**: each bearing a view gave to a corner (engine/given/corners.py),
  ``bearing`` degrees;
- **the starts**: a trial from a start seen before begins where the first trial
  from it did (``start`` inches, ``start_heading`` degrees); the first start is
  the frame's origin;
- **the goal**: each pose at which the goal signal came lies within ``goal``
  inches of a point, one point for each stay of the platform (the agent tells
  the map when it concluded the platform moved).

The loss is robust (``loss``: "cauchy", "soft_l1" or "linear", each residual
in its standard deviations), so that a misread corner or a slide the wall
test missed does not bend the rest. The unknowns start where the last solution
had them; the poses since join ``chunk`` at a time, each chunk started from
the last solved pose by the motions commanded (a trial's first pose where the
filter had it, and a trial from a start never seen before where its summed
motions fit its bearings and signals best, on a grid of ``align_turn`` degrees
and ``align_step`` inches), and each chunk is solved with everything before it
by Levenberg-Marquardt steps on the sparse normal equations (scipy), at most
``iterations`` of them with a soft_l1 loss and as many with ``loss``. The
wall test then runs on the solution and the whole is solved once more.

A life longer than ``window`` poses solves only the last ``window`` (the older ones held,
the corners and goals held near where they were), past it a trial's end only its last
``span`` poses but now and then the whole window, and the nodes no solve can reach again
are dropped (``Slam.compact``), so that the record, and a solve, stay bounded.

Nothing here reads the world's pose and nothing is random.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import coo_matrix, diags
from scipy.sparse.linalg import spsolve

#: a corner: the colour on its left in the view, and the colour on its right
Key = tuple[str, str]


@dataclass
class SlamConfig:
    """The errors the solution allows (see the module's docstring); ``rays`` and ``spread``
    (degrees): a corner enters the problem once it was seen along this many rays whose
    directions are not all within ``spread`` of one another."""

    scale: float = 0.08
    ahead_floor: float = 0.5
    side: float = 0.7
    drift: float = 2.0
    bearing: float = 1.2
    start: float = 1.0
    start_heading: float = 2.0
    goal: float = 3.2
    loose: float = 4.0
    wall: float = 4.0
    loss: str = "cauchy"
    rays: int = 3
    spread: float = 10.0
    iterations: int = 40
    chunk: int = 25
    align_step: float = 2.0
    align_turn: float = 10.0
    #: the poses solved: the last ``window`` (0: every pose of the life); older ones stay
    #: where they were last solved, and the corners and goals solved before are held near
    #: where they were (``held`` inches) instead of by the bearings and signals of those poses
    window: int = 6000
    held: float = 2.0
    #: past the window (a life longer than it), a solve's unknowns are only the last ``span``
    #: poses, or ``span_new`` times those new since the last solve if more (and each chunk's
    #: likewise, by its own new poses), but once the poses added since the last whole
    #: window's solve reach a ``whole`` share of the window, the whole window after the wall
    #: test (so that a trial's end costs what its new poses do, not the window; 0: the whole
    #: window at every solve)
    span: int = 100
    span_new: int = 4
    whole: float = 0.5
    #: past the window (some poses held), a descent stops when a step gains less than this
    #: share of the cost (1e-6 within the window)
    past_gain: float = 1e-3
    #: past the window, a descent stops after this many damped linear solves, those whose
    #: step was rejected too, so that a trial's end costs at most so many solves of its span
    #: however much the map's observations disagree (0: only ``iterations`` bounds it)
    past_solves: int = 8


@dataclass
class Solution:
    """Where the problem's unknowns are in its vector: ``n`` poses, then the corners, then the goals."""

    n: int
    corners: list[Key]
    stays: list[int]
    #: the first pose solved (those before it are held where they are: the window)
    lo: int = 0


@dataclass
class Slam:
    """What was observed in the agent's life (the nodes are its poses, one per action and one
    at each trial's start) and the last solution."""

    config: SlamConfig = field(default_factory=SlamConfig)
    #: per node: the filter's pose then (x, y, heading), where a first solution starts
    guess: list[tuple[float, float, float]] = field(default_factory=list)
    #: the motions: (the node it starts from, inches ahead, degrees left, blocked)
    motions: list[tuple[int, float, float, bool]] = field(default_factory=list)
    #: the bearings: (node, corner, radians left of the heading)
    seen: list[tuple[int, Key, float]] = field(default_factory=list)
    #: the trials: (which start, the trial's first node)
    trials: list[tuple[int, int]] = field(default_factory=list)
    #: the goal signals: (node, which stay of the platform)
    signals: list[tuple[int, int]] = field(default_factory=list)
    #: the platform's stays so far (a new one when it moved)
    stay: int = 0
    #: the last solution: a pose per node solved, the corners, a goal per stay
    poses: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    corners: dict[Key, tuple[float, float]] = field(default_factory=dict)
    goals: dict[int, tuple[float, float]] = field(default_factory=dict)
    #: per node: whether it was within ``wall`` of a wall in the last solution
    _near: list[bool] = field(default_factory=list)
    #: the index in ``motions`` of the motion from each node
    _motion_at: dict[int, int] = field(default_factory=dict)
    #: the record is bounded by the window: the nodes no solve can reach again are dropped
    #: (``compact``) and the rest renumbered from 0; ``dropped`` counts them
    dropped: int = 0
    #: the solved pose of each start whose first trial's node was dropped (the later trials
    #: from it are tied to it)
    anchors: dict[int, tuple[float, float, float]] = field(default_factory=dict)
    #: the rays (x, y, direction) the dropped nodes' bearings gave to corners not yet solved
    _old_rays: dict[Key, list[tuple[float, float, float]]] = field(default_factory=dict)
    #: the stays of the platform whose signals were all dropped but whose goal is still used
    #: (the current stay and the one before): held where they were solved
    _held_stays: set[int] = field(default_factory=set)
    #: called with ``k`` and the dropped poses when the first ``k`` nodes were dropped: node
    #: ``i >= k`` is now ``i - k`` (what keeps node numbers renumbers them)
    renumbered: list[Callable[[int, np.ndarray], None]] = field(default_factory=list, repr=False,
                                                                 compare=False)
    #: the poses added since the last solve of the whole window (past the window)
    _since_whole: int = 0

    @property
    def node(self) -> int:
        """The current node (the pose after the last action)."""
        return len(self.guess) - 1

    def begin(self, start: int, pose: tuple[float, float, float]) -> int:
        """A trial begins at start number ``start``; the filter has it at ``pose``."""
        self.trials.append((start, len(self.guess)))
        self.guess.append(pose)
        return self.node

    def move(self, ahead: float, turn: float, blocked: bool, pose: tuple[float, float, float]) -> int:
        """An action commanded this motion; the filter has the robot at ``pose`` after it."""
        self.motions.append((self.node, ahead, turn, blocked))
        self.guess.append(pose)
        return self.node

    def see(self, bearings: Mapping[Key, float]) -> None:
        """The view at the current node showed these corners at these bearings."""
        for k, b in bearings.items():
            self.seen.append((self.node, k, b))

    def signal(self, node: int) -> None:
        """The goal signal came at this node (on the platform's current stay)."""
        self.signals.append((node, self.stay))

    def moved(self) -> None:
        """The platform moved: the signals from now on are on another point."""
        self.stay += 1

    def unmove(self) -> None:
        """The platform did not move after all: the last stay's signals are on the one before."""
        if self.stay == 0:
            return
        self.signals = [(nd, self.stay - 1 if s == self.stay else s) for nd, s in self.signals]
        self.goals.pop(self.stay, None)
        self._held_stays.discard(self.stay)
        self.stay -= 1

    # ---- solving
    def solve(self) -> bool:
        """Solve for every pose, corner and goal; False when there is nothing to solve.

        The poses since the last solution are added ``chunk`` at a time, each chunk
        started from the last solved pose by the motions commanded (a trial's first
        pose from the filter's, or from ``_align``), and solved with all before it; then
        the wall test runs and the whole is solved once more. Past the window (``span``),
        a chunk solves only its last ``span`` poses (or ``span_new`` times its new ones),
        and the solve after the wall test those of ``_span``."""
        n = len(self.guess)
        if n < 2:
            return False
        old = len(self.poses)
        p = self._first_guess()
        firsts = {nd for _, nd in self.trials}
        self._near = [False] * n
        x: np.ndarray | None = None
        shape = Solution(0, [], [])
        done = old
        past = self._past()
        span = self._span(n - old) if past else 0
        c = self.config
        for end in list(range(old + self.config.chunk, n, self.config.chunk)) + [n]:
            if x is not None:
                p[:done] = x[: 3 * done].reshape(done, 3)
            for j in range(max(done, 1), end):
                if j not in firsts:
                    p[j] = self._step(p[j - 1], j - 1)
            corners = self._place_corners(p[:end])
            lo = self._window_lo(end)
            if past:
                lo = max(lo, end - max(c.span, c.span_new * (end - done)))
            stays = {s for nd, s in self.signals if nd < end} | (self._held_stays & set(self.goals))
            shape = Solution(end, sorted(corners), sorted(stays), lo)
            x = self._solve(self._vector(p[:end], corners, shape), shape)
            self._store(x, shape)
            done = end
        assert x is not None
        self._near = self._near_walls(x, shape)
        if past:
            lo = self._window_lo(n)
            shape = Solution(n, shape.corners, shape.stays, max(lo, n - span) if span else lo)
        x = self._solve(x, shape)
        self._store(x, shape)
        self.compact()
        return True

    def _window_lo(self, end: int) -> int:
        """The first pose a problem of the poses before ``end`` solves: the window's."""
        w = self.config.window
        return max(0, end + self.dropped - w) - self.dropped if w else 0

    def _past(self) -> bool:
        """The life is longer than the window, and solves are cut to ``span``."""
        c = self.config
        return bool(c.window and c.span and len(self.guess) + self.dropped > c.window)

    def _span(self, new: int) -> int:
        """How many of the last poses the solve after the wall test solves, past the window,
        with ``new`` poses since the last solve (0: the window's). Counts the ``new`` poses
        towards the next whole-window solve, so it is called once a solve."""
        c = self.config
        self._since_whole += new
        if self._since_whole >= c.whole * c.window:
            self._since_whole = 0
            return 0
        return max(c.span, c.span_new * new)

    def compact(self) -> int:
        """Drop the nodes no later solve can reach: with a window, a solve's first unknown is
        at least the last solution's length less the window, and the motion into it starts
        one node before; so the nodes before ``len(poses) - window - 1`` are only ever held.
        They go once there are a quarter window of them (the record then keeps at most 1.25
        windows and two nodes of poses), and with them their motions, bearings, signals and
        trials: what is still used of them is kept apart (a start's first pose in
        ``anchors``, the rays to corners not yet solved, the goal of the current stay and the
        one before); the rest are renumbered from 0 and ``renumbered`` is told. The nodes
        dropped (0: none)."""
        w = self.config.window
        k = len(self.poses) - w - 1
        if not w or k < max(1, w // 4):
            return 0
        old = self.poses[:k].copy()
        for s, nd in self.trials:
            if nd < k and s not in self.anchors:
                self.anchors[s] = (float(old[nd, 0]), float(old[nd, 1]), float(old[nd, 2]))
        for nd, key, b in self.seen:
            if nd < k and key not in self.corners:
                self._old_rays.setdefault(key, []).append((old[nd, 0], old[nd, 1], old[nd, 2] + b))
        self._old_rays = {key: r[-w:] for key, r in self._old_rays.items() if key not in self.corners}
        kept = {s for nd, s in self.signals if nd >= k}
        self._held_stays = {s for s in self._held_stays | set(self.goals)
                            if s >= self.stay - 1 and s not in kept and s in self.goals}
        self.trials = [(s, nd - k) for s, nd in self.trials if nd >= k]
        self.motions = [(nd - k, a, t, b) for nd, a, t, b in self.motions if nd >= k]
        self.seen = [(nd - k, key, b) for nd, key, b in self.seen if nd >= k]
        self.signals = [(nd - k, s) for nd, s in self.signals if nd >= k]
        self.guess = self.guess[k:]
        self.poses = self.poses[k:].copy()
        self._near = self._near[k:]
        self._motion_at = {m[0]: i for i, m in enumerate(self.motions)}
        self.dropped += k
        for tell in self.renumbered:
            tell(k, old)
        return k

    def start_poses(self) -> dict[int, tuple[float, float, float]]:
        """Each start's solved pose: that of the first trial's first node."""
        out = dict(self.anchors)
        p = self.poses
        for start, node in self.trials:
            if start not in out and node < len(p):
                out[start] = (float(p[node, 0]), float(p[node, 1]), float(p[node, 2]))
        return out

    def _first_guess(self) -> np.ndarray:
        """Where the unknowns start: the last solution's poses; since then the filter's, but a
        trial from a start not seen before is its commanded motions summed, set where they
        best explain its bearings to the known corners and its signals (``_align``)."""
        p = np.array(self.guess, dtype=float)
        old = len(self.poses)
        p[:old] = self.poses
        if not self.corners:
            return p
        seen: set[int] = set(self.anchors)
        ends = [nd for _, nd in self.trials[1:]] + [len(p)]
        for (start, first), end in zip(self.trials, ends):
            new = start not in seen
            seen.add(start)
            if new and start != 0 and first >= old:
                placed = self._align(self._chain(first, end), first, end)
                if placed is not None:
                    p[first:end] = placed
        return p

    def _step(self, pose: np.ndarray, node: int) -> np.ndarray:
        """The pose after the motion commanded from ``node``, from ``pose``."""
        if len(self._motion_at) != len(self.motions):
            self._motion_at = {m[0]: i for i, m in enumerate(self.motions)}
        _, ahead, turn, blocked = self.motions[self._motion_at[node]]
        h = pose[2] + math.radians(turn)
        d = 0.0 if blocked else ahead
        return np.array([pose[0] + d * math.cos(h), pose[1] + d * math.sin(h), h])

    def _chain(self, first: int, end: int) -> np.ndarray:
        """The motions commanded from node ``first`` to node ``end - 1`` summed, from (0, 0, 0)."""
        out = np.zeros((end - first, 3))
        x = y = h = 0.0
        for node, ahead, turn, blocked in self.motions:
            if first <= node < end - 1:
                h += math.radians(turn)
                if not blocked:
                    x, y = x + ahead * math.cos(h), y + ahead * math.sin(h)
                out[node + 1 - first] = (x, y, h)
        return out

    def _align(self, chain: np.ndarray, first: int, end: int) -> np.ndarray | None:
        """``chain`` turned and moved to where its bearings to the known corners and its signals
        to the known goals fit best: every heading ``align_turn`` degrees apart and every
        position of ``_grid``, each residual capped
        at 3 standard deviations (twice the bearing's and the goal's). None with fewer than
        3 bearings to known corners."""
        c = self.config
        obs = [(nd - first, self.corners[k], b) for nd, k, b in self.seen if first <= nd < end and k in self.corners]
        sig = [(nd - first, self.goals[s]) for nd, s in self.signals if first <= nd < end and s in self.goals]
        if len(obs) < 3:
            return None
        at = np.array([i for i, _, _ in obs])
        cxy = np.array([q for _, q, _ in obs])
        ob = np.array([b for _, _, b in obs])
        X, Y = self._grid()
        sb = 2 * math.radians(c.bearing)
        best = (math.inf, 0.0, 0.0, 0.0)
        for th in np.radians(np.arange(0.0, 360.0, c.align_turn)):
            ct, st = math.cos(th), math.sin(th)
            rx = ct * chain[at, 0] - st * chain[at, 1]
            ry = st * chain[at, 0] + ct * chain[at, 1]
            u = cxy[None, :, 0] - (X[:, None] + rx[None])
            v = cxy[None, :, 1] - (Y[:, None] + ry[None])
            e = _wrap(np.arctan2(v, u) - (th + chain[at, 2])[None] - ob[None])
            cost = np.minimum((e / sb) ** 2, 9.0).sum(axis=1)
            for i, (gx, gy) in sig:
                qx = X + ct * chain[i, 0] - st * chain[i, 1]
                qy = Y + st * chain[i, 0] + ct * chain[i, 1]
                cost = cost + np.minimum(((qx - gx) ** 2 + (qy - gy) ** 2) / (2 * c.goal) ** 2, 9.0)
            k = int(np.argmin(cost))
            if cost[k] < best[0]:
                best = (float(cost[k]), float(th), float(X[k]), float(Y[k]))
        _, th, bx, by = best
        ct, st = math.cos(th), math.sin(th)
        out = np.empty_like(chain)
        out[:, 0] = bx + ct * chain[:, 0] - st * chain[:, 1]
        out[:, 1] = by + st * chain[:, 0] + ct * chain[:, 1]
        out[:, 2] = th + chain[:, 2]
        return out

    def _grid(self) -> tuple[np.ndarray, np.ndarray]:
        """The positions ``_align`` tries: every ``align_step`` inches within the bounds of the
        solved corners that lie within 100 inches of a solved pose (a corner seen from few
        places can be solved far off), at most 2500 of them (the step grows)."""
        pts = np.array(list(self.corners.values()))
        if len(self.poses):
            d = np.hypot(pts[:, None, 0] - self.poses[None, :, 0], pts[:, None, 1] - self.poses[None, :, 1])
            near = pts[d.min(axis=1) <= 100.0]
            pts = near if len(near) >= 2 else np.vstack([self.poses[:, :2].min(axis=0), self.poses[:, :2].max(axis=0)])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        step = max(self.config.align_step, math.sqrt(float(np.prod(hi - lo + 1e-9)) / 2500.0))
        X, Y = np.meshgrid(np.arange(lo[0], hi[0] + 1e-9, step), np.arange(lo[1], hi[1] + 1e-9, step))
        return X.ravel(), Y.ravel()

    def _vector(self, p: np.ndarray, corners: Mapping[Key, tuple[float, float]], shape: Solution) -> np.ndarray:
        goals = []
        for s in shape.stays:
            if s in self.goals:
                goals.append(self.goals[s])
                continue
            at = p[[nd for nd, t in self.signals if t == s and nd < shape.n], :2]
            goals.append(tuple(at.mean(axis=0)))
        return np.concatenate([p.ravel(), np.array([corners[k] for k in shape.corners]).ravel(),
                               np.array(goals).ravel()])

    def _place_corners(self, p: np.ndarray) -> dict[Key, tuple[float, float]]:
        """The corners solved before where they were; a corner new to the problem where its
        rays from ``p`` meet (least squares), once there are enough of them, spread enough."""
        c = self.config
        rays: dict[Key, list[tuple[float, float, float]]] = {k: list(r) for k, r in self._old_rays.items()}
        for nd, k, b in self.seen:
            if nd < len(p):
                rays.setdefault(k, []).append((p[nd, 0], p[nd, 1], p[nd, 2] + b))
        out: dict[Key, tuple[float, float]] = {}
        for k, r in rays.items():
            if k in self.corners:
                out[k] = self.corners[k]
                continue
            a = np.array(r)
            if len(a) < c.rays or abs(np.exp(1j * a[:, 2]).mean()) > math.cos(math.radians(c.spread)):
                continue
            d = np.stack([np.cos(a[:, 2]), np.sin(a[:, 2])], axis=1)
            across = np.eye(2)[None] - d[:, :, None] * d[:, None, :]
            m = across.sum(axis=0)
            if np.linalg.cond(m) > 1e6:
                continue
            out[k] = tuple(float(v) for v in np.linalg.solve(m, np.einsum("nij,nj->i", across, a[:, :2])))
        for k, q in self.corners.items():  # solved before and not seen since the dropped nodes
            out.setdefault(k, q)
        return out

    def _near_walls(self, x: np.ndarray, shape: Solution) -> list[bool]:
        """Which nodes are within ``wall`` inches of a wall of the solution, or just before one
        that is: a wall is the line between two corners that share a colour (10 to 500 inches
        long)."""
        n, w = shape.n, self.config.wall
        p = x[: 3 * n].reshape(n, 3)
        cc = x[3 * n: 3 * n + 2 * len(shape.corners)].reshape(-1, 2)
        near = np.zeros(n, dtype=bool)
        for i, a in enumerate(shape.corners):
            for j in range(i + 1, len(shape.corners)):
                if not set(a) & set(shape.corners[j]):
                    continue
                d = cc[j] - cc[i]
                length = float(np.hypot(*d))
                if not 10.0 < length < 500.0:
                    continue
                u = d / length
                rel = p[:, :2] - cc[i]
                along = rel @ u
                across = np.abs(rel[:, 0] * u[1] - rel[:, 1] * u[0])
                near |= (across < w) & (along > -w) & (along < length + w)
        out = near.copy()
        out[:-1] |= near[1:]  # and the node before (a drive into the wall ends near it)
        return [bool(v) for v in out]

    def _residuals(self, shape: Solution):
        """The function from the vector of unknowns to the residuals (each in its standard
        deviations) and, when asked, their sparse Jacobian."""
        c = self.config
        n, nc, ng = shape.n, len(shape.corners), len(shape.stays)
        cidx = {k: i for i, k in enumerate(shape.corners)}
        gidx = {s: i for i, s in enumerate(shape.stays)}
        base_c, base_g = 3 * n, 3 * n + 2 * nc
        size = base_g + 2 * ng
        lo = shape.lo  # poses before lo are held (the window): what touches only them is left out
        mot = np.array([m for m in self.motions if lo <= m[0] + 1 < n], dtype=float).reshape(-1, 4)
        mi = mot[:, 0].astype(int)
        ahead = np.where(mot[:, 3] > 0, 0.0, mot[:, 1])
        turn = np.radians(mot[:, 2])
        near = np.array(self._near, dtype=bool)
        loose = (near[mi] | near[mi + 1]) & (mot[:, 1] != 0) if len(mi) else np.zeros(0, dtype=bool)
        sa = np.where(loose, c.loose, np.maximum(c.scale * np.abs(ahead), c.ahead_floor))
        ss = np.where(loose, c.loose, c.side)
        sh = np.hypot(math.radians(c.drift), c.scale * turn)
        obs = [(nd, cidx[k], b) for nd, k, b in self.seen if k in cidx and lo <= nd < n]
        on = np.array([o[0] for o in obs], dtype=int)
        oc = np.array([o[1] for o in obs], dtype=int)
        ob = np.array([o[2] for o in obs], dtype=float)
        sb = math.radians(c.bearing)
        first: dict[int, int] = {}
        ties = []
        anchored = []  # ties to a start's first pose, dropped from the record
        for s, nd in self.trials:
            if nd >= n:
                continue
            if s in self.anchors:
                if nd >= lo:
                    anchored.append((nd, self.anchors[s]))
            elif s in first:
                if nd >= lo:
                    ties.append((first[s], nd))
            else:
                first[s] = nd
        ta = np.array([t[0] for t in ties], dtype=int)
        tb = np.array([t[1] for t in ties], dtype=int)
        an = np.array([t[0] for t in anchored], dtype=int)
        av = np.array([t[1] for t in anchored], dtype=float).reshape(-1, 3)
        origin = np.array([3 * first.get(0, 0)])
        held_at = origin[0] < 3 * lo or 0 in self.anchors  # the origin's pose is held with the window
        windowed = bool(lo or self.dropped)
        signals = [(nd, s) for nd, s in self.signals if lo <= nd < n]
        # with a window, the corners and goals solved before are held near where they were
        hc = [(i, self.corners[k]) for i, k in enumerate(shape.corners) if windowed and k in self.corners]
        hg = [(i, self.goals[s]) for i, s in enumerate(shape.stays) if windowed and s in self.goals]
        hci = np.array([i for i, _ in hc], dtype=int)
        hcv = np.array([q for _, q in hc], dtype=float).reshape(-1, 2)
        hgi = np.array([i for i, _ in hg], dtype=int)
        hgv = np.array([q for _, q in hg], dtype=float).reshape(-1, 2)
        sd = c.held
        sig = np.array([nd for nd, _ in signals], dtype=int)
        sg = np.array([gidx[s] for _, s in signals], dtype=int)
        st, sth, sgl = c.start, math.radians(c.start_heading), c.goal

        def f(x: np.ndarray, jac: bool):
            p = x[: 3 * n].reshape(n, 3)
            cc = x[base_c: base_g].reshape(nc, 2)
            gg = x[base_g:].reshape(ng, 2)
            res: list[np.ndarray] = []
            rows: list[np.ndarray] = []
            cols: list[np.ndarray] = []
            vals: list[np.ndarray] = []

            def add(r: np.ndarray, entries) -> None:
                if jac:
                    at = sum(len(v) for v in res) + np.arange(len(r))
                    for col, val in entries:
                        rows.append(at)
                        cols.append(np.broadcast_to(col, at.shape))
                        vals.append(np.broadcast_to(val, at.shape))
                res.append(r)

            if len(mi):
                a, b = p[mi], p[mi + 1]
                dx, dy = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
                cb, sn = np.cos(b[:, 2]), np.sin(b[:, 2])
                xa, xb = 3 * mi, 3 * (mi + 1)
                along, side = cb * dx + sn * dy, -sn * dx + cb * dy
                add((along - ahead) / sa, [(xa, -cb / sa), (xa + 1, -sn / sa), (xb, cb / sa),
                                           (xb + 1, sn / sa), (xb + 2, side / sa)])
                add(side / ss, [(xa, sn / ss), (xa + 1, -cb / ss), (xb, -sn / ss), (xb + 1, cb / ss),
                                (xb + 2, -along / ss)])
                add(_wrap(b[:, 2] - a[:, 2] - turn) / sh, [(xa + 2, -1 / sh), (xb + 2, 1 / sh)])
            if len(on):
                q = p[on]
                u, v = cc[oc, 0] - q[:, 0], cc[oc, 1] - q[:, 1]
                d2 = np.maximum(u * u + v * v, 1.0)
                add(_wrap(np.arctan2(v, u) - q[:, 2] - ob) / sb,
                    [(3 * on, v / d2 / sb), (3 * on + 1, -u / d2 / sb), (3 * on + 2, -1 / sb),
                     (base_c + 2 * oc, -v / d2 / sb), (base_c + 2 * oc + 1, u / d2 / sb)])
            if len(ta):
                add((p[tb, 0] - p[ta, 0]) / st, [(3 * tb, 1 / st), (3 * ta, -1 / st)])
                add((p[tb, 1] - p[ta, 1]) / st, [(3 * tb + 1, 1 / st), (3 * ta + 1, -1 / st)])
                add(_wrap(p[tb, 2] - p[ta, 2]) / sth, [(3 * tb + 2, 1 / sth), (3 * ta + 2, -1 / sth)])
            if len(an):
                add((p[an, 0] - av[:, 0]) / st, [(3 * an, 1 / st)])
                add((p[an, 1] - av[:, 1]) / st, [(3 * an + 1, 1 / st)])
                add(_wrap(p[an, 2] - av[:, 2]) / sth, [(3 * an + 2, 1 / sth)])
            if not held_at:
                o = origin // 3
                add(p[o, 0] / 0.1, [(origin, 10.0)])  # the first start is the frame's origin
                add(p[o, 1] / 0.1, [(origin + 1, 10.0)])
                add(_wrap(p[o, 2]) / 0.01, [(origin + 2, 100.0)])
            if len(hci):
                add((cc[hci, 0] - hcv[:, 0]) / sd, [(base_c + 2 * hci, 1 / sd)])
                add((cc[hci, 1] - hcv[:, 1]) / sd, [(base_c + 2 * hci + 1, 1 / sd)])
            if len(hgi):
                add((gg[hgi, 0] - hgv[:, 0]) / sd, [(base_g + 2 * hgi, 1 / sd)])
                add((gg[hgi, 1] - hgv[:, 1]) / sd, [(base_g + 2 * hgi + 1, 1 / sd)])
            if len(sig):
                add((p[sig, 0] - gg[sg, 0]) / sgl, [(3 * sig, 1 / sgl), (base_g + 2 * sg, -1 / sgl)])
                add((p[sig, 1] - gg[sg, 1]) / sgl, [(3 * sig + 1, 1 / sgl), (base_g + 2 * sg + 1, -1 / sgl)])
            r = np.concatenate(res)
            if not jac:
                return r, None
            J = coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                           shape=(len(r), size)).tocsr()
            if lo:
                J = J[:, 3 * lo:]  # the held poses are no unknowns
            return r, J

        return f

    @staticmethod
    def _loss(r: np.ndarray, loss: str) -> tuple[float, np.ndarray]:
        """The robust cost of residuals and each one's weight in the next step."""
        if loss == "cauchy":
            return float(np.log1p(r * r).sum()), 1.0 / (1.0 + r * r)
        if loss == "linear":
            return float((r * r).sum()), np.ones_like(r)
        root = np.sqrt(1.0 + r * r)
        return float((2.0 * (root - 1.0)).sum()), 1.0 / root

    def _solve(self, x: np.ndarray, shape: Solution) -> np.ndarray:
        """Levenberg-Marquardt on the robust cost (iteratively reweighted least squares): first
        with "soft_l1", whose pull on a far residual does not vanish, so that unknowns started
        far off still come in, then with ``loss``."""
        f = self._residuals(shape)
        for loss in dict.fromkeys(("soft_l1", self.config.loss)):
            x = self._descend(f, x, loss, 3 * shape.lo)
        return x

    def _descend(self, f, x: np.ndarray, loss: str, held: int = 0) -> np.ndarray:
        """Levenberg-Marquardt steps on ``x[held:]`` (the unknowns before it are held)."""
        damping = 1e-3
        r, J = f(x, True)
        cost, w = self._loss(r, loss)
        budget = self.config.past_solves if held and self.config.past_solves else -1
        for _ in range(self.config.iterations):
            JW = J.T.multiply(w).tocsr()
            A = (JW @ J).tocsc()
            g = JW @ r
            scale = A.diagonal() + 1e-6
            lowered = False
            for _ in range(8):
                if budget == 0:
                    break
                budget -= 1
                if held:
                    trial = x.copy()
                    trial[held:] -= spsolve((A + diags(damping * scale)).tocsc(), g)
                else:
                    trial = x - spsolve((A + diags(damping * scale)).tocsc(), g)
                new_cost, _ = self._loss(f(trial, False)[0], loss)
                if new_cost < cost:
                    damping = max(damping / 3, 1e-7)
                    lowered = True
                    break
                damping *= 10
            if not lowered:
                break  # no step lowers the cost (a minimum), or the solves ran out
            x, done = trial, cost - new_cost < (self.config.past_gain if held else 1e-6) * cost
            if done or budget == 0:
                break  # converged, or the solves ran out: no Jacobian at x is needed
            r, J = f(x, True)
            cost, w = self._loss(r, loss)
        return x

    def _store(self, x: np.ndarray, shape: Solution) -> None:
        n = shape.n
        self.poses = x[: 3 * n].reshape(n, 3).copy()
        self.poses[:, 2] = _wrap(self.poses[:, 2])
        cc = x[3 * n: 3 * n + 2 * len(shape.corners)].reshape(-1, 2)
        self.corners = {k: (float(cc[i, 0]), float(cc[i, 1])) for i, k in enumerate(shape.corners)}
        gg = x[3 * n + 2 * len(shape.corners):].reshape(-1, 2)
        self.goals = {s: (float(gg[i, 0]), float(gg[i, 1])) for i, s in enumerate(shape.stays)}


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi
