"""Scripted worlds (W8) in the language, read into a :class:`ScriptedSpec`.

::

    world corridor: scripted, title "Three rooms", image (160, 120).
    scene s1: red(size=1000, x=80, y=30), range(value=150).
    scene s2: red(size=3000, x=80, y=50), range(value=220).
    transition s1 -> forward -> s2 0.9, s1.
    transition s2 -> backward -> s1.
    state s2: goal.
    start: state s1.
    actions: forward, backward.
    sensor c1: constant 5.
    at trial 3: move goal to s1.

Every named scene is a state showing that scene; ``state NAME: scene OTHER``
makes a state that shows another state's scene. A transition lists outcomes
with probabilities; outcomes without one share what the others leave, and if
every outcome has one and they add up to less than 1, the rest stays put. An
action with no transition from a state leaves the world in that state.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from sbl_lang.terms import Document, Event, Percept, Record, Scene, Transition

from . import events as E
from . import script as S
from .arena_script import sensor_from_record
from .spec import SensorSpec

SCRIPTED_RECORDS = ("world", "state", "start", "actions", "sensor")
WORLD_KEYS = ("arena", "scripted", "title", "image")
STATE_KEYS = ("goal", "scene")
START_KEYS = ("state",)


@dataclass(frozen=True)
class ScriptedSpec:
    """A symbolic world: states with scenes, transitions per action, sensors, events."""

    name: str
    states: tuple[str, ...]
    scenes: dict[str, tuple[Percept, ...]]
    start: str
    transitions: dict[tuple[str, str], tuple[tuple[str, float], ...]] = field(default_factory=dict)
    goals: frozenset[str] = frozenset()
    actions: tuple[str, ...] = ()
    vocabulary: tuple[str, ...] = ()
    sensors: tuple[SensorSpec, ...] = ()
    image: tuple[int, int] = (160, 120)
    events: tuple[Event, ...] = ()
    title: str = ""

    @property
    def objects(self) -> frozenset[str]:
        """Every object any state's scene shows."""
        return frozenset(p.name for ps in self.scenes.values() for p in ps)


def scripted_spec(doc: Document, src: S.Source) -> ScriptedSpec:
    name, _, header = S.world_kind(doc, src)
    f = S.check_keys(header, WORLD_KEYS, src)
    title, image = "", (160, 120)
    if "title" in f:
        try:
            title = S.text(f["title"], src)
        except S.Bad:
            pass
    if "image" in f:
        try:
            w, h = S.vector(f["image"], 2, src, "the image size (WIDTH, HEIGHT) in pixels")
            if not (w.is_integer() and h.is_integer() and w >= 1 and h >= 1):
                src.error("an image size is two whole numbers of pixels", f["image"])
            else:
                image = (int(w), int(h))
        except S.Bad:
            pass

    for st in doc.statements:
        if isinstance(st, Record):
            if st.keyword not in SCRIPTED_RECORDS:
                src.error(
                    f"a scripted world has no '{st.keyword}' records (it has "
                    f"{', '.join(SCRIPTED_RECORDS)} records, scenes, transitions and 'at' events)",
                    st,
                )
        elif not isinstance(st, (Scene, Transition, Event)):
            src.error(
                f"a scripted world holds scenes, transitions, records and 'at' events, not a "
                f"{type(st).__name__.lower()}",
                st,
            )

    scenes: dict[str, tuple[Percept, ...]] = {}
    order: list[str] = []
    for sc in doc.of(Scene):
        if sc.name is not None:
            scenes[sc.name] = sc.percepts
            order.append(sc.name)

    goals: set[str] = set()
    for rec in S.named_records(doc, "state", src, "a state needs a name: 'state s5c: goal.'"):
        sf = S.check_keys(rec, STATE_KEYS, src)
        if "goal" in sf:
            try:
                S.flag(sf["goal"], src)
                goals.add(rec.name)
            except S.Bad:
                pass
        if "scene" in sf:
            try:
                other = S.word(sf["scene"], src, tuple(order), "scene")
            except S.Bad:
                continue
            if rec.name in scenes and rec.name != other:
                src.error(
                    f"'{rec.name}' is a scene already; a state named after a scene shows it",
                    sf["scene"],
                )
                continue
            if rec.name not in scenes:
                order.append(rec.name)
            scenes[rec.name] = scenes[other]
        elif rec.name not in scenes:
            src.error(
                f"state '{rec.name}' has no scene: write 'scene {rec.name}: ...' or "
                f"'state {rec.name}: scene OTHER'{E.suggest(rec.name, order)}",
                rec,
            )
    if not order:
        raise src.fail("a scripted world needs states: 'scene NAME: percepts.' statements", header)

    start = order[0]
    rec = S.only_one(doc.records("start"), src)
    if rec is not None:
        sf = S.check_keys(rec, START_KEYS, src)
        if "state" not in sf:
            src.error(f"say where the world starts: 'start: state {order[0]}.'", rec)
        else:
            try:
                start = S.word(sf["state"], src, tuple(order), "state")
            except S.Bad:
                pass

    vocabulary: list[str] = []
    transitions: dict[tuple[str, str], tuple[tuple[str, float], ...]] = {}
    first: dict[tuple[str, str], Transition] = {}
    for t in doc.of(Transition):
        bad = [n for n in (t.source, *(o for o, _ in t.outcomes)) if n not in scenes]
        if bad:
            src.error(f"unknown state '{bad[0]}'{E.suggest(bad[0], order)} in a transition", t)
            continue
        key = (t.source, t.action)
        if key in first:
            src.error(
                f"a second transition from {t.source} by {t.action} (the first is at line "
                f"{first[key].span.line}); put every outcome in one transition",
                t,
            )
            continue
        first[key] = t
        if t.action not in vocabulary:
            vocabulary.append(t.action)
        transitions[key] = _outcomes(t)

    actions: tuple[str, ...] = tuple(vocabulary)
    rec = S.only_one(doc.records("actions"), src)
    if rec is not None:
        listed: list[str] = []
        for fl in rec.fields:
            if fl.values:
                src.error("list the actions by name: 'actions: forward, backward.'", fl)
            elif fl.key in listed:
                src.error(f"action '{fl.key}' is listed twice", fl)
            else:
                listed.append(fl.key)
        actions = tuple(listed)
        vocabulary = listed + [a for a in vocabulary if a not in listed]

    sensors: list[SensorSpec] = []
    objects = {p.name for ps in scenes.values() for p in ps}
    for rec in doc.records("sensor"):
        if rec.name is None:
            src.error("a sensor needs a name: 'sensor c1: constant 5.'", rec)
            continue
        if rec.name in objects or rec.name in {s.name for s in sensors}:
            src.error(
                f"'{rec.name}' is an object of the scenes already; give the sensor another name",
                rec,
            )
            continue
        s = sensor_from_record(rec, src, None)
        if s is None:
            continue
        if s.kind == "ir":
            src.error(
                "a scripted world has no physics for an IR sensor; write its values in the scenes",
                rec,
            )
            continue
        sensors.append(s)

    spec = ScriptedSpec(
        name=name, states=tuple(order), scenes=scenes, start=start, transitions=transitions,
        goals=frozenset(goals), actions=actions, vocabulary=tuple(vocabulary),
        sensors=tuple(sensors), image=image, events=doc.of(Event), title=title,
    )  # fmt: skip
    for ev in spec.events:
        try:
            check_fault(E.parse(ev), spec, static=True)
        except E.EventError as e:
            src.error(e.message, E.locate(ev, e))
    src.raise_errors()
    return spec


def _outcomes(t: Transition) -> tuple[tuple[str, float], ...]:
    given = sum(p for _, p in t.outcomes if p is not None)
    shared = [o for o, p in t.outcomes if p is None]
    rest = max(0.0, 1.0 - given)
    out: dict[str, float] = {}
    for o, p in t.outcomes:
        q = p if p is not None else rest / len(shared)
        out[o] = out.get(o, 0.0) + q
    if not shared and rest > 1e-12:
        out[t.source] = out.get(t.source, 0.0) + rest
    return tuple((o, p) for o, p in out.items() if p > 0)


def sensor_like(spec: ScriptedSpec) -> set[str]:
    """Names 'remove/drop sensor' may use: objects, sensors, sensors added by events, camera."""
    names = {"camera"} | set(spec.objects) | {s.name for s in spec.sensors}
    for ev in spec.events:
        try:
            fault = E.parse(ev)
        except E.EventError:
            continue
        if isinstance(fault, E.AddSensor) and fault.kind is not None:
            names.add(fault.name)
    return names


def check_fault(fault: E.Fault, spec: ScriptedSpec, static: bool = False) -> None:
    """What a scripted world cannot do: unknown actions, states and sensors; arena-only events."""
    if isinstance(fault, (E.SwapActions, E.AddAction, E.RemoveAction)):
        for a in E.actions_named(fault):
            if a not in spec.vocabulary:
                raise E.EventError(
                    f"unknown action '{a}'{E.suggest(a, spec.vocabulary)} (this world's actions: "
                    f"{', '.join(spec.vocabulary) or 'none'}; list more in its 'actions' record)",
                    subject=a,
                )
    elif isinstance(fault, E.AddSensor):
        if static and fault.kind is None and fault.name not in sensor_like(spec):
            raise E.EventError(
                f"there is no sensor or object '{fault.name}' to bring back; a new sensor needs "
                f"its kind: 'add sensor {fault.name} constant V' or 'random LO HI'",
                subject=fault.name,
            )
        if fault.kind == "ir":
            raise E.EventError("a scripted world has no physics for an IR sensor", subject="ir")
        if fault.kind is not None and (fault.name in spec.objects or fault.name == "camera"):
            raise E.EventError(
                f"'{fault.name}' is an object of the scenes; give the sensor another name",
                subject=fault.name,
            )
    elif isinstance(fault, (E.RemoveSensor, E.DropSensor)):
        if static:
            known = sensor_like(spec)
            if fault.name not in known:
                raise E.EventError(
                    f"unknown sensor or object '{fault.name}'{E.suggest(fault.name, sorted(known))}",
                    subject=fault.name,
                )
    elif isinstance(fault, (E.MoveStart, E.MoveRobot, E.MoveGoal)):
        states = fault.states if isinstance(fault, E.MoveGoal) else (fault.to,)
        for s in states:
            if not isinstance(s, str):
                raise E.EventError(
                    "in a scripted world, places are states, not poses", subject="vector"
                )
            if s not in spec.scenes:
                raise E.EventError(f"unknown state '{s}'{E.suggest(s, spec.states)}", subject=s)
    elif isinstance(fault, E.MovePlatform):
        raise E.EventError(
            "a scripted world has no platform; its goal is states: 'move goal to STATE'",
            subject="platform",
        )
