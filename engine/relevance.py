"""The feature-relevance table (§4.5, SPEC M8) and its four scenarios.

A feature is ``object.attribute`` (``red.size``, ``white.exists``,
``range.value``). The table remembers which features were ever seen and which
ever changed (scenario 1: a constant feature is used for no action), which are
flagged irrelevant to an action and why (scenarios 2 and 3), and the run of
failing cycles per feature and action (scenario 3). Forced relevance
(scenario 4) clears a flag and purges the reminders that would block
relearning.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from collections.abc import Set as AbstractSet
from typing import TYPE_CHECKING, NamedTuple

from .events import Event, Purged, RelevanceChanged

if TYPE_CHECKING:  # pragma: no cover
    from .model import Model

IRRELEVANT, RELEVANT, CONSTANT = "irrelevant", "relevant", "constant"
#: forced relevance (scenario 4) brings a feature back to an action at most this many times
#: (None: without limit). 1 met E3 but left a feature flagged for good, and the left/right
#: swap of tests/agent/test_evidence_scripted.py then rejected no rule: not kept
#: (docs/engine.md, M8). The returns are counted in the reasons.
FORCED_RETURNS: int | None = None
#: forced relevance's back-off: a feature brought back to an action k times (k >= 1) and
#: flagged irrelevant to it again is brought back once more only after it has stayed
#: flagged for ``FORCED_BACKOFF * BACKOFF_GROWTH ** (k - 1)`` cycles (the learner's steps:
#: 32, 1,024, 32,768 ...). A fault (a camera flip, a swap) is one event and its first
#: returns come soon; a random sensor, which changes whenever nothing else does, comes back
#: ever more rarely. None: no back-off (the paper's rule). The count and the step it waits
#: for are kept in the flag's reason (``... (forced back 2 times, not before step 164)``),
#: so a saved model keeps them. Growths 2, 4 and 8 left random sensors in E3 (docs/notes/
#: e3-relevance.md).
FORCED_BACKOFF: int | None = 32
BACKOFF_GROWTH = 32
#: forced relevance's forgiveness: a feature brought back to an action whose rules for it
#: are then right in this many of the action's cycles in a row (some rule of the feature
#: predicted and none failed) has its returns forgiven: counted from 0 again, so a later
#: flag (a camera flip, a swap) is brought back at once. A random sensor's rules are rarely
#: right so long. The run is kept in the reason (``... (confirmed in 5 cycles in a row)``).
#: None: never forgiven.
FORGIVE_AFTER: int | None = 16
#: forced relevance's probation: a feature brought back and not forgiven within this many
#: cycles (the learner's steps) is flagged irrelevant again at the next cycle of the action
#: (also when no rule of its own predicts: rules of other features may read it), and waits
#: out its back-off. None: no probation.
PROBATION: int | None = 300
#: a return that outlived its probation unforgiven, however the feature is flagged again
#: after it, waits as if it had been brought back this many times more
PROBATION_PENALTY = 1
#: flagging a feature irrelevant rejects the action's active rules that read it anywhere (in
#: a later condition too, where splitting put it), not only those whose first condition is it
REJECT_READERS = True
_FORCED = "forced relevance"
_CONFIRMED = re.compile(r" \(confirmed in (\d+) cycles? in a row\)$")
_RETURNS = re.compile(r"\(forced back (\d+) times?(?:, not before step (\d+))?\)$")
#: the action column of a constant feature: it is irrelevant to every action
ANY_ACTION = "*"


class Flag(NamedTuple):
    state: str  # 'irrelevant' | 'relevant' (re-activated by forced relevance)
    step: int
    reason: str


class RelevanceTable:
    """Feature x action -> relevant or not, with the reason for every flag."""

    def __init__(self) -> None:
        self.seen: set[str] = set()
        self.changed: set[str] = set()
        self._flags: dict[tuple[str, str], Flag] = {}
        self.streaks: dict[tuple[str, str], int] = {}
        self._shapes: dict[str, set[str]] = {}
        #: bumped whenever a flag is set (``set_flag``, the only way a flag's state changes;
        #: the reason alone may change in place), for caches of what ``is_relevant`` answers
        self.version = 0

    def is_relevant(self, feature: str, action: str) -> bool:
        """Usable in creation, splitting and refinement for this action?"""
        if feature not in self.changed:
            return False
        flag = self._flags.get((feature, action))
        return flag is None or flag.state != IRRELEVANT

    def flag(self, feature: str, action: str) -> Flag | None:
        return self._flags.get((feature, action))

    def flags(self, action: str | None = None) -> list[tuple[str, str, str, str]]:
        """``(feature, action, state, reason)`` for constants (action ``'*'``) and every flag."""
        out = [
            (f, ANY_ACTION, CONSTANT, "never changed in an observed transition")
            for f in sorted(self.seen - self.changed)
        ]
        out.extend(
            (f, a, fl.state, fl.reason)
            for (f, a), fl in sorted(self._flags.items(), key=lambda kv: (kv[0][1], kv[0][0]))
            if action is None or a == action
        )
        return out

    def items(self) -> list[tuple[str, str, Flag]]:
        return [(f, a, fl) for (f, a), fl in self._flags.items()]

    def set_flag(self, feature: str, action: str, state: str, step: int, reason: str) -> None:
        self._flags[(feature, action)] = Flag(state, step, reason)
        self.streaks.pop((feature, action), None)
        self.version += 1

    def irrelevant_to(self, action: str) -> set[str]:
        """The features flagged irrelevant to an action."""
        if not self._flags:
            return set()
        return {f for (f, a), fl in self._flags.items() if a == action and fl.state == IRRELEVANT}

    def note_scene(self, scene: dict, objects: Iterable[str] | None = None) -> None:
        """Remember the features a scene shows (cheap when they are all known already).

        With ``objects``, only those objects of the scene (the others are known
        to be noted already: the learner notes the scene before a transition,
        then the objects of the scene after that differ from it).
        """
        shapes = self._shapes
        items = scene.items() if objects is None else ((o, scene[o]) for o in objects)
        for obj, attrs in items:
            known = shapes.get(obj)
            if known is not None and known.issuperset(attrs):
                continue
            if known is None:
                known = shapes[obj] = set()
                self.seen.add(f"{obj}.exists")
            for a in attrs:
                if a not in known:
                    known.add(a)
                    self.seen.add(f"{obj}.{a}")

    def note_changed(self, features: Iterable[str]) -> None:
        self.changed.update(features)

    def rebuild(self) -> None:
        """Recompute the per-object index of seen features (after loading)."""
        self._shapes = {}
        for f in self.seen:
            obj, _, attr = f.partition(".")
            known = self._shapes.setdefault(obj, set())
            if attr != "exists":
                known.add(attr)

    def key(self) -> tuple:
        return (sorted(self.seen), sorted(self.changed), sorted(self._flags.items()),
                sorted(self.streaks.items()))


# ---------------------------------------------------------------------------
# scenarios (functions on the model that return events)


def flag_irrelevant(model: Model, feature: str, action: str, step: int, reason: str) -> list[Event]:
    """Flag a feature irrelevant to an action and reject the active rules attached to it."""
    from .forgetting import reject_rules

    table = model.relevance
    old = table.flag(feature, action)
    if old is not None and old.state == IRRELEVANT:
        return []
    returns = forced_returns(old)
    # a return that outlived its probation unforgiven waits the back-off's next step at once
    penalty = (PROBATION_PENALTY if PROBATION is not None and old is not None
               and old.state == RELEVANT and old.reason.startswith(_FORCED)
               and step - old.step >= PROBATION else 0)
    if returns:  # the count of returns goes on with the flag (and with a saved model)
        due = "" if FORCED_BACKOFF is None else f", not before step {step + _backoff(returns + penalty)}"
        reason = f"{reason} (forced back {returns} time{'s' * (returns != 1)}{due})"
    table.set_flag(feature, action, IRRELEVANT, step, reason)
    events: list[Event] = [RelevanceChanged(step, feature, action, IRRELEVANT, reason)]
    if REJECT_READERS:
        active = [r for r in model.rules("active", action) if model.refers(r, feature)]
    else:
        active = [r for r in model.rules("active", action, feature)]
    if active:
        events += reject_rules(model, active, step, "irrelevant feature",
                               f"{feature} is irrelevant to {action}")
        if REJECT_READERS:  # scenario 2 for the features of the rules rejected with it
            others = dict.fromkeys(r.feature for r in active if r.feature != feature)
            events += all_rejected(model, action, others, step)
    return events


def forced_returns(flag: Flag | None) -> int:
    """How many times forced relevance brought the flag's feature back to its action: kept
    in the flag's reason (``forced relevance 2: ...`` while relevant, ``... (forced back 2
    times)`` once irrelevant again), so that it is saved with the model."""
    if flag is None:
        return 0
    if flag.state == RELEVANT and flag.reason.startswith(_FORCED):
        head = flag.reason[len(_FORCED):].split(":", 1)[0].strip()
        return int(head) if head.isdigit() else 1
    m = _RETURNS.search(flag.reason)
    return int(m.group(1)) if m else 0


def _backoff(returns: int) -> int:
    """How long a feature brought back ``returns`` times waits flagged before the next return."""
    assert FORCED_BACKOFF is not None
    return FORCED_BACKOFF * BACKOFF_GROWTH ** (returns - 1)


def return_due(flag: Flag | None) -> int:
    """The first step at which forced relevance may bring the flag's feature back (0: at
    once): the step its reason names (the back-off, ``FORCED_BACKOFF``); a flag saved
    without one (``(forced back 1 time)``) waits from its own step."""
    if flag is None or flag.state != IRRELEVANT:
        return 0
    m = _RETURNS.search(flag.reason)
    if m is None:
        return 0
    if m.group(2) is not None:
        return int(m.group(2))
    if FORCED_BACKOFF is None:
        return 0
    return flag.step + _backoff(int(m.group(1)))


def all_rejected(model: Model, action: str, features: Iterable[str], step: int) -> list[Event]:
    """Scenario 2: every rule of the action with this feature is rejected -> irrelevant."""
    events: list[Event] = []
    for feature in features:
        # some rule active or rejected, and all of those rejected: none active, one rejected
        if (model.status_count(action, feature, "rejected")
                and not model.status_count(action, feature, "active")):
            events += flag_irrelevant(
                model, feature, action, step,
                f"every rule with feature {feature} for {action} is rejected",
            )
    return events


def failure_streaks(
    model: Model, action: str, right: AbstractSet[str], wrong: AbstractSet[str], step: int,
    limit: int,
) -> list[Event]:
    """Scenario 3: a feature whose rules failed in ``limit`` consecutive cycles is irrelevant.

    ``right`` and ``wrong`` are the features of the (non-advice) rules that
    predicted right and wrong in this cycle. A cycle counts as a failure of a
    feature when some rule with that feature failed and none was right; a
    right prediction resets the count; cycles in which no rule with the
    feature predicted leave it as it is.
    """
    table = model.relevance
    streaks = table.streaks
    if streaks:
        for feature in right:
            streaks.pop((feature, action), None)
    events: list[Event] = []
    if FORGIVE_AFTER is not None and table._flags:
        events += _confirmations(model, action, right, wrong, step)
    for feature in sorted(wrong - right):
        key = (feature, action)
        n = streaks.get(key, 0) + 1
        streaks[key] = n
        if n >= limit and table.is_relevant(feature, action):
            events += flag_irrelevant(
                model, feature, action, step,
                f"rules with feature {feature} failed in {n} consecutive cycles of {action}",
            )
    return events


def _probation_failed(fl: Flag, action: str) -> str:
    """The reason of a flag put back at the end of a probation not passed (``PROBATION``)."""
    return (f"brought back at step {fl.step}, its rules for {action} were not right in "
            f"{FORGIVE_AFTER} cycles in a row within {PROBATION} cycles")


def _confirmations(
    model: Model, action: str, right: AbstractSet[str], wrong: AbstractSet[str],
    step: int,
) -> list[Event]:
    """Forgiveness (``FORGIVE_AFTER``): count the cycles in a row in which the rules of a
    feature brought back by forced relevance were right, in the flag's reason; forgive its
    returns after ``FORGIVE_AFTER`` of them. Probation (``PROBATION``): flag a feature of
    the action irrelevant again when it has not been forgiven ``PROBATION`` cycles after its
    return."""
    assert FORGIVE_AFTER is not None
    flags = model.relevance._flags
    events: list[Event] = []
    # in name order: a set's order changes from one process to the next (string hashing)
    for feature in sorted(right | wrong if wrong else right):
        key = (feature, action)
        fl = flags.get(key)
        if fl is None or fl.state != RELEVANT or not fl.reason.startswith(_FORCED):
            continue
        m = _CONFIRMED.search(fl.reason)
        head = fl.reason[:m.start()] if m else fl.reason
        n = 0 if feature in wrong else (int(m.group(1)) if m else 0) + 1
        if n < FORGIVE_AFTER and PROBATION is not None and step - fl.step >= PROBATION:
            events += flag_irrelevant(model, feature, action, step, _probation_failed(fl, action))
            continue
        if feature in wrong:
            if m:  # the run is broken
                flags[key] = Flag(RELEVANT, fl.step, head)
            continue
        if n < FORGIVE_AFTER:
            flags[key] = Flag(RELEVANT, fl.step,
                              f"{head} (confirmed in {n} cycle{'s' * (n != 1)} in a row)")
            continue
        returns = forced_returns(fl)
        reason = (f"its rules for {action} were right in {n} cycles in a row after {_FORCED}: "
                  f"{returns} return{'s' * (returns != 1)} forgiven")
        flags[key] = Flag(RELEVANT, step, reason)
        events.append(RelevanceChanged(step, feature, action, RELEVANT, reason))
    if PROBATION is not None:  # also those no rule of which predicted in this cycle
        due = [f for (f, a), fl in flags.items()
               if a == action and fl.state == RELEVANT and fl.reason.startswith(_FORCED)
               and step - fl.step >= PROBATION]
        for feature in due:
            fl = flags[(feature, action)]
            events += flag_irrelevant(model, feature, action, step, _probation_failed(fl, action))
    return events


def forced_relevance(
    model: Model, action: str, changed: list[str], flagged_before: set[str], step: int
) -> list[Event]:
    """Scenario 4: nothing relevant changed under the action but flagged features did.

    Re-activate those features (they take part from the next cycle on) and
    purge the trace, rejected and abstract rules of the action that refer to
    them, so that they can be relearned. ``flagged_before`` is the set of
    features flagged irrelevant to the action when the cycle began.
    """
    table = model.relevance
    if not changed or not flagged_before or any(f not in flagged_before for f in changed):
        return []
    events: list[Event] = []
    for feature in dict.fromkeys(changed):
        flag = table.flag(feature, action)
        returns = forced_returns(flag)
        if FORCED_RETURNS is not None and returns >= FORCED_RETURNS:
            continue  # brought back before and found irrelevant again: it stays so
        if returns and step < return_due(flag):
            continue  # brought back before and flagged again: not yet (the back-off)
        reason = (f"{_FORCED} {returns + 1}: only flagged features changed under {action}"
                  if returns else f"{_FORCED}: only flagged features changed under {action}")
        table.set_flag(feature, action, RELEVANT, step, reason)
        events.append(RelevanceChanged(step, feature, action, RELEVANT, reason))
        for r in model.rules(None, action):
            if r.status in ("trace", "rejected", "abstract") and model.refers(r, feature):
                status = r.status
                model.purge(r, step, f"forced relevance of {feature}")
                events.append(Purged(step, r.name, status, feature, action))
    return events
