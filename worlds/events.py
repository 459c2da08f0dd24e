"""Faults and changes as events (W4-W6): a small vocabulary, read from ``at`` statements.

An event is written ``at step N: WORDS.`` or ``at trial N: WORDS.``; the words
are one of these (upper case stands for a name or a number)::

    flip camera                      the camera image turns 180 degrees (again: back)
    swap A B                         actions A and B exchange what they do (again: back)
    add action A                     A becomes available
    remove action A                  A is no longer available
    add sensor NAME constant V       a sensor always reading V
    add sensor NAME random LO HI     a sensor reading uniformly in [LO, HI]
    add sensor NAME ir [KEY V ...]   an IR range sensor (keys: max, noise, base, gain)
    add sensor NAME                  a sensor removed earlier comes back (the camera too)
    remove sensor NAME               the sensor (or 'camera') stops giving percepts
    drop sensor NAME for N           the sensor gives no percept for the next N scenes
    move platform to (X, Y)          the hidden platform's centre moves (arena)
    move start to (X, Y, HEADING)    where trials start from now on (arena)
    move robot to (X, Y, HEADING)    the robot is carried there now (arena)
    move start to STATE              scripted worlds: where trials start
    move robot to STATE              scripted worlds: jump there now
    move goal to STATE [STATE ...]   scripted worlds: the goal states

:func:`parse` turns an :class:`~sbl_lang.terms.Event` into one of the typed
faults below, or raises :class:`EventError` naming the offending word; worlds
then check the names against what they know (:meth:`check` of each world).
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from typing import Any

import sbl_lang
from sbl_lang.terms import Event, Number, Vector, Word


class EventError(ValueError):
    """An event that is not in the vocabulary, or names something the world does not have.

    ``where`` is the term (with a span) the message is about, when there is one;
    ``subject`` names the word it is about (``'vector'`` for a position), so
    :func:`locate` can find it in the event.
    """

    def __init__(self, message: str, where: Any = None, subject: str | None = None):
        super().__init__(message)
        self.message = message
        self.where = where
        self.subject = subject


def locate(event: Event, error: EventError) -> Any:
    """The term of ``event`` an error is about, for its line and column."""
    if error.where is not None:
        return error.where
    for w in event.words[1:]:
        if error.subject == "vector" and isinstance(w, Vector):
            return w
        if isinstance(w, Word) and w.name == error.subject:
            return w
    return event


@dataclass(frozen=True)
class FlipCamera:
    pass


@dataclass(frozen=True)
class SwapActions:
    a: str
    b: str


@dataclass(frozen=True)
class AddAction:
    action: str


@dataclass(frozen=True)
class RemoveAction:
    action: str


@dataclass(frozen=True)
class AddSensor:
    """``kind`` None re-adds a sensor removed earlier; ``options`` are ir settings."""

    name: str
    kind: str | None = None
    values: tuple[Number, ...] = ()
    options: tuple[tuple[str, Number], ...] = ()


@dataclass(frozen=True)
class RemoveSensor:
    name: str


@dataclass(frozen=True)
class DropSensor:
    name: str
    scenes: int


@dataclass(frozen=True)
class MovePlatform:
    centre: tuple[float, float]


@dataclass(frozen=True)
class MoveStart:
    """A pose ``(x, y, heading)`` in an arena, a state name in a scripted world."""

    to: tuple[float, float, float] | str


@dataclass(frozen=True)
class MoveRobot:
    to: tuple[float, float, float] | str


@dataclass(frozen=True)
class MoveGoal:
    states: tuple[str, ...]


Fault = (
    FlipCamera | SwapActions | AddAction | RemoveAction | AddSensor | RemoveSensor | DropSensor
    | MovePlatform | MoveStart | MoveRobot | MoveGoal
)  # fmt: skip

#: the vocabulary in words, for messages and ``--help``
VOCABULARY = (
    "flip camera",
    "swap A B",
    "add action A",
    "remove action A",
    "add sensor NAME constant V",
    "add sensor NAME random LO HI",
    "add sensor NAME ir",
    "add sensor NAME",
    "remove sensor NAME",
    "drop sensor NAME for N",
    "move platform to (X, Y)",
    "move start to (X, Y, HEADING)",
    "move robot to (X, Y, HEADING)",
    "move start to STATE",
    "move robot to STATE",
    "move goal to STATE ...",
)

VERBS = ("flip", "swap", "add", "remove", "drop", "move")
IR_OPTIONS = ("max", "noise", "base", "gain")
SENSOR_KINDS = ("constant", "random", "ir")


def actions_named(fault: Fault) -> tuple[str, ...]:
    """The actions an action fault names (none for other faults)."""
    if isinstance(fault, SwapActions):
        return (fault.a, fault.b)
    if isinstance(fault, (AddAction, RemoveAction)):
        return (fault.action,)
    return ()


def change_actions(fault: Fault, actions: list[str], effect: dict[str, str]) -> bool:
    """Apply a fault to the actions, the same in every world: True if it was one.

    ``actions`` are the actions available now; ``effect`` maps an action to
    the action it performs (two swapped actions perform each other's).
    """
    if isinstance(fault, SwapActions):
        effect[fault.a], effect[fault.b] = effect[fault.b], effect[fault.a]
    elif isinstance(fault, AddAction):
        if fault.action in actions:
            raise EventError(f"action '{fault.action}' is already available")
        actions.append(fault.action)
    elif isinstance(fault, RemoveAction):
        if fault.action not in actions:
            raise EventError(f"action '{fault.action}' is not available, so it cannot be removed")
        actions.remove(fault.action)
    else:
        return False
    return True


def suggest(word: str, choices: tuple[str, ...] | list[str]) -> str:
    """ "; did you mean 'x'?" when a choice is close, else ''."""
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f"; did you mean '{close[0]}'?" if close else ""


def _show(v: Any) -> str:
    from sbl_lang.printer import format_value

    try:
        return format_value(v)
    except TypeError:
        return repr(v)


def text_of(event: Event) -> str:
    """The event's words as written, ``move platform to (12, 36)``."""
    return " ".join(_show(w) for w in event.words)


class _Words:
    """The words of one event, read left to right, with messages that say what was expected."""

    def __init__(self, event: Event):
        self.event = event
        self.words = event.words
        self.i = 0

    def where(self, k: int | None = None) -> Any:
        k = self.i if k is None else k
        if 0 <= k < len(self.words) and getattr(self.words[k], "span", None) is not None:
            return self.words[k]
        return self.event

    def fail(self, message: str, k: int | None = None) -> EventError:
        return EventError(message, self.where(k))

    def more(self) -> bool:
        return self.i < len(self.words)

    def name(self, what: str) -> str:
        if not self.more():
            raise self.fail(f"expected {what} after '{text_of(self.event)}'", len(self.words) - 1)
        w = self.words[self.i]
        if not isinstance(w, Word) or "." in w.name:
            raise self.fail(f"expected {what}, not '{_show(w)}'")
        self.i += 1
        return w.name

    def keyword(self, expected: tuple[str, ...], after: str) -> str:
        if not self.more():
            options = " or ".join(f"'{e}'" for e in expected)
            raise self.fail(f"expected {options} after '{after}'", len(self.words) - 1)
        w = self.words[self.i]
        name = w.name if isinstance(w, Word) else _show(w)
        if name not in expected:
            options = " or ".join(f"'{e}'" for e in expected)
            raise self.fail(
                f"expected {options} after '{after}', not '{name}'{suggest(name, expected)}"
            )
        self.i += 1
        return name

    def number(self, what: str) -> Number:
        if not self.more():
            raise self.fail(f"expected {what} after '{text_of(self.event)}'", len(self.words) - 1)
        w = self.words[self.i]
        if isinstance(w, bool) or not isinstance(w, (int, float)):
            raise self.fail(f"expected {what} (a number), not '{_show(w)}'")
        if not finite(w):
            raise self.fail(f"expected {what} (a finite number), not '{_show(w)}'")
        self.i += 1
        return w

    def vector(self, n: int, what: str) -> tuple[float, ...]:
        if not self.more():
            raise self.fail(f"expected {what} after '{text_of(self.event)}'", len(self.words) - 1)
        w = self.words[self.i]
        if not isinstance(w, Vector) or len(w.items) != n or not all(map(finite, w.items)):
            raise self.fail(f"expected {what}, not '{_show(w)}'")
        self.i += 1
        return tuple(float(x) for x in w.items)

    def end(self) -> None:
        if self.more():
            raise self.fail(
                f"unexpected '{_show(self.words[self.i])}' at the end of '{text_of(self.event)}'"
            )


def finite(v: float) -> bool:
    """Is v a number a float holds? (Parsed numbers are; an int built in code may not be.)"""
    try:
        return math.isfinite(v)
    except OverflowError:
        return False


def parse(event: Event) -> Fault:
    """The fault an event stands for; :class:`EventError` at the offending word if none."""
    r = _Words(event)
    if not event.words or not isinstance(event.words[0], Word):
        raise r.fail(f"an event starts with one of {', '.join(VERBS)}", 0)
    verb = event.words[0].name
    r.i = 1
    if verb == "flip":
        r.keyword(("camera",), "flip")
        r.end()
        return FlipCamera()
    if verb == "swap":
        a = r.name("an action name")
        b = r.name("a second action name")
        r.end()
        if a == b:
            raise r.fail(f"'swap {a} {a}' swaps an action with itself", 1)
        return SwapActions(a, b)
    if verb in ("add", "remove"):
        what = r.keyword(("action", "sensor"), verb)
        if what == "action":
            a = r.name("an action name")
            r.end()
            return AddAction(a) if verb == "add" else RemoveAction(a)
        name = r.name("a sensor name")
        if verb == "remove":
            r.end()
            return RemoveSensor(name)
        return _add_sensor(r, name)
    if verb == "drop":
        r.keyword(("sensor",), "drop")
        name = r.name("a sensor name")
        r.keyword(("for",), f"drop sensor {name}")
        k = r.i
        n = r.number("how many scenes")
        r.end()
        if not isinstance(n, int) or n < 1:
            raise r.fail(
                f"'drop sensor {name} for N' needs N, a whole number of scenes, at least 1", k
            )
        return DropSensor(name, n)
    if verb == "move":
        what = r.keyword(("platform", "start", "robot", "goal"), "move")
        r.keyword(("to",), f"move {what}")
        if what == "platform":
            x, y = r.vector(2, "the platform's centre (X, Y)")
            r.end()
            return MovePlatform((x, y))
        if what == "goal":
            states = [r.name("a state name")]
            while r.more():
                states.append(r.name("a state name"))
            return MoveGoal(tuple(states))
        if r.more() and isinstance(event.words[r.i], Word):
            target: tuple[float, float, float] | str = r.name("a state name")
        else:
            target = r.vector(3, "a pose (X, Y, HEADING) or a state name")  # type: ignore[assignment]
        r.end()
        return MoveStart(target) if what == "start" else MoveRobot(target)
    raise r.fail(
        f"unknown event '{verb}'{suggest(verb, VERBS)} (events: {'; '.join(VOCABULARY)})", 0
    )


def _add_sensor(r: _Words, name: str) -> AddSensor:
    if not r.more():
        return AddSensor(name)
    kind = r.keyword(SENSOR_KINDS, f"add sensor {name}")
    if kind == "constant":
        v = r.number("the constant value")
        r.end()
        return AddSensor(name, kind, (v,))
    if kind == "random":
        k = r.i
        lo = r.number("the lowest value")
        hi = r.number("the highest value")
        r.end()
        if lo > hi:
            raise r.fail(f"the lowest value {lo} is above the highest {hi}", k)
        return AddSensor(name, kind, (lo, hi))
    options = []
    while r.more():
        key = r.keyword(IR_OPTIONS, "an ir sensor setting")
        options.append((key, r.number(f"the value of '{key}'")))
    return AddSensor(name, kind, (), tuple(options))


def command(text: str, clock: str = "step", at: int = 0) -> Event:
    """An event from its words alone, for a REPL: ``command("flip camera")``.

    Parsed by the language (``at step N: WORDS.``) so the words read exactly
    as in a script; raises :class:`sbl_lang.SblError` if they do not parse.
    """
    body = text.strip().rstrip(".")
    doc = sbl_lang.loads(f"at {clock} {int(at)}: {body}.", "<command>")
    events = doc.of(Event)
    if len(doc) != 1 or not events:
        raise EventError(f"'{text}' is not one event")
    return events[0]
