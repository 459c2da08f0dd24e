"""The learning cycle (§4.1, Fig. 2): predict, detect surprises, analyse, adapt.

``Learner.observe(before, action, after)`` runs one whole cycle on the model
and returns the events it caused, in this order (docs/engine.md):

1. M1 prediction: the active and advice rules of the action whose condition holds;
2. M3 surprise detection: each of their predictions is checked on the transition;
3. M9b consecutive failure: a pair whose other member failed last time is rejected;
4. M8 scenario 2 (every rule of a feature rejected) and 3 (failing cycles in a row);
5. M4 analysis and M5/M6 splitting (with M9a) or M7 refinement of each surprised rule;
6. M2 creation, when no rule predicted or every predicting rule was still general;
7. M8 scenario 4, forced relevance, judged on the flags as they were when the cycle began.

The engine is pure: no I/O, no printing, no randomness.
"""

from __future__ import annotations

from collections.abc import Set as AbstractSet
from dataclasses import dataclass, field, replace
from operator import attrgetter
from pathlib import Path
from typing import Any

from sbl_lang.terms import Atom, Clause, Goal, Record, Rule, Scene, Sequence, rule_shaped_advice

from .analysis import causes, observation, strongest
from .compare import DEFAULT_TOLERANCES, SceneDict, Tolerances, scene_dict
from .creation import create
from .cycle import Cycle
from .evaluate import compile_condition, compile_prediction
from .events import Added, Duplicate, Event, Surprised, Unexplained
from .forgetting import reject_pair
from .model import Model, ModelError, RuleState, resolve_feature
from .refinement import refine
from .relevance import all_rejected, failure_streaks, forced_relevance
from .splitting import split


@dataclass
class LearnerConfig:
    """How the learner compares and forgets.

    ``tolerances`` per attribute (an attribute not listed gets
    ``default_tolerance``); ``fail_limit`` is N of relevance scenario 3 (cycles
    in a row in which the rules of a feature fail); ``revise_advice`` lets
    surprises split, refine and reject advice rules like learned ones;
    ``create_when_general`` is §4.2.1's "safe practice" of also creating rules
    when every rule that predicted was still general. ``max_causes`` keeps
    only the strongest causes of a surprise (by tier, then by how much the
    feature differs): ``None`` is the paper's one pair for every cause; a
    number bounds how many alternative pairs one surprise makes, which keeps
    a life-long run in a world tractable (docs/engine.md).
    """

    tolerances: dict[str, float] = field(default_factory=lambda: dict(DEFAULT_TOLERANCES))
    default_tolerance: float = 0
    fail_limit: int = 3
    revise_advice: bool = False
    create_when_general: bool = True
    max_causes: int | None = None

    def __post_init__(self) -> None:
        Tolerances(self.tolerances, self.default_tolerance)  # validates
        if not isinstance(self.fail_limit, int) or self.fail_limit < 1:
            raise ValueError(f"fail_limit must be a whole number of at least 1, not {self.fail_limit!r}")
        if self.max_causes is not None and (not isinstance(self.max_causes, int) or self.max_causes < 1):
            raise ValueError(f"max_causes must be a whole number of at least 1, not {self.max_causes!r}")


@dataclass(frozen=True)
class SurpriseEntry:
    """One surprised rule of a cycle: what it predicted, what happened, what was found."""

    rule: str
    predicted: Clause
    observed: Clause | None
    base: tuple[str, str] | None
    tier: int
    causes: tuple[Atom, ...]
    outcome: str  # 'split' | 'refined' | 'rejected' | 'unexplained' | 'advice' | 'unchanged'


@dataclass(frozen=True)
class SurpriseReport:
    """The last cycle with a surprise, for ':why'."""

    step: int
    action: str
    before: str
    after: str
    entries: tuple[SurpriseEntry, ...]
    judged: str | None = None  # 'good' | 'bad' when the model has goals

    @property
    def rules(self) -> tuple[str, ...]:
        return tuple(e.rule for e in self.entries)

    def entry(self, rule: str) -> SurpriseEntry:
        for e in self.entries:
            if e.rule == rule:
                return e
        raise KeyError(rule)


class Learner:
    """An SBL learner: a model of prediction rules and the cycle that revises it."""

    def __init__(self, config: LearnerConfig | None = None) -> None:
        self.config = config if config is not None else LearnerConfig()
        self.model = Model(Tolerances(self.config.tolerances, self.config.default_tolerance))
        self.step = 0
        self.last_surprise: SurpriseReport | None = None
        self._dicts: list[tuple[Scene, SceneDict]] = []
        self._fired: tuple[Any, ...] | None = None
        self._sigs: dict[tuple[RuleState, ...], tuple[tuple[Any, ...], frozenset[str], int]] = {}
        self._sig_version = -1

    # ---- evaluation
    def _dict(self, scene: Scene) -> SceneDict:
        for s, d in self._dicts:
            if s is scene:
                return d
        d = scene_dict(scene)
        self._dicts.insert(0, (scene, d))
        del self._dicts[4:]
        return d

    def holds(self, clause: Clause, scene: Scene) -> bool:
        """Does a condition clause hold in a scene, with the model's tolerances?"""
        return compile_condition(clause, self.model.tol)(self._dict(scene))

    def predicted(self, clause: Clause, before: Scene, after: Scene) -> bool:
        """Did a prediction clause hold over ``before -> after``, with the model's tolerances?"""
        return compile_prediction(clause, self.model.tol)(self._dict(before), self._dict(after))

    def predict(self, scene: Scene, action: str) -> list[RuleState]:
        """M1: the active and advice rules of the action whose condition holds. No state change."""
        return list(self._predict(scene, self._dict(scene), action))

    def _predict(self, scene: Scene, sd: SceneDict, action: str) -> list[RuleState]:
        """The rules that fire, in the order they were made (remembered for the last scene)."""
        c = self._fired
        model = self.model
        if c is not None and c[0] is scene and c[1] == action and c[2] == model.version:
            return c[3]
        out = model.match(action, sd)
        self._fired = (scene, action, model.version, out)
        return out

    def _signature(self, fired: list[RuleState]) -> tuple[tuple[Any, ...], frozenset[str], int]:
        """What a cycle needs to know of the rules that fired, beyond their own counters.

        ``(distinct prediction functions, features of the learned rules, number
        of advice rules)``: fixed for a set of rules as long as the model's
        predicting rules are unchanged, so remembered for the last few sets
        (a model in a familiar world fires the same rules again and again).
        """
        version = self.model.version
        if self._sig_version != version:
            self._sigs.clear()
            self._sig_version = version
        key = tuple(fired)
        sig = self._sigs.get(key)
        if sig is None:
            if len(self._sigs) >= 64:
                self._sigs.clear()
            learned = [r for r in fired if r.weight is None]
            sig = self._sigs[key] = (tuple(dict.fromkeys(r._pred_fn for r in fired)),
                                     frozenset(r.feature for r in learned),
                                     len(fired) - len(learned))
        return sig

    # ---- the cycle
    def observe(self, before: Scene, action: str, after: Scene) -> list[Event]:
        """One whole cycle (M1-M9) on ``before -action-> after``; returns its events."""
        model = self.model
        cfg = self.config
        step = self.step + 1
        bd, ad = self._dict(before), self._dict(after)
        fired = self._predict(before, bd, action)  # in the order the rules were made
        cyc = Cycle(model, step, before, action, after, bd, ad)
        table = model.relevance
        flagged_before = table.irrelevant_to(action)
        table.note_scene(bd)
        table.note_scene(ad, cyc.differing)  # the objects equal in both are noted already
        table.note_changed(cyc.changed_features())
        events: list[Event] = []

        # M3: surprise detection (each distinct prediction evaluated once)
        failed: list[RuleState] = []
        right: AbstractSet[str]  # features of rules that predicted right (scenario 3)
        wrong: set[str] = set()
        preds, learned_features, advice = self._signature(fired)
        memo = {f: bool(f(bd, ad)) for f in preds}
        unbased = False  # an added rule that has no base scenes yet fired
        specialised = False  # a rule of a pair fired
        if not advice and all(memo.values()):
            # the usual cycle: every rule right, none of them advice
            right = learned_features
            for r in fired:
                r.fired += 1
                p = r.pair
                if p is not None:
                    p.last_failed = None  # the pair was used without failure
                    specialised = True
                if r.base is None:
                    unbased = True
        else:
            advice = 0
            right = right_now = set()
            for r in fired:
                r.fired += 1
                ok = memo[r._pred_fn]
                p = r.pair
                if r.weight is not None:  # advice
                    advice += 1
                else:
                    if p is not None:
                        specialised = True
                    (right_now if ok else wrong).add(r.feature)
                if ok:
                    if p is not None:
                        p.last_failed = None  # the pair was used without failure
                    if r.base is None:
                        unbased = True
                    continue
                r.failed += 1
                failed.append(r)
        if unbased:
            for r in fired:
                if r.base is None and memo[r._pred_fn]:
                    # an added rule: its first confirmation is its base
                    r.base = cyc.names()
                    model.lineage.nodes[r.name]["scenes"] = r.base
        failed.sort(key=_seq)
        observed_of: dict[str, Clause | None] = {}
        judged = self._judge(ad) if failed else None
        for r in failed:
            r.surprise = cyc.names()
            obs = observation(r.prediction, bd, ad, model.tol)
            observed_of[r.name] = obs
            events.append(Surprised(step, r.name, r.prediction, obs, r.surprise[0], r.surprise[1],
                                    judged))

        # M9b: a pair whose other member failed last time is rejected
        outcome: dict[str, str] = {}
        for r in failed:
            p = r.pair
            if p is None or r.status != "active":
                continue
            if p.last_failed == p.other(r.name):
                events += reject_pair(model, p, step, "consecutive failure",
                                      f"{p.last_failed} failed, then {r.name} at step {step}")
                outcome[r.name] = "rejected"
                events += all_rejected(model, action, [r.feature], step)
            else:
                p.last_failed = r.name

        # M8 scenario 3: cycles in a row in which the rules of a feature failed
        events += failure_streaks(model, action, right, wrong, step, cfg.fail_limit)

        # M4-M7: analyse and rewrite every surprised rule still active
        entries: list[SurpriseEntry] = []
        for r in failed:
            found_tier, found = 0, ()
            if r.status == "advice" and not cfg.revise_advice:
                result = "advice"
            elif r.status not in ("active", "advice"):
                result = outcome.get(r.name, r.status)
            elif r.base is None:
                result = "unexplained"
                events.append(Unexplained(step, r.name, "(no base scene)", r.surprise[0]))
            else:
                analysis = causes(model.scene_dict(r.base[0]), bd, r.objects(), action,
                                  model.tol, table)
                if cfg.max_causes is not None:
                    analysis = strongest(analysis, model.scene_dict(r.base[0]), bd, cfg.max_causes)
                found_tier, found = analysis.tier, tuple(c.atom for c in analysis.causes)
                if not analysis.causes:
                    result = "unexplained"
                    events.append(Unexplained(step, r.name, r.base[0], r.surprise[0]))
                else:
                    surprise = {
                        "scenes": (r.base[0], r.base[1], r.surprise[0], r.surprise[1]),
                        "surprise": (r.prediction, observed_of[r.name]),
                    }
                    if r.pair is None:
                        new = split(model, r, analysis, cyc, surprise)
                    else:
                        new = refine(model, r, analysis, cyc, surprise)
                    events += new
                    if r.status == "trace":
                        result = "split" if r.pair is None else "refined"
                    else:
                        result = "unchanged"
                    rejected = [e for e in new if e.kind == "rejected"]
                    if rejected:
                        events += all_rejected(model, action, [r.feature], step)
            entries.append(SurpriseEntry(r.name, r.prediction, observed_of[r.name], r.base,
                                         found_tier, found, result))

        # M2: creation (advice never blocks learning; "general": no pair when it predicted)
        if advice == len(fired):
            events += create(model, cyc, "no prediction")
        elif cfg.create_when_general and not specialised:
            events += create(model, cyc, "all general")

        # M8 scenario 4: forced relevance
        events += forced_relevance(model, action, cyc.changed_features(), flagged_before, step)

        self.step = step
        if failed:
            names = cyc.names()
            self.last_surprise = SurpriseReport(step, action, names[0], names[1], tuple(entries),
                                                judged)
        self._forget_purged_from_report()
        if len(model.scenes) > model.scenes_due:  # bounded over a lifetime (issue 37)
            model.collect_scenes(self.surprise_scenes())
        return events

    def _forget_purged_from_report(self) -> None:
        """The last surprise report keeps only its entries about rules the model still knows
        (a rule or a purged rule's record): forced relevance may purge a rule the report names,
        and the record of a purged rule goes beyond :data:`engine.model.PURGED_KEPT`, so
        that a saved report would name a rule the file does not hold (and not load back).
        With none left there is no report."""
        s = self.last_surprise
        if s is None:
            return
        known = self.model.lineage
        if all(e.rule in known for e in s.entries):
            return
        kept = tuple(e for e in s.entries if e.rule in known)
        self.last_surprise = replace(s, entries=kept) if kept else None

    def surprise_scenes(self) -> set[str]:
        """The scenes the last surprise report names (kept when scenes are collected)."""
        s = self.last_surprise
        if s is None:
            return set()
        names = {s.before, s.after}
        for e in s.entries:
            if e.base:
                names.update(e.base)
        return names

    def _judge(self, after: SceneDict) -> str | None:
        """A surprise is good when the scene after reaches a goal, else bad (no goals: None)."""
        if not self.model.goals:
            return None
        tol = self.model.tol
        for g in self.model.goals:
            ok = True
            for p in g.percepts:
                have = after.get(p.name)
                if have is None or any(
                    k not in have or abs(have[k] - v) > tol[k] for k, v in p.attrs
                ):
                    ok = False
                    break
            if ok:
                return "good"
        return "bad"

    # ---- adding statements
    def add(self, statement: Any) -> list[Event]:
        """Put a statement of the language into the model.

        A rule (any status) or a one-step advice (status ``advice`` with its
        weight) joins the rules; a goal joins (or replaces the goal of the same
        name in) the goals; a scene joins the scene store; a ``tolerance``
        record sets tolerances. A rule equal to an active, rejected or trace
        rule is not added (a ``duplicate`` event says which); advice always is.
        """
        model = self.model
        if isinstance(statement, Rule):
            return self._add_rule(statement, None)
        if isinstance(statement, Sequence):
            rule = rule_shaped_advice(statement)
            if rule is None:
                raise ModelError(
                    f"{statement.kind} {statement.name}: only an advice of one step from a "
                    "condition becomes a rule (replay examples with 'sbl replay')"
                )
            return self._add_rule(Rule(rule.name, rule.condition, rule.action, rule.prediction,
                                       "advice"), statement.weight)
        if isinstance(statement, Goal):
            for i, g in enumerate(model.goals):
                if g.name == statement.name:
                    model.goals[i] = statement
                    break
            else:
                model.goals.append(statement)
            return [Added(self.step, statement.name, "goal")]
        if isinstance(statement, Scene):
            if statement.name is None:
                raise ModelError("an inline scene has no name to be stored under")
            held = model.scenes.get(statement.name)
            if held is not None and frozenset(held.percepts) != frozenset(statement.percepts):
                raise ModelError(f"a different scene named {statement.name} is already stored")
            model.store_scene(statement, statement.name)
            return [Added(self.step, statement.name, "scene")]
        if isinstance(statement, Record) and statement.keyword == "tolerance":
            values = dict(model.tol.values)
            for f in statement.fields:
                if len(f.values) != 1 or not isinstance(f.values[0], (int, float)):
                    raise ModelError(f"tolerance {f.key} needs one number")
                values[f.key] = f.values[0]
            self.set_tolerances(values)
            return []
        raise ModelError(f"cannot add {type(statement).__name__} to a model")

    def _add_rule(self, rule: Rule, weight: str | None) -> list[Event]:
        model = self.model
        if model.taken(rule.name):
            raise ModelError(f"a rule named {rule.name} already exists")
        if rule.status in ("active", "rejected", "trace"):
            # advice is a different thing from a learned rule with the same content: it
            # carries a weight, so a learned rule never keeps it out (nor it a learned one)
            same = model.find_equal(rule.condition, rule.action, rule.prediction)
            if same is not None:
                return [Duplicate(self.step, rule.name, same)]
        first = _first_atom(rule.prediction)
        feature = resolve_feature(first, model.relevance.seen) if first else "?"
        rs = RuleState(rule, stem=rule.condition, phi=None, p0=rule.prediction, feature=feature,
                       base=None, born=self.step, origin="added", weight=weight)
        model.prefix(rule.action)
        model.insert(rs)
        return [Added(self.step, rule.name, "advice" if weight else "rule", rule.status)]

    def set_tolerances(self, tolerances: dict[str, float], default: float | None = None) -> None:
        """Change the tolerances (of the config and the model) and recompile the rules."""
        d = self.model.tol.default if default is None else default
        tol = Tolerances(tolerances, d)
        self.config.tolerances = dict(tol.values)
        self.config.default_tolerance = d
        self.model.set_tolerances(tol)
        self._fired = None

    # ---- saving
    def dumps(self) -> str:
        """The whole state as canonical text in the language."""
        from .persist import dumps

        return dumps(self)

    @classmethod
    def loads(cls, text: str, source: str | None = None) -> Learner:
        """A learner from a saved model; a located ``SblSyntaxError`` when it is not one."""
        from .persist import loads

        return loads(text, source)

    def save(self, path: str | Path) -> None:
        """Save atomically (a temporary file and a rename)."""
        from sbl_lang.files import write_atomic

        write_atomic(path, self.dumps())

    @classmethod
    def load(cls, path: str | Path) -> Learner:
        from sbl_lang.files import read_source

        return cls.loads(read_source(path), str(path))


_seq = attrgetter("seq")


def _first_atom(clause: Clause) -> Atom | None:
    from sbl_lang.terms import atoms_of

    atoms = atoms_of(clause)
    return atoms[0] if atoms else None
