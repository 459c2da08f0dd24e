"""The SBL life cycle in a world (paper §4.1, Fig. 2; SPEC M11-M14, §5.3).

Each cycle: choose an action (planned towards the tracked goal scene, else
exploratory), predict, act, observe, detect, analyse, adapt. Around the
cycle, the hidden-goal strategy of §4.6: record goal scenes while on the goal,
track the best of them, count failures when a tracked scene is reached
without the goal signal, conclude the goal moved when every scene was tried
in vain, and take 10 random actions after each success to gather and
reinforce goal scenes.

The agent is given only what SPEC §3.1 allows, through its :class:`~.body.Body`:
the action names, the scene after each action, the goal signal, the trial
boundaries and the declared sensor metadata, besides what a user writes
(advice, goals, sequences). It knows the learner only through its public
methods. Its records (the trial's start, the oracle) come from a
:class:`~.body.Witness` the harness may give it, passed on unread. All its
randomness comes from one generator seeded from the run's seed (or, by
``AgentConfig.streams``, two spawned from it), so a run is repeatable bit for
bit (M14).

An agent given more than this (an efference copy, a camera model) is an
extension in engine/given/, built on the hooks ``_given_choice``,
``_trial_begun``, ``_acted``, ``_goal_moved`` and ``_trial_ended``, which do
nothing here.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sbl_lang.terms import Goal, Scene

from ..learner import Learner, LearnerConfig
from .body import REFERENCE_SPANS, Body, Witness
from .explore import ADVICE_FACTORS, Explorer
from .goals import GoalEvent, GoalList, Similarity, matches, success_ratio
from .history import HistoryGraph
from .motion import LearnedMotion
from .oscillation import OscillationDetector, scene_key
from .places import GOAL, new_place
from .planner import PlanConfig, Planner, to_dict

#: tolerances for the arena's percepts: pixel areas, pixel locations (a 160 x 120 image), IR
#: readings (a span of 200); scaled to the spans a world declares
ARENA_TOLERANCES = {"size": 400, "x": 4, "y": 4, "value": 6}
#: causes kept per surprise in a life-long run (the engine's default, None, keeps all)
AGENT_MAX_CAUSES = 1


def learner_config_for(world: Any) -> LearnerConfig:
    """The learner an agent starts with in a world (or body): the arena's tolerances where the
    sensors declare measured percepts, exact comparisons for symbolic ones; one pair per
    surprise (docs/agent.md)."""
    body = world if isinstance(world, Body) else Body(world)
    if body.measured:  # the arena's, scaled to the spans the sensors declare
        tol = {k: v * ((span / REFERENCE_SPANS[k]) if (span := body.span("", k)) else 1.0)
               for k, v in ARENA_TOLERANCES.items()}
        tol = {k: (int(v) if float(v).is_integer() else v) for k, v in tol.items()}
    else:
        tol = {"size": 0, "x": 0, "y": 0, "value": 0}
    return LearnerConfig(tolerances=tol, max_causes=AGENT_MAX_CAUSES)


#: how an agent's randomness is drawn (AgentConfig.streams)
STREAMS = ("one", "split")
#: the settings whose default (None) is resolved from the body's declared sensors, and where
#: that default is on: where percepts are "measured" (noisy) or "exact"
BY_PERCEPTS = {"explore_frontier": "exact", "motion": "measured", "home_sweep": "measured"}


@dataclass
class AgentConfig:
    """How the agent lives in its world.

    ``random_after_goal`` actions follow each success (§5.3: 10);
    ``trial_budget`` caps the actions of one trial (the trial is then given up);
    ``track_budget`` caps the actions spent tracking one goal scene before it
    counts as tried; ``patience`` is how many planned actions in a row may
    fail to bring the tracked scene closer before the agent calls it an
    oscillation and breaks it with ``burst`` exploratory actions;
    ``forget_moved``: once the goal is concluded moved, the goal scenes listed then
    are not tracked again until one is met on the goal (engine/agent/goals.py);
    ``give_ups_conclude``: a goal scene given up (not reached in ``track_budget``)
    counts towards concluding that the goal moved (False: only scenes reached
    without the signal do); ``place_optimism``: on the place graph, an action never
    taken from a place is assumed to lead this many actions from the goal (0: off;
    engine/agent/places.py), so the agent tries what it has not tried where that
    could be shorter than the way it knows; ``search_patience``: searching for a goal
    thought moved, this many searched actions in a row that reach no place not visited
    since are an oscillation, broken by one exploratory action (0: off; the search's
    ways can go round between two look-alike places, issue 35); ``doubt_edges``: a goal
    doubted (every goal scene failed at look-alikes, so not thought moved) is searched for
    first by the place-and-action pairs that brought the signal, then as after a move;
    ``history``: places told apart by how they were entered (engine/agent/history.py):
    while the goal is not thought moved and some lived action brought the signal, the
    step is the one the entries' record says leads there soonest (with ``place_optimism``
    for actions never taken from a place), ahead of the place graph and the rules;
    ``history_patience`` such steps in a row that do not bring its cost down are an
    oscillation, broken by one exploratory action; ``history_similar``, in a world whose
    sensors declare their percepts measured (noisy): where neither an entry nor its place
    has a record of an action, that of a place within this many ``place_radius`` of the
    place's first scene (one known when the place was founded, the nearest with a record)
    stands in (0: off), so that a view the noise moved a little off a known one is not a
    place of which nothing is known; ``history_untried`` (0, off, by default): likewise an
    action counts as untried (``place_optimism``) only where no place within this many
    ``place_radius`` took it; ``track_nearest``: the goal scene tracked next is, of the
    untried ones that have not failed more often than they were met on the goal, the one
    whose view is nearest the scene now (ties to the better success ratio), so that the
    rules planner descends to a snapshot that matches where the agent looks (off by
    default: SPEC M11 and the paper track the best success ratio; docs/agent.md gives
    what it does to the figures); ``search_kept``: an action taken this many times with
    the goal signal on that never switched it (on to off or off to on, the scene changing)
    keeps the signal as far as the agent has seen (a turn on the spot); searching for a goal
    thought moved, a place one such action leads to from a place searched is searched too
    (the signal there is the same), and the search steps off the known world by the other
    actions first (0: off); ``motion``: what each action does learned from the scenes
    alone (engine/agent/motion.py: ``babble`` repetitions of each at the start of
    life at most, turn or drive and by how much), the path integrated from each trial's
    start, and a start seen before homed from to where the goal signal came, giving up on
    arriving there without it (within ``home_arrive`` drives), on two blocked drives or past
    ``home_slack`` times the way's cost; ``None`` (the default): on where the sensors
    declare their percepts measured, off where they are exact (there the place graph's
    places are the world's states and the ways lived to the goal home on them, and
    babbling, a few hundred actions, costs a small world's first trials); never without
    the place graph (it keeps its poses and starts by place); ``home_anchor``: a place
    seen from the same start with a pose integrated over fewer actions corrects the pose;
    ``home_search``: arrived without the signal, this many actions searching round (0: off); ``home_link``: a start
    that knows no goal learns one from another start's, through two places both saw;
    ``home_ahead`` (off): a forward that ends against what is ahead is integrated as far as
    that was, read from the percept the agent learned measures it (motion.py's ``Ahead``);
    ``home_sweep``: once the goal is concluded moved, the agent goes over the ground
    it has been on from this start (drive squares of its integrated path), the nearest
    square not been in since first, before the place graph's search (motion.py's
    ``sweep``); ``None`` (the default): on where the sensors declare their percepts
    measured, off where they are exact (there the place graph's places are the world's
    own, and its search for places not visited since the "moved" already covers the
    ground; in noise a place is founded nearly every step and the sweep's squares of the
    integrated path are what cover it); with ``home_sweep_sure`` (on) only after a
    "moved" it is sure of: this trial arrived without the signal where the goal was held
    from this start, and the last trial from here that met the goal met it within 3 drives
    of that estimate (off: after any "moved").

    ``explore_frontier``: with no goal scene to track (before the first goal signal), the
    step heads for the edge of the place graph instead of the biased random one: an action
    never taken from the place here (one at random), else the first step of the shortest
    known way to a place with one; ``search_patience`` such steps in a row that try no new
    (place, action) give one exploratory action (look-alike places can send the way round).
    ``None`` (the default): on where the sensors declare their percepts exact, off where
    they are measured (noisy: there the noise founds a new place nearly every step, so
    every place is at the edge and the step is a uniformly random one).

    ``streams``: ``"one"`` (the default), every random choice from one generator
    seeded with ``seed``; ``"split"``, two generators spawned from ``seed``
    (numpy's ``SeedSequence.spawn``), one for choosing actions and one for an
    extension's own sampling (the given-odometry agent's particle filter), so that
    two settings of the extension compared on the same seed choose the same actions
    until they first steer differently. Either is repeatable; they are different
    runs of a seed.
    """

    seed: int = 0
    random_after_goal: int = 10
    trial_budget: int = 600
    track_budget: int = 40
    patience: int = 6
    burst: int = 1
    plan: PlanConfig = field(default_factory=PlanConfig)
    similarity: Similarity = field(default_factory=Similarity)
    forget_moved: bool = True
    give_ups_conclude: bool = True
    place_optimism: float = 6.0
    search_patience: int = 12
    doubt_edges: bool = True
    history: bool = True
    history_patience: int = 12
    history_similar: float = 3.0
    history_untried: float = 0.0
    track_nearest: bool = False
    search_kept: int = 3
    motion: bool | None = None
    babble: int = 16
    home_arrive: float = 0.5
    home_slack: float = 2.0
    home_anchor: bool = True
    home_search: int = 0
    home_link: bool = True
    home_ahead: bool = False
    home_sweep: bool | None = None
    home_sweep_sure: bool = True
    explore_frontier: bool | None = None
    streams: str = "one"

    def on(self, name: str, measured: bool) -> bool:
        """A setting of :data:`BY_PERCEPTS`: as set, or (None) resolved from whether the
        body's sensors declare their percepts measured."""
        v = getattr(self, name)
        return (measured == (BY_PERCEPTS[name] == "measured")) if v is None else v

    def __post_init__(self) -> None:
        if self.streams not in STREAMS:
            raise ValueError(f"streams must be one of {', '.join(STREAMS)}, not {self.streams!r}")
        for name in ("history_similar", "history_untried", "home_arrive", "home_slack"):
            v = getattr(self, name)
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and 0 <= v < math.inf):
                raise ValueError(f"{name} must be a finite number of at least 0, not {v!r}")
        if isinstance(self.babble, bool) or not isinstance(self.babble, int) or self.babble < 3:
            raise ValueError(f"babble must be a whole number of at least 3, not {self.babble!r}")
        for name, where in BY_PERCEPTS.items():
            v = getattr(self, name)
            if v is not None and not isinstance(v, bool):
                raise ValueError(f"{name} must be true, false or null (None: on where "
                                 f"percepts are {where}), not {v!r}")
        for name in ("search_patience", "search_kept"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise ValueError(f"{name} must be a whole number of at least 0, not {v!r}")


@dataclass
class TrialRecord:
    """One row of trials.csv."""

    trial: int
    start: str
    platform: str
    actions: int
    oracle: int | None
    reached: bool
    first_step: int
    last_step: int


@dataclass
class StepRecord:
    """What one cycle did, for progress displays and tests."""

    step: int
    trial: int
    action: str
    planned: bool
    target: str | None
    goal: bool
    surprises: int
    events: list[Any]


class Agent:
    """An SBL agent: a learner, a body, the goal list, a planner and an explorer.

    ``body`` is a :class:`~.body.Body`, or a world, which is then wrapped in one
    (so that the agent reads nothing else of it). ``log`` receives one dict per
    event (engine events, goal events, world events, actions, trials), each with
    its ``step`` and ``trial``. ``witness`` (the harness's, optional) fills the
    trial records' start, goal place and oracle and logs the world's events.
    """

    def __init__(
        self,
        body: Any,
        learner: Learner | None = None,
        config: AgentConfig | None = None,
        log: Callable[[dict], None] | None = None,
        witness: Witness | None = None,
    ) -> None:
        self.body = body if isinstance(body, Body) else Body(body)
        self.witness = witness
        self.config = config or AgentConfig()
        self.learner = learner or Learner(learner_config_for(self.body))
        if self.config.streams == "split":
            acting, spare = np.random.SeedSequence(self.config.seed).spawn(2)
            self.rng = np.random.default_rng(acting)
            #: the generator an extension samples with (the given-odometry agent's filter)
            self.spare_rng = np.random.default_rng(spare)
        else:
            self.rng = self.spare_rng = np.random.default_rng(self.config.seed)
        self.explorer = Explorer(self.rng)
        self.goals = GoalList(self.learner.model.goals, self.config.similarity, self._relevant_anywhere,
                              forget_moved=self.config.forget_moved,
                              give_ups_conclude=self.config.give_ups_conclude,
                              spans=self._declared_span)
        self.planner = Planner(self.learner, self.config.plan, self._advice_cost, self._relevant_anywhere)
        # distances and tolerances scale by the spans the sensors declare (ranges, image), else
        # by those seen (engine/agent/places.py)
        self.planner.declared = self.body.span
        self.planner.places.optimism = self.config.place_optimism
        self.planner.places.features_key = self._relevance_key  # its relevance mask, kept
        # a bounded place memory (PlanConfig.place_capacity) keeps the goal's places and
        # tells the agent which places it forgot
        self.planner.places.protected = self._protected_places
        self.planner.places.renumbered.append(self._renumber_places)
        self.planner.places.renumbered.append(self._renumber_entries)
        #: M11's oscillation between goals (and plans that undo each other), detected and
        #: logged; the agent's response is the ``patience`` count's exploratory burst
        self.oscillation = OscillationDetector(
            window=2 * self.config.patience, repeats=2, margin=self.config.plan.margin,
            key=lambda s: (("place", p) if (p := self.planner.places.place_of(s, create=False)) is not None
                           else scene_key(s)))
        self._log = log or (lambda record: None)
        self.scene: Scene | None = None
        self.trials: list[TrialRecord] = []
        #: trial records dropped from ``trials`` (a long run's memory, :meth:`drop_trials`),
        #: and how many of them reached the goal: the summary still counts them
        self.trials_dropped = 0
        self.trials_dropped_reached = 0
        self.surprises = 0
        self.actions_taken = 0
        self._tracking_steps = 0
        self._best_distance = math.inf
        self._stale = 0
        self._burst = 0
        #: the places where each goal scene was met with the goal signal on
        self.goal_places: dict[str, set[int]] = {}
        #: places visited since the goal was last concluded moved
        self._searched: set[int] = set()
        #: action -> [times taken with the goal signal on (the scene changing), times it
        #: switched the signal]: the actions that keep it (``search_kept``)
        self._signal_uses: dict[str, list[int]] = {}
        #: visits of each place with and without the goal signal, while the goal was not
        #: concluded moved: how often a goal scene's view comes without the goal (a look-alike)
        self._visits: dict[int, list[int]] = {}  # place -> [with the signal, without]
        self._last_visit: tuple[int | None, bool] | None = None
        #: (place, action) -> whether each of its latest outcomes brought the goal signal, for
        #: the edges that ever did (taken off the goal); engine/agent/places.py goal_edges
        self._goal_edges: dict[tuple[int, str], deque] = {}
        self._was_on_goal = False
        #: goal places where a goal scene failed at a view seen without the goal before
        self._alike: set[int] = set()
        #: how the last action was chosen: places, rules, search, explore or given (an
        #: extension adds its own: home, sweep)
        self.via = "explore"
        self._warned_no_goal = False
        #: the actions that, taken in the current scene, left it as it was (since it last
        #: changed): planning and search do not choose them again here
        self._idle: set[str] = set()
        #: searched actions in a row that reached no place unvisited since the "moved", and
        #: how many places had been visited then
        self._search_stale = 0
        self._search_seen = 0
        #: ``explore_frontier``: frontier steps in a row that tried no new (place, action), and
        #: how many had been tried then
        self._frontier_stale = 0
        self._frontier_seen = 0
        self._frontier_on = (self.config.on("explore_frontier", self.body.measured)
                             and self.config.plan.use_places)
        #: places told apart by how they were entered (engine/agent/history.py): the node the
        #: agent is at, and how many history steps in a row did not bring it closer
        similar = None
        r = self.config.plan.place_radius
        reach = max(self.config.history_similar, self.config.history_untried) * r
        if self.config.history and reach > 0 and self.body.measured:  # noise: measured percepts
            self.planner.places.similar_radius = reach
            similar = lambda p: self.planner.places.similar[p]
        self.history = HistoryGraph(optimism=self.config.place_optimism,
                                    capacity=self.config.plan.place_capacity, similar=similar,
                                    similar_radius=self.config.history_similar * r,
                                    untried_radius=self.config.history_untried * r)
        self.history.renumbered.append(self._forgot_entries)
        #: what the actions do, learned (babbling first), the path integrated from each
        #: trial's start and the way home from a start known (engine/agent/motion.py)
        c, places = self.config, self.planner.places
        sweep, learn_motion = c.on("home_sweep", self.body.measured), c.on("motion", self.body.measured)
        self.motion = (LearnedMotion(places.between, places.change, places.change_size,
                                     c.plan.place_radius, babble=c.babble, arrive=c.home_arrive,
                                     slack=c.home_slack, anchor=c.home_anchor,
                                     search=c.home_search, link=c.home_link,
                                     ahead=c.home_ahead, sweep=sweep,
                                     sweep_sure=c.home_sweep_sure)
                       if learn_motion and c.plan.use_places else None)
        if self.motion is not None:
            self.planner.places.renumbered.append(self.motion.renumber)
        self._entry: int | None = None
        self._prev_step = None
        self._history_expects = False
        self._history_best = math.inf
        self._history_stale = 0

    # ---- advice and relevance
    def advice_factor(self, scene: Scene, action: str) -> float:
        """The product of the weights of the advice that applies to ``action`` here (M12)."""
        f = 1.0
        for r in self.learner.model.rules(status="advice", action=action):
            if self.learner.holds(r.condition, scene):
                f *= ADVICE_FACTORS.get(r.weight or "sometimes", 1.0)
        return f

    def _advice_cost(self, scene: Scene, action: str) -> float:
        f = self.advice_factor(scene, action)
        if f <= 0:
            return math.inf
        return 0.0 if f >= 1 else self.config.plan.step_cost * (1.0 / f - 1.0)

    def _protected_places(self) -> set[int]:
        """The places a bounded place graph never forgets: where a goal scene was met on the goal."""
        return set().union(*self.goal_places.values()) if self.goal_places else set()

    def _renumber_places(self, new_of: np.ndarray) -> None:
        """The place graph forgot places (``new_of``: old place -> new, -1 forgotten): what the
        agent keeps by place follows, the forgotten ones dropped."""
        self.goal_places = {g: {q for p in ps if (q := new_place(new_of, p)) is not None}
                            for g, ps in self.goal_places.items()}
        self._searched = {q for p in self._searched if (q := new_place(new_of, p)) is not None}
        self._alike = {q for p in self._alike if (q := new_place(new_of, p)) is not None}
        self._visits = {q: n for p, n in self._visits.items()
                        if (q := new_place(new_of, p)) is not None}
        self._goal_edges = {(q, a): d for (p, a), d in self._goal_edges.items()
                            if (q := new_place(new_of, p)) is not None}
        if self._last_visit is not None and self._last_visit[0] is not None:
            self._last_visit = (new_place(new_of, self._last_visit[0]), self._last_visit[1])
        self.oscillation.reset()

    def _forgot_entries(self, keep: dict[int, int]) -> None:
        """The bounded entries forgot some (``keep``: old -> new): the agent's own follows."""
        self._entry = keep.get(self._entry) if self._entry is not None else None

    def _renumber_entries(self, new_of: np.ndarray) -> None:
        """The place graph forgot places: the entries follow, and the agent's own with them."""
        self._forgot_entries(self.history.renumber(new_of))

    def _declared_span(self, obj: str, attr: str) -> float | None:
        """The span a tolerance scales to: the config's width and height, else the body's."""
        return self.planner._declared(obj, attr)

    def _relevant_anywhere(self, obj: str, attr: str) -> bool:
        table = self.learner.model.relevance
        feature = f"{obj}.{attr}"
        actions = self.body.actions
        return any(table.is_relevant(feature, a) for a in actions) if actions else True

    def _relevance_key(self) -> tuple:
        """What ``_relevant_anywhere`` answers from (a place graph keeps its relevance mask
        while this is the same): the table's changed features (a set that only grows) and
        flags' states (``is_relevant`` reads nothing else: their version), and the actions
        offered now."""
        table = self.learner.model.relevance
        return (table, table.changed, len(table.changed), table.version, self.body.actions)

    # ---- bookkeeping
    def emit(self, record: dict) -> None:
        record.setdefault("step", self.body.step)
        record.setdefault("trial", self.body.trial)
        self._log(record)

    def _world_events(self) -> None:
        """The events the world applied, from the harness's witness, to the log (unread)."""
        if self.witness is not None:
            for rec in self.witness.events():
                self.emit(rec)

    # ---- starting
    def start(self, seed: int | None = None) -> Scene:
        self.scene = self.body.reset(seed=self.config.seed if seed is None else seed)
        self._idle = set()
        self._was_on_goal = False
        self._world_events()
        if not self.body.offers_goal and not self._warned_no_goal:
            self._warned_no_goal = True
            self.emit({"kind": "no-goal-signal", "goal": None,
                       "detail": "the world offers no goal signal: the agent explores and learns, "
                                 "and tracks only the goals a user gives"})
        self._begin_entry()
        if self.motion is not None:
            self.motion.trial_begun(self.scene)
        self._trial_begun()
        return self.scene

    def next_trial(self) -> Scene:
        self.scene = self.body.next_trial()
        self._idle = set()
        self._was_on_goal = False
        self._world_events()
        self.goals.tried.clear()
        self.goals.doubted = False
        self.goals.current = None
        self._reset_tracking()
        self.oscillation.reset()
        self._begin_entry()
        if self.motion is not None:
            self.motion.trial_begun(self.scene)
        self._trial_begun()
        return self.scene

    def _begin_entry(self) -> None:
        """A trial begins: its first place is an entry of its own (nothing before it)."""
        assert self.scene is not None
        self._entry = self.history.node(None, None, self.planner.places.place_of(self.scene, create=False))
        self._prev_step: tuple[int | None, str] | None = None  # (place, action) of the last step
        self._history_best = math.inf
        self._history_stale = 0

    # ---- hooks for an extension given more (engine/given/); nothing here
    def _trial_begun(self) -> None:
        """A trial began (``self.scene`` is its first scene)."""

    def _given_choice(self, allowed: Callable[[str], bool]) -> str | None:
        """An action chosen by what an extension is given, before the goal scenes; None: none."""
        return None

    def _acted(self, before: Scene, action: str, after: Scene, on_goal: bool, place: int | None) -> None:
        """One action was taken and learned from."""

    def _met_goal(self, name: str | None) -> None:
        """The goal signal came, in the view of goal scene ``name``."""

    def _goal_moved(self) -> None:
        """The goal list concluded that the goal moved."""

    def _trial_ended(self, reached: bool) -> None:
        """The trial ended, its random actions after the goal included."""

    def _motion_events(self) -> None:
        assert self.motion is not None
        for ev in self.motion.events:
            self.emit(ev)
        self.motion.events.clear()

    def _reset_tracking(self) -> None:
        self._tracking_steps = 0
        self._best_distance = math.inf
        self._stale = 0

    # ---- choosing
    def choose(self, explore_only: bool = False) -> tuple[str, bool, str | None]:
        """(action, planned?, tracked goal name).

        Tracking: plan from here to the best goal scene; the first planned
        action replaces the exploratory one. Without a plan, or when planned
        actions keep failing to bring the goal closer (an oscillation), one
        exploratory action forces a scene change and tracking resumes.
        """
        scene = self.scene
        assert scene is not None
        actions = self.body.actions
        if not actions:
            raise RuntimeError("the body offers no action now")
        self.via = "explore"
        allowed = lambda a: a in actions and self.advice_factor(scene, a) > 0
        if not explore_only:
            step = self._given_choice(allowed)
            if step is not None:
                return step, True, None
            if self.motion is not None:
                if self.motion.babbling:
                    step = self.motion.babble(actions, scene, allowed)
                    if step is not None:
                        self.via = "babble"
                        return step, False, None
                step = self.motion.home(allowed, actions)
                self._motion_events()
                if step is not None:
                    self.via = "home"
                    return step, True, None
                if self.goals.moved:
                    step = self.motion.sweep(allowed, actions)
                    if step is not None:
                        self.via = "sweep"
                        return step, True, None
        # an action that left this very scene unchanged is not planned or searched again here
        # (it would be again and again: 593 forwards into a wall, issue 35)
        moving = tuple(a for a in actions if a not in self._idle) or actions
        if (not explore_only and self.config.history and self.config.plan.use_places
                and not self.goals.moved):
            step = self._history_step(scene, moving)
            if step is not None:
                self.via = "history"
                # the goal scenes are tracked as ever (M11) where the way lived expects the
                # signal: a view of one reached then without it is a failure of that scene
                # (passing a look-alike on the way is not)
                target = None
                self._history_expects = self.history.expects_signal(self._entry, step)
                if self._history_expects:
                    target = self._target()
                return step, True, target.name if target is not None else None
        if not explore_only and (self.goals.moved or self.goals.doubted):
            step = self._search(scene, moving)
            if step is not None and self._search_stuck():
                explore = self.explorer.choose(scene, actions, self.advice_factor)
                if explore is not None:
                    return explore, False, None
            if step is not None:
                self.via = "search"
                return step, True, None
        if not explore_only:
            target = self._target()
            if target is not None:
                plan = None
                if self._burst > 0:
                    self._burst -= 1
                elif self._stale <= self.config.patience:
                    plan = self.planner.plan(scene, target, moving, targets=self._targets(target))
                if plan is not None:
                    self._progress(plan)
                    seen = self.oscillation.observe(
                        f"{target.name}/{plan.subgoal}" if plan.subgoal else target.name,
                        plan.action, scene, plan.distance_now, step=self.body.step)
                    if seen is not None:
                        self.emit(seen)
                    self.via = "places" if plan.subgoal == "places" else "rules"
                    return plan.action, True, target.name
                if self._stale > self.config.patience:
                    self.emit({"kind": "oscillation", "goal": target.name, "pattern": "stale",
                               "detail": f"{self._stale} planned actions without getting closer; "
                                         f"{self.config.burst} exploratory actions"})
                    self._stale = 0
                    self._best_distance = math.inf
                    self._burst = self.config.burst - 1
                explore = self.explorer.choose(scene, actions, self.advice_factor)
                if explore is None:
                    raise RuntimeError("advice forbids every action here: " + ", ".join(actions))
                return explore, False, target.name
        if not explore_only and self._frontier_on:
            step = self._frontier(scene, moving)
            if step is not None:
                self.via = "frontier"
                return step, False, None
        action = self.explorer.choose(scene, actions, self.advice_factor)
        if action is None:
            raise RuntimeError("advice forbids every action here: " + ", ".join(actions))
        return action, False, None

    def _frontier(self, scene: Scene, actions: tuple[str, ...]) -> str | None:
        """``explore_frontier``: with no goal scene to track, the step towards the edge of the
        known world: an action never taken from the place here (one at random), else the first
        step of the place graph's shortest way to a place with one. None (a plain exploratory
        action instead) where there is none, and once ``search_patience`` frontier steps in a
        row tried no new (place, action) (look-alike places can send the way round)."""
        pg = self.planner.places
        allowed = lambda a: self.advice_factor(scene, a) > 0
        tried = len(pg.edges)
        if tried != self._frontier_seen:
            self._frontier_seen, self._frontier_stale = tried, 0
        else:
            self._frontier_stale += 1
            n = self.config.search_patience
            if n and self._frontier_stale >= n:
                self._frontier_stale = 0
                return None
        _, untried = self._untried_here(scene, actions, allowed)
        if untried:
            return untried[int(self.rng.integers(len(untried)))]
        return self._toward(scene, pg.untried(actions), actions, allowed)

    def _untried_here(self, scene: Scene, actions: tuple[str, ...],
                      allowed: Callable[[str], bool]) -> tuple[int | None, list[str]]:
        """The place the scene is (None: none yet) and the allowed actions never taken from it."""
        pg = self.planner.places
        here = pg.place_of(scene, create=False)
        if here is None:
            return None, []
        return here, [a for a in actions if (here, a) not in pg.edges and allowed(a)]

    def _toward(self, scene: Scene, targets: set[int], actions: tuple[str, ...],
                allowed: Callable[[str], bool]) -> str | None:
        """The first step of the place graph's way from the scene to ``targets`` (None: no way
        known, or no targets)."""
        plan = self.config.plan
        step = self.planner.places.best_action(scene, targets, actions, plan.place_neighbours,
                                               plan.place_reach, allowed)
        return step[0] if step is not None else None

    def _history_step(self, scene: Scene, actions: tuple[str, ...]) -> str | None:
        """``history``: the step of the way lived from this entry to the goal signal, if any.
        ``history_patience`` such steps in a row that do not bring the cost down are an
        oscillation (a way through look-alikes the entries do not tell apart, or optimism
        about what is untried), logged and broken by one exploratory action."""
        if not self.history.knows_signal:
            return None
        found = self.history.best_action(self._entry, actions,
                                         lambda a: self.advice_factor(scene, a) > 0)
        if found is None:
            return None
        action, cost = found
        if cost < self._history_best - 1e-9:
            self._history_best, self._history_stale = cost, 0
        else:
            self._history_stale += 1
            if self._history_stale >= self.config.history_patience:
                self._history_stale = 0
                self._history_best = math.inf
                self.emit({"kind": "oscillation", "goal": None, "pattern": "history",
                           "detail": f"{self.config.history_patience} steps of the lived way without "
                                     f"getting closer; one exploratory action"})
                return self.explorer.choose(scene, actions, self.advice_factor)
        return action

    def _search_stuck(self) -> bool:
        """A searched action is due: True (and an oscillation logged) when ``search_patience``
        searched actions in a row have reached no place not visited since the goal moved."""
        seen = len(self._searched)
        if seen != self._search_seen:
            self._search_seen, self._search_stale = seen, 0
            return False
        self._search_stale += 1
        n = self.config.search_patience
        if not n or self._search_stale < n:
            return False
        self._search_stale = 0
        self.emit({"kind": "oscillation", "goal": None, "pattern": "search",
                   "detail": f"{n} searched actions reached no place not visited since; "
                             f"one exploratory action"})
        return True

    def _search(self, scene: Scene, actions: tuple[str, ...]) -> str | None:
        """The goal moved: search for it where the agent has not been since, using what it knows.

        The known places not visited since the goal was concluded moved are the
        targets; the way there is planned on the place graph, so the search
        covers the world instead of wandering at random. None when no such place
        is reachable (then the agent explores at random).
        """
        pg = self.planner.places
        allowed = lambda a: self.advice_factor(scene, a) > 0
        if self.config.doubt_edges and self.goals.doubted and not self.goals.moved:
            # not moved, only a look-alike: head first for the actions that brought the signal
            edges = self._signal_edges()
            if edges:
                pg.goal_edges = edges
                step = self._toward(scene, {GOAL}, actions, allowed)
                if step is not None:
                    return step
        kept = self._signal_keepers(actions)
        searched = self._searched_with(kept)
        here, untried = self._untried_here(scene, actions, allowed)
        if kept and here in searched and any(a not in kept for a in untried):
            untried = [a for a in untried if a not in kept]  # the same signal: not first
        if untried:  # the edge of the known world: step off it
            return untried[int(self.rng.integers(len(untried)))]
        frontier = pg.untried(actions)
        if kept:  # a searched place whose untried actions all keep the signal holds no news
            frontier = {p for p in frontier if p not in searched
                        or any((p, a) not in pg.edges for a in actions if a not in kept)}
        targets = {p for p in range(len(pg)) if p not in searched} | frontier
        if not targets:
            return None
        return self._toward(scene, targets, actions, allowed)

    def _signal_keepers(self, actions: tuple[str, ...]) -> set[str]:
        """The actions that keep the goal signal as far as the agent has seen (``search_kept``
        uses with it on, none switching it), if some action does not."""
        n = self.config.search_kept
        if not n:
            return set()
        kept = {a for a in actions if (u := self._signal_uses.get(a)) is not None and u[0] >= n and not u[1]}
        return kept if len(kept) < len(actions) else set()

    def _searched_with(self, kept: set[str]) -> set[int]:
        """The places searched since the "moved": those visited, and those an action that
        keeps the signal leads to from a searched one (followed on)."""
        if not kept:
            return self._searched
        edges = self.planner.places.edges
        out = set(self._searched)
        todo = list(out)
        while todo:
            p = todo.pop()
            for a in kept:
                for q in edges.get((p, a), ()):
                    if q not in out:
                        out.add(q)
                        todo.append(q)
        return out

    def _targets(self, target: Goal) -> set[int]:
        """Where to go: the places where an untried goal scene was met on the goal.

        The tracked scene's own places come first in the goal list's order, but
        every untried goal scene's places are targets, so the agent heads for the
        nearest place where it has had the goal signal.
        """
        out = set(self.goal_places.get(target.name, ()))
        for g in self.goals.goals:
            if g.name not in self.goals.failed and not self.goals.forgotten(g.name):
                out |= self.goal_places.get(g.name, set())
        # a goal place where a goal scene failed though its view had come without the goal
        # before is a look-alike (a view that comes in two poses, MiniGrid's corners): head
        # instead for the actions that brought the signal
        alike = out & self._alike
        edges = self._signal_edges()
        self.planner.places.goal_edges = edges if alike else {}
        if alike and edges:
            out = (out - alike) | {GOAL}
        return out

    def _signal_edges(self) -> dict[tuple[int, str], float]:
        """(place, action) -> the share of its latest outcomes that brought the goal signal, for
        the edges that ever did (the place graph's ``goal_edges``)."""
        return {k: sum(v) / len(v) for k, v in self._goal_edges.items() if any(v)}

    def _progress(self, plan) -> None:
        """Planned actions should bring the goal closer: fewer actions left, or a smaller distance."""
        measure = plan.distance_now if plan.subgoal == "places" else 1000.0 + plan.distance_now
        if measure < self._best_distance - 1e-9:
            self._best_distance = measure
            self._stale = 0
        else:
            self._stale += 1

    def _target(self) -> Goal | None:
        g = self.goals.get(self.goals.current) if self.goals.current else None
        if g is not None and self._tracking_steps >= self.config.track_budget:
            self.emit({"kind": "goal-given-up", "goal": g.name,
                       "detail": f"not reached in {self._tracking_steps} actions"})
            for ev in self.goals.give_up(g.name, self.body.step):
                self._goal_event(ev)
            self._reset_tracking()
            g = None
        if g is None:
            g = self.goals.best()
            if g is not None and self.config.track_nearest:
                g = self._nearest_goal() or g
            if g is not None:
                self.goals.current = g.name
                self._reset_tracking()
                self._goal_event(GoalEvent("goal-tracking", g.name, self.body.step,
                                           f"successes {g.successes} failures {g.failures}"))
        return g

    def _nearest_goal(self) -> Goal | None:
        """``track_nearest``: of the untried goal scenes that have not failed more often than
        they were met on the goal, the one whose view is nearest the scene now (a snapshot
        that matches where the agent looks), ties to the better success ratio."""
        sd = to_dict(self.scene)
        best = None
        for g in self.goals.untried():
            if g.failures > g.successes:
                continue
            key = (self.planner.distance(sd, self.planner.goal_view(g)), -success_ratio(g))
            if best is None or key < best[0]:
                best = (key, g)
        return best[1] if best is not None else None

    def _goal_event(self, ev: GoalEvent) -> None:
        if ev.kind == "goal-moved":
            self._searched = set()
            # what brought the goal, and where views of it came without it, held for the old goal
            self._goal_edges.clear()
            self.history.forget_signal()
            self._alike.clear()
            self._visits.clear()
            if self.motion is not None:
                self.motion.goal_moved()
            self._goal_moved()
        elif ev.kind == "goal-doubted":
            self._searched = set()
        self.emit({**ev.to_dict(), "kind": ev.kind})

    # ---- the cycle
    def cycle(self, explore_only: bool = False, action: str | None = None) -> StepRecord:
        """One pass of the life cycle: choose, predict, act, observe, detect, analyse, adapt."""
        if self.scene is None:
            self.start()
        before = self.scene
        assert before is not None
        planned, target = False, None
        self.via = "given"
        if action is None:
            action, planned, target = self.choose(explore_only)
        self.learner.predict(before, action)  # M1: what the model expects (observe re-checks it)
        after = self.body.act(action)
        self.actions_taken += 1
        self._world_events()
        events = self.learner.observe(before, action, after)
        self.planner.remember(before, action, after)
        surprised = sum(1 for e in events if e.kind == "surprised")
        self.surprises += surprised
        self.explorer.record(before, action, surprised > 0)
        self.emit({"kind": "action", "action": action, "planned": planned, "via": self.via,
                   "goal": target, "surprises": surprised})
        for e in events:
            self.emit(e.to_dict())
        self.scene = after
        if after == before:
            self._idle.add(action)
        else:
            self._idle.clear()
        if target is not None:
            self._tracking_steps += 1
        on_goal = self.body.goal
        place = self.planner.places.place_of(after, create=False)
        start = self.planner.places.place_of(before, create=False)
        if self._entry is None and start is not None:
            # the scene before founded its place only now (a trial's new start): its entry
            prev = self._prev_step
            self._entry = (self.history.node(None, None, start) if prev is None
                           else self.history.node(prev[0], prev[1], start))
        self._prev_step = (start, action)
        entry = self.history.node(start, action, place)  # (a bounded graph may renumber _entry)
        if not self._was_on_goal:  # an action taken on the goal (an ended episode) says nothing
            key = (start, action)
            if start is not None and (on_goal or key in self._goal_edges):
                self._goal_edges.setdefault(key, deque(maxlen=4)).append(on_goal)
        if self._entry is not None and not (self._was_on_goal and after == before):
            # the entries learn from the actions after the goal too (the ways back onto it
            # from beside it), but not from an ended episode, which holds still
            self.history.record(self._entry, action, entry, on_goal)
        self._entry = entry
        if after != before and (on_goal or self._was_on_goal):
            use = self._signal_uses.setdefault(action, [0, 0])
            use[0] += self._was_on_goal
            use[1] += on_goal != self._was_on_goal
        self._was_on_goal = on_goal
        if self.motion is not None:
            self.motion.observe(before, action, after, place)
            self._motion_events()
        self._acted(before, action, after, on_goal, place)
        if place is not None:
            self._searched.add(place)
        pending = None
        if place is not None and not self.goals.moved and (place, on_goal) != self._last_visit:
            # a visit counts once however long the agent stays (an ended episode holds still)
            pending = (place, 0 if on_goal else 1)
        self._last_visit = (place, on_goal)
        if on_goal:
            ev = self.goals.on_goal(after, self.body.step)
            self._goal_event(ev)
            if ev.goal is not None and place is not None:
                self.goal_places.setdefault(ev.goal, set()).add(place)
            if self.motion is not None:
                self.motion.on_goal()
            self._met_goal(ev.goal)
            self._reset_tracking()
        elif (target is not None and not self.goal_places.get(target)
              and (g := self.goals.get(target)) is not None
              and (matches(after, g, self.learner.model.tol.__getitem__) if g.successes == 0
                   else planned and self.goals.similar(after, g))):
            # a goal given by the user, never met on the goal signal: the scene has what it
            # lists (engine/agent/goals.py, matches), however the agent got there; a goal
            # scene met on it but with no place here (a loaded model's) is a view, compared
            # whole when a plan got there
            self.emit({"kind": "goal-reached", "goal": target,
                       "detail": f"the scene looks like {target}; tracking the next goal scene"})
            self.goals.tried.add(target)
            self.goals.current = None
            self._reset_tracking()
        elif target is not None and planned:
            reached = []
            expected = self.via == "history" and self._history_expects
            for n, ps in self.goal_places.items():
                g = self.goals.get(n)
                if (g is not None and n not in self.goals.failed
                        and (expected or (place is not None and place in ps))
                        and self.goals.similar(after, g)):  # the whole view compared last
                    # a goal scene's view where it was met on the goal, or where the way lived
                    # brought the signal before (the place itself may differ by a little noise)
                    reached.append(n)
            if (expected and not reached and target not in self.goals.failed
                    and self.goals.get(target) is not None):
                # the way lived brought the signal here before and did not now: the tracked
                # scene was, as far as the agent can tell, reached in vain
                reached.append(target)
            on, off = self._visits.get(place, (0, 0))
            chance = off / (on + off) if place is not None and on + off else 0.0
            if reached and chance > 0:
                self._alike.add(place)
            for name in reached:
                for ev in self.goals.on_reached_without_goal(name, self.body.step, chance):
                    self._goal_event(ev)
            if reached:
                self._reset_tracking()
        if pending is not None:  # counted after the failure's chance was read
            self._visits.setdefault(pending[0], [0, 0])[pending[1]] += 1
        return StepRecord(self.body.step, self.body.trial, action, planned, target, on_goal, surprised, events)

    # ---- runs
    def run_trials(self, trials: int, progress: Callable[[StepRecord], None] | None = None) -> list[TrialRecord]:
        """Run whole trials: seek the goal, then the random actions that follow a success."""
        for i in range(trials):
            if i == 0 and self.scene is None:
                self.start()
            elif i > 0:
                self.next_trial()
            self.trials.append(self.run_trial(progress))
        return self.trials

    def run_steps(self, steps: int, progress: Callable[[StepRecord], None] | None = None) -> list[TrialRecord]:
        """Run a number of actions; a reached goal ends the trial and the next one starts."""
        if self.scene is None:
            self.start()
        end = self.body.step + steps
        while self.body.step < end:
            rec = self.run_trial(progress, limit=end - self.body.step)
            self.trials.append(rec)
            if self.body.step >= end or not rec.reached:
                break
            self.next_trial()
        return self.trials

    def run_trial(self, progress: Callable[[StepRecord], None] | None, limit: int | None = None) -> TrialRecord:
        body = self.body
        trial = body.trial
        seen = self.witness.trial() if self.witness is not None else {}
        oracle, start, platform = seen.get("oracle"), seen.get("start", ""), seen.get("platform", "")
        first = body.step + 1
        self.emit({"kind": "trial-start", "start": start, "oracle": oracle})
        budget = self.config.trial_budget if limit is None else min(self.config.trial_budget, limit)
        n = 0
        reached = False
        while n < budget:
            rec = self.cycle()
            n += 1
            if progress:
                progress(rec)
            if rec.goal:
                reached = True
                break
        seek_actions = n
        if reached:
            extra = self.config.random_after_goal
            if limit is not None:
                extra = min(extra, max(limit - n, 0))
            for _ in range(extra):
                rec = self.cycle(explore_only=True)
                if progress:
                    progress(rec)
        if self.motion is not None:
            self.motion.trial_ended(reached, seek_actions)
        self._trial_ended(reached)
        record = TrialRecord(trial, start, platform, seek_actions, oracle, reached, first, body.step)
        self.emit({"kind": "trial-end", "actions": seek_actions, "oracle": oracle, "reached": reached})
        return record

    def drop_trials(self, keep: int) -> None:
        """Keep only the latest ``keep`` trial records (engine/experiments.py bounds a long
        run's memory so; its trials.csv has them all); :meth:`summary` still counts them."""
        gone = len(self.trials) - max(keep, 0)
        if gone > 0:
            self.trials_dropped += gone
            self.trials_dropped_reached += sum(1 for t in self.trials[:gone] if t.reached)
            del self.trials[:gone]

    # ---- summary
    def summary(self) -> dict[str, Any]:
        model = self.learner.model
        rules = list(model)
        flags = model.relevance.flags()
        return {
            "actions": self.actions_taken,
            "surprises": self.surprises,
            "active rules": sum(1 for r in rules if r.status == "active"),
            "explored rules": sum(1 for r in rules if r.status in ("active", "rejected", "trace")),
            "rejected rules": sum(1 for r in rules if r.status == "rejected"),
            "abstract rules": sum(1 for r in rules if r.status == "abstract"),
            "relevance flags": len(flags),
            "goal scenes": len(self.goals.goals),
            "trials": self.trials_dropped + len(self.trials),
            "trials reached": self.trials_dropped_reached + sum(1 for t in self.trials if t.reached),
        }
