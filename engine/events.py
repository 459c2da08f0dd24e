"""What the learner did, as values: every mutating call returns a list of these.

Each event has a ``kind``, the ``step`` (cycle) it happened in, ``describe()``
(one line for people, used by ``sbl replay``) and ``to_dict()`` (plain data for
JSON lines). Clauses in ``to_dict()`` are written in the language.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, ClassVar

from sbl_lang.printer import format_clause
from sbl_lang.terms import And, Atom, Clause, Not, Or

_WIDTH = 10  # the kind column of describe()


def _text(v: Any) -> Any:
    if isinstance(v, (Atom, Not, And, Or)):
        return format_clause(v)
    if isinstance(v, tuple):
        return [_text(x) for x in v]
    return v


@dataclass(frozen=True)
class Event:
    """Base of every event."""

    step: int
    kind: ClassVar[str] = "event"

    def describe(self) -> str:
        return self.kind

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"kind": self.kind}
        for f in fields(self):
            out[f.name] = _text(getattr(self, f.name))
        return out

    def _line(self, body: str) -> str:
        return f"{self.kind:<{_WIDTH}}{body}"


def _rule_text(condition: Clause, action: str, prediction: Clause) -> str:
    return f"{format_clause(condition)} -> {action} -> {format_clause(prediction)}"


@dataclass(frozen=True)
class Created(Event):
    """A rule made from an observed change (M2)."""

    rule: str
    condition: Clause
    action: str
    prediction: Clause
    base: tuple[str, str]
    reason: str  # 'no prediction' | 'all general'
    kind: ClassVar[str] = "created"

    def describe(self) -> str:
        return self._line(f"{self.rule}: {_rule_text(self.condition, self.action, self.prediction)}")


@dataclass(frozen=True)
class Added(Event):
    """A statement the user put into the model (a rule, advice, goal or scene)."""

    name: str
    what: str  # 'rule' | 'advice' | 'goal' | 'scene'
    status: str | None = None
    kind: ClassVar[str] = "added"

    def describe(self) -> str:
        status = f" ({self.status})" if self.status else ""
        return self._line(f"{self.what} {self.name}{status}")


@dataclass(frozen=True)
class Duplicate(Event):
    """A statement not added because an equal rule is already known."""

    name: str
    existing: str
    kind: ClassVar[str] = "duplicate"

    def describe(self) -> str:
        return self._line(f"{self.name} not added: it equals {self.existing}")


@dataclass(frozen=True)
class Surprised(Event):
    """A prediction that failed (M3)."""

    rule: str
    predicted: Clause
    observed: Clause | None
    before: str
    after: str
    judged: str | None = None  # 'good' | 'bad' when a goal is known
    kind: ClassVar[str] = "surprised"

    def describe(self) -> str:
        obs = format_clause(self.observed) if self.observed is not None else "no change"
        judged = f"  ({self.judged})" if self.judged else ""
        return self._line(
            f"{self.rule} predicted {format_clause(self.predicted)}, observed {obs}"
            f"  [{self.before} -> {self.after}]{judged}"
        )


@dataclass(frozen=True)
class Unexplained(Event):
    """A surprise whose analysis found no difference: the model is left as it is (M4)."""

    rule: str
    base: str
    surprised: str
    kind: ClassVar[str] = "unexplained"

    def describe(self) -> str:
        return f"{'no cause':<{_WIDTH}}" + (
            f"{self.rule}: {self.base} and {self.surprised} do not differ in a relevant feature"
        )


@dataclass(frozen=True)
class Split(Event):
    """A rule split into a complementary pair for one cause (M5)."""

    rule: str
    children: tuple[str, str]
    cause: Atom
    px: Clause
    tier: int
    kind: ClassVar[str] = "split"

    def describe(self) -> str:
        return self._line(
            f"{self.rule} -> {self.children[0]}, {self.children[1]}  "
            f"cause {format_clause(self.cause)}  Px {format_clause(self.px)}"
        )


@dataclass(frozen=True)
class Abstracted(Event):
    """The abstract rule of a new pair, for the planner (M6)."""

    rule: str
    pair: tuple[str, str]
    condition: Clause
    action: str
    prediction: Clause
    kind: ClassVar[str] = "abstract"

    def describe(self) -> str:
        return self._line(f"{self.rule}: {_rule_text(self.condition, self.action, self.prediction)}")


@dataclass(frozen=True)
class Refined(Event):
    """A pair refined for one cause (M7): the surprised rule specialised, its sibling generalised."""

    rule: str
    sibling: str
    children: tuple[str, str]
    cause: Atom
    tier: int
    kind: ClassVar[str] = "refined"

    def describe(self) -> str:
        return self._line(
            f"{self.rule}, {self.sibling} -> {self.children[0]}, {self.children[1]}  "
            f"cause {format_clause(self.cause)}"
        )


@dataclass(frozen=True)
class Skipped(Event):
    """A pair not made because one of its rules equals a known rule (uniqueness)."""

    rule: str
    cause: Atom
    existing: str
    kind: ClassVar[str] = "skipped"

    def describe(self) -> str:
        return self._line(
            f"{self.rule}: no pair for cause {format_clause(self.cause)}, it would repeat {self.existing}"
        )


@dataclass(frozen=True)
class Rejected(Event):
    """A rule marked rejected and kept as a reminder (M9, M8)."""

    rule: str
    reason: str  # 'contradiction' | 'consecutive failure' | 'irrelevant feature'
    detail: str
    kind: ClassVar[str] = "rejected"

    def describe(self) -> str:
        return self._line(f"{self.rule}  {self.reason}: {self.detail}")


@dataclass(frozen=True)
class RelevanceChanged(Event):
    """A feature flagged irrelevant to an action, or re-activated by forced relevance (M8)."""

    feature: str
    action: str
    state: str  # 'irrelevant' | 'relevant'
    reason: str
    kind: ClassVar[str] = "relevance"

    def describe(self) -> str:
        return self._line(f"{self.feature} {self.state} to {self.action}: {self.reason}")


@dataclass(frozen=True)
class Purged(Event):
    """A trace, rejected or abstract rule forgotten so that its feature can be relearned."""

    rule: str
    status: str
    feature: str
    action: str
    kind: ClassVar[str] = "purged"

    def describe(self) -> str:
        return self._line(f"{self.rule} ({self.status}) so that {self.feature} can be relearned for {self.action}")
