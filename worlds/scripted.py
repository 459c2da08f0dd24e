"""Scripted worlds (W8): states with scenes, transitions per action, events; no physics.

For tests, for the worked example of the paper, and for scaling studies with
many objects, sensors and actions (:mod:`worlds.generate`).
"""

from __future__ import annotations

from bisect import bisect_right
from collections import deque
from typing import ClassVar

import numpy as np

from sbl_lang.terms import Event, Percept, Scene

from . import events as E
from .base import Clocked, check_seed
from .scripted_script import ScriptedSpec, check_fault
from .sensors import Uniforms, percept, scalar_value
from .spec import SensorSpec


class ScriptedWorld(Clocked):
    """A symbolic world written in the language.

    Description
        A finite set of states, each showing a scene; an action moves the
        world along the state's transition for that action, drawing among
        noisy outcomes with the world's generator; an action with no
        transition from a state leaves the world where it is.

    Actions
        The ``actions`` record's, or every action the transitions name, in
        order of first appearance; events add and remove them.

    Percepts
        The state's scene as written, then the constant and random sensors.
        With the camera flipped, every ``x`` becomes ``W - 1 - x`` and every
        ``y`` becomes ``H - 1 - y`` for the world's image size.

    Events
        Those of :mod:`worlds.events` that make sense without physics: flip
        camera, swap actions, add/remove actions and sensors (any object of the
        scenes counts as a sensor; ``camera`` stands for every percept with a
        location), drop sensors, move the start, the robot (the current state)
        and the goal states.
    """

    render_modes: tuple[str, ...] = ()
    #: as Gymnasium declares them, for a bridge
    metadata: ClassVar[dict[str, list[str]]] = {"render_modes": []}

    def __init__(self, spec: ScriptedSpec):
        self.spec = spec
        self.name = spec.name
        self._schedule: dict[tuple[str, int], list[Event]] = {}
        for ev in spec.events:
            self._schedule.setdefault((ev.clock, ev.at), []).append(ev)
        self._table: dict[tuple[str, str], tuple[tuple[str, ...], list[float] | None]] = {}
        for key, outs in spec.transitions.items():
            targets = tuple(o for o, _ in outs)
            if len(outs) == 1:
                self._table[key] = (targets, None)
            else:
                cum = np.cumsum([p for _, p in outs])
                self._table[key] = (targets, (cum / cum[-1])[:-1].tolist())
        self._rng: np.random.Generator | None = None
        self._uniform: Uniforms | None = None
        self._init_state()

    def _init_state(self) -> None:
        spec = self.spec
        self._state = spec.start
        self._start = spec.start
        self._goals = set(spec.goals)
        self._actions: list[str] = list(spec.actions)
        self._effect: dict[str, str] = {a: a for a in spec.vocabulary}
        self._flipped = False
        self._sensors: dict[str, SensorSpec] = {s.name: s for s in spec.sensors if s.enabled}
        self._removed_sensors: dict[str, SensorSpec] = {}
        self._hidden: set[str] = (
            set()
        )  # objects removed from the scenes ('camera' for all located ones)
        self._dropped: dict[str, int] = {}
        self._cache: dict[tuple, tuple[Percept, ...]] = {}
        self._step = 0
        self._trial = 1
        self._applied: tuple[Event, ...] = ()
        self._scene: Scene | None = None

    # ---- the World protocol

    @property
    def sensor_metadata(self) -> dict[str, object]:
        """Declared sensor metadata: the image size that locations refer to; percepts are
        symbols, exact."""
        return {"image": self.spec.image, "measured": False}

    @property
    def goal(self) -> bool:
        return self._state in self._goals

    @property
    def state(self) -> str:
        return self._state

    @property
    def goal_states(self) -> tuple[str, ...]:
        """The states where the goal signal is on now (they move with 'move goal to')."""
        return tuple(sorted(self._goals))

    @property
    def scene(self) -> Scene | None:
        return self._scene

    def reset(self, seed: int | None = None) -> Scene:
        check_seed(seed)
        if seed is not None or self._rng is None:
            self._rng = np.random.default_rng(seed)
            self._uniform = Uniforms(self._rng)
        self._init_state()
        applied = self._fire("trial", 1)
        self._state = self._start
        applied += self._fire("step", 0)
        self._applied = tuple(applied)
        return self._perceive()

    def act(self, action: str) -> Scene:
        uniform = self._uniform
        if uniform is None:
            raise RuntimeError("reset() the world before acting in it")
        if action not in self._actions:
            have = ", ".join(self._actions) or "none"
            if action in self._effect:
                raise ValueError(f"action '{action}' is not available now (available: {have})")
            raise ValueError(
                f"unknown action '{action}'{E.suggest(action, self._actions)} (available: {have})"
            )
        entry = self._table.get((self._state, self._effect[action]))
        if entry is not None:
            targets, cum = entry
            if cum is None:
                self._state = targets[0]
            else:
                self._state = targets[bisect_right(cum, uniform())]
        self._step += 1
        self._applied = tuple(self._fire("step", self._step)) if self._schedule else ()
        return self._perceive()

    def next_trial(self) -> Scene:
        if self._rng is None:
            raise RuntimeError("reset() the world before acting in it")
        self._trial += 1
        applied = self._fire("trial", self._trial)
        self._state = self._start
        self._applied = tuple(applied)
        return self._perceive()

    def apply(self, event: Event) -> None:
        fault = E.parse(event)
        check_fault(fault, self.spec)
        self._do(fault)

    def oracle(self) -> int | None:
        """Fewest actions to a goal state, each action taking its most probable outcome."""
        if not self._goals:
            return None
        if self._state in self._goals:
            return 0
        effects = [self._effect[a] for a in self._actions]
        seen = {self._state}
        queue = deque([(self._state, 0)])
        while queue:
            s, d = queue.popleft()
            for e in effects:
                outs = self.spec.transitions.get((s, e))
                t = s if outs is None else max(outs, key=lambda o: o[1])[0]
                if t in self._goals:
                    return d + 1
                if t not in seen:
                    seen.add(t)
                    queue.append((t, d + 1))
        return None

    def set_state(self, state: str) -> Scene:
        """Jump to a state and look again (``sbl world --pose STATE``); ValueError if unknown."""
        if self._rng is None:
            raise RuntimeError("reset() the world before acting in it")
        if state not in self.spec.scenes:
            raise ValueError(f"unknown state '{state}'{E.suggest(state, self.spec.states)}")
        self._state = state
        return self._perceive()

    def render(self, mode: str) -> np.ndarray:
        raise ValueError(
            f"a scripted world has no renders (asked for '{mode}'); see describe_state()"
        )

    def describe_state(self) -> str:
        return self._state

    # ---- inside

    def _fire(self, clock: str, at: int) -> list[Event]:
        done = []
        for ev in self._schedule.get((clock, at), ()):
            try:
                self.apply(ev)
            except E.EventError as e:
                where = f"{ev.span}: " if ev.span is not None else ""
                raise E.EventError(
                    f"{where}'at {clock} {at}: {E.text_of(ev)}' cannot happen: {e}"
                ) from None
            done.append(ev)
        return done

    def _percepts_of(self, state: str) -> tuple[Percept, ...]:
        hidden = self._hidden | set(self._dropped)
        key = (state, self._flipped, frozenset(hidden))
        got = self._cache.get(key)
        if got is None:
            out = []
            camera_off = "camera" in hidden
            w, h = self.spec.image
            for p in self.spec.scenes[state]:
                located = any(k in ("x", "y") for k, _ in p.attrs)
                if p.name in hidden or (camera_off and located):
                    continue
                if self._flipped and located:
                    p = Percept(p.name, tuple(_mirror(k, v, w, h) for k, v in p.attrs))
                out.append(p)
            got = tuple(out)
            self._cache[key] = got
        return got

    def _perceive(self) -> Scene:
        percepts = self._percepts_of(self._state)
        if self._sensors:
            assert self._uniform is not None
            u = self._uniform
            extra = [
                _reading(n, scalar_value(s, u())) if s.kind == "random" else _constant(n, s)
                for n, s in self._sensors.items()
                if n not in self._dropped
            ]
            percepts = percepts + tuple(extra)
        if self._dropped:
            for name in list(self._dropped):
                self._dropped[name] -= 1
                if self._dropped[name] <= 0:
                    del self._dropped[name]
        self._scene = Scene(None, percepts)
        return self._scene

    def _do(self, fault: E.Fault) -> None:
        if isinstance(fault, E.FlipCamera):
            self._flipped = not self._flipped
        elif E.change_actions(fault, self._actions, self._effect):
            pass
        elif isinstance(fault, E.AddSensor):
            self._add_sensor(fault)
        elif isinstance(fault, E.RemoveSensor):
            name = fault.name
            if name in self._sensors:
                self._removed_sensors[name] = self._sensors.pop(name)
            elif name in self._hidden:
                raise E.EventError(f"'{name}' is removed already")
            elif name == "camera" or name in self.spec.objects:
                self._hidden.add(name)
            else:
                raise E.EventError(f"there is no sensor or object '{name}' now")
        elif isinstance(fault, E.DropSensor):
            name = fault.name
            if name not in self._sensors and name != "camera" and name not in self.spec.objects:
                raise E.EventError(f"there is no sensor or object '{name}' now")
            self._dropped[name] = fault.scenes
        elif isinstance(fault, E.MoveStart):
            assert isinstance(fault.to, str)
            self._start = fault.to
        elif isinstance(fault, E.MoveRobot):
            assert isinstance(fault.to, str)
            self._state = fault.to
        elif isinstance(fault, E.MoveGoal):
            self._goals = set(fault.states)
        else:  # pragma: no cover - check_fault refuses the rest
            raise E.EventError(f"a scripted world cannot do {fault}")

    def _add_sensor(self, fault: E.AddSensor) -> None:
        name = fault.name
        if fault.kind is None:
            if name in self._removed_sensors:
                self._sensors[name] = self._removed_sensors.pop(name)
            elif name in self._hidden:
                self._hidden.discard(name)
            else:
                raise E.EventError(
                    f"there is no removed sensor '{name}' to bring back; to add a new one say "
                    f"'add sensor {name} constant V' or 'random LO HI'"
                )
            return
        if name in self._sensors:
            raise E.EventError(f"there is a sensor '{name}' already; remove it first")
        if fault.kind == "constant":
            self._sensors[name] = SensorSpec(name, "constant", value=float(fault.values[0]))
        else:
            self._sensors[name] = SensorSpec(
                name, "random", low=float(fault.values[0]), high=float(fault.values[1])
            )
        self._removed_sensors.pop(name, None)


_CONSTANTS: dict[tuple[str, float], Percept] = {}


def _constant(name: str, spec: SensorSpec) -> Percept:
    """A constant sensor's percept, made once (percepts are values)."""
    key = (name, spec.value)
    p = _CONSTANTS.get(key)
    if p is None:
        p = _CONSTANTS[key] = percept(name, scalar_value(spec))
    return p


_READINGS: dict[tuple[str, int], Percept] = {}


def _reading(name: str, value: float) -> Percept:
    """A random sensor's percept; whole-number readings are made once each (percepts are values)."""
    if type(value) is not int or not -1000 <= value <= 1000:
        return percept(name, value)
    key = (name, value)
    p = _READINGS.get(key)
    if p is None:
        p = _READINGS[key] = percept(name, value)
    return p


def _mirror(key: str, value: float, width: int, height: int) -> tuple[str, float]:
    if key == "x":
        return (key, (width - 1) - value)
    if key == "y":
        return (key, (height - 1) - value)
    return (key, value)
