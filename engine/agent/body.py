"""The agent's body: all that the paper's robot is given of its world (SPEC §3.1).

An SBL agent has "no a priori knowledge" of what its actions do, of its sensors
or of its environment (paper §2, §3, §6). So it meets its world only through a
:class:`Body`: the names of the actions it can take now, the scene after each
action, the goal signal (a bit, never a percept), the trial boundaries (its own
clock: step and trial), and the declared metadata of its sensors (an image's
width and height, whether percepts are measured with noise), used only to scale
tolerances and distances. Nothing else: not the world's geometry, not the
robot's pose, not the nominal motion of an action, not the camera's optics,
not the oracle.

The world stays out of reach by construction, not by convention: a body holds
closures over the few members it reads, and no attribute that leads back to
the world. An agent that is given more than this (an efference copy, a camera
model) is an extension (engine/given/), opt-in and reported apart.

:class:`Witness` is the other side: what the harness (``sbl run``, the
experiments, the REPL) knows about a trial for its records, the start, the
goal's place and the oracle's fewest actions, and the events the world applied,
for the event log. The agent passes what a witness says to the log and to the
trial records unread; its choices never depend on it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any

from sbl_lang.terms import Scene

#: the spans the agent's tolerances and distances are written for: a 160 x 120 camera image
#: (x, y, a blob's size) and a scalar reading over 200; a world's declared spans
#: (:func:`declared_span`) scale them
REFERENCE_SPANS = {"x": 160.0, "y": 120.0, "size": 160.0 * 120.0, "value": 200.0}


class Body:
    """The agent's senses and motors over a world (see the module docstring).

    ``sensors`` is the world's declared sensor metadata (``world.sensor_metadata``
    when it offers it): ``image``, the camera image's (width, height) in pixels;
    ``measured``, whether percepts are measurements (noisy, compared with the
    arena's tolerances) rather than symbols (compared exactly); ``ranges``, the
    (low, high) of percept attributes (``{"x": (0, 6), "range.value": (0, 6)}``),
    which scale distances and tolerances (:meth:`span`). A world that
    offers no goal signal gives ``goal`` False throughout.
    """

    __slots__ = ("_act", "_actions", "_clock", "_goal", "_next", "_reset", "offers_goal", "sensors")

    def __init__(self, world: Any) -> None:
        self._actions: Callable[[], tuple[str, ...]] = lambda: tuple(world.actions)
        # looked up at each call, so a world whose methods are wrapped later is followed
        self._act: Callable[[str], Scene] = lambda action: world.act(action)
        self._reset: Callable[..., Scene] = lambda seed=None: world.reset(seed=seed)
        self._next: Callable[[], Scene] = lambda: world.next_trial()
        self._clock: Callable[[], tuple[int, int]] = lambda: (world.step, world.trial)
        try:
            type(world).goal  # noqa: B018 - does the world declare a goal signal at all?
            declared = True
        except AttributeError:
            declared = hasattr(world, "goal")
        self.offers_goal = declared
        self._goal: Callable[[], bool] = (lambda: bool(world.goal)) if declared else (lambda: False)
        sensors = getattr(world, "sensor_metadata", None)
        self.sensors: Mapping[str, Any] = MappingProxyType(dict(sensors) if sensors else {})

    @property
    def actions(self) -> tuple[str, ...]:
        """The names of the actions the body can take now (a fault may add or remove some)."""
        return self._actions()

    def act(self, action: str) -> Scene:
        """Take one action; the scene after it. ValueError if the body cannot take it now."""
        return self._act(action)

    def reset(self, seed: int | None = None) -> Scene:
        """Begin the first trial; the first scene."""
        return self._reset(seed=seed)

    def next_trial(self) -> Scene:
        """A trial boundary: the next trial begins; its first scene."""
        return self._next()

    @property
    def goal(self) -> bool:
        """The goal signal: one bit, never a percept."""
        return self._goal()

    @property
    def step(self) -> int:
        return self._clock()[0]

    @property
    def trial(self) -> int:
        return self._clock()[1]

    @property
    def image(self) -> tuple[float, float] | None:
        """The declared (width, height) of the camera image, if the sensors declare one."""
        im = self.sensors.get("image")
        return (float(im[0]), float(im[1])) if im else None

    def span(self, obj: str, attr: str) -> float | None:
        """The declared span (high - low) of a percept attribute, for scaling only: the
        world's ``ranges`` (``"obj.attr"`` first, then ``attr``), else the image's width (x),
        height (y) and area (size); None when the sensors declare none."""
        return declared_span(self.sensors, obj, attr)

    @property
    def measured(self) -> bool:
        """Whether percepts are noisy measurements (a camera, an IR sensor) rather than symbols."""
        return bool(self.sensors.get("measured", False))


def declared_span(sensors: Mapping[str, Any], obj: str, attr: str) -> float | None:
    """See :meth:`Body.span`."""
    ranges = sensors.get("ranges") or {}
    for key in (f"{obj}.{attr}", attr):
        r = ranges.get(key)
        if r is not None:
            lo, hi = float(r[0]), float(r[1])
            return hi - lo if hi > lo else None
    im = sensors.get("image")
    if im:
        w, h = float(im[0]), float(im[1])
        return {"x": w, "y": h, "size": w * h}.get(attr)
    return None


class Witness:
    """What the harness knows about a run, for its records (see the module docstring).

    ``trial()`` gives, at a trial's start, the start's description, the goal's
    place and the oracle's fewest actions; ``events()`` the events the world last
    applied, as log records.
    """

    __slots__ = ("_events", "_trial")

    def __init__(self, world: Any) -> None:
        def trial() -> dict[str, Any]:
            return {"start": world.describe_state(), "platform": describe_goal(world),
                    "oracle": world.oracle()}

        def events() -> list[dict[str, Any]]:
            from sbl_lang.printer import format_value

            return [{"kind": "world",
                     "event": f"at {ev.clock} {ev.at}: " + " ".join(format_value(w) for w in ev.words)}
                    for ev in world.applied]

        self._trial = trial
        self._events = events

    def trial(self) -> dict[str, Any]:
        return self._trial()

    def events(self) -> list[dict[str, Any]]:
        return self._events()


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
