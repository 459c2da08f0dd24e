"""Motion learned from the agent's own percepts, in units of its own actions (issue 33, item 3).

The SBL agent is told nothing of what its actions do (SPEC §3.1). This module
learns it, as Pierce and Kuipers' robot learned its uninterpreted effectors (the
paper's reference [31]): first by *babbling*, each action taken over and over at
the start of life, then from every action after. docs/motion.md says the same for a
user, with the figures.

- **Turns and drives.** An action repeated until the view comes back (the scene
  after ``k`` of them nearest the one before the first, and under 0.3 of the
  farthest between) is a *turn* of period ``k`` (a fraction of a repetition read
  off the distances either side of the nearest, as the vertex of a V; a whole
  number where the view comes back exactly): one turn is ``2 pi / k`` of heading.
  An action that changes the view but never brings it back within ``babble`` is a
  *drive*; one that changes nothing is babbled again a quarter turn on (a drive against
  a wall changes nothing either, in a world without noise), up to three more ways, and is
  *still* if it changed nothing facing any of them. A run at ``babble`` whose view has come
  nearer the first for three steps goes on (four times ``babble`` at most): a turn of
  less than ``2 pi / babble``. The first turn and the first drive the body lists are the
  units. What babbling concluded is checked against the life:
  a drive that moves the view past the noise in under a quarter of its uses is still
  after all (babbled, it acted once, as picking up what lay ahead) unless those uses
  changed most of what is in view (a drive moves the whole view), a still action
  that does in half or more is a drive (babbled, it faced a wall); the units are then
  settled again and what was integrated in the old ones forgotten.
- **Directions and lengths.** Another turn's direction is its mean scene change's
  against the first turn's (every measured attribute of every object seen before
  and after). Another drive's length is measured against the first: two of the
  first (off a wall), three more, then the other until the view before the three
  comes back nearest (``m`` of them: 3 / m of the first's, the other way), measured
  ``_MEASURES`` (3) times, each facing the other way from the last, the median kept (one
  measure's return is off by a repetition or so in the noise; one that comes back exactly,
  in a world without noise, is taken at once); where it does not come back (a wall slid
  along), twice more after half a turn, then the mean changes decide (their direction and
  the ratio of their sizes).
- **How far ahead** (``ahead``, off by default: :class:`Ahead`). A drive judged blocked
  leaves the agent against what is ahead; the drives after it on the same heading say how
  far from it each scene was, and the percept attribute a straight line fits best reads
  that distance in any scene. A forward that ends against it (under a quarter of a drive
  away) moved only as far as it was, not a whole drive (arena seeds 1, 3, 5, 6: the error
  of such drives' lengths 0.10 against 0.43 of a forward; the E5 figure did not follow,
  docs/notes/sbl-agent.md).
- **Blocked.** A drive that met a wall changes the view by the sensors' noise alone:
  the lowest of the drives' changes. One whose change is at most 2.5 times the 5th
  percentile of every drive's over the life (counted in bins a tenth of a decade
  wide) moved the agent nowhere (on arena seeds 1-3, against the simulator's pose
  read for the measurement only: 57-71 % of the drives that moved under an inch
  caught, 0.3-4 % of those that moved 3 inches or more taken for blocked). In a
  world without noise, a drive that changed nothing.

With these the agent integrates its path (x, y in drives, a heading) from each
trial's start, and keeps, per start it recognises (the view at a trial's start
within the place radius of an earlier trial's: a :class:`Frame`), where the goal
signal came (the mean position of the steps on the goal in the trial with the
fewest actions that reached it), and the pose at each place it met (the one
integrated over the fewest actions). A place met again with a pose integrated over
fewer actions anchors the pose. A start that knows no goal, at two places seen from
another start that does, learns where that goal is from here (a link). A trial from
a start with a goal *homes*: the action whose nominal outcome brings the goal
nearest (a drive's length ahead plus the turns left to face it), until the signal
comes, or it arrives without it (optionally searching round), two drives in a row
are blocked, or the steps run past ``slack`` times the way's cost; then the agent's
other ways (the entries, the place graph, the rules, the search) carry on.

Nothing here reads the world: only the actions' names, the scenes, the goal signal
and the trial boundaries (the body), and the place graph's scene distances and
places. The structure assumed is a body that turns on the spot and drives along
its heading on a plane; every number is learned.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np

from sbl_lang.terms import Scene

TURN, DRIVE, STILL = "turn", "drive", "still"
#: how many new drives renew the threshold of a blocked one
_SPLIT_EVERY = 20
#: a drive moved nowhere when its change is at most _NOISE times the _LOW quantile of the
#: drives' changes (those of drives into a wall, the sensors' noise, are the low ones)
_NOISE, _LOW = 2.5, 0.05
#: babbling's kinds checked every _CHECK_EVERY uses (a drive that moved the view in under
#: _DRIVE_LOW of its uses is still; a still action that did in _STILL_HIGH or more, a drive)
_CHECK_EVERY, _DRIVE_LOW, _STILL_HIGH = 20, 0.25, 0.5
#: a drive whose uses that moved the view changed more than this share of the objects in
#: view, on average, moves the whole view: a drive, however seldom it moves (in a small room a
#: forward is blocked in most uses); an action that acts on what lies ahead (MiniGrid's
#: ``pickup``: the key gone from view) changes about half of them
_BROAD = 0.6
#: a run at the babble limit whose view came nearer the first for three steps, and to under
#: _COMING of the farthest, goes on (to _EXTEND times the limit at most): a small turn's
_EXTEND, _COMING = 4, 0.6
#: each other drive's length measured this many times (facing the other way each time), the
#: median kept: one measure's view-return is off by a repetition or so in the noise
_MEASURES = 3
#: a babble that changed nothing is tried again this many times, a quarter turn on each time
#: (the other three ways, where a turn is a quarter: the end of a corridor is blocked three ways)
_STILL_TRIES = 3
#: the distance ahead (class Ahead): examples kept, refitted every so many, kept only up to
#: so many unit drives away, and the line's fit needed to use it
_AHEAD_KEEP, _AHEAD_EVERY, _AHEAD_REACH, _AHEAD_FIT = 400, 8, 1.5, 0.6
#: a drive whose scene after is under this many unit drives from what is ahead ran into it
_AHEAD_AT = 0.25
#: the goal met within this many unit drives of where it was held from a start bears the
#: estimate out (``Frame.held``); a sweep follows a "moved" only from an estimate borne out.
#: About as near as the estimates get: homing's arrivals in the arena land a median of 2.9
#: drives from the platform (1.5 kept fewer than half of E6's true moves, docs/notes)
_HELD_WITHIN = 3.0
#: the drives' change sizes over the life, counted in bins of a tenth of a decade
_BINS = np.logspace(-5, 3, 81)


def _split(counts: np.ndarray) -> float:
    """The size below which a drive moved nowhere: ``_NOISE`` times the ``_LOW`` quantile of
    the drives' change sizes over the life (0, never, before ``_SPLIT_EVERY`` of them)."""
    n = int(counts.sum())
    if n < _SPLIT_EVERY:
        return 0.0
    k = int(np.searchsorted(np.cumsum(counts), _LOW * n))  # bin k holds the quantile
    edges = np.concatenate([[0.0], _BINS, [np.inf]])
    return _NOISE * float(edges[min(k + 1, len(edges) - 2)])


@dataclass
class Frame:
    """A start the agent recognises: its first view, and where the goal was from it."""

    start: Scene
    goal: tuple[float, float] | None = None
    goal_actions: int = 0  # the seek actions of the trial the goal was learned in
    fails: int = 0  # homing from here in a row that ended without the goal
    #: the last trial from here that met the goal met it within _HELD_WITHIN of the estimate
    held: bool = False
    #: place -> the pose the agent was at there, and how many actions it had integrated
    #: since its pose was last known (trial start or an anchor): the fewest kept
    places: dict[int, tuple[float, float, float, int]] = field(default_factory=dict)
    #: the cells (a drive square, by the integrated position) the agent has been in from
    #: here, those since the goal was concluded moved, and those a sweep could not reach
    cells: set = field(default_factory=set)
    swept: set = field(default_factory=set)
    unreached: set = field(default_factory=set)


@dataclass
class Babble:
    """One action's run of repetitions: the scenes seen, the first before it."""

    action: str
    scenes: list[Scene] = field(default_factory=list)
    dists: list[float] = field(default_factory=list)


class Ahead:
    """How far the agent is from what its unit drive runs into, learned from the scenes.

    A drive judged blocked leaves the agent against what is ahead (0 units of the unit
    drive away); each free drive after it on the same heading moves that distance by its
    length (a backward drive away from it, a forward towards it, 0 at least), and a turn
    loses it. Every scene so placed is an example; the percept attribute whose value a
    straight line through the examples a unit or nearer fits best (R^2 at least
    ``_AHEAD_FIT``, seen in nearly all of them) says how far ahead the wall is in any scene
    (None: past what the examples reach). Nothing is assumed of which sensor it is.
    """

    def __init__(self) -> None:
        self.s: float | None = None
        self.examples: list[tuple[dict[tuple[str, str], float], float]] = []
        self.fit: tuple[tuple[str, str], float, float, float] | None = None
        self._new = 0

    @staticmethod
    def values(scene: Scene) -> dict[tuple[str, str], float]:
        return {(p.name, k): float(v) for p in scene.percepts for k, v in p.attrs}

    def distance(self, scene: Scene) -> float | None:
        """How far ahead what a unit drive would run into is, in unit drives (None: not known)."""
        if self.fit is None:
            return None
        (obj, attr), slope, icpt, top = self.fit
        p = scene.get(obj)
        v = dict(p.attrs).get(attr) if p is not None else None
        if v is None:
            return None
        d = icpt + slope * float(v)
        return None if d > top else max(d, 0.0)

    def step(self, before: Scene, after: Scene, turn: float, length: float, blocked: bool) -> None:
        """What one action says of the distance ahead (``length``: the drive's, 0 for a turn)."""
        if turn:
            self.s = None
            return
        if not length:
            return
        if blocked:
            if length > 0:
                self.s = 0.0
                self._add(before, 0.0)
        elif self.s is not None:
            self.s = max(self.s - length, 0.0)
        if self.s is not None and self.s <= _AHEAD_REACH:
            self._add(after, self.s)
        elif self.s is not None:
            self.s = None

    def _add(self, scene: Scene, s: float) -> None:
        self.examples.append((self.values(scene), s))
        del self.examples[:-_AHEAD_KEEP]
        self._new += 1
        if self._new >= _AHEAD_EVERY:
            self._new = 0
            self._refit()

    @staticmethod
    def _line(v: np.ndarray, y: np.ndarray) -> tuple[float, float, float] | None:
        """A straight line y ~ v by least squares, fitted again without the tenth of the
        points farthest from it (a drive judged blocked that was not): (R^2 of the kept
        points, slope, intercept); None when v does not vary."""
        if np.ptp(v) <= 0:
            return None
        slope, icpt = np.polyfit(v, y, 1)
        keep = np.argsort(np.abs(y - (icpt + slope * v)), kind="stable")[: max(2, int(0.9 * len(v)))]
        v, y = v[keep], y[keep]
        if np.ptp(v) <= 0:
            return None
        slope, icpt = np.polyfit(v, y, 1)
        total = float(np.sum((y - y.mean()) ** 2))
        if total <= 0:
            return None
        return 1.0 - float(np.sum((y - (icpt + slope * v)) ** 2)) / total, float(slope), float(icpt)

    def _refit(self) -> None:
        ex = self.examples
        if len({round(s, 2) for _, s in ex}) < 2:  # one distance only: no line
            return
        keys: dict[tuple[str, str], int] = {}
        for vals, _ in ex:
            for k in vals:
                keys[k] = keys.get(k, 0) + 1
        best = None
        for k, n in sorted(keys.items()):
            if n < 0.9 * len(ex):
                continue
            pts = np.array([(vals[k], s) for vals, s in ex if k in vals])
            fit = self._line(pts[:, 0], pts[:, 1])
            if fit is not None and (best is None or fit[0] > best[0]):
                best = (fit[0], k, fit[1], fit[2])
        self.fit = ((best[1], best[2], best[3], float(max(s for _, s in ex)))
                    if best is not None and best[0] >= _AHEAD_FIT else None)


class LearnedMotion:
    """What the agent learned its actions do, its integrated path, and homing (module docstring).

    ``between(a, b)``: the place graph's scene distance; ``change(before, after)``: a
    scene change as {(object, attribute): scaled difference}; ``size(a, b[, change])``: a
    change's size, relevance aside (``change``: the two scenes' change, computed already);
    ``radius``: the place radius (a view within it of another is the same view). The other
    settings are AgentConfig's ``babble`` and ``home_*``.
    """

    def __init__(self, between: Callable[[Scene, Scene], float],
                 change: Callable[[Scene, Scene], dict[tuple[str, str], float]],
                 size: Callable[..., float],
                 radius: float, babble: int = 16, arrive: float = 0.5, slack: float = 2.0,
                 anchor: bool = True, search: int = 0, link: bool = True, ahead: bool = False,
                 sweep: bool = False, sweep_sure: bool = True):
        self.between, self.change, self.size, self.radius = between, change, size, radius
        self.babble_limit = babble
        self.anchor = anchor
        self.search = search
        self.link = link
        #: after the goal moved: go over the cells been in from this start (``sweep``)
        self.sweep_on = sweep
        #: only after a "moved" it is sure of (:meth:`goal_moved`); False: after any
        self.sweep_sure = sweep_sure
        self._sweeping = False
        self._cell: tuple[int, int] | None = None
        #: this trial the agent arrived where the goal was from this start, without the signal
        self._missed = False
        self._cell_steps = 0
        self._cell_budget = 0.0
        #: how far ahead a drive runs into something, learned (None: not used)
        self.ahead = Ahead() if ahead else None
        #: another start (by id) -> where its goal is from here, by each place met this trial
        self._links: dict[int, list[tuple[float, float]]] = {}
        #: searching round where the goal was: the points left and the one headed for
        self._points: list[tuple[float, float]] | None = None
        self._point: tuple[float, float] | None = None
        self.arrive, self.slack = arrive, slack
        #: action -> (kind, period for a turn, else 0)
        self.kind: dict[str, tuple[str, float]] = {}
        #: action -> (heading change in radians, drive length in units of the first drive)
        self.motion: dict[str, tuple[float, float]] = {}
        self._sum: dict[str, dict[tuple[str, str], float]] = {}
        #: the drives' change sizes over the life (counts in ``_BINS``), how many drives so
        #: far, and the threshold of a blocked one (renewed every ``_SPLIT_EVERY`` drives)
        self._sizes = np.zeros(len(_BINS) + 1, dtype=np.int64)
        self._drives = 0
        self._below: tuple[int, float] = (-1, 0.0)
        self._uses: dict[str, int] = {}
        self._queue: list[str] | None = None
        #: the drives still to measure against the first, the one being measured, and the
        #: lengths found (None: it does not undo the first; its mean change decides)
        self._tests: list[str] | None = None
        self._test: dict | None = None
        #: drive -> its lengths measured so far against the first (the median is used)
        self._samples: dict[str, list[float]] = {}
        self._settled = False
        #: after babbling, per drive or still action: its uses and those that moved the view
        #: past the noise (:meth:`_check`); the actions babbling settled with
        self._checks: dict[str, tuple[int, int]] = {}
        self._actions: tuple[str, ...] = ()
        self._run: Babble | None = None
        #: an action whose babble changed nothing, and how often: babbled again facing
        #: another way (a drive against a wall changes nothing either), ``_STILL_TRIES`` at most
        self._still_tries: dict[str, int] = {}
        #: [the action to babble again, the turn to face another way first, turns left]
        self._pre: list | None = None
        #: a drive -> [the shares of the objects in view its moving uses changed, summed; how
        #: many such uses] (:meth:`_check`)
        self._broad: dict[str, list[float]] = {}
        self.frames: list[Frame] = []
        self.frame: Frame | None = None
        self.pose = (0.0, 0.0, 0.0)
        self.u = 0
        self.valid = False
        self._on_goal: list[tuple[float, float]] = []
        #: the trial's actions so far and the size of each one's change: integrated anew
        #: (blocked judged then) once babbling has learned the motions
        self._trial_log: list[tuple[str, float]] = []
        self._homing = False
        self._home_steps = 0
        self._blocked_run = 0
        self._home_budget = 0.0
        self._home_failed = False
        self.events: list[dict] = []

    # ---- babbling
    @property
    def babbling(self) -> bool:
        return not self._settled

    def babble(self, actions: tuple[str, ...], scene: Scene,
               allowed: Callable[[str], bool] | None = None) -> str | None:
        """The next action of babbling, None when done (every action offered is learned) or
        when advice forbids it here (the run of repetitions then starts again later)."""
        step = self._babble(actions, scene)
        if step is not None and allowed is not None and not allowed(step):
            if self._run is not None:
                self._run = Babble(self._run.action, [])
            if self._test is not None:
                self._test.update(stage=0, n=0)
            return None
        if self._run is not None and not self._run.scenes:
            self._run.scenes.append(scene)
        return step

    def _babble(self, actions: tuple[str, ...], scene: Scene) -> str | None:
        if self._queue is None:
            self._queue = [a for a in actions if a not in self.kind]
        if self._run is not None and self._run.action not in actions:
            self._run = None  # the action is gone (a fault): not learned
        while self._run is None:
            if self._pre is not None:
                a, turn, left = self._pre
                if a not in actions or turn not in actions:
                    self._pre = None  # gone (a fault): the next in the queue
                    continue
                if left > 0:
                    return turn
                self._pre = None
                self._run = Babble(a, [scene])
                break
            if not self._queue:
                step = self._measure(actions, scene)
                if step is not None:
                    return step
                self._actions = tuple(actions)
                self._settle(actions)
                self._settled = True
                self._replay()
                return None
            a = self._queue.pop(0)
            if a in actions and a not in self.kind:
                if a not in self._still_tries:
                    self._run = Babble(a, [scene])
                    continue
                turn = next((b for b in actions if self.kind.get(b, ("",))[0] == TURN), None)
                if turn is None:  # no way to face another way: still it is
                    self._learned(a, STILL, 0.0)
                    continue
                self._pre = [a, turn, max(1, round(self.kind[turn][1] / 4))]
        return self._run.action

    def _still(self, action: str) -> None:
        """A babble that changed nothing: still, or a drive that faced a wall. Babbled again
        after a quarter turn (of the first turn known), ``_STILL_TRIES`` times at most, one
        try after the other so that each faces another way; still once every heading tried
        changed nothing. With no turn known yet it waits at the queue's end for one."""
        assert self._queue is not None  # babbling began with the queue
        tries = self._still_tries.get(action, 0)
        if tries >= _STILL_TRIES:
            self._learned(action, STILL, 0.0)
            return
        self._still_tries[action] = tries + 1
        self._run = None
        if any(k == TURN for k, _ in self.kind.values()):
            self._queue.insert(0, action)
        else:
            self._queue.append(action)

    def _babbled(self, after: Scene) -> None:
        run = self._run
        assert run is not None
        run.scenes.append(after)
        run.dists.append(self.size(run.scenes[0], after))
        d, k = run.dists, len(run.dists)
        if k >= 3 and max(d) <= 0.0:
            self._still(run.action)
        elif k >= 3 and d[-1] > d[-2] and d[-2] < 0.3 * max(d[:-2]):
            self._learned(run.action, TURN, self._period(d, k - 2))
        elif k >= self.babble_limit:
            i = int(np.argmin(d[1:])) + 1 if k > 1 else 0
            if i + 1 < k and d[i] < 0.3 * max(d[:i]):
                self._learned(run.action, TURN, self._period(d, i))
            elif (k < _EXTEND * self.babble_limit and d[-1] < d[-2] < d[-3]
                  and d[-1] < _COMING * max(d)):
                return  # the view is coming back: a turn that takes more than ``babble`` a revolution
            elif max(d) > 0:
                self._learned(run.action, DRIVE, 0.0)
            else:
                self._still(run.action)

    def _measure(self, actions: tuple[str, ...], scene: Scene) -> str | None:
        """Each drive's length against the first's: two of the first to leave a wall behind,
        three more, then the other drive until the view of before those three comes back
        nearest (``m`` of them: its length is 3 / m of the first's, the other way); when it
        does not come back in 12 (a wall slid along), twice more after half a turn's period;
        None when every drive is measured."""
        drives = [a for a in actions if self.kind.get(a, ("",))[0] == DRIVE]
        if self._tests is None:
            self._tests = drives[1:]
        t = self._test
        if t is None:
            while self._tests and self._tests[0] not in actions:
                self._tests.pop(0)
            if not self._tests or not drives:
                return None
            t = self._test = {"b": self._tests.pop(0), "r": drives[0], "stage": 0, "n": 0,
                              "tries": 0, "turns": 0}
        if t["r"] not in actions or t["b"] not in actions:
            self._test = None
            return self._measure(actions, scene)
        if t["stage"] == 0:
            turn = next((a for a in actions if self.kind.get(a, ("",))[0] == TURN), None)
            if t["turns"] > 0 and turn is not None:  # a try again faces the other way first
                t["turns"] -= 1
                return turn
            if t["n"] < 2:
                t["n"] += 1
                return t["r"]
            t.update(stage=1, n=0, s0=scene)
        if t["stage"] == 1:
            if t["n"] < 3:
                t["n"] += 1
                return t["r"]
            t.update(stage=2, d=[self.size(t["s0"], scene)])
        return t["b"]

    def _measured(self, after: Scene) -> None:
        t = self._test
        assert t is not None
        d = t["d"]
        d.append(self.size(t["s0"], after))
        k = len(d) - 1
        done = None
        if k >= 2 and d[-1] > d[-2] and d[-2] < 0.3 * d[0]:
            done = self._period(d[1:], k - 2)
        elif k >= 12:
            done = 0.0
        if done is not None:
            if done > 0:
                self._samples.setdefault(t["b"], []).append(-3.0 / done)
            self._test = None
            if done == 0.0:  # a wall in the way, perhaps: again
                self._retry(t)
            elif len(self._samples[t["b"]]) < _MEASURES and d[-2] > 0.0:
                self._retry(t, again=True)  # not exact: measured again, facing the other way

    def _retry(self, t: dict, again: bool = False) -> None:
        """The measure again after half a turn's period: twice at most after a wall in the way;
        ``again``, a measure that came back repeated (the count of tries starts anew)."""
        turn = next((p for k, p in self.kind.values() if k == TURN), 0.0)
        self._test = None
        if (again or t["tries"] < 2) and turn:
            t.update(stage=0, n=0, tries=0 if again else t["tries"] + 1, turns=round(turn / 2))
            self._test = t

    @staticmethod
    def _period(d: list[float], i: int) -> float:
        """Repetitions to the view's return, from the nearest (index ``i``: ``i + 1`` of them)
        and its neighbours, as the vertex of a V through the three."""
        lo, mid, hi = d[i - 1], d[i], d[i + 1]
        if mid <= 0.0:  # the very view again (a world without noise): a whole number of them
            return float(i + 1)
        off = 0.0
        if lo >= hi and lo > mid:
            off = 0.5 * (1.0 - (hi - mid) / (lo - mid))
        elif hi > lo and hi > mid:
            off = -0.5 * (1.0 - (lo - mid) / (hi - mid))
        return i + 1 + max(-0.5, min(0.5, off))

    def _learned(self, action: str, kind: str, period: float) -> None:
        self.kind[action] = (kind, period)
        if kind == DRIVE and self._run is not None:  # its babble's steps are a drive's
            sc = self._run.scenes
            for a, b in itertools.pairwise(sc):
                self._count(self.size(a, b))
        self._run = None
        self.events.append({"kind": "motion-learned", "action": action, "motion": kind,
                            "detail": (f"{action}: the view comes back after {period:.2f}"
                                       if kind == TURN else f"{action}: a {kind}")})

    def _settle(self, actions: Iterable[str]) -> None:
        """Directions and lengths from the mean changes, the first turn and drive the units."""
        def mean(a: str) -> dict[tuple[str, str], float]:
            n = max(self._uses.get(a, 0), 1)
            return {k: v / n for k, v in self._sum.get(a, {}).items()}

        def cos_norm(u: dict, v: dict) -> tuple[float, float]:
            keys = set(u) | set(v)
            dot = sum(u.get(k, 0.0) * v.get(k, 0.0) for k in keys)
            nu = math.sqrt(sum(x * x for x in u.values()))
            nv = math.sqrt(sum(x * x for x in v.values()))
            return (dot / (nu * nv) if nu > 0 and nv > 0 else 0.0), (nu / nv if nv > 0 else 0.0)

        self.motion = {}
        ref = {TURN: None, DRIVE: None}
        for a in actions:
            kind, period = self.kind.get(a, (None, 0.0))
            if kind == STILL:
                self.motion[a] = (0.0, 0.0)
                continue
            if kind not in ref:
                continue
            if ref[kind] is None:
                ref[kind] = a
                sign, size = 1.0, 1.0
            elif kind == DRIVE and self._samples.get(a):
                sign, size = -1.0, -float(np.median(self._samples[a]))
            else:
                c, ratio = cos_norm(mean(a), mean(ref[kind]))
                if abs(c) < 0.3:
                    continue  # its way relative to the unit's is not clear: not used
                sign, size = math.copysign(1.0, c), ratio
            if kind == TURN:
                self.motion[a] = (sign * 2.0 * math.pi / period, 0.0)
            else:
                self.motion[a] = (0.0, sign * size)
        self.events.append({"kind": "motion-learned", "action": None, "motion": "units",
                            "detail": "; ".join(f"{a}: turn {math.degrees(t):+.1f} deg, drive {u:+.2f}"
                                                for a, (t, u) in self.motion.items())})

    def _replay(self) -> None:
        """The trial's path so far, integrated with what was just learned."""
        self.pose, self.valid, self.u = (0.0, 0.0, 0.0), bool(self.motion), 0
        for action, size in self._trial_log:  # blocked judged now the drives are known
            self._integrate(action, self.kind.get(action, ("",))[0] == DRIVE and self.blocked(size))

    # ---- the life
    def _count(self, size: float) -> None:
        self._sizes[int(np.searchsorted(_BINS, size))] += 1
        self._drives += 1

    def blocked(self, size: float) -> bool:
        """Did a drive of this change's size move the agent nowhere (module docstring)?"""
        n, cut = self._below
        if n < 0 or self._drives - n >= _SPLIT_EVERY or (n < _SPLIT_EVERY and self._drives != n):
            cut = _split(self._sizes)
            self._below = (self._drives, cut)
        return size <= cut

    def observe(self, before: Scene, action: str, after: Scene, place: int | None = None) -> None:
        """One action and what it did: learn its change, integrate the path; at ``place`` (the
        place graph's, of ``after``), anchor the pose (:meth:`_anchor`)."""
        ch = self.change(before, after)
        size = self.size(before, after, ch)
        kind = self.kind.get(action, (None, 0.0))[0]
        if kind == DRIVE:
            self._count(size)
        quiet = kind in (DRIVE, STILL) and self.blocked(size)  # the view moved by the noise alone
        blocked = kind == DRIVE and quiet
        s = self._sum.setdefault(action, {})
        for k, v in ch.items():
            s[k] = s.get(k, 0.0) + v
        self._uses[action] = self._uses.get(action, 0) + 1
        if self._pre is not None and self._run is None and action == self._pre[1]:
            self._pre[2] -= 1  # a turn to face another way before babbling again
        elif self._run is not None and self._run.action == action:
            self._babbled(after)
        elif self._test is not None and self._test["stage"] == 2 and action == self._test["b"]:
            self._measured(after)
        elif (self._test is not None and self._test["stage"] == 1 and action == self._test["r"]
              and blocked):
            self._retry(self._test)  # a wall in the way of the three: not a measure
        if kind == DRIVE and not quiet and not self.babbling:
            nb, na = {p.name for p in before.percepts}, {p.name for p in after.percepts}
            changed = (nb ^ na) | {o for (o, _), v in ch.items() if v != 0.0}
            b = self._broad.setdefault(action, [0.0, 0])
            b[0] += len(changed) / max(1, len(nb | na))
            b[1] += 1
        if self.babbling:
            self._trial_log.append((action, size))
        elif kind in (DRIVE, STILL) and self._check(action, kind, not quiet):
            return  # relearned: the path is lost until the next trial
        length = None
        m = self.motion.get(action)
        if self.ahead is not None and m is not None and not self.babbling:
            if kind == DRIVE and m[1] > 0 and not blocked:
                sb, sa = self.ahead.distance(before), self.ahead.distance(after)
                if sb is not None and sa is not None and sa < _AHEAD_AT and sb < m[1] - 0.1:
                    length = sb  # it ran into what was ahead: as far as that was
            self.ahead.step(before, after, m[0], m[1] if kind == DRIVE else 0.0, blocked)
        self._integrate(action, blocked, length)
        if place is not None and self.valid and self.frame is not None:
            self._anchor(self.frame, place)
            if self.link and self.frame.goal is None:
                self._link(self.frame, place)

    def _check(self, action: str, kind: str, moved_now: bool) -> bool:
        """What babbling concluded, checked against the life: every ``_CHECK_EVERY`` uses of
        a drive or a still action, a drive that moved the view past the noise in under
        ``_DRIVE_LOW`` of its uses is still after all (it acted once while babbled, as picking
        up what lay ahead), unless those uses changed most of the view (``_BROAD``: a drive
        seldom free, as a forward in a small room), a still one that did in ``_STILL_HIGH``
        or more is a drive (it faced a wall while babbled). Then the units are settled again, every start's goal
        and places are forgotten (they were in the old units) and the path is lost until
        the next trial (True). ``moved_now``: this use moved the view past the noise."""
        n, moved = self._checks.get(action, (0, 0))
        n, moved = n + 1, moved + int(moved_now)
        self._checks[action] = (n, moved)
        if n % _CHECK_EVERY:
            return False
        share = moved / n
        broad = self._broad.get(action, (0.0, 0))
        whole = broad[1] > 0 and broad[0] / broad[1] > _BROAD  # it moves the whole view
        new = (STILL if kind == DRIVE and share < _DRIVE_LOW and not whole
               else DRIVE if kind == STILL and share >= _STILL_HIGH else None)
        if new is None:
            return False
        self.kind[action] = (new, 0.0)
        self._checks[action] = (0, 0)
        self._samples.clear()  # measured against a unit that may be another now
        if self.ahead is not None:
            self.ahead = Ahead()  # its distances were in the old unit too
        self.events.append({"kind": "motion-learned", "action": action, "motion": new,
                            "detail": f"{action}: a {new} after all (the view moved past the "
                                      f"noise in {moved} of its {n} uses)"})
        self._settle(self._actions)
        for f in self.frames:
            f.goal, f.fails, f.places = None, 0, {}
            f.cells, f.swept, f.unreached = set(), set(), set()
        self.valid = self._homing = False
        return True

    def _anchor(self, f: Frame, place: int) -> None:
        """A place seen from this start before with a pose integrated over fewer actions than
        the pose now: the pose is taken from there (if the two agree within what that many
        actions can drift); else the pose now is kept for the place if it is the better."""
        x, y, h = self.pose
        kept = f.places.get(place)
        if kept is not None and kept[3] < self.u and self.anchor:
            kx, ky, kh, ku = kept
            dh = abs((kh - h + math.pi) % (2 * math.pi) - math.pi)
            if math.hypot(kx - x, ky - y) <= 1.0 + 0.15 * self.u and dh <= 0.3 + 0.02 * self.u:
                self.pose, self.u = (kx, ky, kh), ku
            return
        if kept is None or self.u < kept[3]:
            f.places[place] = (x, y, h, self.u)

    def _link(self, f: Frame, place: int) -> None:
        """A start with no goal known, at a place seen from another start that knows one:
        where that goal is from here (the other start's pose of the place turned and moved
        onto the pose now). Two such places that agree within a drive and a half (from the
        same other start) give the goal from here, and homing begins (provisional: the
        first trial from here that reaches the goal replaces it)."""
        x, y, h = self.pose
        for g in self.frames:
            kept = g.places.get(place)
            if g is f or g.goal is None or kept is None:
                continue
            kx, ky, kh, _ = kept
            phi = h - kh
            c, s = math.cos(phi), math.sin(phi)
            gx, gy = g.goal[0] - kx, g.goal[1] - ky
            est = (x + c * gx - s * gy, y + s * gx + c * gy)
            seen = self._links.setdefault(id(g), [])
            for other in seen:
                if math.hypot(other[0] - est[0], other[1] - est[1]) <= 1.5:
                    f.goal = ((est[0] + other[0]) / 2, (est[1] + other[1]) / 2)
                    f.goal_actions, f.fails = 1 << 30, 0
                    self._links.clear()
                    self._homing, self._home_steps, self._home_budget = True, 0, -1.0
                    self._blocked_run, self._points, self._point = 0, None, None
                    self.events.append({"kind": "motion-linked", "action": None, "motion": None,
                                        "detail": "a start with no goal known met places seen "
                                                  "from another start: homing to its goal"})
                    return
            seen.append(est)
            del seen[:-8]

    def renumber(self, new_of: np.ndarray) -> None:
        """The place graph forgot places (old -> new, -1 forgotten)."""
        for f in self.frames:
            f.places = {int(new_of[p]): v for p, v in f.places.items()
                        if 0 <= p < len(new_of) and new_of[p] >= 0}

    def _integrate(self, action: str, blocked: bool, length: float | None = None) -> None:
        if not self.valid:
            return
        m = self.motion.get(action)
        if m is None:
            self.valid = False  # an action whose motion is not known: the path is lost
            return
        x, y, h = self.pose
        turn = m[0]
        length = m[1] if length is None else length
        if length and not blocked:
            x, y = x + length * math.cos(h), y + length * math.sin(h)
        self.pose = (x, y, h + turn)
        self.u += 1
        if self.sweep_on and self.frame is not None:
            c = (round(x), round(y))
            self.frame.cells.add(c)
            if self._sweeping:
                self.frame.swept.add(c)
                if blocked and length and self._cell is not None:
                    self.frame.unreached.add(self._cell)  # driving there ran into something
                    self._cell = None
        if self._homing:
            self._home_steps += 1
            self._blocked_run = self._blocked_run + 1 if blocked and length else 0
            if self._blocked_run >= 2:
                self._give_up("two drives in a row were blocked")

    def trial_begun(self, scene: Scene) -> None:
        """A trial began: its start is an earlier one's when the views are the same."""
        if self._run is not None:  # a run broken by the trial's end starts again
            self._run = Babble(self._run.action, [scene])
        if self._test is not None:  # so does a measure
            self._test.update(stage=0, n=0)
        best, frame = self.radius, None
        for f in self.frames:
            d = self.between(scene, f.start)
            if d <= best:
                best, frame = d, f
        if frame is None:
            frame = Frame(scene)
            self.frames.append(frame)
            if len(self.frames) > 64:
                self.frames.pop(0)
        self.frame = frame
        self.pose = (0.0, 0.0, 0.0)
        if self.ahead is not None:
            self.ahead.s = None  # a new start: how far the wall ahead is, not known
        self.valid = bool(self.motion)
        self._on_goal = []
        self._trial_log = []
        self._homing = self.valid and frame.goal is not None and frame.fails < 2
        self.u = 0
        self._home_steps = 0
        self._blocked_run = 0
        self._points = self._point = None
        self._links = {}
        self._home_budget = -1.0
        self._home_failed = False
        self._missed = False
        self._cell = None  # a square of another start's frame is not headed for from this one

    def on_goal(self) -> None:
        if self.valid:
            self._on_goal.append(self.pose[:2])
        self._homing = False
        self._sweeping = False

    def trial_ended(self, reached: bool, seek_actions: int) -> None:
        f = self.frame
        if f is None:
            return
        gx = gy = 0.0
        if reached and self._on_goal:
            gx = sum(p[0] for p in self._on_goal) / len(self._on_goal)
            gy = sum(p[1] for p in self._on_goal) / len(self._on_goal)
        if self._home_failed:
            f.fails += 1
        if reached and self._on_goal and f.goal is not None:
            f.held = math.hypot(gx - f.goal[0], gy - f.goal[1]) <= _HELD_WITHIN
        if reached and self._on_goal and (f.goal is None or f.fails >= 2
                                          or seek_actions <= f.goal_actions):
            f.goal, f.goal_actions, f.fails = (gx, gy), seek_actions, 0

    def goal_moved(self) -> None:
        """The goal moved: where it was from each start holds no more. With ``sweep`` the
        sweep begins; with ``sweep_sure`` only when this trial arrived where the goal was
        held from this start, the estimate borne out before, without the signal (sure that
        the goal is not there)."""
        sure = not self.sweep_sure or (self._missed and self.frame is not None and self.frame.held)
        for f in self.frames:
            f.goal, f.fails, f.held = None, 0, False
            f.swept, f.unreached = set(), set()
        self._homing = False
        if self.sweep_on and sure:
            self._sweeping, self._cell = True, None
            if self.valid and self.frame is not None:
                x, y, _ = self.pose
                self.frame.swept.add((round(x), round(y)))

    def sweep(self, allowed: Callable[[str], bool], actions: tuple[str, ...]) -> str | None:
        """After the goal moved (``sweep``): the step towards the nearest cell been in from this
        start and not since, nor found out of reach (a drive blocked on the way, no step
        nearer, or more steps than twice its cost then plus 4); None when there is none or
        the path is lost."""
        f = self.frame
        if not self._sweeping or not self.valid or f is None or not self.motion:
            return None
        for _ in range(8):
            chosen = self._cell is None or self._cell in f.swept or self._cell in f.unreached
            if chosen:
                left = f.cells - f.swept - f.unreached
                if not left:
                    return None
                self._cell = min(left, key=lambda c: (self._cost(self.pose, c), c))
                self._cell_steps = 0
            now = self._cost(self.pose, self._cell)
            if chosen:
                self._cell_budget = 2.0 * now + 4.0
            self._cell_steps += 1
            best = self._nearer(self._cell, allowed, actions)
            if best is None or best[0] >= now - 1e-9 or self._cell_steps > self._cell_budget:
                f.unreached.add(self._cell)  # as near as the actions get, or too long on the way
                self._cell = None
                continue
            return best[2]
        return None

    # ---- homing
    def _cost(self, pose: tuple[float, float, float], goal: tuple[float, float]) -> float:
        """Actions (roughly) from ``pose`` to the goal: the drives there and the turns to face it."""
        dx, dy = goal[0] - pose[0], goal[1] - pose[1]
        dist = math.hypot(dx, dy)
        if dist <= self.arrive:  # there: no turn is needed to face it
            return 0.0
        bearing = math.atan2(dy, dx) - pose[2]
        turn = min((abs(t) for t, _ in self.motion.values() if t), default=0.0)
        best = math.inf
        for _, length in self.motion.values():
            if length == 0:
                continue
            face = bearing if length > 0 else bearing - math.pi
            face = abs((face + math.pi) % (2 * math.pi) - math.pi)
            best = min(best, dist / abs(length) + (face / turn if turn > 0 else 0.0))
        return best

    def home(self, allowed: Callable[[str], bool], actions: tuple[str, ...]) -> str | None:
        """The homing step, None when not homing (or homing just gave up). Arrived where the
        goal was without the signal (or as near as the actions get), the agent searches round
        it: points a drive and two drives away (6 and 12 of them), the nearest first, for at
        most ``search`` more actions."""
        f = self.frame
        if not self._homing or not self.valid or f is None or f.goal is None:
            return None
        while True:
            target = self._point if self._points is not None else f.goal
            if target is None:
                self._give_up("searched round where the goal was, without the signal")
                return None
            x, y, _ = self.pose
            if math.hypot(target[0] - x, target[1] - y) <= self.arrive:
                if not self._arrived(f.goal):
                    return None
                continue
            now = self._cost(self.pose, target)
            if self._home_budget < 0:
                self._home_budget = self.slack * now + 4.0
            if self._home_steps > self._home_budget:
                self._give_up(f"{self._home_steps} steps, more than the way should cost")
                return None
            best = self._nearer(target, allowed, actions)
            if best is None or best[0] >= now - 1e-9:  # as near as the actions get
                if not self._arrived(f.goal):
                    return None
                continue
            return best[2]

    def _nearer(self, target: tuple[float, float], allowed: Callable[[str], bool],
                actions: tuple[str, ...]) -> tuple[float, int, str] | None:
        """The action whose learned motion from the pose now leaves ``target`` cheapest
        (its cost, its place among ``actions`` and its name; ties to the first listed)."""
        x, y, h = self.pose
        best = None
        for i, a in enumerate(actions):
            m = self.motion.get(a)
            if m is None or not allowed(a):
                continue
            turn, length = m
            if not turn and not length:
                continue
            q = (x + length * math.cos(h), y + length * math.sin(h), h + turn)
            c = self._cost(q, target)
            if best is None or (c, i) < best[:2]:
                best = (c, i, a)
        return best

    def _arrived(self, goal: tuple[float, float]) -> bool:
        """At the goal or a searched point without the signal: the next point (True), or the
        search given up (False)."""
        if self._points is None:
            self._missed = True
            if self.search <= 0:
                self._give_up("arrived where the goal was, without the signal")
                return False
            self._points = [(goal[0] + r * math.cos(2 * math.pi * k / n),
                             goal[1] + r * math.sin(2 * math.pi * k / n))
                            for r, n in ((1.0, 6), (2.0, 12)) for k in range(n)]
            self._home_budget = self._home_steps + self.search
            self.events.append({"kind": "homing-search", "action": None, "motion": None,
                                "detail": "arrived where the goal was, without the signal: "
                                          "searching round it"})
        elif self._point in self._points:
            self._points.remove(self._point)
        if not self._points:
            self._point = None
            return True
        x, y, _ = self.pose
        self._point = min(self._points, key=lambda p: (math.hypot(p[0] - x, p[1] - y), p))
        return True

    def _give_up(self, why: str) -> None:
        self._homing = False
        self._home_failed = True
        self.events.append({"kind": "homing-gave-up", "action": None, "motion": None, "detail": why})
