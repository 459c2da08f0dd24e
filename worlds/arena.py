"""The arena world (W1-W7): the paper's box with a robot, a camera, an IR sensor and faults."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from sbl_lang.terms import Event, Percept, Scene

from . import events as E
from . import vision
from .arena_script import check_fault
from .base import Clocked, check_seed
from .camera import Camera, NoiseBank
from .colours import COLOUR_NAMES
from .overhead import draw_overhead
from .physics import ArenaPhysics
from .physics import motions as nominal_motions
from .platform import covers, moved
from .sensors import ir_value, percept, scalar_value
from .spec import MOTIONS, ArenaSpec, PlatformSpec, Pose, SensorSpec, disc_inside


class ArenaWorld(Clocked):
    """A robot in a box with four coloured walls and a hidden platform.

    Description
        The box of the paper (§3): 48 x 48 inches by default, red (north),
        green (east), blue (south) and yellow (west) walls, a white floor. A
        disc robot drives by motors for a fixed duration per action (pymunk
        physics, noise and slippage from the world's generator); walls stop
        it. The pose frame: origin at the south-west corner, x east, y north,
        heading 0 facing east, degrees counter-clockwise.

    Actions
        ``forward``, ``backward``, ``left``, ``right``, and on demand
        ``large_left``, ``large_right`` (nominally 6 and 4 inches, 30 and 60
        degrees in 5 simulated seconds). Which are available is set by the
        script and changed by events.

    Percepts
        One blob per colour seen by the camera, ``red(size=AREA, x=X, y=Y)``
        (pixel area and centroid, origin top-left, y down, whole numbers),
        from the rendered image through mean shift and HSV classes only; the
        IR range ``range(value=V)``; constant and random sensors
        ``c1(value=V)``. The goal signal (:attr:`goal`) is not a percept.

    Events
        ``at step N:`` / ``at trial N:`` with the words of :mod:`worlds.events`:
        flip camera, swap two actions, add or remove actions and sensors, drop
        a sensor for N scenes, move the platform, the start or the robot.
    """

    render_modes: tuple[str, ...] = ("camera", "overhead")
    #: as Gymnasium declares them, for a bridge
    metadata: ClassVar[dict[str, list[str]]] = {"render_modes": ["camera", "overhead"]}

    def __init__(self, spec: ArenaSpec | None = None):
        self.spec = spec if spec is not None else ArenaSpec()
        self.name = self.spec.name
        self.physics = ArenaPhysics(self.spec)
        self.camera = Camera(self.spec)
        self._schedule: dict[tuple[str, int], list[Event]] = {}
        for ev in self.spec.events:
            self._schedule.setdefault((ev.clock, ev.at), []).append(ev)
        self._rng: np.random.Generator | None = None
        self._bank: NoiseBank | None = None
        self._oracle: Any = None
        self._init_state()

    def _init_state(self) -> None:
        spec = self.spec
        self._actions: list[str] = list(spec.actions)
        self._effect: dict[str, str] = {m: m for m in MOTIONS}
        self._flipped = False
        self._camera_on = spec.camera.enabled
        self._sensors: dict[str, SensorSpec] = {s.name: s for s in spec.sensors if s.enabled}
        self._removed: dict[str, SensorSpec] = {s.name: s for s in spec.sensors if not s.enabled}
        self._dropped: dict[str, int] = {}
        self._platform: PlatformSpec | None = spec.platform
        self._start: Pose = spec.robot.start
        self._step = 0
        self._trial = 1
        self._applied: tuple[Event, ...] = ()
        self._trajectory: list[list[tuple[float, float]]] = []
        #: actions taken in this trial, and where the goal was first reached in it:
        #: (polyline, point, actions so far), for the overhead picture
        self._trial_actions = 0
        self._goal_mark: tuple[int, int, int] | None = None
        #: where the platform was before each move, with the trial it moved in
        self._old_platforms: list[tuple[PlatformSpec, int]] = []
        self._scene: Scene | None = None
        self._image: np.ndarray | None = None

    # ---- the World protocol

    @property
    def sensor_metadata(self) -> dict[str, object]:
        """Declared sensor metadata (no geometry, no optics): the camera image's size in
        pixels, and that percepts are noisy measurements."""
        return {"image": self.spec.camera.resolution, "measured": True}

    @property
    def goal(self) -> bool:
        x, y = self.physics.position
        return covers(x, y, self.spec.robot.radius, self._platform)

    def reset(self, seed: int | None = None) -> Scene:
        """Step 0, trial 1: the 'at trial 1' events, the robot at the start, the 'at step 0' events.

        A seed makes a fresh generator; without one the world keeps its
        generator (or makes one from the operating system's entropy).
        """
        check_seed(seed)
        if seed is not None or self._rng is None:
            self._rng = np.random.default_rng(seed)
        self.physics = ArenaPhysics(self.spec)  # a fresh space: nothing carries over
        self._init_state()
        self._bank = self.camera.noise_bank(self._rng)
        applied = self._fire("trial", 1)
        self._place(self._start)
        applied += self._fire("step", 0)
        self._applied = tuple(applied)
        return self._perceive()

    def act(self, action: str) -> Scene:
        """Drive one action; the step's events follow, then the robot looks."""
        rng = self._need_reset()
        if action not in self._actions:
            raise ValueError(self._unknown_action(action))
        self.physics.drive(self._effect[action], rng, self._trajectory[-1])
        self._step += 1
        self._trial_actions += 1
        if self._goal_mark is None and self.goal:  # the goal moment of this trial
            line = len(self._trajectory) - 1
            self._goal_mark = (line, len(self._trajectory[line]), self._trial_actions)
        self._applied = tuple(self._fire("step", self._step))
        return self._perceive()

    def next_trial(self) -> Scene:
        """The next trial: its events, then the robot back at the (perhaps moved) start."""
        self._need_reset()
        self._trial += 1
        self._trial_actions = 0
        self._goal_mark = None
        applied = self._fire("trial", self._trial)
        self._trajectory = []
        self._place(self._start)
        self._applied = tuple(applied)
        return self._perceive()

    def apply(self, event: Event) -> None:
        """Apply an event now (a REPL's ':fault flip camera'); EventError if it cannot happen."""
        fault = E.parse(event)
        check_fault(fault, self.spec, platform_size=self._platform.size if self._platform else None)
        self._do(fault)

    def oracle(self) -> int | None:
        """The fewest nominal actions from the current pose to the platform (None: unreachable)."""
        if self._platform is None:
            return None
        from .oracle import ArenaOracle

        if self._oracle is None:
            self._oracle = ArenaOracle(self.spec)
        effects = tuple(dict.fromkeys(self._effect[a] for a in self._actions))
        return self._oracle.fewest(self.physics.pose, self._platform, effects)

    def render(self, mode: str) -> np.ndarray:
        """``camera``: the image the robot last saw; ``overhead``: the arena from above."""
        if mode == "camera":
            if self._image is None:
                x, y, h = self.physics.pose
                return self.camera.render(x, y, h, None, self._flipped)
            return self._image
        if mode == "overhead":
            return draw_overhead(
                self.spec, self.physics.pose, self._platform, self._trajectory,
                self._caption(), goal_at=self._goal_mark[:2] if self._goal_mark else None,
                old_platforms=[p for p, _ in self._old_platforms],
                moved_at=[t for _, t in self._old_platforms],
            )
        raise ValueError(f"unknown render mode '{mode}' (modes: {', '.join(self.render_modes)})")

    def _caption(self) -> str:
        """What the overhead picture says: the trial's actions as trials.csv counts them (to the
        platform), then the actions after it."""
        head = f"{self.name}  trial {self._trial}: "
        if self._goal_mark is not None:
            k = self._goal_mark[2]
            more = self._trial_actions - k
            text = f"{k} action{'s' if k != 1 else ''} to the platform"
            if more:
                text += f", then {more} more"
        else:
            n = self._trial_actions
            text = f"{n} action{'s' if n != 1 else ''}, platform not reached"
        return head + text

    def describe_state(self) -> str:
        x, y, h = self.physics.pose
        return f"x={x:.1f} y={y:.1f} heading={_heading(h)}"

    # ---- more for people and tests

    @property
    def pose(self) -> Pose:
        """The robot's pose: inches from the south-west corner, degrees counter-clockwise from east."""
        return self.physics.pose

    @property
    def scene(self) -> Scene | None:
        """The scene last perceived."""
        return self._scene

    @property
    def platform(self) -> PlatformSpec | None:
        return self._platform

    @property
    def start(self) -> Pose:
        return self._start

    @property
    def flipped(self) -> bool:
        return self._flipped

    @property
    def sensors(self) -> tuple[str, ...]:
        """The sensors giving percepts now (the camera first, when on)."""
        return (("camera",) if self._camera_on else ()) + tuple(self._sensors)

    @property
    def trajectory(self) -> tuple[tuple[tuple[float, float], ...], ...]:
        """The robot's path in the current trial: polylines (a teleport starts a new one)."""
        return tuple(tuple(line) for line in self._trajectory)

    @property
    def motions(self) -> dict[str, tuple[float, float]]:
        """What each action offered now commands, nominally: (inches ahead, degrees left).

        The robot's efference copy, for path integration: the motor command an
        action name is wired to in the robot's design, not what the motors did
        (noise, slip and walls are not in it) and not a sensed pose. A swap fault
        rewires the motors without changing it, as a crossed cable would.
        """
        nominal = nominal_motions(self.spec.robot)
        return {a: (nominal[a].distance, nominal[a].turn) for a in self._actions}

    @property
    def lens(self) -> tuple[int, float, int, float, float, float]:
        """The camera's design: the image's width and the focal length, in pixels; the
        image's rows, how far the optical axis lies above the image's centre (pixels: the
        tilt, made by a shift lens), the camera's height above the floor and how far ahead of
        the robot's centre it is mounted (inches).

        Like ``motions``, what the robot is built with, not a percept: the agent
        turns a column of the image into a bearing with it, and predicts how much floor
        a pose would show (engine/given/corners.py). A flip fault turns the camera
        without changing it.
        """
        cam = self.spec.camera
        return cam.width, cam.focal, cam.rows, cam.focal * math.tan(cam.pitch), cam.height, cam.mount

    def effect(self, action: str) -> str:
        """The motion an action name drives now (swaps change it)."""
        return self._effect[action]

    def set_pose(self, pose: Pose) -> Scene:
        """Carry the robot to a pose and look again; ValueError if it does not fit there."""
        self._need_reset()
        self._check_pose(pose)
        self._place(pose)
        return self._perceive()

    # ---- inside

    def _need_reset(self) -> np.random.Generator:
        if self._rng is None:
            raise RuntimeError("reset() the world before acting in it")
        return self._rng

    def _unknown_action(self, action: str) -> str:
        have = ", ".join(self._actions) or "none"
        if action in MOTIONS:
            return f"action '{action}' is not available now (available: {have})"
        return f"unknown action '{action}'{E.suggest(action, self._actions)} (available: {have})"

    def _place(self, pose: Pose) -> None:
        self.physics.set_pose(pose)
        self._trajectory.append([(float(pose[0]), float(pose[1]))])

    def _check_pose(self, pose: Pose) -> None:
        if len(pose) != 3 or not all(math.isfinite(v) for v in pose):
            raise ValueError(f"a pose is three finite numbers (x, y, heading), not {tuple(pose)}")
        why = disc_inside(self.spec, pose[0], pose[1], self.spec.robot.radius)
        if why:
            raise ValueError(f"the robot cannot be there: {why}")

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

    def _perceive(self) -> Scene:
        rng = self._need_reset()
        x, y, h = self.physics.pose
        noise = self._bank.frame(rng) if self._bank is not None else None
        self._image = self.camera.render(x, y, h, noise, self._flipped)
        percepts: list[Percept] = []
        dropped = self._dropped
        if self._camera_on and "camera" not in dropped:
            percepts.extend(vision.perceive(self._image, self.spec.vision))
        for name, s in self._sensors.items():
            if name in dropped:
                continue
            if s.kind == "ir":
                origin = self.camera.origin(x, y, h)
                hit = self.physics.ray(origin, h, s.max_range)
                dist, refl = (
                    (None, 0.0) if hit is None else (hit[0], self.spec.walls[hit[1]].reflectance)
                )
                e = float(rng.standard_normal()) if s.noise > 0 else 0.0
                percepts.append(percept(name, ir_value(dist, refl, s, e)))
            else:
                percepts.append(percept(name, scalar_value(s, float(rng.random()))))
        for name in list(dropped):
            dropped[name] -= 1
            if dropped[name] <= 0:
                del dropped[name]
        self._scene = Scene(None, tuple(percepts))
        return self._scene

    def _do(self, fault: E.Fault) -> None:
        if isinstance(fault, E.FlipCamera):
            self._flipped = not self._flipped
        elif E.change_actions(fault, self._actions, self._effect):
            pass
        elif isinstance(fault, E.AddSensor):
            self._add_sensor(fault)
        elif isinstance(fault, E.RemoveSensor):
            if fault.name == "camera":
                if not self._camera_on:
                    raise E.EventError("the camera is already removed")
                self._camera_on = False
            elif fault.name in self._sensors:
                self._removed[fault.name] = self._sensors.pop(fault.name)
            else:
                raise E.EventError(self._no_sensor(fault.name))
        elif isinstance(fault, E.DropSensor):
            if not (fault.name == "camera" and self._camera_on) and fault.name not in self._sensors:
                raise E.EventError(self._no_sensor(fault.name))
            self._dropped[fault.name] = fault.scenes
        elif isinstance(fault, E.MovePlatform):
            try:
                before = self._platform
                self._platform = moved(self.spec, self._platform, fault.centre)
            except ValueError as e:
                raise E.EventError(str(e)) from None
            if before is not None and before != self._platform:
                self._old_platforms.append((before, self._trial))
        elif isinstance(fault, E.MoveStart):
            assert not isinstance(fault.to, str)
            self._start = fault.to
        elif isinstance(fault, E.MoveRobot):
            assert not isinstance(fault.to, str)
            self._place(fault.to)
        else:  # pragma: no cover - check_fault refuses the rest
            raise E.EventError(f"an arena cannot do {fault}")

    def _no_sensor(self, name: str) -> str:
        have = ", ".join(self.sensors) or "none"
        return f"there is no sensor '{name}' now{E.suggest(name, self.sensors)} (sensors: {have})"

    def _add_sensor(self, fault: E.AddSensor) -> None:
        name = fault.name
        if fault.kind is None:
            if name == "camera":
                if self._camera_on:
                    raise E.EventError("the camera is already on")
                self._camera_on = True
            elif name in self._removed:
                self._sensors[name] = self._removed.pop(name)
            elif name in self._sensors:
                raise E.EventError(f"sensor '{name}' is already there")
            else:
                raise E.EventError(
                    f"there is no removed sensor '{name}' to bring back; to add a new one say "
                    f"'add sensor {name} constant V', 'random LO HI' or 'ir'"
                )
            return
        if name in self._sensors or name == "camera" or name in COLOUR_NAMES:
            raise E.EventError(f"there is a sensor '{name}' already; remove it first")
        if fault.kind == "constant":
            spec = SensorSpec(name, "constant", value=float(fault.values[0]))
        elif fault.kind == "random":
            spec = SensorSpec(
                name, "random", low=float(fault.values[0]), high=float(fault.values[1])
            )
        else:
            opts = dict(fault.options)
            renamed = {"max": "max_range"}
            spec = SensorSpec(name, "ir", **{renamed.get(k, k): float(v) for k, v in opts.items()})
        self._removed.pop(name, None)
        self._sensors[name] = spec


def _heading(h: float) -> str:
    """A heading in whole degrees when it is one, else one decimal (0 <= h < 360)."""
    r = round(h, 1) % 360.0
    return f"{r:.0f}" if math.isclose(r, round(r)) else f"{r:.1f}"
