"""Arena scripts (W7): an arena described in the language, read into an :class:`ArenaSpec`.

::

    world water_maze: arena, title "Morris water maze, fixed platform".
    arena: size (48, 48), floor white, wall_height 12.
    wall north: colour red, reflectance 1.
    wall pillar: colour magenta, from (20, 20), to (24, 24).
    robot: start (10, 10, 90), forward 6, turn 30, noise 0.05, slip 0.05.
    platform: at (34, 34), size (6, 6).
    camera: resolution (160, 120), fov 60, height 3, floor_edge 6, noise 3.
    sensor range: ir, max 10, noise 2.
    sensor c1: constant 5.
    actions: forward, backward, left, right.
    at trial 4: move start to (38, 10, 180).

Every record is optional; what a script leaves out is the paper's box
(:class:`~worlds.spec.ArenaSpec` defaults). docs/worlds.md lists every key.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from sbl_lang.terms import Document, Event, Record, Scene

from . import events as E
from . import script as S
from .colours import COLOUR_NAMES
from .spec import (
    MOTIONS,
    SIDES,
    ArenaSpec,
    CameraSpec,
    PlatformSpec,
    RobotSpec,
    SensorSpec,
    VisionSpec,
    Wall,
    box_walls,
    disc_inside,
    rect_inside,
)

WORLD_KEYS = ("arena", "scripted", "title")
ARENA_KEYS = ("size", "floor", "wall_height", "rate", "substeps")
WALL_KEYS = ("colour", "color", "reflectance", "from", "to")
ROBOT_KEYS = (
    "start", "radius", "forward", "backward", "turn", "large_turn", "duration", "noise",
    "slip", "traction",
)  # fmt: skip
PLATFORM_KEYS = ("at", "size")
CAMERA_KEYS = ("resolution", "fov", "height", "floor_edge", "pitch", "noise", "mount", "off")
VISION_KEYS = ("spatial_radius", "colour_radius", "levels", "min_blob")
SENSOR_KEYS = ("ir", "constant", "random", "off", "max", "noise", "base", "gain")
ARENA_RECORDS = (
    "world",
    "arena",
    "wall",
    "robot",
    "platform",
    "camera",
    "vision",
    "sensor",
    "actions",
)


def arena_spec(doc: Document, src: S.Source) -> ArenaSpec:
    """Read an arena script; every mistake is collected and raised as one located error."""
    name, _, header = S.world_kind(doc, src)
    title = ""
    fields = S.check_keys(header, WORLD_KEYS, src)
    if "title" in fields:
        try:
            title = S.text(fields["title"], src)
        except S.Bad:
            pass

    for st in doc.statements:
        if isinstance(st, Record):
            if st.keyword not in ARENA_RECORDS:
                src.error(
                    f"an arena script has no '{st.keyword}' records (it has "
                    f"{', '.join(ARENA_RECORDS)} records and 'at' events)",
                    st,
                )
        elif not isinstance(st, Event):
            kind = "scene" if isinstance(st, Scene) else type(st).__name__.lower()
            src.error(
                f"an arena script holds records and 'at' events, not a {kind}; "
                "scenes and transitions make a scripted world ('world NAME: scripted.')",
                st,
            )

    spec = ArenaSpec(name=name, title=title)
    spec = _arena(doc, src, spec)
    spec = _walls(doc, src, spec)
    spec = _robot(doc, src, spec)
    spec = _platform(doc, src, spec)
    spec = _camera(doc, src, spec)
    spec = _vision(doc, src, spec)
    spec = _sensors(doc, src, spec)
    spec = _actions(doc, src, spec)
    spec = replace(spec, events=doc.of(Event))  # checked against what was read, mistakes and all
    for ev in spec.events:
        try:
            check_fault(E.parse(ev), spec, static=True)
        except E.EventError as e:
            src.error(e.message, E.locate(ev, e))
    src.raise_errors()
    return spec


def _read(fields: dict, key: str, fn: Any, default: Any) -> Any:
    if key not in fields:
        return default
    try:
        return fn(fields[key])
    except S.Bad:
        return default


def _arena(doc: Document, src: S.Source, spec: ArenaSpec) -> ArenaSpec:
    rec = S.only_one(doc.records("arena"), src)
    if rec is None:
        return spec
    f = S.check_keys(rec, ARENA_KEYS, src)
    size = _read(f, "size", lambda x: S.vector(x, 2, src, "(WIDTH, DEPTH) in inches"), spec.size)
    if min(size) < 12 or max(size) > 1000:
        src.error("the box is between 12 and 1000 inches a side", f["size"])
        size = spec.size
    floor = _read(f, "floor", lambda x: S.word(x, src, COLOUR_NAMES, "colour"), spec.floor)
    wall_height = _read(f, "wall_height", lambda x: S.number(x, src, above=0), spec.wall_height)
    rate = _read(f, "rate", lambda x: S.number(x, src, low=1, high=1000, whole=True), spec.rate)
    substeps = _read(
        f, "substeps", lambda x: S.number(x, src, low=1, high=100, whole=True), spec.substeps
    )
    return replace(
        spec, size=size, floor=floor, wall_height=wall_height, rate=int(rate),
        substeps=int(substeps), walls=box_walls(*size),
    )  # fmt: skip


def _walls(doc: Document, src: S.Source, spec: ArenaSpec) -> ArenaSpec:
    colours: dict[str, str] = {}
    refl: dict[str, float] = {}
    inner: list[Wall] = []
    where: dict[str, Any] = {}
    unnamed = (f"a wall needs a name: one of {', '.join(SIDES)}, or any name for a wall "
               "inside the box (with 'from' and 'to')")
    for rec in S.named_records(doc, "wall", src, unnamed):
        f = S.check_keys(rec, WALL_KEYS, src)
        if "colour" in f and "color" in f:
            src.error("give 'colour' or 'color', not both", f["color"])
        cf = f.get("colour") or f.get("color")
        colour = _read(
            {"c": cf} if cf else {}, "c", lambda x: S.word(x, src, COLOUR_NAMES, "colour"), None
        )
        reflectance = _read(f, "reflectance", lambda x: S.number(x, src, low=0, high=1), None)
        if rec.name in SIDES:
            for k in ("from", "to"):
                if k in f:
                    src.error(f"the {rec.name} wall is a side of the box: it takes no '{k}'", f[k])
            if colour is not None:
                colours[rec.name] = colour
                where[rec.name] = cf.values[0] if cf and cf.values else rec
            if reflectance is not None:
                refl[rec.name] = reflectance
            continue
        if "from" not in f or "to" not in f:
            src.error(
                f"wall '{rec.name}' is not a side of the box ({', '.join(SIDES)}), so it needs "
                "'from (X, Y)' and 'to (X, Y)', two opposite corners",
                rec,
            )
            continue
        if colour is None:
            if cf is None:
                src.error(f"wall '{rec.name}' needs a colour", rec)
            continue
        try:
            a = S.vector(f["from"], 2, src, "a corner (X, Y)")
            b = S.vector(f["to"], 2, src, "a corner (X, Y)")
        except S.Bad:
            continue
        rect = (min(a[0], b[0]), min(a[1], b[1]), max(a[0], b[0]), max(a[1], b[1]))
        if rect[2] - rect[0] < 0.25 or rect[3] - rect[1] < 0.25:
            src.error("a wall inside the box is a rectangle at least 0.25 inches thick", f["to"])
            continue
        why = rect_inside(spec, rect)
        if why:
            src.error(f"wall '{rec.name}' is not inside the box: {why}", f["to"])
            continue
        inner.append(Wall(rec.name, colour, 1.0 if reflectance is None else reflectance, rect))
        where[rec.name] = cf.values[0] if cf and cf.values else rec
    walls = box_walls(*spec.size, colours, refl) + tuple(inner)
    used: dict[str, str] = {spec.floor: "the floor"}
    for w in walls:
        if w.colour in used:
            src.error(
                f"wall '{w.name}' is {w.colour} like {used[w.colour]}; every wall and the floor "
                "need their own colour, or vision cannot tell them apart",
                where.get(w.name, doc.records("arena")[0] if doc.records("arena") else None),
            )
        used[w.colour] = f"wall '{w.name}'"
    return replace(spec, walls=walls)


def _robot(doc: Document, src: S.Source, spec: ArenaSpec) -> ArenaSpec:
    rec = S.only_one(doc.records("robot"), src)
    if rec is None:
        return _check_start(spec, src, None)
    f = S.check_keys(rec, ROBOT_KEYS, src)
    r = spec.robot
    positive = {"radius": (0.25, 12), "forward": (0, 48), "backward": (0, 48), "turn": (0, 180),
                "large_turn": (0, 180), "duration": (0.05, 600), "noise": (0, 1), "slip": (0, 1),
                "traction": (1, 1e6)}  # fmt: skip
    values = {}
    for key, (lo, hi) in positive.items():
        values[key] = _read(
            f, key, lambda x, lo=lo, hi=hi: S.number(x, src, low=lo, high=hi), getattr(r, key)
        )
    start = _read(f, "start", lambda x: S.vector(x, 3, src, "a pose (X, Y, HEADING)"), r.start)
    robot = RobotSpec(start=start, **values)
    return _check_start(replace(spec, robot=robot), src, f.get("start"))


def _check_start(spec: ArenaSpec, src: S.Source, where: Any) -> ArenaSpec:
    x, y, _ = spec.robot.start
    why = disc_inside(spec, x, y, spec.robot.radius)
    if why:
        src.error(f"the robot cannot start there: {why}", where.values[0] if where else None)
    return spec


def _platform(doc: Document, src: S.Source, spec: ArenaSpec) -> ArenaSpec:
    rec = S.only_one(doc.records("platform"), src)
    if rec is None:
        return spec
    f = S.check_keys(rec, PLATFORM_KEYS, src)
    if "at" not in f:
        src.error("a platform needs 'at (X, Y)', its centre", rec)
        return spec
    try:
        centre = S.vector(f["at"], 2, src, "the platform's centre (X, Y)")
    except S.Bad:
        return spec
    size = _read(f, "size", lambda x: S.vector(x, 2, src, "(WIDTH, DEPTH) in inches"), (6.0, 6.0))
    if min(size) <= 0:
        src.error("a platform's sides are more than 0 inches", f["size"])
        return spec
    platform = PlatformSpec(centre, size)
    why = rect_inside(spec, platform.rect)
    if why:
        src.error(f"the platform is outside the box: {why}", f["at"].values[0])
        return spec
    return replace(spec, platform=platform)


def _camera(doc: Document, src: S.Source, spec: ArenaSpec) -> ArenaSpec:
    rec = S.only_one(doc.records("camera"), src)
    if rec is None:
        return spec
    f = S.check_keys(rec, CAMERA_KEYS, src)
    c = spec.camera
    res = _read(
        f, "resolution", lambda x: S.vector(x, 2, src, "(WIDTH, HEIGHT) in pixels"), c.resolution
    )
    if not all(float(v).is_integer() and 16 <= v <= 4096 for v in res):
        src.error("a resolution is two whole numbers of pixels, 16 to 4096", f["resolution"])
        res = c.resolution
    fov = _read(f, "fov", lambda x: S.number(x, src, above=0, high=170), c.fov)
    height = _read(f, "height", lambda x: S.number(x, src, above=0), c.height)
    noise = _read(f, "noise", lambda x: S.number(x, src, low=0, high=128), c.noise)
    mount = _read(f, "mount", lambda x: S.number(x, src, low=0), c.mount)
    if mount >= spec.robot.radius:
        src.error(f"the camera sits on the robot: 'mount' must be less than its radius, {spec.robot.radius:g}",
                  f["mount"])  # fmt: skip
        mount = c.mount
    floor_edge, pitch = c.floor_edge, c.pitch_deg
    if "floor_edge" in f and "pitch" in f:
        src.error("give 'floor_edge' or 'pitch', not both: each sets the camera's tilt", f["pitch"])
    elif "pitch" in f:
        pitch = _read(f, "pitch", lambda x: S.number(x, src, low=-60, high=60), None)
        floor_edge = None if pitch is not None else c.floor_edge
    elif "floor_edge" in f:
        floor_edge = _read(f, "floor_edge", lambda x: S.number(x, src, above=0), c.floor_edge)
    enabled = not _read(f, "off", lambda x: S.flag(x, src), False)
    cam = CameraSpec(
        (int(res[0]), int(res[1])), fov, height, floor_edge, pitch, noise, mount, enabled
    )
    return replace(spec, camera=cam)


def _vision(doc: Document, src: S.Source, spec: ArenaSpec) -> ArenaSpec:
    rec = S.only_one(doc.records("vision"), src)
    if rec is None:
        return spec
    f = S.check_keys(rec, VISION_KEYS, src)
    v = spec.vision
    vision = VisionSpec(
        _read(f, "spatial_radius", lambda x: S.number(x, src, above=0, high=100), v.spatial_radius),
        _read(f, "colour_radius", lambda x: S.number(x, src, above=0, high=255), v.colour_radius),
        int(_read(f, "levels", lambda x: S.number(x, src, low=0, high=6, whole=True), v.levels)),
        _read(f, "min_blob", lambda x: S.number(x, src, low=0, high=1), v.min_blob),
    )
    return replace(spec, vision=vision)


def _sensors(doc: Document, src: S.Source, spec: ArenaSpec) -> ArenaSpec:
    sensors = {s.name: s for s in spec.sensors}
    order = [s.name for s in spec.sensors]
    unnamed = "a sensor needs a name: 'sensor range: ir.', 'sensor c1: constant 5.'"
    for rec in S.named_records(doc, "sensor", src, unnamed):
        if rec.name == "camera" or rec.name in COLOUR_NAMES:
            src.error(f"'{rec.name}' names a camera percept; give the sensor another name", rec)
            continue
        s = sensor_from_record(rec, src, sensors.get(rec.name))
        if s is None:
            continue
        if s.name not in sensors:
            order.append(s.name)
        sensors[s.name] = s
    return replace(spec, sensors=tuple(sensors[n] for n in order))


def sensor_from_record(rec: Record, src: S.Source, old: SensorSpec | None) -> SensorSpec | None:
    """A ``sensor NAME: KIND ...`` record: ``ir`` (with settings), ``constant V``, ``random LO HI``, ``off``."""
    f = S.check_keys(rec, SENSOR_KEYS, src)
    kinds = [k for k in ("ir", "constant", "random") if k in f]
    assert rec.name is not None
    if "off" in f:
        if kinds or len(f) > 1:
            src.error("'off' switches the sensor off; it takes nothing else", f["off"])
            return None
        if old is None:
            src.error(f"there is no sensor '{rec.name}' to switch off", rec)
            return None
        return replace(old, enabled=False)
    if len(kinds) != 1:
        src.error(
            "a sensor is one of: 'ir' (range along the camera axis), 'constant V', 'random LO HI'",
            rec,
        )
        return None
    kind = kinds[0]
    try:
        if kind == "constant":
            (v,) = S.numbers(f["constant"], 1, src)
            return SensorSpec(rec.name, "constant", value=v)
        if kind == "random":
            lo, hi = S.numbers(f["random"], 2, src)
            if lo > hi:
                src.error(f"the lowest value {lo:g} is above the highest {hi:g}", f["random"])
                return None
            return SensorSpec(rec.name, "random", low=lo, high=hi)
        S.flag(f["ir"], src)
    except S.Bad:
        return None
    base = SensorSpec(rec.name, "ir")
    return SensorSpec(
        rec.name, "ir",
        max_range=_read(f, "max", lambda x: S.number(x, src, above=0), base.max_range),
        noise=_read(f, "noise", lambda x: S.number(x, src, low=0), base.noise),
        base=_read(f, "base", lambda x: S.number(x, src), base.base),
        gain=_read(f, "gain", lambda x: S.number(x, src, low=0), base.gain),
    )  # fmt: skip


def _actions(doc: Document, src: S.Source, spec: ArenaSpec) -> ArenaSpec:
    rec = S.only_one(doc.records("actions"), src)
    if rec is None:
        return spec
    out: list[str] = []
    for f in rec.fields:
        if f.values:
            src.error(f"list the actions by name: 'actions: {', '.join(spec.actions)}.'", f)
        elif f.key not in MOTIONS:
            src.error(f"unknown action '{f.key}'{E.suggest(f.key, MOTIONS)} (an arena robot knows "
                      f"{', '.join(MOTIONS)})", f)  # fmt: skip
        elif f.key in out:
            src.error(f"action '{f.key}' is listed twice", f)
        else:
            out.append(f.key)
    return replace(spec, actions=tuple(out)) if out else spec


# ---- events


def sensor_names(spec: ArenaSpec) -> set[str]:
    """Every sensor name a script's sensors and events mention, and the camera."""
    names = {"camera"} | {s.name for s in spec.sensors}
    for ev in spec.events:
        try:
            fault = E.parse(ev)
        except E.EventError:
            continue
        if isinstance(fault, E.AddSensor) and fault.kind is not None:
            names.add(fault.name)
    return names


def check_fault(fault: E.Fault, spec: ArenaSpec, static: bool = False,
                platform_size: tuple[float, float] | None = None) -> None:  # fmt: skip
    """What an arena cannot do: unknown actions and sensors, places outside the box.

    ``static`` checks a script before it runs (sensors added by any event count as known).
    """
    if isinstance(fault, (E.SwapActions, E.AddAction, E.RemoveAction)):
        for a in E.actions_named(fault):
            if a not in MOTIONS:
                raise E.EventError(
                    f"unknown action '{a}'{E.suggest(a, MOTIONS)} (an arena robot knows "
                    f"{', '.join(MOTIONS)})",
                    subject=a,
                )
    elif isinstance(fault, E.AddSensor):
        if static and fault.kind is None and fault.name not in sensor_names(spec):
            raise E.EventError(
                f"there is no sensor '{fault.name}' to bring back; a new one needs its kind: "
                f"'add sensor {fault.name} constant V', 'random LO HI' or 'ir'",
                subject=fault.name,
            )
        if fault.kind is not None and (fault.name == "camera" or fault.name in COLOUR_NAMES):
            raise E.EventError(
                f"'{fault.name}' names a camera percept; give the sensor another name",
                subject=fault.name,
            )
    elif isinstance(fault, (E.RemoveSensor, E.DropSensor)):
        if static:
            known = sensor_names(spec)
            if fault.name not in known:
                raise E.EventError(
                    f"unknown sensor '{fault.name}'{E.suggest(fault.name, sorted(known))} "
                    f"(sensors: {', '.join(sorted(known))})",
                    subject=fault.name,
                )
    elif isinstance(fault, E.MovePlatform):
        size = platform_size or (spec.platform.size if spec.platform else (6.0, 6.0))
        why = rect_inside(spec, PlatformSpec(fault.centre, size).rect)
        if why:
            raise E.EventError(f"the platform would be outside the box: {why}", subject="vector")
    elif isinstance(fault, (E.MoveStart, E.MoveRobot)):
        what = "start" if isinstance(fault, E.MoveStart) else "robot"
        if isinstance(fault.to, str):
            raise E.EventError(
                f"in an arena, 'move {what} to' takes a pose (X, Y, HEADING), not a state name",
                subject=fault.to,
            )
        x, y, _ = fault.to
        why = disc_inside(spec, x, y, spec.robot.radius)
        if why:
            raise E.EventError(f"the robot cannot be there: {why}", subject="vector")
    elif isinstance(fault, E.MoveGoal):
        raise E.EventError(
            "'move goal' is for scripted worlds; an arena's goal is its platform: "
            "'move platform to (X, Y)'",
            subject="goal",
        )
