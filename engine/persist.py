"""Saved models: the whole learner state as readable, canonical text in the language.

A saved model is a sequence of ordinary statements (docs/engine.md):

    model: format 1, step 11, fail_limit 3, revise_advice no, create_when_general yes, default_tolerance 0.
    tolerance: size 0, x 0, y 0, value 0.
    action forward: prefix F, last 6.
    features: seen red.exists red.size ..., changed red.size ....
    scene s3b: white(size=6000, x=80, y=90), red(size=1000, x=80, y=30), range(value=150).
    trace rule F1: (white, %, 0) -> forward -> (white, <).
    rule F1.1.1: (white, %, 0) & (red, <, 2500) -> forward -> (white, <) | !(red, >).
    info F1.1.1: feature white.size, born 2, origin split, base s3b s3c, fired 1.
    pair F1.1.1: sibling F1.1.2, stem (white, %, 0), p0 (white, <), cause (red, <, 2500), px (red, >), abstract F1.1.X.
    lineage F1.1.1: parent F1, op split, step 2, scenes s3b s3c s4a s4b, ...
    relevance left: white.y irrelevant 9 "every rule with feature white.y for left is rejected".
    surprise F2.1.1: step 5, action forward, before s5b, after s5c, ...
    goal g1: red(size=3000) successes 3 failures 1.

Loading checks what it reads and reports a located error for anything that is
not a saved model. Saving what was loaded gives the same text.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from sbl_lang import dumps as print_terms
from sbl_lang import loads as parse
from sbl_lang.errors import SblSyntaxError, diagnostic_at
from sbl_lang.terms import (
    And,
    Atom,
    Field,
    Goal,
    Not,
    Or,
    Record,
    Rule,
    Scene,
    Sequence,
    Text,
    Word,
    rule_shaped_advice,
)

from .compare import Tolerances
from .model import ModelError, Pair, RuleState, split_condition
from .relevance import Flag

if TYPE_CHECKING:  # pragma: no cover
    from .learner import Learner

FORMAT = 1
_CLAUSES = (Atom, Not, And, Or)
#: the record keywords a saved model is made of
MODEL_RECORDS = ("model", "tolerance", "action", "features", "info", "pair", "lineage", "purged",
                 "relevance", "surprise")


# ---------------------------------------------------------------------------
# writing


def _w(name: str) -> Word:
    return Word(name)


def _f(key: str, *values: Any) -> Field:
    return Field(key, tuple(values))


def _yes(b: bool) -> Word:
    return Word("yes" if b else "no")


def _fate_fields(node: dict[str, Any]) -> list[Field]:
    fate = node.get("fate")
    if not fate:
        return []
    return [_f("fate", _w(fate["op"]), fate["step"], Text(fate["reason"]), Text(fate["detail"]))]


def dumps(learner: Learner) -> str:
    """The learner's whole state as canonical text."""
    model, cfg = learner.model, learner.config
    out: list[Any] = [
        Record("model", None, (
            _f("format", FORMAT), _f("step", learner.step), _f("fail_limit", cfg.fail_limit),
            _f("revise_advice", _yes(cfg.revise_advice)),
            _f("create_when_general", _yes(cfg.create_when_general)),
            _f("default_tolerance", model.tol.default),
        ) + ((_f("max_causes", cfg.max_causes),) if cfg.max_causes is not None else ())),
    ]
    tol = model.tol.values
    if tol:
        out.append(Record("tolerance", None, tuple(_f(k, v) for k, v in tol.items())))
    for action, prefix in model.prefixes.items():
        out.append(Record("action", action, (_f("prefix", _w(prefix)),
                                              _f("last", model.counters.get(action, 0)))))
    rel = model.relevance
    out.append(Record("features", None, (
        _f("seen", *(_w(f) for f in sorted(rel.seen))),
        _f("changed", *(_w(f) for f in sorted(rel.changed))),
    )))
    dropped = set(model.droppable_scenes(learner.surprise_scenes()))  # referred to by nothing
    out.extend(sc for n, sc in model.scenes.items() if n not in dropped)
    states = list(model)
    out.extend(r.statement() for r in states)
    for r in states:
        node = model.lineage.nodes[r.name]
        fields = [_f("feature", _w(r.feature)), _f("born", r.born), _f("origin", _w(r.origin))]
        if node.get("reason"):
            fields.append(_f("why", Text(node["reason"])))
        if r.base is not None:
            fields.append(_f("base", *map(_w, r.base)))
        if r.surprise is not None:
            fields.append(_f("surprise", *map(_w, r.surprise)))
        if r.fired:
            fields.append(_f("fired", r.fired))
        if r.failed:
            fields.append(_f("failed", r.failed))
        fields += _fate_fields(node)
        out.append(Record("info", r.name, tuple(fields)))
    for p in model.pairs():
        fields = [_f("sibling", _w(p.second)), _f("stem", p.stem), _f("p0", p.p0),
                  _f("cause", p.cause), _f("px", p.px)]
        if p.abstract is not None:
            fields.append(_f("abstract", _w(p.abstract)))
        if p.last_failed is not None:
            fields.append(_f("last_failed", _w(p.last_failed)))
        out.append(Record("pair", p.first, tuple(fields)))
    for parent, child, d in model.edges():
        out.append(Record("lineage", child, tuple(_edge_fields(parent, d))))
    for name, node in model.lineage.nodes(data=True):
        if node.get("status") != "purged":
            continue
        rule: Rule = node["rule"]
        pur = node["purged"]
        fields = [_f("was", _w(pur["was"])), _f("condition", rule.condition),
                  _f("action", _w(rule.action)), _f("prediction", rule.prediction),
                  _f("step", pur["step"]), _f("reason", Text(pur["reason"])),
                  _f("born", node.get("born", 0)), _f("origin", _w(node.get("origin", "added")))]
        if node.get("reason"):
            fields.append(_f("why", Text(node["reason"])))
        if node.get("scenes"):
            fields.append(_f("base", *map(_w, node["scenes"])))
        fields += _fate_fields(node)
        out.append(Record("purged", name, tuple(fields)))
    by_action: dict[str, list[Field]] = {}
    for f, a, fl in sorted(rel.items(), key=lambda x: (x[1], x[0])):
        by_action.setdefault(a, []).append(_f(f, _w(fl.state), fl.step, Text(fl.reason)))
    for (f, a), n in sorted(rel.streaks.items(), key=lambda x: (x[0][1], x[0][0])):
        by_action.setdefault(a, []).append(_f(f, _w("streak"), n))
    for a in sorted(by_action):
        out.append(Record("relevance", a, tuple(by_action[a])))
    s = learner.last_surprise
    if s is not None:
        for e in s.entries:
            fields = [_f("step", s.step), _f("action", _w(s.action)), _f("before", _w(s.before)),
                      _f("after", _w(s.after)), _f("predicted", e.predicted)]
            if e.observed is not None:
                fields.append(_f("observed", e.observed))
            if e.base is not None:
                fields.append(_f("base", *map(_w, e.base)))
            fields += [_f("tier", e.tier), _f("causes", *e.causes), _f("outcome", _w(e.outcome))]
            if s.judged:
                fields.append(_f("judged", _w(s.judged)))
            out.append(Record("surprise", e.rule, tuple(fields)))
    out.extend(model.goals)
    return print_terms(out)


def _edge_fields(parent: str, d: dict[str, Any]) -> list[Field]:
    fields = [_f("parent", _w(parent)), _f("op", _w(d["op"])), _f("step", d["step"])]
    if d.get("scenes"):
        fields.append(_f("scenes", *map(_w, d["scenes"])))
    sur = d.get("surprise")
    if sur:
        fields.append(_f("predicted", sur[0]))
        if sur[1] is not None:
            fields.append(_f("observed", sur[1]))
    for key in ("cause", "px"):
        if d.get(key) is not None:
            fields.append(_f(key, d[key]))
    for key in ("tier", "k"):
        if d.get(key) is not None:
            fields.append(_f(key, d[key]))
    if d.get("surprised"):
        fields.append(_f("surprised", _w(d["surprised"])))
    return fields


# ---------------------------------------------------------------------------
# reading


class _Reader:
    """Field access with located errors."""

    def __init__(self, text: str, source: str | None) -> None:
        self.text, self.source = text, source

    def fail(self, message: str, where: Any = None) -> SblSyntaxError:
        sp = getattr(where, "span", None)
        line, col = (sp.line, sp.column) if sp is not None else (1, 1)
        return SblSyntaxError(diagnostic_at(message, self.text, self.source, line, col))

    def field(self, rec: Record, key: str, required: bool = True) -> Field | None:
        f = rec.get(key)
        if f is None and required:
            raise self.fail(f"'{rec.keyword}' needs a field '{key}'", rec)
        return f

    def one(self, rec: Record, key: str, kind: Any, required: bool = True) -> Any:
        f = self.field(rec, key, required)
        if f is None:
            return None
        if len(f.values) != 1 or not isinstance(f.values[0], kind) or isinstance(f.values[0], bool):
            raise self.fail(f"'{key}' of '{rec.keyword}' needs one {_kind_name(kind)}", f)
        return f.values[0]

    def number(self, rec: Record, key: str, required: bool = True, whole: bool = True) -> Any:
        v = self.one(rec, key, int if whole else (int, float), required)
        if v is not None and v < 0:
            raise self.fail(f"'{key}' of '{rec.keyword}' cannot be negative", rec.get(key))
        return v

    def word(self, rec: Record, key: str, required: bool = True) -> str | None:
        v = self.one(rec, key, Word, required)
        return v.name if v is not None else None

    def text_(self, rec: Record, key: str) -> str:
        return self.one(rec, key, Text).value

    def words(self, rec: Record, key: str, n: int | None = None, required: bool = True) -> tuple[str, ...] | None:
        f = self.field(rec, key, required)
        if f is None:
            return None
        if not all(isinstance(v, Word) for v in f.values) or (n is not None and len(f.values) != n):
            count = f"{n} names" if n is not None else "names"
            raise self.fail(f"'{key}' of '{rec.keyword}' needs {count}", f)
        return tuple(v.name for v in f.values)

    def clause(self, rec: Record, key: str, required: bool = True) -> Any:
        return self.one(rec, key, _CLAUSES, required)

    def yes(self, rec: Record, key: str) -> bool:
        w = self.word(rec, key)
        if w not in ("yes", "no"):
            raise self.fail(f"'{key}' is 'yes' or 'no', not '{w}'", rec.get(key))
        return w == "yes"


def _kind_name(kind: Any) -> str:
    if kind is int:
        return "whole number"
    if kind == (int, float):
        return "number"
    if kind is Word:
        return "name"
    if kind is Text:
        return "quoted text"
    return "clause"


def loads(text: str, source: str | None = None) -> Learner:
    """Rebuild a learner from saved text; located ``SblSyntaxError`` when it is not a saved model."""
    from .learner import Learner, LearnerConfig, SurpriseEntry, SurpriseReport

    doc = parse(text, source)
    rd = _Reader(text, source)
    sts = doc.statements
    if not sts or not (isinstance(sts[0], Record) and sts[0].keyword == "model"):
        raise rd.fail("expected a saved model: no 'model' header")
    head = sts[0]
    fmt = rd.number(head, "format")
    if fmt != FORMAT:
        raise rd.fail(f"saved model format {fmt} is not known (this sbl reads format {FORMAT})",
                      head.get("format"))
    records: dict[str, list[Record]] = {k: [] for k in MODEL_RECORDS}
    rules: list[tuple[Rule, str | None, Any]] = []
    scenes: list[Scene] = []
    goals: list[Goal] = []
    for st in sts[1:]:
        if isinstance(st, Record):
            if st.keyword not in records or st.keyword == "model":
                raise rd.fail(f"a saved model has no '{st.keyword}' statements", st)
            records[st.keyword].append(st)
        elif isinstance(st, Rule):
            rules.append((st, None, st))
        elif isinstance(st, Sequence):
            r = rule_shaped_advice(st)
            if r is None:
                raise rd.fail(f"a saved model holds no {st.kind} sequences", st)
            rules.append((Rule(r.name, r.condition, r.action, r.prediction, "advice"), st.weight, st))
        elif isinstance(st, Scene):
            scenes.append(st)
        elif isinstance(st, Goal):
            goals.append(st)
        else:
            raise rd.fail("a saved model holds no world statements", st)

    tol_values: dict[str, float] = {}
    for rec in records["tolerance"]:
        for f in rec.fields:
            if len(f.values) != 1 or not isinstance(f.values[0], (int, float)) or f.values[0] < 0:
                raise rd.fail(f"tolerance {f.key} needs one number of at least 0", f)
            tol_values[f.key] = f.values[0]
    # checked here, located, before LearnerConfig's own checks (which raise ValueError)
    fail_limit = rd.number(head, "fail_limit")
    if fail_limit < 1:
        raise rd.fail("fail_limit must be at least 1", head.get("fail_limit"))
    max_causes = rd.number(head, "max_causes", required=False)
    if max_causes is not None and max_causes < 1:
        raise rd.fail("max_causes must be at least 1", head.get("max_causes"))
    cfg = LearnerConfig(
        tolerances=tol_values,
        default_tolerance=rd.number(head, "default_tolerance", whole=False),
        fail_limit=fail_limit,
        revise_advice=rd.yes(head, "revise_advice"),
        create_when_general=rd.yes(head, "create_when_general"),
        max_causes=max_causes,
    )
    learner = Learner(cfg)
    learner.step = rd.number(head, "step")
    model = learner.model
    model.tol = Tolerances(tol_values, cfg.default_tolerance)

    for rec in records["action"]:
        prefix = rd.word(rec, "prefix")
        if rec.name is None:
            raise rd.fail("'action' needs the action's name: action NAME: prefix P, last N", rec)
        model.prefixes[rec.name] = prefix
        model.counters[rec.name] = rd.number(rec, "last")
    rel = model.relevance
    for rec in records["features"]:
        rel.seen.update(rd.words(rec, "seen") or ())
        rel.changed.update(rd.words(rec, "changed") or ())
    rel.rebuild()
    for sc in scenes:
        model.scenes[sc.name] = sc

    def scene_names(rec: Record, key: str, n: int, required: bool = False) -> tuple[str, ...] | None:
        names = rd.words(rec, key, n, required)
        if names:
            for nm in names:
                if nm not in model.scenes:
                    raise rd.fail(f"'{rec.keyword} {rec.name}' refers to an unknown scene '{nm}'",
                                  rec.get(key))
        return names

    infos: dict[str, Record] = {}
    for rec in records["info"]:
        if rec.name is None:
            raise rd.fail("'info' needs the rule's name", rec)
        infos[rec.name] = rec
    pairs: dict[str, Record] = {}
    for rec in records["pair"]:
        if rec.name is None:
            raise rd.fail("'pair' needs its first rule's name", rec)
        pairs[rec.name] = rec
    partner: dict[str, Record] = {}
    for rec in records["pair"]:
        partner[rd.word(rec, "sibling")] = rec
        partner[rec.name] = rec

    fates: dict[str, dict[str, Any]] = {}
    for rule, weight, term in rules:
        info = infos.get(rule.name)
        if info is None:
            raise rd.fail(f"rule {rule.name} has no 'info' statement", term)
        prec = partner.get(rule.name)
        if prec is not None:
            stem = rd.clause(prec, "stem")
        else:
            stem = rule.condition
        try:
            phi = split_condition(rule.condition, stem) if prec is not None else None
        except ModelError:
            raise rd.fail(f"the condition of {rule.name} does not start with its pair's stem", term) from None
        p0 = rd.clause(prec, "p0") if prec is not None else rule.prediction
        rs = RuleState(rule, stem=stem, phi=phi, p0=p0, feature=rd.word(info, "feature"),
                       base=scene_names(info, "base", 2), born=rd.number(info, "born"),
                       origin=rd.word(info, "origin"), weight=weight)
        rs.surprise = scene_names(info, "surprise", 2)
        rs.fired = rd.number(info, "fired", required=False) or 0
        rs.failed = rd.number(info, "failed", required=False) or 0
        if rule.name in model:
            raise rd.fail(f"rule {rule.name} is given twice", term)
        extra: dict[str, Any] = {}
        why = info.get("why")
        if why is not None:
            extra["reason"] = rd.text_(info, "why")
        model.insert(rs, extra)
        fate = _read_fate(rd, info)
        if fate:
            model.lineage.nodes[rule.name]["fate"] = fate
            fates[rule.name] = fate
    for name, rec in infos.items():
        if name not in model:
            raise rd.fail(f"'info' names an unknown rule '{name}'", rec)

    for name, rec in pairs.items():
        second = rd.word(rec, "sibling")
        for n in (name, second):
            if n not in model:
                raise rd.fail(f"'pair' names an unknown rule '{n}'", rec)
        abstract = rd.word(rec, "abstract", required=False)
        if abstract is not None and abstract not in model:
            raise rd.fail(f"'pair' names an unknown abstract rule '{abstract}'", rec.get("abstract"))
        last = rd.word(rec, "last_failed", required=False)
        if last is not None and last not in (name, second):
            raise rd.fail(f"last_failed must name {name} or {second}", rec.get("last_failed"))
        pair = Pair(name, second, rd.clause(rec, "stem"), rd.clause(rec, "p0"),
                    rd.clause(rec, "cause"), rd.clause(rec, "px"), abstract, last)
        model.rule(name).pair = pair
        model.rule(second).pair = pair

    for rec in records["purged"]:
        if rec.name is None or model.taken(rec.name):
            raise rd.fail("'purged' needs the name of a rule not otherwise in the model", rec)
        rule = Rule(rec.name, rd.clause(rec, "condition"), rd.word(rec, "action"),
                    rd.clause(rec, "prediction"), rd.word(rec, "was"))
        node = {"rule": rule, "status": "purged", "born": rd.number(rec, "born"),
                "origin": rd.word(rec, "origin"), "scenes": scene_names(rec, "base", 2),
                "purged": {"step": rd.number(rec, "step"), "reason": rd.text_(rec, "reason"),
                           "was": rd.word(rec, "was")}}
        if rec.get("why") is not None:
            node["reason"] = rd.text_(rec, "why")
        fate = _read_fate(rd, rec)
        if fate:
            node["fate"] = fate
        model.lineage.add_node(rec.name, **node)

    for rec in records["lineage"]:
        parent = rd.word(rec, "parent")
        for n in (parent, rec.name):
            if n is None or n not in model.lineage:
                raise rd.fail(f"a lineage edge names an unknown rule '{n}'", rec)
        data: dict[str, Any] = {"op": rd.word(rec, "op"), "step": rd.number(rec, "step")}
        sc = scene_names(rec, "scenes", 4 if rec.get("scenes") and len(rec.get("scenes").values) == 4 else None)
        if sc:
            data["scenes"] = sc
        pred = rd.clause(rec, "predicted", required=False)
        if pred is not None:
            data["surprise"] = (pred, rd.clause(rec, "observed", required=False))
        for key in ("cause", "px"):
            v = rd.clause(rec, key, required=False)
            if v is not None:
                data[key] = v
        for key in ("tier", "k"):
            v = rd.number(rec, key, required=False)
            if v is not None:
                data[key] = v
        surprised = rd.word(rec, "surprised", required=False)
        if surprised:
            data["surprised"] = surprised
        model.link(parent, rec.name, **data)
    for name in sorted((n for n, d in model.lineage.nodes(data="status") if d == "purged"),
                       key=lambda n: model.lineage.nodes[n]["purged"]["step"]):
        model.note_purged(name)  # the oldest beyond the cap go, as when they were purged

    for rec in records["relevance"]:
        if rec.name is None:
            raise rd.fail("'relevance' needs the action's name", rec)
        for f in rec.fields:
            vals = f.values
            if len(vals) == 2 and vals[0] == Word("streak") and isinstance(vals[1], int):
                rel.streaks[(f.key, rec.name)] = vals[1]
            elif (len(vals) == 3 and isinstance(vals[0], Word)
                  and vals[0].name in ("irrelevant", "relevant")
                  and isinstance(vals[1], int) and isinstance(vals[2], Text)):
                rel._flags[(f.key, rec.name)] = Flag(vals[0].name, vals[1], vals[2].value)
            else:
                raise rd.fail("expected 'FEATURE irrelevant STEP \"reason\"', "
                              "'FEATURE relevant STEP \"reason\"' or 'FEATURE streak N'", f)

    entries = []
    head_s: tuple | None = None
    for rec in records["surprise"]:
        if rec.name is None or rec.name not in model.lineage:
            raise rd.fail(f"'surprise' names an unknown rule '{rec.name}'", rec)
        this = (rd.number(rec, "step"), rd.word(rec, "action"),
                scene_names(rec, "before", 1, True)[0], scene_names(rec, "after", 1, True)[0],
                rd.word(rec, "judged", required=False))
        if head_s is not None and this != head_s:
            raise rd.fail("every 'surprise' statement must be about the same cycle", rec)
        head_s = this
        causes = rd.field(rec, "causes").values
        if not all(isinstance(c, Atom) for c in causes):
            raise rd.fail("'causes' lists condition atoms", rec.get("causes"))
        entries.append(SurpriseEntry(rec.name, rd.clause(rec, "predicted"),
                                     rd.clause(rec, "observed", required=False),
                                     scene_names(rec, "base", 2), rd.number(rec, "tier"),
                                     tuple(causes), rd.word(rec, "outcome")))
    if head_s is not None:
        learner.last_surprise = SurpriseReport(head_s[0], head_s[1], head_s[2], head_s[3],
                                               tuple(entries), head_s[4])
    model.goals.extend(goals)
    return learner


def _read_fate(rd: _Reader, rec: Record) -> dict[str, Any] | None:
    f = rec.get("fate")
    if f is None:
        return None
    v = f.values
    if not (len(v) == 4 and isinstance(v[0], Word) and isinstance(v[1], int)
            and isinstance(v[2], Text) and isinstance(v[3], Text)):
        raise rd.fail("'fate' is STATUS STEP \"reason\" \"detail\"", f)
    return {"op": v[0].name, "step": v[1], "reason": v[2].value, "detail": v[3].value}


def state(learner: Learner) -> dict[str, Any]:
    """A structural picture of the whole state, for comparing two learners (save/load equality).

    The engine's scenes that nothing refers to are left out, as a saved model leaves them."""
    m = learner.model
    dropped = set(m.droppable_scenes(learner.surprise_scenes()))
    return {
        "step": learner.step,
        "config": (learner.config.fail_limit, learner.config.revise_advice,
                   learner.config.create_when_general, learner.config.max_causes),
        "tolerances": (m.tol.values, m.tol.default),
        "names": (dict(m.prefixes), dict(m.counters)),
        "rules": [(r.rule, r.stem, r.phi, r.p0, r.feature, r.base, r.surprise, r.weight, r.fired,
                   r.failed, r.born, r.origin, r.sibling, r.abstract) for r in m],
        "pairs": [p.key() for p in m.pairs()],
        "nodes": {n: dict(d) for n, d in m.lineage.nodes(data=True)},
        "edges": {(u, v): {k: x for k, x in d.items() if k != "n"} for u, v, d in m.edges()},
        "edge_order": [(u, v) for u, v, _ in m.edges()],
        "scenes": {n: sc for n, sc in m.scenes.items() if n not in dropped},
        "relevance": m.relevance.key(),
        "goals": list(m.goals),
        "surprise": learner.last_surprise,
    }
