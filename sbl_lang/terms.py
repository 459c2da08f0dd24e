"""The terms of the sbl language: frozen, hashable values, equal by content.

Every construct a user writes or the engine saves is one of these dataclasses.
Each carries the :class:`Span` it was parsed from; spans never take part in
equality or hashing, so a term built in code equals the same term parsed from
text.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, NamedTuple

Number = int | float

# ---------------------------------------------------------------------------
# operators (SPEC §1)

PRESENCE_OPS = ("%", "~")
MAGNITUDE_OPS = ("<", "<=", "=", ">=", ">")
LOCATION_OPS = tuple(axis + op for axis in ("x", "y") for op in MAGNITUDE_OPS)
OPERATORS = PRESENCE_OPS + MAGNITUDE_OPS + LOCATION_OPS

STATUSES = ("active", "rejected", "trace", "abstract")
WEIGHTS = ("never", "rarely", "sometimes")
SEQUENCE_KINDS = ("plan", "exploration", "experiment", "example", "advice")
EVENT_CLOCKS = ("step", "trial")

#: attribute an operator reads when the atom names no attribute explicitly;
#: ``None`` for magnitude operators means "size, else value" (blobs have a
#: size, scalar sensors a value).
_AXIS_ATTRIBUTE = {"x": "x", "y": "y"}


def _span() -> Span | None:
    return field(default=None, compare=False, hash=False, repr=False)


def _repr(self: Any) -> str:
    """A term's canonical text (the printer's), so a list of terms reads as the language: a
    statement as ``<rule F1: (white, %, 0) -> forward -> (white, <)>``, any other term after its
    type, ``<And (white, %, 0) & (red, <, 2500)>``."""
    from .printer import term_text

    try:
        text = term_text(self)
        if isinstance(self, (Rule, Sequence, Goal, Record, Event, Transition)) or (
                isinstance(self, Scene) and self.name is not None):
            return f"<{text}>"  # a statement says what it is: <rule F1: ...>, <goal g1: ...>
        return f"<{type(self).__name__} {text}>"
    except (TypeError, ValueError):  # a term the language cannot write (a NaN, say)
        fields = ", ".join(f"{f.name}={getattr(self, f.name)!r}" for f in dataclasses.fields(self)
                           if f.repr)
        return f"{type(self).__name__}({fields})"


class Span(NamedTuple):
    """Where a term came from: 1-based line and column of its first and last character.

    A named tuple rather than a dataclass: the parser makes one for every token.
    """

    source: str | None
    line: int
    column: int
    end_line: int
    end_column: int

    def __str__(self) -> str:
        return f"{self.source or '<string>'}:{self.line}:{self.column}"


# ---------------------------------------------------------------------------
# clauses


@dataclass(frozen=True)
class Atom:
    """``(feature, op, value)`` about one scene, or ``(feature, op)`` about a change.

    ``obj`` names the percept's object (``red``); ``attr`` is set when the
    feature was written with an explicit attribute (``red.size``); ``value`` is
    ``None`` for a prediction atom.
    """

    __repr__ = _repr

    obj: str
    op: str
    value: Number | None = None
    attr: str | None = None
    span: Span | None = _span()

    @property
    def feature(self) -> str:
        """The feature as written: ``obj`` or ``obj.attr``.

        >>> Atom("red", "<", 2500).feature, Atom("red", ">=", None, "size").feature
        ('red', 'red.size')
        """
        return self.obj if self.attr is None else f"{self.obj}.{self.attr}"

    @property
    def axis(self) -> str | None:
        """``'x'`` or ``'y'`` for a location operator, else ``None``."""
        return self.op[0] if self.op[0] in "xy" else None

    @property
    def base_op(self) -> str:
        """The operator without its location prefix (``'<'`` for ``'y<'``)."""
        return self.op[1:] if self.op[0] in "xy" else self.op

    @property
    def is_presence(self) -> bool:
        return self.op in PRESENCE_OPS

    @property
    def is_prediction(self) -> bool:
        return self.value is None


@dataclass(frozen=True)
class Not:
    """Negation ``!clause``."""

    __repr__ = _repr

    arg: Clause
    span: Span | None = _span()


@dataclass(frozen=True)
class And:
    """Conjunction of two or more clauses, ``a & b & c``."""

    __repr__ = _repr

    args: tuple[Clause, ...]
    span: Span | None = _span()

    def __post_init__(self) -> None:
        if len(self.args) < 2:
            raise ValueError("And needs at least two clauses")


@dataclass(frozen=True)
class Or:
    """Disjunction of two or more clauses, ``a | b``."""

    __repr__ = _repr

    args: tuple[Clause, ...]
    span: Span | None = _span()

    def __post_init__(self) -> None:
        if len(self.args) < 2:
            raise ValueError("Or needs at least two clauses")


Clause = Atom | Not | And | Or


def atoms_of(clause: Clause) -> tuple[Atom, ...]:
    """Every atom of a clause, left to right."""
    if isinstance(clause, Atom):
        return (clause,)
    if isinstance(clause, Not):
        return atoms_of(clause.arg)
    out: list[Atom] = []
    for arg in clause.args:
        out.extend(atoms_of(arg))
    return tuple(out)


def conjoin(*clauses: Clause) -> Clause:
    """``a & b & ...`` flattened one level (nested Ands are merged)."""
    args: list[Clause] = []
    for c in clauses:
        if isinstance(c, And):
            args.extend(c.args)
        else:
            args.append(c)
    return args[0] if len(args) == 1 else And(tuple(args))


def disjoin(*clauses: Clause) -> Clause:
    """``a | b | ...`` flattened one level (nested Ors are merged)."""
    args: list[Clause] = []
    for c in clauses:
        if isinstance(c, Or):
            args.extend(c.args)
        else:
            args.append(c)
    return args[0] if len(args) == 1 else Or(tuple(args))


# ---------------------------------------------------------------------------
# scenes

#: canonical order of the well-known attributes; others follow alphabetically
ATTRIBUTE_ORDER = ("size", "x", "y", "value")


def _attr_key(name: str) -> tuple[int, str]:
    try:
        return (ATTRIBUTE_ORDER.index(name), "")
    except ValueError:
        return (len(ATTRIBUTE_ORDER), name)


@dataclass(frozen=True)
class Percept:
    """One object seen in a scene with its attributes, ``red(size=1000, x=80, y=30)``.

    Attributes are kept in canonical order (size, x, y, value, then the rest
    alphabetically) so that equal percepts compare equal however written.
    """

    __repr__ = _repr

    name: str
    attrs: tuple[tuple[str, Number], ...] = ()
    span: Span | None = _span()

    def __post_init__(self) -> None:
        ordered = tuple(sorted(self.attrs, key=lambda kv: _attr_key(kv[0])))
        if ordered != self.attrs:
            object.__setattr__(self, "attrs", ordered)

    def get(self, attr: str, default: Number | None = None) -> Number | None:
        for k, v in self.attrs:
            if k == attr:
                return v
        return default

    def as_dict(self) -> dict[str, Number]:
        return dict(self.attrs)


@dataclass(frozen=True, eq=False)
class Scene:
    """The set of percepts observed at one instant; an unseen object is absent.

    ``name`` is ``None`` for an inline scene. Percepts keep the order they were
    written or perceived in, but equality is that of a set: two scenes are equal
    when they have the same name and the same percepts in any order.
    """

    __repr__ = _repr

    name: str | None
    percepts: tuple[Percept, ...] = ()
    span: Span | None = _span()

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Scene):
            return NotImplemented
        return self.name == other.name and (
            self.percepts == other.percepts or frozenset(self.percepts) == frozenset(other.percepts)
        )

    def __hash__(self) -> int:
        return hash((self.name, frozenset(self.percepts)))

    def __contains__(self, obj: object) -> bool:
        return any(p.name == obj for p in self.percepts)

    def get(self, obj: str) -> Percept | None:
        for p in self.percepts:
            if p.name == obj:
                return p
        return None

    @property
    def objects(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.percepts)

    def as_dict(self) -> dict[str, dict[str, Number]]:
        """``{object: {attribute: value}}``, the shape the engine matches against."""
        return {p.name: dict(p.attrs) for p in self.percepts}

    def renamed(self, name: str | None) -> Scene:
        return Scene(name, self.percepts)


@dataclass(frozen=True)
class SceneRef:
    """A scene named elsewhere in the document (or the model)."""

    __repr__ = _repr

    name: str
    span: Span | None = _span()


# ---------------------------------------------------------------------------
# statements


@dataclass(frozen=True)
class Rule:
    """``[status] rule NAME: condition -> action -> prediction.``"""

    __repr__ = _repr

    name: str
    condition: Clause
    action: str
    prediction: Clause
    status: str = "active"
    span: Span | None = _span()


@dataclass(frozen=True)
class Step:
    """One ``-> action -> expectation`` of a sequence.

    The expectation is a prediction clause, or a recorded scene (by name or inline).
    """

    __repr__ = _repr

    action: str
    expect: Clause | SceneRef | Scene
    span: Span | None = _span()


@dataclass(frozen=True)
class Sequence:
    """A prediction sequence ``[s0, a1, p1, ..., an, pn]`` (§4.1).

    ``kind`` is one of plan, exploration, experiment, example, advice; ``start``
    is a condition clause or a scene; ``weight`` is set only for advice.
    An advice with one step whose start is a clause is an advice rule.
    """

    __repr__ = _repr

    kind: str
    name: str
    start: Clause | SceneRef | Scene
    steps: tuple[Step, ...]
    weight: str | None = None
    span: Span | None = _span()

    @property
    def is_rule_shaped(self) -> bool:
        return (
            len(self.steps) == 1
            and not isinstance(self.start, (Scene, SceneRef))
            and not isinstance(self.steps[0].expect, (Scene, SceneRef))
        )


@dataclass(frozen=True, eq=False)
class Goal:
    """``goal NAME: percepts [successes N failures M].`` A goal scene with its counts.

    Like a scene, the percepts compare as a set.
    """

    __repr__ = _repr

    name: str
    percepts: tuple[Percept, ...]
    successes: int = 0
    failures: int = 0
    span: Span | None = _span()

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Goal):
            return NotImplemented
        return (
            self.name == other.name
            and self.successes == other.successes
            and self.failures == other.failures
            and frozenset(self.percepts) == frozenset(other.percepts)
        )

    def __hash__(self) -> int:
        return hash((self.name, frozenset(self.percepts), self.successes, self.failures))

    @property
    def scene(self) -> Scene:
        return Scene(self.name, self.percepts)


@dataclass(frozen=True)
class Vector:
    """A parenthesised tuple of numbers, ``(12, 36)`` or ``(24, 12, 90)``."""

    __repr__ = _repr

    items: tuple[Number, ...]
    span: Span | None = _span()


@dataclass(frozen=True)
class Text:
    """A quoted string, ``"Water maze"``."""

    __repr__ = _repr

    value: str
    span: Span | None = _span()


@dataclass(frozen=True)
class Word:
    """A bare name used as a value in a record or an event (``irrelevant``, ``camera``)."""

    __repr__ = _repr

    name: str
    span: Span | None = _span()


#: what a record field or an event may hold
Value = int | float | Word | Text | Vector | Atom | Not | And | Or


@dataclass(frozen=True)
class Field:
    """``key value value ...`` inside a record: ``start (24, 12, 90)``, ``fired 3``."""

    __repr__ = _repr

    key: str
    values: tuple[Value, ...] = ()
    span: Span | None = _span()


@dataclass(frozen=True)
class Record:
    """``KEYWORD [NAME]: field, field, ... .``

    The extensible statement of the language: saved models (tolerances,
    counters, pairs, lineage, relevance, statistics) and arena scripts
    (arena, walls, robot, platform, camera, sensors, actions) are records.
    The keyword must be one of :data:`RECORD_KEYWORDS`.
    """

    __repr__ = _repr

    keyword: str
    name: str | None
    fields: tuple[Field, ...]
    span: Span | None = _span()

    def get(self, key: str) -> Field | None:
        for f in self.fields:
            if f.key == key:
                return f
        return None


@dataclass(frozen=True)
class Event:
    """``at step 300: flip camera.`` / ``at trial 4: move platform to (12, 36).``"""

    __repr__ = _repr

    clock: str
    at: int
    words: tuple[Value, ...]
    span: Span | None = _span()


@dataclass(frozen=True)
class Transition:
    """``transition s4a -> forward -> s4b 0.9, s4c 0.1.`` (scripted worlds, W8).

    ``outcomes`` pairs a target state with its probability (``None``: the rest,
    shared equally among outcomes without one).
    """

    __repr__ = _repr

    source: str
    action: str
    outcomes: tuple[tuple[str, float | None], ...]
    span: Span | None = _span()


Statement = Scene | Rule | Sequence | Goal | Record | Event | Transition


@dataclass(frozen=True)
class Document:
    """A parsed file: its statements in order."""

    __repr__ = _repr

    statements: tuple[Statement, ...]
    source: str | None = field(default=None, compare=False, hash=False)

    def __iter__(self):
        return iter(self.statements)

    def __len__(self) -> int:
        return len(self.statements)

    def of(self, kind: type) -> tuple:
        """The statements of one type, in file order."""
        return tuple(s for s in self.statements if isinstance(s, kind))

    @property
    def rules(self) -> tuple[Rule, ...]:
        return self.of(Rule)

    @property
    def scenes(self) -> dict[str, Scene]:
        return {s.name: s for s in self.of(Scene) if s.name is not None}

    def records(self, keyword: str) -> tuple[Record, ...]:
        return tuple(r for r in self.of(Record) if r.keyword == keyword)


#: Record keywords the language knows. Saved models and arena scripts add
#: statements here; a file using an unknown keyword gets a located error.
RECORD_KEYWORDS: dict[str, str] = {
    # saved models (engine)
    "model": "a saved model's header: format, step and counters",
    "tolerance": "per-attribute tolerances for '=' and '<'",
    "pair": "a complementary pair: its stem, cause, observed change and abstract rule",
    "info": "what the engine knows about a rule: base and surprise scenes, counts",
    "lineage": "one rewrite of the rule lineage graph",
    "relevance": "the feature-relevance table for one action",
    "surprise": "the last surprise the engine analysed",
    "action": "an action of a saved model: the letters of its rule names and the last number",
    "features": "the features a saved model has seen, and those it has seen change",
    "purged": "a rule purged by forced relevance, kept for the lineage",
    # arena scripts and scripted worlds (worlds)
    "world": "a world's header: its kind and global settings",
    "arena": "the arena's geometry and floor",
    "wall": "one wall of the arena and its colour",
    "robot": "the robot: start pose, drive, noise",
    "platform": "the hidden platform",
    "camera": "the onboard camera",
    "sensor": "an extra sensor (ir, constant, random)",
    "actions": "the actions available to the agent",
    "state": "a state of a scripted world",
    "start": "where a scripted world starts",
    "vision": "the arena robot's vision: mean-shift settings and the smallest blob",
}


def rule_shaped_advice(seq: Sequence) -> Rule | None:
    """The rule an advice of one step stands for (status ``advice`` in the engine)."""
    if seq.kind != "advice" or not seq.is_rule_shaped:
        return None
    step = seq.steps[0]
    return Rule(seq.name, seq.start, step.action, step.expect)  # type: ignore[arg-type]


def attribute_of(atom: Atom) -> str | None:
    """The attribute an atom reads: explicit, or ``x``/``y`` for location, ``exists`` for
    presence, ``None`` for magnitude (the engine resolves it to ``size`` or ``value``).

    >>> [attribute_of(Atom("red", op, 1)) for op in ("y<", "%", "<")]
    ['y', 'exists', None]
    """
    if atom.attr is not None:
        return atom.attr
    if atom.is_presence:
        return "exists"
    axis = atom.axis
    return _AXIS_ATTRIBUTE[axis] if axis else None
