"""The SBL life cycle in a world (paper §4.1, Fig. 2; SPEC M11-M14, §5.3).

Each cycle: choose an action (planned towards the tracked goal scene, else
exploratory), predict, act, observe, detect, analyse, adapt. Around the
cycle, the hidden-goal strategy of §4.6: record goal scenes while on the goal,
track the best of them, count failures when a tracked scene is reached
without the goal signal, conclude the goal moved when every scene was tried
in vain, and take 10 random actions after each success to gather and
reinforce goal scenes.

The agent knows the world only through the :class:`worlds.World` protocol
(structurally; it imports no world) and the learner only through its public
methods. All its randomness comes from one generator seeded from the run's
seed (or, by ``AgentConfig.streams``, two spawned from it), so a run is
repeatable bit for bit (M14).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from itertools import product
from typing import Any

import numpy as np

from sbl_lang.terms import Goal, Scene

from ..learner import Learner, LearnerConfig
from .corners import Lens
from .explore import ADVICE_FACTORS, Explorer
from .goals import GoalEvent, GoalList, Similarity
from .homing import Homing, HomingConfig
from .planner import PlanConfig, Planner
from .sweep import Sweep

#: tolerances for the arena's percepts: pixel areas, pixel locations, IR readings
ARENA_TOLERANCES = {"size": 400, "x": 4, "y": 4, "value": 6}
#: causes kept per surprise in a life-long run (the engine's default, None, keeps all)
AGENT_MAX_CAUSES = 1


def learner_config_for(world: Any) -> LearnerConfig:
    """The learner an agent starts with in a world: the arena's tolerances for a camera world,
    exact comparisons for a scripted one; one pair per surprise (docs/agent.md)."""
    camera = "camera" in getattr(world, "render_modes", ())
    tol = dict(ARENA_TOLERANCES) if camera else {"size": 0, "x": 0, "y": 0, "value": 0}
    return LearnerConfig(tolerances=tol, max_causes=AGENT_MAX_CAUSES)


#: how an agent's randomness is drawn (AgentConfig.streams)
STREAMS = ("one", "split")


@dataclass
class AgentConfig:
    """How the agent lives in its world.

    ``random_after_goal`` actions follow each success (§5.3: 10);
    ``trial_budget`` caps the actions of one trial (the trial is then given up);
    ``track_budget`` caps the actions spent tracking one goal scene before it
    counts as tried; ``patience`` is how many planned actions in a row may
    fail to bring the tracked scene closer before the agent calls it an
    oscillation and breaks it with ``burst`` exploratory actions;
    ``homing`` heads for where the goal signal came, localised by a particle
    filter over the motions commanded and the agent's map of views, in a world
    that offers its actions' nominal motions (engine/agent/homing.py).

    ``streams``: ``"one"`` (the default), every random choice from one generator
    seeded with ``seed``; ``"split"``, two generators spawned from ``seed``
    (numpy's ``SeedSequence.spawn``), one for choosing actions and one for the
    particle filter, so that two settings of the filter compared on the same seed
    choose the same actions until their filters first steer differently (a run is
    chaotic, and one shared generator makes the first trial differ as well, though
    nothing homes in it). Either is repeatable; they are different runs of a seed.
    """

    seed: int = 0
    random_after_goal: int = 10
    trial_budget: int = 600
    track_budget: int = 40
    patience: int = 6
    burst: int = 1
    plan: PlanConfig = field(default_factory=PlanConfig)
    similarity: Similarity = field(default_factory=Similarity)
    homing: HomingConfig = field(default_factory=HomingConfig)
    streams: str = "one"

    def __post_init__(self) -> None:
        if self.streams not in STREAMS:
            raise ValueError(f"streams must be one of {', '.join(STREAMS)}, not {self.streams!r}")


def describe_goal(world: Any) -> str:
    """Where the hidden goal is, for trials.csv: the platform's centre and size, or the goal states."""
    platform = getattr(world, "platform", None)
    if platform is not None and hasattr(platform, "centre"):
        (cx, cy), (w, h) = platform.centre, platform.size
        return f"({cx:g}, {cy:g}) {w:g}x{h:g}"
    states = getattr(world, "goal_states", None)
    if states:
        return " ".join(states)
    return ""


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
    """An SBL agent: a learner, a world, the goal list, a planner and an explorer.

    ``log`` receives one dict per event (engine events, goal events, world
    events, actions, trials), each with its ``step`` and ``trial``.
    """

    def __init__(
        self,
        world: Any,
        learner: Learner | None = None,
        config: AgentConfig | None = None,
        log: Callable[[dict], None] | None = None,
    ) -> None:
        self.world = world
        self.config = config or AgentConfig()
        self.learner = learner or Learner(learner_config_for(world))
        if self.config.streams == "split":
            acting, filtering = np.random.SeedSequence(self.config.seed).spawn(2)
            self.rng = np.random.default_rng(acting)
            filter_rng = np.random.default_rng(filtering)
        else:
            self.rng = filter_rng = np.random.default_rng(self.config.seed)
        self.explorer = Explorer(self.rng)
        self.goals = GoalList(self.learner.model.goals, self.config.similarity, self._relevant_anywhere,
                              forget_moved=self.config.homing.forget_moved)
        self.planner = Planner(self.learner, self.config.plan, self._advice_cost, self._relevant_anywhere)
        self._log = log or (lambda record: None)
        self.scene: Scene | None = None
        self.trials: list[TrialRecord] = []
        self.surprises = 0
        self.actions_taken = 0
        self._tracking_steps = 0
        self._best_distance = math.inf
        self._stale = 0
        self._burst = 0
        #: the places where each goal scene was met with the goal signal on
        self.goal_places: dict[str, set[int]] = {}
        #: where, in the homing frame, each goal scene was met with the goal signal on: the
        #: filter's x and y, the metric map's node (-1: none) and whether the filter was sure
        self.goal_poses: dict[str, list[tuple[float, float, int, bool]]] = {}
        #: places visited since the goal was last concluded moved
        self._searched: set[int] = set()
        #: the sweep after the goal was concluded moved (HomingConfig.sweep), this trial
        self._sweep: Sweep | None = None
        self._place: int | None = None
        #: how the last action was chosen: home, places, rules, sweep, search, explore or given
        self.via = "explore"
        motions = getattr(world, "motions", None)
        #: path integration, in a world that says what its actions command (None: not offered)
        self.homing = (Homing(motions, self.goals.similar, filter_rng, self.config.homing)
                       if motions is not None and self.config.homing.enabled else None)
        lens = getattr(world, "lens", None)
        if self.homing is not None and lens is not None:
            self.homing.see_with(Lens(*lens))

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

    def _situation(self, scene: Scene) -> object:
        """What counts as 'the same situation' for exploration: the same known place."""
        place = self.planner.places.place_of(scene, create=False)
        return place if place is not None else frozenset(p.name for p in scene.percepts)

    def _relevant_anywhere(self, obj: str, attr: str) -> bool:
        table = self.learner.model.relevance
        feature = f"{obj}.{attr}"
        actions = self.world.actions
        return any(table.is_relevant(feature, a) for a in actions) if actions else True

    # ---- bookkeeping
    def emit(self, record: dict) -> None:
        record.setdefault("step", self.world.step)
        record.setdefault("trial", self.world.trial)
        self._log(record)

    def _world_events(self) -> None:
        from sbl_lang.printer import format_value

        for ev in self.world.applied:
            self.emit({"kind": "world", "event": f"at {ev.clock} {ev.at}: " + " ".join(format_value(w) for w in ev.words)})

    # ---- starting
    def start(self, seed: int | None = None) -> Scene:
        self.scene = self.world.reset(seed=self.config.seed if seed is None else seed)
        self._world_events()
        self._begin_homing()
        return self.scene

    def next_trial(self) -> Scene:
        self.scene = self.world.next_trial()
        self._world_events()
        self.goals.tried.clear()
        self.goals.current = None
        self._reset_tracking()
        self._begin_homing()
        return self.scene

    def _tried_by_homing(self) -> None:
        """Homing went round the remembered goal in vain: the goal scenes met on the signal
        there (within the rings) have been tried where they were met, and count as tried."""
        h = self.homing
        if h is None or h.goal is None or not h.searched_in_vain or not h.began_known:
            return
        reach = h.reach
        for g in list(self.goals.goals):
            if self.goals.moved:  # the last scene counted concluded it
                break
            if g.name in self.goals.tried:
                continue
            if any(math.dist(p, h.goal) <= reach for p in h.where_met(self.goal_poses.get(g.name, ()))):
                for ev in self.goals.give_up(g.name, self.world.step):
                    self._goal_event(ev)

    def _new_sweep(self) -> None:
        self._sweep = (Sweep(self.homing.motions) if self.homing is not None and self.config.homing.sweep
                       else None)

    def _begin_homing(self) -> None:
        if self.homing is None or self.scene is None:
            return
        if self.goals.moved:
            self._new_sweep()
        h = self.homing
        h.motions = self.world.motions
        start = h.begin_trial(self.scene, self.planner.places.place_of(self.scene, create=False))
        if h.goal is not None:
            where = "a start seen before" if start.trials else "a new start"
            self.emit({"kind": "goal-homing", "goal": None,
                       "detail": f"{where}; the goal signal came at ({h.goal[0]:.1f}, {h.goal[1]:.1f}) "
                                 f"in the agent's frame, here is ({h.x:.1f}, {h.y:.1f})"
                                 + ("" if h.sure else ", not sure yet")})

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
        actions = self.world.actions
        self.via = "explore"
        allowed = lambda a: a in actions and self.advice_factor(scene, a) > 0
        if not explore_only and self.homing is not None:
            step, missed = self.homing.choose(allowed)
            if missed is not None:
                self.emit({"kind": "goal-home-missed", "goal": None, "detail": missed})
                if self.config.homing.tried_by_homing:
                    self._tried_by_homing()
            if step is not None:
                self.via = "home"
                return step, True, None
        if not explore_only and self.goals.moved:
            sw = self._sweep
            if sw is not None and self.homing is not None and sw.actions < self.config.homing.sweep:
                step = sw.next(self.homing.last_blocked, allowed)
                if step is not None:
                    self.via = "sweep"
                    return step, True, None
            step = self._search(scene, actions)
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
                    plan = self.planner.plan(scene, target, actions, targets=self._targets(target))
                if plan is not None:
                    self._progress(plan)
                    self.via = "places" if plan.subgoal == "places" else "rules"
                    return plan.action, True, target.name
                if self._stale > self.config.patience:
                    self.emit({"kind": "oscillation", "goal": target.name,
                               "detail": f"{self._stale} planned actions without getting closer; "
                                         f"{self.config.burst} exploratory actions"})
                    self._stale = 0
                    self._best_distance = math.inf
                    self._burst = self.config.burst - 1
                explore = self.explorer.choose(scene, actions, self.advice_factor)
                if explore is None:
                    raise RuntimeError("advice forbids every action here: " + ", ".join(actions))
                return explore, False, target.name
        action = self.explorer.choose(scene, actions, self.advice_factor)
        if action is None:
            raise RuntimeError("advice forbids every action here: " + ", ".join(actions))
        return action, False, None

    def _search(self, scene: Scene, actions: tuple[str, ...]) -> str | None:
        """The goal moved: search for it where the agent has not been since, using what it knows.

        The known places not visited since the goal was concluded moved are the
        targets; the way there is planned on the place graph, so the search
        covers the world instead of wandering at random. None when no such place
        is reachable (then the agent explores at random).
        """
        pg = self.planner.places
        allowed = lambda a: self.advice_factor(scene, a) > 0
        here = pg.place_of(scene, create=False)
        if here is not None:
            untried = [a for a in actions if (here, a) not in pg.edges and allowed(a)]
            if untried:  # the edge of the known world: step off it
                return untried[int(self.rng.integers(len(untried)))]
        frontier = {p for (p, a) in product(range(len(pg)), actions) if (p, a) not in pg.edges}
        targets = {p for p in range(len(pg)) if p not in self._searched} | frontier
        if not targets:
            return None
        step = pg.best_action(scene, targets, actions, self.config.plan.place_neighbours,
                              self.config.plan.place_reach, allowed)
        return step[0] if step is not None else None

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
        return out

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
            for ev in self.goals.give_up(g.name, self.world.step):
                self._goal_event(ev)
            self._reset_tracking()
            g = None
        if g is None:
            g = self.goals.best()
            if g is not None:
                self.goals.current = g.name
                self._reset_tracking()
                self._goal_event(GoalEvent("goal-tracking", g.name, self.world.step,
                                           f"successes {g.successes} failures {g.failures}"))
        return g

    def _goal_event(self, ev: GoalEvent) -> None:
        if ev.kind == "goal-moved":
            self._searched = set()
            self._new_sweep()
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
        after = self.world.act(action)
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
        if target is not None:
            self._tracking_steps += 1
        on_goal = bool(self.world.goal)
        place = self.planner.places.place_of(after, create=False)
        if self.homing is not None:
            self.homing.motions = self.world.motions
            pg = self.planner.places
            blocked = pg.between(before, after) < self.config.homing.blocked
            alike = self.homing.look_alikes(place, lambda: pg.distances(*pg.vector(after)))
            self.homing.moved_by(action, blocked, on_goal, place, alike, after)
        if place is not None:
            self._searched.add(place)
        if on_goal:
            ev = self.goals.on_goal(after, self.world.step)
            self._goal_event(ev)
            if ev.goal is not None and place is not None:
                self.goal_places.setdefault(ev.goal, set()).add(place)
            h = self.homing
            sure = h is not None and h.filter_spread <= h.config.mapped
            if ev.goal is not None and h is not None and (sure or h.follows_map):
                poses = self.goal_poses.setdefault(ev.goal, [])
                poses.append((h.x, h.y, h.map_node, sure))
                del poses[:-h.config.localise.records]  # the latest, as the map keeps them
            self._reset_tracking()
        elif (target is not None and planned and not self.goal_places.get(target)
              and (g := self.goals.get(target)) is not None and self.goals.similar(after, g)):
            # a goal given by the user (never met on the goal signal): the plan got there
            self.emit({"kind": "goal-reached", "goal": target,
                       "detail": f"the scene looks like {target}; tracking the next goal scene"})
            self.goals.tried.add(target)
            self.goals.current = None
            self._reset_tracking()
        elif target is not None and planned:
            reached = []
            for n, ps in self.goal_places.items():
                g = self.goals.get(n)
                if (g is not None and n not in self.goals.failed and place is not None and place in ps
                        and self.goals.similar(after, g)):
                    reached.append(n)
            for name in reached:
                for ev in self.goals.on_reached_without_goal(name, self.world.step):
                    self._goal_event(ev)
            if reached:
                self._reset_tracking()
        return StepRecord(self.world.step, self.world.trial, action, planned, target, on_goal, surprised, events)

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
        end = self.world.step + steps
        while self.world.step < end:
            rec = self.run_trial(progress, limit=end - self.world.step)
            self.trials.append(rec)
            if self.world.step >= end or not rec.reached:
                break
            self.next_trial()
        return self.trials

    def run_trial(self, progress: Callable[[StepRecord], None] | None, limit: int | None = None) -> TrialRecord:
        world = self.world
        trial = world.trial
        oracle = world.oracle()
        start = world.describe_state()
        platform = describe_goal(world)
        first = world.step + 1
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
        if self.homing is not None:
            self.homing.end_trial(reached)
        record = TrialRecord(trial, start, platform, seek_actions, oracle, reached, first, world.step)
        self.emit({"kind": "trial-end", "actions": seek_actions, "oracle": oracle, "reached": reached})
        return record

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
            "trials": len(self.trials),
            "trials reached": sum(1 for t in self.trials if t.reached),
        }
