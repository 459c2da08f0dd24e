"""The SBL agent given an efference copy and the camera's geometry (beyond the paper).

:class:`OdometryAgent` is the SBL agent of engine/agent/life.py plus homing
(engine/given/homing.py): it reads ``world.motions`` (the nominal motion each
action commands: inches ahead, degrees left) and ``world.lens`` (the camera's
design), which SPEC §3.1 does not give the SBL agent. It is built on the
agent's hooks, so the SBL agent's modules read without it. Its results are
reported apart: "beyond the paper: given an efference copy and the camera's
geometry".
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from sbl_lang.terms import Scene

from ..agent.body import Witness
from ..agent.life import Agent, AgentConfig
from ..agent.places import new_place
from ..learner import Learner
from .corners import Lens
from .homing import Homing, HomingConfig
from .sweep import Sweep

#: what ``sbl run --given`` accepts: the name and what it gives
GIVEN = {"odometry": "an efference copy (each action's nominal motion) and the camera's geometry"}


@dataclass
class OdometryConfig(AgentConfig):
    """The SBL agent's settings, and ``homing``: how it homes on what it is given. The
    entries of engine/agent/history.py are off (``history``), and so is the learned motion
    of engine/agent/motion.py (``motion``): homing on the map is this agent's way to the
    goal, and its figures (docs/given.md) were measured so."""

    homing: HomingConfig = field(default_factory=HomingConfig)
    history: bool = False
    motion: bool = False

    @classmethod
    def of(cls, config: AgentConfig | None, homing: HomingConfig | None = None) -> OdometryConfig:
        """An agent's settings with homing settings added (the defaults when None)."""
        base = config or AgentConfig()
        own = {f.name: getattr(base, f.name) for f in fields(AgentConfig)}
        own["history"] = base.history if isinstance(base, OdometryConfig) else False
        own["motion"] = base.motion if isinstance(base, OdometryConfig) else False
        return cls(**own, homing=homing or getattr(base, "homing", None) or HomingConfig())


class OdometryAgent(Agent):
    """The SBL agent with homing on the commanded motions and the camera's lens.

    ``world`` is handed over whole, since this agent reads its ``motions`` and
    ``lens`` (a world that offers no motions gives an agent that never homes);
    ``config`` an :class:`OdometryConfig` (an AgentConfig gets homing's defaults).
    """

    def __init__(
        self,
        world: Any,
        learner: Learner | None = None,
        config: AgentConfig | None = None,
        log: Callable[[dict], None] | None = None,
        witness: Witness | None = None,
    ) -> None:
        config = config if isinstance(config, OdometryConfig) else OdometryConfig.of(config)
        super().__init__(world, learner, config, log, witness)
        #: the whole world: this agent is given more than a body
        self.world = world
        # its view map keeps poses by place: it follows a bounded place graph's forgetting
        self.planner.places.renumbered.append(self._renumber_views)
        self.homing_config = config.homing
        self.goals.forget_moved = self.homing_config.forget_moved
        self._motions: Callable[[], Any] = lambda: getattr(world, "motions", None)
        #: where, in the homing frame, each goal scene was met with the goal signal on: the
        #: filter's x and y, the metric map's node (-1: none) and whether the filter was sure
        self.goal_poses: dict[str, list[tuple[float, float, int, bool]]] = {}
        #: the sweep after the goal was concluded moved (HomingConfig.sweep), this trial
        self._sweep: Sweep | None = None
        motions = self._motions()
        #: path integration, in a world that says what its actions command (None: not offered)
        self.homing = (Homing(motions, self.goals.similar, self.spare_rng, self.homing_config)
                       if motions is not None and self.homing_config.enabled else None)
        lens = getattr(world, "lens", None)
        if self.homing is not None and lens is not None:
            self.homing.see_with(Lens(*lens))
            if self.homing.metric is not None:
                self.homing.metric.renumbered.append(self._renumber_goal_poses)

    def _renumber_views(self, new_of: np.ndarray) -> None:
        """The place graph forgot places (``new_of``: old place -> new, -1 forgotten): the view
        map's poses of a forgotten place go with it, the rest are renumbered."""
        if self.homing is None:
            return
        vm = self.homing.view_map
        vm.records = {q: rows for p, rows in vm.records.items()
                      if (q := new_place(new_of, p)) is not None}

    def _renumber_goal_poses(self, k: int, dropped: np.ndarray) -> None:
        """The metric map dropped its first ``k`` nodes (their solved poses ``dropped``): a goal
        scene met at one of them is kept where the map last had it, if the map is followed
        (``Homing.where_met``), else as it was; its node is -1, the rest move down."""
        follows = self.homing is not None and self.homing.follows_map
        for poses in self.goal_poses.values():
            out = []
            for x, y, node, sure in poses:
                if node >= k:
                    out.append((x, y, node - k, sure))
                elif node < 0:
                    out.append((x, y, node, sure))
                elif follows:
                    out.append((float(dropped[node, 0]), float(dropped[node, 1]), -1, True))
                else:
                    out.append((x, y, -1, sure))
            poses[:] = out

    # ---- the hooks
    def _trial_begun(self) -> None:
        if self.homing is None or self.scene is None:
            return
        if self.goals.moved:
            self._new_sweep()
        h = self.homing
        h.motions = self._motions()
        start = h.begin_trial(self.scene, self.planner.places.place_of(self.scene, create=False))
        if h.goal is not None:
            where = "a start seen before" if start.trials else "a new start"
            self.emit({"kind": "goal-homing", "goal": None,
                       "detail": f"{where}; the goal signal came at ({h.goal[0]:.1f}, {h.goal[1]:.1f}) "
                                 f"in the agent's frame, here is ({h.x:.1f}, {h.y:.1f})"
                                 + ("" if h.sure else ", not sure yet")})

    def _given_choice(self, allowed: Callable[[str], bool]) -> str | None:
        if self.homing is not None:
            step, missed = self.homing.choose(allowed)
            if missed is not None:
                self.emit({"kind": "goal-home-missed", "goal": None, "detail": missed})
                if self.homing_config.tried_by_homing:
                    self._tried_by_homing()
            if step is not None:
                self.via = "home"
                return step
        if self.goals.moved:
            sw = self._sweep
            if sw is not None and self.homing is not None and sw.actions < self.homing_config.sweep:
                step = sw.next(self.homing.last_blocked, allowed)
                if step is not None:
                    self.via = "sweep"
                    return step
        return None

    def _acted(self, before: Scene, action: str, after: Scene, on_goal: bool, place: int | None) -> None:
        if self.homing is None:
            return
        self.homing.motions = self._motions()
        pg = self.planner.places
        blocked = pg.between(before, after) < self.homing_config.blocked
        alike = self.homing.look_alikes(place, lambda: pg.distances(*pg.vector(after)))
        self.homing.moved_by(action, blocked, on_goal, place, alike, after)

    def _met_goal(self, name: str | None) -> None:
        h = self.homing
        if name is None or h is None:
            return
        sure = h.filter_spread <= h.config.mapped
        if sure or h.follows_map:
            poses = self.goal_poses.setdefault(name, [])
            poses.append((h.x, h.y, h.map_node, sure))
            del poses[:-h.config.localise.records]  # the latest, as the map keeps them

    def _goal_moved(self) -> None:
        self._new_sweep()

    def _trial_ended(self, reached: bool) -> None:
        if self.homing is not None:
            self.homing.end_trial(reached)

    # ---- homing's own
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
                for ev in self.goals.give_up(g.name, self.body.step):
                    self._goal_event(ev)

    def _new_sweep(self) -> None:
        self._sweep = (Sweep(self.homing.motions) if self.homing is not None and self.homing_config.sweep
                       else None)


def given_agent(
    given: str | None,
    world: Any,
    learner: Learner | None = None,
    config: AgentConfig | None = None,
    log: Callable[[dict], None] | None = None,
    witness: Witness | None = None,
    homing: HomingConfig | None = None,
) -> Agent:
    """The agent for ``--given``: None, the SBL agent (given nothing); ``"odometry"``, the
    :class:`OdometryAgent`. ValueError for another name, or homing settings without it."""
    if given is None:
        if homing is not None:
            raise ValueError("homing settings need --given odometry (the SBL agent is given no motions)")
        return Agent(world, learner, config, log, witness)
    if given not in GIVEN:
        raise ValueError(f"unknown --given '{given}' (known: {', '.join(GIVEN)})")
    return OdometryAgent(world, learner, OdometryConfig.of(config, homing), log, witness)
