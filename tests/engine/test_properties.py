"""Property-based tests of the invariants of SPEC §3 (hypothesis, a RuleBasedStateMachine).

Random objects, attributes, presence and values, random actions and transitions;
after every step: complementary conditions under C0 and complementary predictions
for every pair, on the scenes seen and on a fixed pool of other scenes; no rule
both active and rejected; no two active rules equal; the matching index agrees with
a brute-force evaluation; save/load gives an equal model and identical text.
"""

from __future__ import annotations

import itertools

from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, rule

from engine import Learner, LearnerConfig
from engine.compare import scene_dict
from engine.evaluate import compile_condition, compile_prediction
from engine.persist import state
from sbl_lang.terms import Percept, Scene, atoms_of

OBJECTS = {"a": ("size", "x"), "b": ("value",), "c": ("size", "y")}
ACTIONS = ("go", "turn")
VALUES = st.integers(0, 3)


@st.composite
def scenes(draw, objects=OBJECTS, values=VALUES):
    percepts = []
    for obj, attrs in objects.items():
        if draw(st.booleans()) or draw(st.booleans()):  # present 3 times in 4
            percepts.append(Percept(obj, tuple((a, draw(values)) for a in attrs)))
    return Scene(None, tuple(percepts))


def pool() -> list[Scene]:
    """A fixed set of other scenes to check complementarity on."""
    out = []
    for va, vb, vc in itertools.product((0, 2, 3), (0, 1, 3), (1, 3)):
        out.append(Scene(None, (Percept("a", (("size", va), ("x", vb))), Percept("b", (("value", vb),)),
                                Percept("c", (("size", vc), ("y", va))))))
        out.append(Scene(None, (Percept("b", (("value", va),)), Percept("c", (("size", vb), ("y", vc))))))
    return out


POOL = pool()
POOL_DICTS = [scene_dict(s) for s in POOL]


def check_invariants(L: Learner, scene_dicts: list[dict], transitions: list[tuple[dict, dict]]) -> None:
    m = L.model
    tol = m.tol
    for p in m.pairs():
        r1, r2 = m.rule(p.first), m.rule(p.second)
        stem = compile_condition(p.stem, tol)
        c1, c2 = compile_condition(r1.condition, tol), compile_condition(r2.condition, tol)
        for sd in scene_dicts:
            if stem(sd):
                assert c1(sd) != c2(sd), (p.first, p.second, sd)
            else:
                assert not c1(sd) and not c2(sd)
        q1, q2 = compile_prediction(r1.prediction, tol), compile_prediction(r2.prediction, tol)
        for b, a in transitions:
            assert q1(b, a) != q2(b, a), (p.first, p.second, b, a)
    active = [r for r in m.rules("active")]
    content = [(r.condition, r.action, r.prediction) for r in active]
    assert len(set(content)) == len(content), "two equal active rules"
    rejected = {(r.condition, r.action, r.prediction) for r in m.rules("rejected")}
    assert not rejected & set(content), "a rule both active and rejected"
    for r in m:
        assert m.lineage.nodes[r.name]["status"] == r.status
    # the index M1 walks agrees with evaluating every predicting rule
    for sd, action in itertools.product(scene_dicts[-3:], ACTIONS):
        sc = Scene(None, tuple(Percept(o, tuple(v.items())) for o, v in sd.items()))
        got = [r.name for r in L.predict(sc, action)]
        want = [r.name for r in m.rules(action=action) if r.status in ("active", "advice")
                and compile_condition(r.condition, tol)(sd)]
        assert got == want


class LearnerMachine(RuleBasedStateMachine):
    @initialize(tol=st.sampled_from([0, 1]), limit=st.sampled_from([2, 3]))
    def start(self, tol, limit):
        self.L = Learner(LearnerConfig(tolerances={"size": tol, "x": 0, "y": tol, "value": 0},
                                       fail_limit=limit))
        self.seen: list[dict] = []
        self.transitions: list[tuple[dict, dict]] = []

    @rule(before=scenes(), action=st.sampled_from(ACTIONS), after=scenes())
    def observe(self, before, action, after):
        self.L.observe(before, action, after)
        self._remember(before, after)

    @rule(action=st.sampled_from(ACTIONS), after=scenes())
    def observe_chained(self, action, after):
        """The usual case: the scene after one action is the scene before the next."""
        if not self.seen:
            return
        before = Scene(None, tuple(Percept(o, tuple(v.items())) for o, v in self.seen[-1].items()))
        self.L.observe(before, action, after)
        self._remember(before, after)

    def _remember(self, before, after):
        b, a = scene_dict(before), scene_dict(after)
        self.seen += [b, a]
        self.transitions.append((b, a))

    @invariant()
    def complementary_unique_and_indexed(self):
        if hasattr(self, "L"):
            extra = list(zip(POOL_DICTS, POOL_DICTS[1:] + POOL_DICTS[:1]))
            check_invariants(self.L, self.seen[-20:] + POOL_DICTS, self.transitions[-10:] + extra)

    @invariant()
    def save_and_load_give_an_equal_model(self):
        if hasattr(self, "L"):
            text = self.L.dumps()
            L2 = Learner.loads(text)
            assert L2.dumps() == text
            assert state(L2) == state(self.L)


TestLearnerMachine = LearnerMachine.TestCase
TestLearnerMachine.settings = settings(max_examples=30, stateful_step_count=20)


# ---------------------------------------------------------------------------
# relevance properties

KNOWN = {"a": ("size",), "b": ("value",)}


@settings(max_examples=40)
@given(st.lists(st.tuples(scenes(KNOWN), st.sampled_from(ACTIONS), scenes(KNOWN)), min_size=1,
                max_size=30), st.integers(-5, 5))
def test_a_constant_feature_never_enters_a_rule(stream, k):
    L = Learner()
    const = Percept("k", (("value", k),))
    for before, action, after in stream:
        L.observe(Scene(None, before.percepts + (const,)), action,
                  Scene(None, after.percepts + (const,)))
    for r in L.model:
        assert all(a.obj != "k" for a in atoms_of(r.condition) + atoms_of(r.prediction))
    assert not L.model.relevance.is_relevant("k.value", "go")
    assert ("k.value", "*", "constant") in [f[:3] for f in L.model.relevance.flags()]


@settings(max_examples=25)
@given(st.lists(st.integers(0, 9), min_size=200, max_size=200))
def test_a_random_feature_that_keeps_failing_ends_flagged_irrelevant(noise):
    """d counts up under 'up' (a lawful sensor); r reads noise. r ends irrelevant to 'up'."""
    L = Learner()
    d = 0
    for i in range(len(noise) - 1):
        before = Scene(None, (Percept("d", (("value", d),)), Percept("r", (("value", noise[i]),))))
        d = (d + 1) % 50
        after = Scene(None, (Percept("d", (("value", d),)), Percept("r", (("value", noise[i + 1]),))))
        L.observe(before, "up", after)
    assert not L.model.relevance.is_relevant("r.value", "up")
    assert L.model.rules("active", "up", "r.value") == []
    assert L.model.relevance.is_relevant("d.value", "up")


@settings(max_examples=30)
@given(st.sampled_from(["a", "b", "zz"]), st.integers(1, 5), st.integers(1, 3))
def test_forced_relevance_reactivates_a_flagged_feature_and_purges_its_reminders(obj, v, step):
    L = Learner(LearnerConfig(fail_limit=1))
    x = f"{obj}.value"

    def sc(value, other=None):
        o = () if other is None else (Percept("o", (("value", other),)),)
        return Scene(None, (Percept(obj, (("value", value),)),) + o)

    L.observe(sc(v, 0), "up", sc(v + step, 1))          # creates a rule for obj and one for o
    L.observe(sc(v, 0), "up", sc(v, 1))                 # obj's rule fails: flagged at once
    assert not L.model.relevance.is_relevant(x, "up")
    reminders = [r.name for r in L.model.rules(action="up")
                 if r.status in ("trace", "rejected", "abstract") and L.model.refers(r, x)]
    assert reminders
    events = L.observe(sc(v), "up", sc(v + step))  # only the flagged feature changes
    assert [(e.feature, e.state) for e in events if e.kind == "relevance"] == [(x, "relevant")]
    assert sorted(e.rule for e in events if e.kind == "purged") == sorted(reminders)
    assert all(n not in L.model for n in reminders)
    assert L.model.relevance.is_relevant(x, "up")
    created = [e for e in L.observe(sc(v), "up", sc(v + step)) if e.kind == "created"]
    assert [sorted({a.obj for a in atoms_of(e.prediction)}) for e in created] == [[obj]]
