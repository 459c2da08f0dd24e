"""The fast paths of the cycle agree with the plain meaning of the rules (docs/engine.md).

M1 walks a matching plan per action whose blocks start as the rules' closures
and are compiled into Python code once the plan has been used a few times;
plans, blocks and the learner's memory of the rules that fired are rebuilt
when rules change. Here: every way of matching gives what evaluating each
rule's condition gives, caches follow rule changes and tolerances, and a
learner that compiles at once behaves exactly like one that never does.
"""

from __future__ import annotations

import random
from collections import Counter

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import engine.model as model_module
import sbl_lang
from engine import Learner, LearnerConfig
from engine.compare import Tolerances, change_list, changes, scene_dict
from engine.evaluate import compile_condition, compile_prediction, holds, predicted
from engine.model import Model, Pair, RuleState
from engine.persist import state
from engine.relevance import RelevanceTable
from sbl_lang.terms import And, Atom, Not, Or, Percept, Rule, Scene, conjoin

OBJECTS = ("a", "b", "c")
ATTRS = {"a": ("size", "x"), "b": ("value",), "c": ("size", "y")}
OPS = ("<", "<=", "=", ">=", ">", "x<", "y>", "x=")


def atoms() -> st.SearchStrategy[Atom]:
    value = st.builds(Atom, st.sampled_from(OBJECTS), st.sampled_from(OPS), st.integers(0, 4))
    named = st.builds(lambda o, op, v: Atom(o, op, v, "value"), st.sampled_from(OBJECTS),
                      st.sampled_from(("<", "=", ">")), st.integers(0, 4))
    presence = st.builds(Atom, st.sampled_from(OBJECTS), st.sampled_from(("%", "~")), st.just(0))
    return st.one_of(value, named, presence)


def clauses(depth: int = 3) -> st.SearchStrategy:
    return st.recursive(
        atoms(),
        lambda inner: st.one_of(
            st.builds(Not, inner),
            st.builds(lambda xs: And(tuple(xs)), st.lists(inner, min_size=2, max_size=3)),
            st.builds(lambda xs: Or(tuple(xs)), st.lists(inner, min_size=2, max_size=3)),
        ),
        max_leaves=6,
    )


@st.composite
def scene_dicts(draw):
    out = {}
    for obj in OBJECTS:
        if draw(st.integers(0, 3)):
            out[obj] = {a: draw(st.integers(0, 4)) for a in ATTRS[obj]}
    return out


@st.composite
def models(draw):
    """A model of one action: families of pairs over a few stems, general and added rules."""
    tol = draw(st.sampled_from([0, 1]))
    m = Model(Tolerances({"size": tol, "x": 0, "y": tol, "value": 0}))
    stems = draw(st.lists(atoms(), min_size=1, max_size=3))
    for n in range(1, draw(st.integers(1, 12)) + 1):
        stem = draw(st.sampled_from(stems))
        kind = draw(st.sampled_from(["pair", "pair", "single", "negated", "added"]))
        p0 = Atom(draw(st.sampled_from(OBJECTS)), draw(st.sampled_from(("<", ">", "="))))
        status = draw(st.sampled_from(["active", "active", "active", "advice", "trace",
                                       "rejected"]))
        if kind == "pair":
            phi = draw(clauses())
            pair = Pair(f"R{n}.1", f"R{n}.2", stem, p0, Atom("a", "%", 0), p0, None)
            for name, ph in ((f"R{n}.1", phi), (f"R{n}.2", Not(phi))):
                rs = RuleState(Rule(name, conjoin(stem, ph), "go", p0, status), stem=stem,
                               phi=ph, p0=p0, feature="a.size", base=None, born=0,
                               origin="split")
                rs.pair = pair
                m.insert(rs)
        elif kind in ("single", "negated"):
            phi = draw(clauses())
            phi = Not(phi) if kind == "negated" else phi
            m.insert(RuleState(Rule(f"R{n}", conjoin(stem, phi), "go", p0, status), stem=stem,
                               phi=phi, p0=p0, feature="a.size", base=None, born=0,
                               origin="refined"))
        else:
            cond = draw(clauses())
            m.insert(RuleState(Rule(f"R{n}", cond, "go", p0, status), stem=cond, phi=None,
                               p0=p0, feature="a.size", base=None, born=0, origin="added"))
    return m


def brute_force(m: Model, sd: dict) -> list[str]:
    return [r.name for r in m.rules(action="go") if r.status in ("active", "advice")
            and compile_condition(r.condition, m.tol)(sd)]


@pytest.fixture
def compile_at(monkeypatch):
    def set_(n: int) -> None:
        monkeypatch.setattr(model_module, "COMPILE_AFTER", n)
    return set_


@settings(max_examples=150)
@given(m=models(), sds=st.lists(scene_dicts(), min_size=1, max_size=4))
def test_interpreted_and_compiled_plans_match_what_the_conditions_say(m, sds):
    want = [brute_force(m, sd) for sd in sds]
    saved = model_module.COMPILE_AFTER
    try:
        model_module.COMPILE_AFTER = 10**9  # closures only
        assert [[r.name for r in m.match("go", sd)] for sd in sds] == want
        model_module.COMPILE_AFTER = 1  # compiled at the next use
        assert [[r.name for r in m.match("go", sd)] for sd in sds] == want
        assert all(b.compiled for b in m._blocks["go"].values())
        assert [[r.name for r in m.match("go", sd)] for sd in sds] == want
    finally:
        model_module.COMPILE_AFTER = saved


def test_deep_clauses_are_called_through_their_closure(compile_at):
    compile_at(1)
    m = Model()
    deep = Atom("b", "<", 3)
    for _ in range(60):  # deeper than the source a block writes out
        deep = Not(And((deep, Atom("b", ">", -1))))
    stem = Atom("a", "%", 0)
    for i, phi in enumerate((deep, Not(deep))):
        m.insert(RuleState(Rule(f"D{i}", conjoin(stem, phi), "go", Atom("a", ">")), stem=stem,
                           phi=phi, p0=Atom("a", ">"), feature="a.value", base=None, born=0,
                           origin="split"))
    for v in range(5):
        sd = {"a": {"value": 1}, "b": {"value": v}}
        assert [r.name for r in m.match("go", sd)] == brute_force(m, sd)


def test_a_plan_follows_added_rejected_and_purged_rules(compile_at):
    compile_at(1)
    L = Learner()
    m = L.model
    sc = Scene(None, (Percept("a", (("value", 1),)), Percept("b", (("value", 2),))))
    for i, op in enumerate(("<", ">", "=", "<=", ">=", "x<")):  # one stem: one block
        L.add(Rule(f"U{i}", Atom("a", "%", 0), "up", Atom("a", op)))
    names = lambda: [r.name for r in L.predict(sc, "up")]
    assert names() == [f"U{i}" for i in range(6)]
    assert all(b.compiled for b in m._blocks["up"].values())
    kept = dict(m._blocks["up"])
    L.add(Rule("V", Atom("b", "=", 2), "up", Atom("b", "=")))
    assert names() == [f"U{i}" for i in range(6)] + ["V"]
    # the unchanged block is kept, compiled; the new rule is evaluated through its closure
    assert all(m._blocks["up"][k] is b for k, b in kept.items())
    m.set_status(m.rule("U2"), "rejected", 1, "test")
    assert names() == ["U0", "U1", "U3", "U4", "U5", "V"]
    m.set_status(m.rule("U2"), "active", 1, "test")  # back, in the order made
    assert names() == [f"U{i}" for i in range(6)] + ["V"]
    m.set_status(m.rule("U4"), "trace", 1, "test")
    m.purge(m.rule("U4"), 1, "test")
    assert names() == ["U0", "U1", "U2", "U3", "U5", "V"]
    assert L.predict(sc, "down") == []


def test_a_plan_follows_the_tolerances(compile_at):
    compile_at(1)
    L = Learner()
    L.add(Rule("U1", Atom("a", "<", 5), "up", Atom("a", ">")))
    sc = Scene(None, (Percept("a", (("value", 4),)),))
    for _ in range(3):
        assert [r.name for r in L.predict(sc, "up")] == ["U1"]
    L.set_tolerances({"size": 0, "x": 0, "y": 0, "value": 2})  # 4 is not below 5 beyond 2
    assert L.predict(sc, "up") == []


def test_predict_gives_a_fresh_list():
    L = Learner()
    L.add(Rule("U1", Atom("a", "%", 0), "up", Atom("a", ">")))
    sc = Scene(None, (Percept("a", (("value", 4),)),))
    L.predict(sc, "up").clear()
    assert [r.name for r in L.predict(sc, "up")] == ["U1"]


def stream(seed: int, n: int) -> list[tuple[Scene, str, Scene]]:
    rng = random.Random(seed)

    def sc() -> Scene:
        return Scene(None, tuple(Percept(o, tuple((a, rng.randint(0, 3)) for a in ATTRS[o]))
                                 for o in OBJECTS if rng.random() < 0.8))

    out = []
    before = sc()
    for _ in range(n):
        after = sc()
        out.append((before, rng.choice(["go", "turn"]), after))
        before = after if rng.random() < 0.7 else sc()
    return out


@pytest.mark.parametrize("seed", range(6))
def test_a_learner_that_compiles_at_once_behaves_like_one_that_never_does(seed, monkeypatch):
    runs = []
    for after in (1, 10**9):
        monkeypatch.setattr(model_module, "COMPILE_AFTER", after)
        L = Learner(LearnerConfig(tolerances={"size": seed % 2, "x": 0, "y": 0, "value": 0},
                                  fail_limit=2 + seed % 2))
        if seed % 3 == 0:
            L.add(Rule("hint", Atom("a", "%", 0), "go", Atom("a", "%")))  # an added rule
        log = []
        for before, action, after_ in stream(seed, 120):
            fired = [r.name for r in L.predict(before, action)]
            events = [e.describe() for e in L.observe(before, action, after_)]
            log.append((fired, events))
        runs.append((log, L.dumps(), state(L)))
        m = L.model  # the indexes agree with the store
        counts = Counter((r.action, r.feature, r.status) for r in m)
        assert all(m.status_count(*k) == n for k, n in counts.items())
        for status, action in {(r.status, r.action) for r in m}:
            assert m.rules(status, action) == [
                x for x in m if (x.status, x.action) == (status, action)]
    assert runs[0][0] == runs[1][0]
    assert runs[0][1] == runs[1][1]
    assert runs[0][2] == runs[1][2]


def test_the_memory_of_the_rules_that_fired_follows_rule_changes():
    L = Learner()
    a1 = Scene(None, (Percept("a", (("value", 1),)),))
    a2 = Scene(None, (Percept("a", (("value", 2),)),))
    L.observe(a1, "up", a2)  # creates U1: (a, %, 0) -> up -> (a, >)
    for _ in range(3):
        assert L.observe(a1, "up", a2) == []
    assert L.model.rule("U1").fired == 3
    # an advice rule joins the rules that fire: the cycle counts it as advice
    L.add(sbl_lang.loads("advice rarely careful: (a, %, 0) -> up -> (a, =).").statements[0])
    events = L.observe(a1, "up", a2)
    assert [e.kind for e in events] == ["surprised"]
    assert L.model.rule("U1").fired == 4 and L.model.rule("careful").failed == 1


def test_an_added_rule_takes_its_first_confirmation_as_base_on_the_fast_path():
    L = Learner()
    L.add(Rule("U1", Atom("a", "%", 0), "up", Atom("a", ">")))
    a1 = Scene("s1", (Percept("a", (("value", 1),)),))
    a2 = Scene("s2", (Percept("a", (("value", 2),)),))
    assert L.observe(a1, "up", a2) == []
    assert L.model.rule("U1").base == ("s1", "s2")
    assert L.model.lineage.nodes["U1"]["scenes"] == ("s1", "s2")


@settings(max_examples=200)
@given(before=scene_dicts(), after=scene_dicts(), tol=st.sampled_from([0, 1]))
def test_change_list_is_changes_and_names_the_objects_that_differ(before, after, tol):
    t = Tolerances({"size": tol, "x": 0, "y": tol, "value": 0})
    differing: list[str] = []
    assert change_list(before, after, t, differing) == [
        (c.obj, c.attr, c.op) for c in changes(before, after, t)]
    assert set(differing) == {o for o, a in after.items() if before.get(o) != a}
    # noting the scene before, then the objects that differ, notes the whole scene after
    full, part = RelevanceTable(), RelevanceTable()
    for table, objects in ((full, None), (part, differing)):
        table.note_scene(before)
        table.note_scene(after, objects)
    assert part.seen == full.seen
    full.note_scene(after)
    assert part.seen == full.seen


@settings(max_examples=200)
@given(c=clauses(), sd=scene_dicts(), tol=st.sampled_from([0, 1, 2.5]))
def test_atoms_written_out_keep_their_meaning(c, sd, tol):
    """The atoms' functions against the definitions of docs/engine.md, written plainly."""
    t = Tolerances({"size": tol, "x": tol, "y": 0, "value": tol})

    def plain(c) -> bool:
        if isinstance(c, Not):
            return not plain(c.arg)
        if isinstance(c, And):
            return all(plain(x) for x in c.args)
        if isinstance(c, Or):
            return any(plain(x) for x in c.args)
        if c.op == "%":
            return c.obj in sd
        if c.op == "~":
            return c.obj not in sd
        p = sd.get(c.obj)
        if p is None:
            return False
        attr = c.attr or c.axis or ("size" if "size" in p else "value")
        x = p.get(attr)
        if x is None:
            return False
        v, d = c.value, t[attr]
        return {"<": x < v - d, "<=": x <= v + d, "=": v - d <= x <= v + d,
                ">=": x >= v - d, ">": x > v + d}[c.base_op]

    assert holds(c, sd, t) is plain(c)


@settings(max_examples=200)
@given(b=scene_dicts(), a=scene_dicts(), tol=st.sampled_from([0, 1]),
       obj=st.sampled_from(OBJECTS), op=st.sampled_from(("<", "<=", "=", ">=", ">", "x<", "y=")),
       neg=st.booleans())
def test_prediction_atoms_keep_their_meaning(b, a, tol, obj, op, neg):
    t = Tolerances({"size": tol, "x": 0, "y": tol, "value": 0})
    atom = Atom(obj, op)
    pb, pa = b.get(obj), a.get(obj)
    want = False
    if pb is not None and pa is not None:
        attr = atom.axis or ("size" if "size" in pb and "size" in pa else "value")
        if attr in pb and attr in pa:
            xb, xa, d = pb[attr], pa[attr], t[attr]
            want = {"<": xa < xb - d, "<=": xa <= xb + d, "=": -d <= xa - xb <= d,
                    ">=": xa >= xb - d, ">": xa > xb + d}[atom.base_op]
    assert predicted(atom, b, a, t) is want
    other = Atom("b", "=")
    clause = And((Not(atom), other)) if neg else Or((atom, Not(other)))
    fn = compile_prediction(clause, t, {})
    x, y = want, predicted(other, b, a, t)
    assert fn(b, a) is ((not x and y) if neg else (x or not y))
    assert scene_dict(Scene(None, ())) == {}


def test_generated_code_holds_no_text_from_the_model(monkeypatch: pytest.MonkeyPatch) -> None:
    """The code the fast paths generate comes from fixed templates: the model's names and
    numbers are bound as values, never written into source, so nothing from a user's file
    can become code (STYLE: nothing loaded from a user's file executes)."""
    import engine.evaluate as evaluate_module

    sources: list[str] = []
    real = compile

    def spy(src, *args, **kwargs):
        sources.append(src)
        return real(src, *args, **kwargs)

    monkeypatch.setattr(evaluate_module, "compile", spy, raising=False)
    monkeypatch.setattr(evaluate_module, "_FACTORIES", {})
    monkeypatch.setattr(evaluate_module, "_CODE", {})
    monkeypatch.setattr(model_module, "COMPILE_AFTER", 1)
    names = ("zq_secret_obj", "zq_other_obj")
    rng = random.Random(5)
    learner = Learner(LearnerConfig(tolerances={"size": 7}))
    for step in range(60):
        before = {o: rng.randint(123450, 123460) for o in names}
        after = {o: v + rng.choice((-30, 0, 30)) for o, v in before.items()}
        mk = lambda d: Scene(None, tuple(Percept(o, (("size", v),)) for o, v in d.items()))
        learner.observe(mk(before), rng.choice(("zq_go", "zq_turn")), mk(after))
        learner.predict(mk(after), "zq_go")
    assert sources, "the fast paths compiled nothing: the test no longer looks at them"
    assert any(src.startswith("def block") for src in sources)  # the matching blocks too
    text = "\n".join(sources)
    for word in (*names, "zq_go", "zq_turn", "12345", "12346"):
        assert word not in text
