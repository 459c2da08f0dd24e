"""Heading straight for where the goal signal came: localisation in the agent's own map.

A rat in the water maze does not only steer by the cues on the walls: it also
keeps track of its own movements (path integration) and knows where in the
room the platform was. The agent does the same when its world offers an
*efference copy*, the nominal motion each action name commands
(``world.motions``: inches ahead, degrees left; the arena has it, scripted
worlds do not):

- its frame is the first start's (the robot at the origin, heading 0); a
  particle filter over poses in that frame (engine/given/localise.py) moves by
  the commanded motions and is weighed by the views, against the map of where
  each place was seen (optionally, a view not mapped yet by the mapped places it
  looks most like); a drive whose scene did not change (the robot pushing
  against a wall) moves it by nothing;
- where the goal signal came is remembered in the frame: the mean of the
  filter's estimates with the signal on, fused with what it remembered when
  they agree and replacing it when they do not and homing missed it (the goal
  moved) or the new one is the surer, or when homing went round it in vain and
  the signal came beyond the rings searched;
- each start is recognised by its scene (the goal list's similarity); a start
  seen before begins the filter at its pose, a new one begins it lost (guesses
  drawn from the map), and its pose is learned where the signal first comes
  (the filter's pose less the motion commanded since the trial began; without
  a signal, where the filter was first sure); a trial that reached the goal
  within ``direct`` actions gives its start a vector, the commanded motion from
  the start to the goal, which later trials from there follow on the commanded
  motion alone (dropped when it misses);
- when the filter is sure of the pose and the goal position is known, the
  agent turns towards it and drives; arriving within ``arrive`` inches without
  the signal, it searches rings around it; when that fails too (or takes more
  than ``budget`` actions) homing missed, and the agent goes back to its goal
  scenes for the rest of the trial. While the filter is unsure, the goal scenes
  and the places lead.

Nothing here reads the world's pose: the estimates are the agent's own, and
they drift with the noise and slip of the motors and slide with walls, which is
why a miss falls back on the goal scenes. A fault that rewires the motors (a
swap) makes the commanded motions wrong; the views then disagree with them and
the filter stays unsure, so the goal scenes lead until the rules are relearned.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import MISSING, dataclass, field, fields
from typing import Any

import numpy as np

from sbl_lang.terms import Scene

from . import corners as C
from .localise import LocaliseConfig, ParticleFilter, ViewMap
from .slam import Slam, SlamConfig

#: the views solved whose floor tells how well the solved box fits (the latest)
FLOOR_VIEWS = 400


@dataclass
class HomingConfig:
    """How the agent homes.

    ``blocked``: a scene distance under which a drive counts as blocked by a wall;
    ``arrive``: inches from a point that count as there; ``rings`` and
    ``ring_points``: the circles around the remembered position searched when the
    signal is not there (inches, and points on each; the defaults put neighbouring
    points about 6 inches apart, so the search does not step over a goal region of
    about that size, and stay within 8 inches, since where the signal comes the
    filter is mostly 1-6 inches from the remembered position); ``budget``: the
    actions homing and its search may take in a trial; ``moved``: how many standard
    deviations a new goal position may be from the remembered one and still be the
    same place; ``sure`` (inches) and ``sure_heading`` (degrees): the filter's
    spread under which the agent starts homing, ``keep`` and ``keep_heading`` the
    spread under which it goes on; ``guess``: the share of the weight near the
    likeliest guess with which the agent homes on that guess while it is not sure
    (1: never); ``direct``: a trial that found the goal within this many actions
    from its start gives that start a vector (the commanded motion from the start to
    the goal, trusted on its own: over a few actions it drifts little), which later
    trials from there follow (0: never); ``mapped``: the spread (inches) under which
    the filter's estimate enters the map; ``similar``: a view whose own place is not
    in the map weighs the guesses by the poses of the ``similar_places`` mapped places
    nearest to it in scene distance, within this distance (0: never, the default),
    each pose's variance widened by ``similar_widen`` square inches (a look-alike is
    weaker evidence than a second sight of the place; docs/notes/agent-log.md has what 0.25
    does: it pays with a map without error, not yet with the agent's own).
    ``map_lost``: a trial begun lost (at a new start) maps its views before the goal
    signal has come in it, too (False, the default: only after it, from the view after
    the first signal at which the filter was within ``mapped``; True: the agent before
    this was measured). A lost filter is often sure of a look-alike; what it
    maps then is where it wrongly thought it was, and misleads every later trial, while
    the signal pulls the filter to the remembered goal, so from then on its poses are
    the goal's. It changes nothing in a trial from a known start. docs/notes/agent-log.md has
    what it does: E5's trials 5-9 a paired geometric mean of 0.865 over 120 seeds with
    the draws split, 0.96 over 150 with one generator (a median of 4.12 times the
    oracle to 4.02), and E6 unchanged (its start never moves).

    Three more options, off by default: ``drift``, square inches per action of its
    trial added to the variance by which a pose where the signal came is fused with
    the remembered goal (the filter is often surer than the motion it has summed
    warrants, and a long first trial pins the goal where it drifted to);
    ``anchor_start``, a start seen before is turned, where the signal comes, so that
    the motion commanded from it leads to the remembered goal (the filter's heading
    is the start's plus the turns, so without it an error in the start's heading
    stays); ``start_within``, a new start's pose is learned only from a signal within
    this many actions of it (the motion summed over a longer trial, with its walls,
    is too far off; the start stays unknown and the next trial from it begins lost;
    0: always). docs/notes/agent-log.md has what they do: together they take the arena's E5
    from a median of 3.9 times the oracle to 3.4 over 30 seeds, and make E6 worse.

    Three more serve the hidden goal after it moved (engine/agent/life.py), on by
    default since they were measured together (off before): ``tried_by_homing``, the goal
    scenes met on the signal within the rings of the remembered goal count as tried when
    homing went round it in vain in a trial begun at a known start; ``sweep``, the actions
    a trial may spend sweeping the box lane by lane (engine/given/sweep.py) once the goal
    is concluded moved, before the place search (0: never; 150, the default, is what was
    measured); ``forget_moved``, on the goal list (engine/agent/goals.py): the scenes
    listed when the goal was concluded moved are not tracked again, nor needed for the
    next "moved", until one is met on the goal again, so after a second move the first
    place's scenes are not tried one by one. docs/notes/agent-log.md has what they do: E6's new
    place found sooner than trial 1 after 68 of 96 moves (seeds 1-48) instead of 36, and
    E5's trials 5-9 as before (seeds 1-150, the paired geometric mean 1.03).

    ``tour`` (off by default) orders the search round the remembered position to cost
    fewer turns: from it straight on, along the heading, to the nearest point of each
    ring in turn, then round the outermost ring to the left, then the inner rings' other
    points, where by default the nearest point left comes next, which often lies behind
    the robot (half a circle of turns for a few inches). ``benchmarks/ring_search.py``
    compares the orders in free space; docs/notes/agent-log.md has what it does in whole runs:
    E5's trials 5-9 from a median of 4.1 times the oracle to 3.5 over 150 seeds (the
    paired geometric mean 0.92, within the spread between seeds), and E6 worse.

    ``slam`` (on by default) keeps a metric map in a world that offers its camera's lens
    (engine/given/slam.py): at the end of each trial every pose of the life (the last
    ``SlamConfig.window`` of a longer one), the walls' corners and the goal are solved
    together, and the solution moves the map of views, the starts and the goal (``metric``:
    its settings). In a trial begun lost, each view that
    shows a known corner weighs the guesses by the bearing they predict (``corner_sigma``
    degrees), after drawing the share ``corner_fresh`` of them afresh where they would see
    the corner so (``corner_lost`` at the trial's first view), at most ``corner_reach``
    inches from it; ``corners_known`` weighs the trials from a known start so too.
    docs/notes/agent-log.md has what it does: E5's trials 5-9 from a median of 4.02 times the oracle
    to 2.25 over seeds 1-150 (the paired geometric mean 0.55), at twice the oracle or below
    in 60 runs instead of 26 (with ``floor_sigma``: 1.42 and 111); and E6 worse: the new
    place found sooner than trial 1 after 55 of 96 moves instead of 68, until ``map_moved``
    (69 of 96).

    ``map_moved`` (on) lets the map decide, in a trial whose homing missed the goal,
    whether the platform moved: the trial's signals join it as a new stay of the
    platform, which is merged back into the one before when the two solved points lie
    within ``arrive`` and the widest ring of each other; without it the filter's
    estimates with the signal on decide, and they are drawn towards the remembered goal.
    With it, too, where each goal scene was met (for ``tried_by_homing``) is the map's
    solved pose of that moment once solved, not the filter's at the time.

    ``floor_sigma`` (rows; 0: off) weighs the guesses of a trial begun lost (of every trial,
    with ``floor_known``) by how much floor each would see, the walls being the lines
    between the solved corners and the camera's design giving the rows of floor below a
    wall so far away (``corners.floor_likelihood``): a bearing to a corner says in which
    direction the robot is, the floor how far. The box is used only while it explains the
    floor seen at the solved poses within ``floor_fit`` rows per column (median), and only at
    a view that also shows a known corner (``floor_alone``: at every view; the floor alone
    is one number for a pose's three, and sharp enough to leave a few guesses on a wrong one).
    docs/notes/agent-log.md has what it does: E5's trials 5-9 from a median of 2.25 times the oracle
    to 1.42 over seeds 1-150 (the paired geometric mean 0.70), at twice the oracle or below
    in 111 runs instead of 62; E6 unchanged (no trial there begins lost).
    """

    enabled: bool = True
    blocked: float = 0.03
    arrive: float = 3.0
    rings: tuple[float, ...] = (4.0, 8.0)
    ring_points: tuple[int, ...] = (4, 8)
    budget: int = 60
    moved: float = 3.0
    sure: float = 5.0
    sure_heading: float = 15.0
    keep: float = 9.0
    keep_heading: float = 25.0
    guess: float = 0.3
    direct: int = 20
    mapped: float = 10.0
    similar: float = 0.0
    similar_places: int = 3
    similar_widen: float = 16.0
    drift: float = 0.0
    anchor_start: bool = False
    start_within: int = 0
    sweep: int = 150
    tried_by_homing: bool = True
    forget_moved: bool = True
    tour: bool = False
    map_lost: bool = False
    slam: bool = True
    corners_known: bool = False
    corner_sigma: float = 4.0
    corner_fresh: float = 0.02
    corner_lost: float = 0.3
    corner_reach: float = 60.0
    map_moved: bool = True
    floor_sigma: float = 0.5
    floor_known: bool = False
    floor_alone: bool = False
    floor_fit: float = 6.0
    localise: LocaliseConfig = field(default_factory=LocaliseConfig)
    metric: SlamConfig = field(default_factory=SlamConfig)


@dataclass
class StartMemory:
    """A start the agent has been put at, and its pose in the agent's frame (None: not known yet)."""

    scene: Scene
    pose: tuple[float, float, float] | None = None
    variance: float = math.inf
    trials: int = 0
    #: the commanded motion from this start to where the signal came, in a trial short
    #: enough (``direct`` actions) for the sum to be trusted on its own
    vector: tuple[float, float] | None = None


@dataclass
class Homing:
    """The agent's frame, its map of views, its pose guesses, the starts and the goal position."""

    motions: Mapping[str, tuple[float, float]]
    same_start: Callable[[Scene, Scene], bool]
    rng: np.random.Generator
    config: HomingConfig = field(default_factory=HomingConfig)
    starts: list[StartMemory] = field(default_factory=list)
    view_map: ViewMap = field(default_factory=ViewMap)
    #: where the goal signal came, in the agent's frame, and its variance (square inches)
    goal: tuple[float, float] | None = None
    goal_variance: float = math.inf
    start: StartMemory | None = None
    missed: bool = False
    homing_steps: int = 0
    x: float = 0.0
    y: float = 0.0
    heading: float = 0.0
    #: homing in this trial steers by the start's vector (the commanded motion alone)
    _direct: bool = False
    #: the filter is sure enough of the pose to home, or homes on its likeliest guess
    sure: bool = False
    guessing: bool = False
    #: actions integrated in this life, and in this trial
    steps: int = 0
    trial_steps: int = 0
    filter: ParticleFilter = field(init=False)
    _todo: list[tuple[float, float]] = field(default_factory=list)
    #: this trial's estimates with the signal on: x, y, the filter's variance, and the
    #: drift's (``drift`` times the actions of the trial so far)
    _signal: list[tuple[float, float, float, float]] = field(default_factory=list)
    #: the remembered goal's variance without the drift, for telling whether two agree
    _goal_agree: float = math.inf
    #: the commanded motion summed since the trial began, and the start's pose it gave
    #: when the filter was first sure in this trial (a new start's pose)
    _odometry: tuple[float, float, float] = (0.0, 0.0, 0.0)
    _start_guess: tuple[float, float, float] | None = None
    #: the signal came in this trial after more than ``start_within`` actions
    _late_signal: bool = False
    #: homing went to the remembered place and round its rings without the signal, this trial
    _searched_in_vain: bool = False
    #: the last action was a drive the blocked test caught
    last_blocked: bool = False
    #: the filter's spread (inches) after the last action
    filter_spread: float = math.inf
    #: this trial began at a start whose pose was known (the filter began there, not lost)
    _began_known: bool = False
    #: the camera's design (``world.lens``): without it there are no corners and no metric map
    lens: C.Lens | None = None
    #: which colour is the floor, counted from the views
    floor: C.Floor = field(default_factory=C.Floor)
    #: the metric map (``slam``, with a lens)
    metric: Slam | None = None
    #: the nodes of this trial at which the signal came (they join the map at its end)
    _signal_nodes: list[int] = field(default_factory=list)
    #: the walls of the solved corners, and the corners they are of
    _box: np.ndarray | None = None
    _box_key: tuple | None = None
    #: the floor each view showed (pixels), by the metric map's node it was seen at
    _floors: list[tuple[int, float]] = field(default_factory=list)
    #: how well the solved box explains the floor seen (median rows per column off)
    box_fit: float = math.inf

    def __post_init__(self) -> None:
        self.view_map.keep = self.config.localise.records
        self.filter = ParticleFilter(self.rng, self.config.localise)

    def see_with(self, lens: C.Lens) -> None:
        """The world's camera: with it (and ``slam``) the corners are seen and the map solved."""
        self.lens = lens
        if self.config.slam and self.metric is None:
            self.metric = Slam(self.config.metric)
            self.metric.renumbered.append(self._renumber_nodes)

    def _renumber_nodes(self, k: int, dropped: np.ndarray) -> None:
        """The metric map dropped its first ``k`` nodes (``Slam.compact``; their solved poses
        ``dropped``): the views seen at them keep the pose they were last moved to and no
        longer follow the map (node -1), the floors seen at them go, the rest move down."""
        for rows in self.view_map.records.values():
            nodes = rows[:, 5]
            rows[:, 5] = np.where(nodes >= k, nodes - k, np.where(nodes >= 0, -1.0, nodes))
        self._floors = [(nd - k, size) for nd, size in self._floors if nd >= k]
        self._signal_nodes = [nd - k for nd in self._signal_nodes if nd >= k]

    def _corners(self, scene: Scene | None, fresh: float) -> None:
        """The corners a view shows: recorded in the metric map and, in a trial begun lost
        (or in every trial, with ``corners_known``), weighing the guesses by the bearings the
        solved corners predict, after drawing the share ``fresh`` of them afresh where they
        would see a known corner as the view does; then, with ``floor_sigma`` (in a trial
        begun lost, or in every trial with ``floor_known``), at a view that shows a known
        corner (or any, with ``floor_alone``), weighing them by how much floor they would see
        between them and the walls of the solved corners (``corners.box``)."""
        m, c = self.metric, self.config
        if m is None or self.lens is None or scene is None:
            return
        self.floor.count(scene)
        floor = self.floor.colour()
        seen = C.observe(scene, self.lens, floor)
        m.see(seen)
        size = C.floor_seen(scene, next(iter(floor))) if self.lens.sees_floor and len(floor) == 1 else None
        if size is not None:
            self._floors.append((m.node, size))
        if not m.corners:
            return
        f = self.filter
        corner = any(k in m.corners for k in seen)
        if seen and (not self._began_known or c.corners_known):
            k = round(fresh * len(f.x))
            if k:
                guesses = C.draw(self.rng, seen, m.corners, k, c.corner_reach, math.radians(2.0))
                if guesses is not None:
                    f.put(self.rng.choice(len(f.x), size=k, replace=False), *guesses)
            like = C.likelihood(f.x, f.y, f.h, seen, m.corners, math.radians(c.corner_sigma))
            if like is not None:
                f.weigh(like)
        if (size is not None and c.floor_sigma > 0 and (not self._began_known or c.floor_known)
                and (corner or c.floor_alone)):
            walls = self._walls()
            if walls is not None:
                f.weigh(C.floor_likelihood(f.x, f.y, f.h, size, walls, self.lens, c.floor_sigma))

    def _walls(self) -> np.ndarray | None:
        """The box's walls between the solved corners (``corners.box``), if they explain the
        floor seen where the solution put the robot (a median error of at most
        ``floor_fit`` rows per column over the latest ``FLOOR_VIEWS`` (400) views solved; a corner solved far
        off gives a box that does not), kept until the solution changes."""
        m = self.metric
        assert m is not None and self.lens is not None
        key = (tuple(sorted(m.corners.items())), len(m.poses))
        if self._box_key != key:
            walls = C.box(m.corners)
            self.box_fit = math.inf
            if walls is not None:
                seen = np.array([r for r in self._floors if r[0] < len(m.poses)][-FLOOR_VIEWS:]).reshape(-1, 2)
                if len(seen):
                    p = m.poses[seen[:, 0].astype(int)]
                    error = C.floor_predicted(p[:, 0], p[:, 1], p[:, 2], walls, self.lens) - seen[:, 1] / self.lens.width
                    self.box_fit = float(np.median(np.abs(error)))
            self._box_key = key
            self._box = walls if self.box_fit <= self.config.floor_fit else None
        return self._box

    def _solve_map(self) -> None:
        """Solve the metric map and put its solution in: the poses of the map of views, the
        starts' poses (other than the first, the frame's origin) and the goal's."""
        m = self.metric
        if m is None or not m.solve():
            return
        p = m.poses
        for rows in self.view_map.records.values():
            nodes = rows[:, 5].astype(int)
            ok = (nodes >= 0) & (nodes < len(p))
            rows[ok, 0:3] = p[nodes[ok]]
        del self._floors[:-FLOOR_VIEWS]  # all solved now: the latest are all _walls reads
        first = m.start_poses()
        for i, s in enumerate(self.starts):
            if i and s.pose is not None and i in first:
                s.pose = first[i]
        if self.goal is not None and m.stay in m.goals:
            self.goal = m.goals[m.stay]

    def _signals_join(self, moved: bool) -> None:
        """This trial's signals join the metric map, on a new stay of the platform if it moved."""
        if self.metric is None:
            return
        if moved:
            self.metric.moved()
        for node in self._signal_nodes:
            self.metric.signal(node)

    # ---- trials
    def begin_trial(self, scene: Scene, place: int | None) -> StartMemory:
        """A trial starts here: the start remembered or recorded, the guesses where it is."""
        self.missed = False
        self.homing_steps = 0
        self._signal = []
        self._odometry = (0.0, 0.0, 0.0)
        self._start_guess = None
        self._late_signal = False
        self._searched_in_vain = False
        self.trial_steps = 0
        for s in self.starts:
            if self.same_start(scene, s.scene):
                self.start = s
                break
        else:
            self.start = StartMemory(scene, (0.0, 0.0, 0.0) if not self.starts else None)
            self.starts.append(self.start)
        self._direct = self.config.direct > 0 and self.start.vector is not None
        self._began_known = self.start.pose is not None
        if self.start.pose is not None:
            self.filter.at(self.start.pose)
        else:
            self.filter.anywhere(self.view_map, place)
            self.filter.see(self.view_map, place, self.steps - self.config.localise.recent)
        self._signal_nodes = []
        if self.metric is not None:
            self.metric.begin(self.starts.index(self.start), (self.x, self.y, self.heading))
        self._corners(scene, self.config.corner_lost)
        self._update_estimate(place)
        if self.metric is not None:
            self.metric.guess[-1] = (self.x, self.y, self.heading)
        return self.start

    def end_trial(self, reached: bool) -> tuple[float, float] | None:
        """Learn the start's pose if it was new, and where the signal came (None: it never came).

        The filter's estimates with the signal on are averaged, each weighing
        by the inverse of its variance (the filter's, plus the drift's); the
        result is fused with the remembered position, by those variances, when
        they agree (within ``moved`` standard deviations of the filter's alone)
        and replaces it when they do not and homing missed it in this trial (the
        goal moved) or the new one is the surer; and when homing went round the
        remembered position in vain and the signal came beyond the rings.
        """
        s = self.start
        if s is None:
            return None
        s.trials += 1
        if s.pose is None and self._start_guess is not None and not (reached and self._late_signal):
            s.pose = self._start_guess  # no signal came: the first sure pose's
        if reached and self.missed and self._moved_by_map():
            return self.goal
        if not reached or not self._signal:
            self._solve_map()
            return None
        w = [1.0 / (v + d + 1.0) for (_, _, v, d) in self._signal]
        total = sum(w)
        gx = sum(p[0] * k for p, k in zip(self._signal, w)) / total
        gy = sum(p[1] * k for p, k in zip(self._signal, w)) / total
        var, agree = self._signal_variances()
        if self.goal is None:
            self.goal, self.goal_variance, self._goal_agree = (gx, gy), var, agree
            self._signals_join(moved=False)
        else:
            apart = math.dist(self.goal, (gx, gy))
            # homing searched the remembered place and its rings in vain, and the signal came
            # beyond them: the goal moved, however unsure both positions are
            moved = self._searched_in_vain and apart > self.reach
            if not moved and apart <= self.config.moved * math.sqrt(agree + self._goal_agree) + self.config.arrive:
                k = self.goal_variance / (self.goal_variance + var)
                self.goal = (self.goal[0] + k * (gx - self.goal[0]), self.goal[1] + k * (gy - self.goal[1]))
                self.goal_variance = (1 - k) * self.goal_variance
                self._goal_agree = self._goal_agree * agree / (self._goal_agree + agree)
                self._signals_join(moved=False)
            elif moved or self.missed or var < self.goal_variance:
                self.goal, self.goal_variance, self._goal_agree = (gx, gy), var, agree
                self._signals_join(moved=True)
        self._solve_map()
        return self.goal

    @property
    def reach(self) -> float:
        """How far round the remembered goal homing searches: ``arrive`` and the widest ring."""
        return self.config.arrive + max(self.config.rings, default=0.0)

    @property
    def follows_map(self) -> bool:
        """Where goal scenes were met is taken from the metric map once solved (``map_moved``)."""
        return self.metric is not None and self.config.map_moved

    @property
    def map_node(self) -> int:
        """The metric map's current node (-1: no map)."""
        return self.metric.node if self.metric is not None else -1

    def where_met(self, met: Sequence[tuple[float, float, int, bool]]) -> list[tuple[float, float]]:
        """Where a goal scene was met on the signal (x, y, node, the filter sure): at the metric
        map's solved pose of the node once solved (``follows_map``), else where the filter had
        it, if it was sure."""
        solved = self.metric.poses if self.follows_map and self.metric is not None else None
        out = []
        for x, y, node, sure in met:
            if solved is not None and 0 <= node < len(solved):
                out.append((float(solved[node, 0]), float(solved[node, 1])))
            elif sure:
                out.append((x, y))
        return out

    def _moved_by_map(self) -> bool:
        """In a trial whose homing missed the goal, the metric map decides whether the platform
        moved (``map_moved``): the trial's signals join it on a new stay, it is solved, and
        the stay is merged back into the one before when the two solved points lie within
        ``arrive`` and the widest ring of each other. False when the map cannot decide (no
        map, no signal, or no point solved for the stay before), and the filter's
        estimates decide as without a map."""
        m = self.metric
        if not self.config.map_moved or m is None or not self._signal_nodes or m.stay not in m.goals:
            return False
        before = m.stay
        self._signals_join(moved=True)
        self._solve_map()
        new = m.goals.get(m.stay)
        if new is None or math.dist(new, m.goals[before]) <= self.reach:
            m.unmove()
            self._solve_map()
            return True
        self.goal = m.goals[m.stay]
        self.goal_variance, self._goal_agree = self._signal_variances()
        return True

    def _signal_variances(self) -> tuple[float, float]:
        """This trial's signals' variance, with the drift's and without (for telling whether
        two positions agree): the least of each, plus one; the spread ``mapped`` allows, when
        the filter was never sure on the signal."""
        unsure = self.config.mapped ** 2
        var = min((v + d for (_, _, v, d) in self._signal), default=unsure) + 1.0
        agree = min((v for (_, _, v, _) in self._signal), default=unsure) + 1.0
        return var, agree

    # ---- moving
    def look_alikes(self, place: int | None, distances: Callable[[], np.ndarray]) -> list[int]:
        """The mapped places that stand in for a view whose own place is not mapped: the
        ``similar_places`` nearest to it by ``distances()`` (the scene distance to every
        place), within ``similar``; none when its place is mapped or ``similar`` is 0."""
        c, records = self.config, self.view_map.records
        if not c.similar or (place is not None and place in records):
            return []
        d = distances()
        near = [int(i) for i in np.argsort(d, kind="stable") if d[i] <= c.similar and int(i) in records]
        return near[: c.similar_places]

    def moved_by(self, action: str, blocked: bool, on_goal: bool, place: int | None,
                 look_alikes: Sequence[int] = (), scene: Scene | None = None) -> None:
        """One commanded motion and the view after it: move the guesses, weigh them by the
        view's place (or by ``look_alikes``, when given: ``look_alikes()`` gives them for a
        view whose place is not mapped), map the view."""
        ahead, turn = self.motions.get(action, (0.0, 0.0))
        f = self.filter
        f.move(ahead, turn, blocked)
        self.last_blocked = bool(ahead) and blocked
        ox, oy, oh = self._odometry
        oh = oh + math.radians(turn)
        if ahead and not blocked:
            ox, oy = ox + ahead * math.cos(oh), oy + ahead * math.sin(oh)
        self._odometry = (ox, oy, oh)
        self.steps += 1
        self.trial_steps += 1
        recent = self.steps - self.config.localise.recent
        if self.metric is not None:
            self.metric.move(ahead, turn, blocked, (self.x, self.y, self.heading))
        if look_alikes:
            rows = np.vstack([self.view_map.records[p] for p in look_alikes])
            f.see_rows(rows, recent, self.config.similar_widen)
        else:
            f.see(self.view_map, place, recent)
        self._corners(scene, self.config.corner_fresh)
        if on_goal and self.goal is not None:
            f.near(self.goal, self.goal_variance + self.config.arrive ** 2)
        first = on_goal and not self._signal
        spread = self._update_estimate(place)
        if self.metric is not None:
            self.metric.guess[-1] = (self.x, self.y, self.heading)
            if on_goal:
                self._signal_nodes.append(self.metric.node)
        if on_goal and spread <= self.config.mapped:
            self._signal.append((self.x, self.y, spread * spread, self.config.drift * self.trial_steps))
        if first:
            self._late_signal = 0 < self.config.start_within < self.trial_steps
        new_start = self.start is not None and self.start.pose is None
        if first and spread <= self.config.mapped and not (self._late_signal and new_start):
            self._start_from_here(spread)
        if first and self.trial_steps <= self.config.direct and self.start is not None:
            self.start.vector = (ox, oy)

    def _start_from_here(self, spread: float) -> None:
        """The start's pose: this pose less the motion commanded since the trial began,
        fused with what was known of it (the first start is the frame's origin and stays)."""
        s = self.start
        if s is None or s is self.starts[0]:
            return
        ox, oy, _ = self._odometry
        if (self.config.anchor_start and s.pose is not None and s.variance < math.inf
                and self.goal is not None and math.hypot(ox, oy) >= 6.0):
            # the robot is at the goal: turn the known start so that the motion commanded
            # since it leads to the goal, and slide it along that line to the right length
            px, py, _ = s.pose
            gx, gy = self.goal
            guess = self._start_behind(gx, gy, math.atan2(gy - py, gx - px) - math.atan2(oy, ox))
        else:
            guess = self._start_seen_from_here()
        var = spread * spread + 1.0
        if s.pose is None or s.variance == math.inf:
            s.pose, s.variance = guess, var
            return
        k = s.variance / (s.variance + var)
        px, py, ph = s.pose
        s.pose = (px + k * (guess[0] - px), py + k * (guess[1] - py), _wrap(ph + k * _wrap(guess[2] - ph)))
        s.variance = (1 - k) * s.variance

    def _update_estimate(self, place: int | None) -> float:
        """The filter's mean becomes the agent's pose; a sure one enters the map."""
        x, y, h, spread, heading_spread = self.filter.estimate()
        self.x, self.y, self.heading = x, y, h
        self.filter_spread = spread
        c = self.config
        if self.homing_steps and not self.missed:
            self.sure = spread <= c.keep and heading_spread <= c.keep_heading
        else:
            self.sure = spread <= c.sure and heading_spread <= c.sure_heading
        self.guessing = False
        if not self.sure and c.guess < 1.0:
            mx, my, mh, mass = self.filter.mode(c.sure, c.sure_heading)
            if mass >= c.guess:
                self.guessing = True
                self.x, self.y, self.heading = mx, my, mh
        if place is not None and spread <= c.mapped and (c.map_lost or self._began_known or self._signal):
            self.view_map.add(place, x, y, h, spread * spread, self.steps, self.map_node)
        if self.sure and self.start is not None and self.start.pose is None and self._start_guess is None:
            self._start_guess = self._start_seen_from_here()
        return spread

    def _start_seen_from_here(self) -> tuple[float, float, float]:
        """Where the trial began, by this pose less the motion commanded since."""
        return self._start_behind(self.x, self.y, self.heading - self._odometry[2])

    def _start_behind(self, x: float, y: float, start_heading: float) -> tuple[float, float, float]:
        """The start's pose, for a start facing ``start_heading`` from which the motion
        commanded since the trial began leads to (x, y)."""
        ox, oy, _ = self._odometry
        sh = _wrap(start_heading)
        c, s = math.cos(sh), math.sin(sh)
        return (x - (c * ox - s * oy), y - (s * ox + c * oy), sh)

    # ---- choosing
    def _control(self) -> tuple[tuple[float, float, float], tuple[float, float] | None]:
        """The pose homing steers by and the point it steers to: the commanded motion summed
        since the start and the start's vector, or the filter's pose and the goal in the map."""
        if self._direct and self.start is not None and self.start.vector is not None:
            return self._odometry, self.start.vector
        return (self.x, self.y, self.heading), self.goal

    def _waypoints(self, goal: tuple[float, float]) -> list[tuple[float, float]]:
        """Where to look, in order: the remembered position, then rings around it."""
        out = [goal]
        for radius, n in zip(self.config.rings, self.config.ring_points):
            out.extend(_ring(goal, radius, n))
        return out

    def _tour(self, goal: tuple[float, float], heading: float) -> list[tuple[float, float]]:
        """The ring points as one round (``HomingConfig.tour``): out along ``heading`` to the
        point of each ring nearest that bearing, round the outermost ring to the left from
        there, then the inner rings' other points, outer ring first, each ring to the right
        (back the way the round came)."""
        rings = list(zip(self.config.rings, self.config.ring_points))
        out: list[tuple[float, float]] = []
        after: list[tuple[float, float]] = []
        for i, (radius, n) in enumerate(rings):
            if not n:
                continue
            first = min(range(n), key=lambda k: abs(_wrap(2 * math.pi * k / n - heading)))
            points = _ring(goal, radius, n, first)
            if i == len(rings) - 1:
                out.extend(points)
            else:
                out.append(points[0])
                after = points[1:][::-1] + after
        return out + after

    @property
    def searching(self) -> bool:
        """Homing got to the point it steers to (the remembered position, or the end of the
        start's vector) without the signal and is going round the rings about it."""
        return (self.homing_steps > 0 and not self.missed
                and len(self._todo) < 1 + sum(self.config.ring_points))

    @property
    def searched_in_vain(self) -> bool:
        """Homing went to the remembered place and round its rings without the signal, this trial."""
        return self._searched_in_vain

    @property
    def began_known(self) -> bool:
        """This trial began at a start whose pose was known, so the filter began there, not lost."""
        return self._began_known

    @property
    def by_vector(self) -> bool:
        """Homing in this trial steers by the start's vector, on the commanded motion alone."""
        return self._direct

    @property
    def active(self) -> bool:
        if not self.config.enabled or self.missed:
            return False
        if self._direct:
            return True
        return self.goal is not None and (self.sure or self.guessing)

    def choose(self, allowed: Callable[[str], bool]) -> tuple[str | None, str | None]:
        """(action, why homing stopped): the next action towards the remembered position
        (then around it), or None and, the first time, the reason it is a miss."""
        if not self.active:
            return None, None
        pose, goal = self._control()
        if goal is None:
            return None, None
        if self.homing_steps == 0:
            self._todo = self._waypoints(goal)
        here = (pose[0], pose[1])
        while self._todo and math.dist(self._todo[0], here) <= self.config.arrive:
            at_centre = len(self._todo) == 1 + sum(self.config.ring_points)
            self._todo.pop(0)
            if not self._todo:
                break
            if not self.config.tour:  # the nearest of the rest next
                self._todo.sort(key=lambda p: math.dist(p, here))
            elif at_centre:  # the whole round, in order, from here and this heading
                self._todo = self._tour(goal, pose[2])
        if not self._todo:
            self._searched_in_vain = True
            return None, self._miss("at the remembered place and around it without the goal signal")
        if self.homing_steps >= self.config.budget:
            return None, self._miss(f"not there in {self.homing_steps} actions")
        best = self._steer(pose, self._todo[0], allowed)
        if best is None:
            return None, self._miss("advice forbids every way on")
        self.homing_steps += 1
        return best, None

    def _steer(self, pose: tuple[float, float, float], t: tuple[float, float],
               allowed: Callable[[str], bool]) -> str | None:
        """Facing ``t`` (within half the smallest turn): the longest drive ahead; else the turn
        that brings the heading nearest to facing it."""
        error = math.degrees(_wrap(math.atan2(t[1] - pose[1], t[0] - pose[0]) - pose[2]))
        ok = {a: m for a, m in self.motions.items() if allowed(a)}
        turns = [abs(m[1]) for m in ok.values() if m[1] and not m[0]]
        half = (min(turns) if turns else 30.0) / 2 + 1.0
        drive = longest_drive(self.motions, allowed)
        if abs(error) <= half and drive is not None:
            return drive
        options = [(abs(error - m[1]), a) for a, m in ok.items() if m[1] and not m[0]]
        if not options:
            return drive
        return min(options)[1]

    def _miss(self, why: str) -> str:
        """Homing is over for this trial; a start's vector that missed no longer leads to the goal."""
        self.missed = True
        if self._direct and self.start is not None:
            self.start.vector = None
            why += " (by the way from this start)"
        return why


_TRUE, _FALSE = ("true", "yes", "on", "1"), ("false", "no", "off", "0")
#: numbers in ASCII digits: int() and float() also read '٣', '1_0', 'inf' and 'nan'
_WHOLE = re.compile(r"[0-9]+")
_REAL = re.compile(r"[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?")
#: settings that are shares of a whole, from 0 to 1
_SHARES = frozenset(("guess", "corner_fresh", "corner_lost"))
#: settings that must be more than 0 (inches within which a point counts as reached)
_POSITIVE = frozenset(("arrive",))


def _read(kind: type, text: str) -> int | float:
    t = text.strip()
    if not (_WHOLE if kind is int else _REAL).fullmatch(t):
        raise ValueError(text)
    return kind(t)


def setting_from_text(name: str, text: str) -> Any:
    """A HomingConfig field's value from text, by the type of its default: true or false (also
    yes/no, on/off, 1/0), a whole number, a number, or numbers separated by commas (``rings``,
    ``ring_points``); numbers are finite, in ASCII digits and 0 or more, shares at most 1,
    ``arrive`` and the radii of ``rings`` more than 0, each ring at least 1 point. Never
    evaluated; ValueError says what is wrong."""
    known = {f.name: f.default for f in fields(HomingConfig) if f.default is not MISSING}
    if name not in known:
        raise ValueError(f"no homing setting named '{name}' (the settings: {', '.join(sorted(known))})")
    default, value = known[name], text.strip()
    try:
        if isinstance(default, bool):
            if value.lower() not in _TRUE + _FALSE:
                raise ValueError
            return value.lower() in _TRUE
        if isinstance(default, tuple):
            kind = type(default[0]) if default else float
            number: Any = tuple(_read(kind, v) for v in value.split(",") if v.strip())
        else:
            number = _read(type(default), value)
    except ValueError:
        if isinstance(default, bool):
            what = "true or false"
        elif isinstance(default, tuple):
            whole = bool(default) and isinstance(default[0], int)
            what = f"{'whole numbers' if whole else 'numbers'} of 0 or more, separated by commas"
        else:
            kind_of = "a whole number" if isinstance(default, int) else "a finite number"
            what = f"{kind_of} of 0 or more"
        raise ValueError(f"{name} must be {what}, not '{value}'") from None
    _check_value(name, number, value)
    return number


def _check_value(name: str, v: Any, shown: str | None = None) -> None:
    """The range of one setting's value; ValueError names the setting and the value."""
    if shown is None:
        shown = ",".join(map(str, v)) if isinstance(v, tuple) else str(v)
    if isinstance(v, bool):
        return
    if isinstance(v, tuple):
        if not all(isinstance(x, (int, float)) and math.isfinite(x) for x in v):
            raise ValueError(f"{name} must be finite numbers, not {shown}")
        if not all(x >= 0 for x in v):
            raise ValueError(f"{name} must be numbers of 0 or more, not {shown}")
        if name == "rings" and not all(x > 0 for x in v):
            raise ValueError(f"rings must be radii of more than 0 inches, not {shown}")
        if name == "ring_points" and not all(x >= 1 for x in v):
            raise ValueError("ring_points must be whole numbers of 1 or more (points on each "
                             f"ring), not {shown}")
        return
    if not isinstance(v, (int, float)):
        return  # a nested configuration (localise, metric), checked by its own type
    if not math.isfinite(v):
        raise ValueError(f"{name} must be a finite number, not {shown}")
    if not v >= 0:
        raise ValueError(f"{name} must be 0 or more, not {shown}")
    if name in _SHARES and v > 1:
        raise ValueError(f"{name} is a share, from 0 to 1, not {shown}")
    if name in _POSITIVE and v == 0:
        raise ValueError(f"{name} must be more than 0, not {shown}")


def check_settings(settings: Mapping[str, Any]) -> None:
    """Settings out of range (when made in code, not by :func:`setting_from_text`), or that
    each parse but do not go together: ValueError says which."""
    for name, v in settings.items():
        _check_value(name, v)
    rings = settings.get("rings", HomingConfig.rings)
    points = settings.get("ring_points", HomingConfig.ring_points)
    if len(rings) != len(points):
        raise ValueError(f"rings ({len(rings)}) and ring_points ({len(points)}) must have as many "
                         "entries, one number of points per ring")


def _ring(goal: tuple[float, float], radius: float, n: int, first: int = 0) -> list[tuple[float, float]]:
    """The ``n`` points evenly round ``goal`` at ``radius``, the first at angle ``first``/``n`` of a
    circle from the frame's x axis, then to the left."""
    gx, gy = goal
    return [(gx + radius * math.cos(a), gy + radius * math.sin(a))
            for a in (2 * math.pi * ((first + j) % n) / n for j in range(n))]


def longest_drive(motions: Mapping[str, tuple[float, float]], allowed: Callable[[str], bool]) -> str | None:
    """The allowed action that drives ahead farthest without turning (None: there is none)."""
    drives = [(m[0], a) for a, m in motions.items() if m[0] > 0 and not m[1] and allowed(a)]
    return max(drives)[1] if drives else None


def _wrap(a: float) -> float:
    """An angle in radians, in (-pi, pi]."""
    return math.atan2(math.sin(a), math.cos(a))
