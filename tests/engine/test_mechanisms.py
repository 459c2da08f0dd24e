"""Each mechanism on small scripted cases: M1-M9, naming, advice, goals, the API."""

from __future__ import annotations

import pytest

import sbl_lang
from engine import Learner, LearnerConfig, ModelError
from engine.compare import scene_dict
from engine.forgetting import contradiction
from engine.model import Pair, RuleState
from engine.naming import choose_prefix
from sbl_lang.terms import Atom, Goal, Not, Percept, Rule, Scene, conjoin


def scene(text: str, name: str | None = None) -> Scene:
    """'a(value=1), b(size=3)' -> a scene."""
    sc = sbl_lang.loads(f"scene s: {text}.").statements[0]
    return Scene(name, sc.percepts)


def rule(text: str) -> Rule:
    return sbl_lang.loads(text).rules[0]


def test_predict_changes_nothing_and_lists_firing_rules_in_order():
    L = Learner()
    L.observe(scene("a(value=1), b(value=1)"), "up", scene("a(value=2), b(value=0)"))
    text = L.dumps()
    fired = L.predict(scene("a(value=5), b(value=5)"), "up")
    assert [r.name for r in fired] == ["U1", "U2"]
    assert L.predict(scene("b(value=5)"), "up")[0].name == "U2"
    assert L.predict(scene("a(value=5)"), "down") == []
    assert L.dumps() == text and L.step == 1


def test_creation_for_appearance_and_disappearance():
    L = Learner()
    ev = L.observe(scene("a(value=1)"), "look", scene("b(value=1)"))
    assert [e.describe().split(None, 1)[1] for e in ev] == [
        "LO1: (a, %, 0) -> look -> (a, ~)", "LO2: (b, ~, 0) -> look -> (b, %)"]  # L is left's


def test_value_of_an_object_with_a_size_is_named_explicitly():
    L = Learner()
    L.observe(scene("a(size=3, value=1)"), "go", scene("a(size=3, value=4)"))
    (r,) = L.model.rules()
    assert sbl_lang.dumps(r.rule) == "rule G1: (a, %, 0) -> go -> (a.value, >)."
    assert r.feature == "a.value"


def test_no_rule_is_created_twice_and_no_change_creates_nothing():
    L = Learner()
    s0, s1 = scene("a(value=1)"), scene("a(value=2)")
    assert len(L.observe(s0, "up", s1)) == 1
    # U1 fires and is right, and it is general, so creation runs again: nothing new
    assert L.observe(s0, "up", s1) == []
    assert L.observe(s0, "up", s0)[0].kind == "surprised"


def test_rejected_and_trace_rules_block_recreation():
    L = Learner()
    L.add(rule("rejected rule X1: (a, %, 0) -> up -> (a, >)."))
    assert L.observe(scene("a(value=1)"), "up", scene("a(value=2)")) == []
    ev = L.add(rule("rule X2: (a, %, 0) -> up -> (a, >)."))
    assert ev[0].kind == "duplicate" and ev[0].existing == "X1"
    with pytest.raises(ModelError):
        L.add(rule("rule X1: (b, %, 0) -> up -> (b, >)."))


def test_action_prefixes_follow_the_paper_and_are_unique():
    assert choose_prefix("large_left", {}) == "LL"
    assert choose_prefix("look_left", {}) == "LOLE"  # LL belongs to large_left
    assert choose_prefix("lift", {"left": "L"}) == "LI"
    assert choose_prefix("turn_90", {}) == "T"
    assert choose_prefix("take", {"turn": "T"}) == "TA"
    L = Learner()
    for a in ("forward", "backward", "left", "right", "large_left", "large_right", "jump_up"):
        L.observe(scene("a(value=1)"), a, scene("a(value=2)"))
    assert [r.name for r in L.model.rules()] == ["F1", "B1", "L1", "R1", "LL1", "LR1", "JU1"]


def _split_history(cfg: LearnerConfig | None = None) -> Learner:
    """a grows under up; b (set by another action) tells when a does not."""
    L = Learner(cfg)
    L.observe(scene("a(value=1), b(value=0)", "p0"), "up", scene("a(value=2), b(value=0)", "p1"))
    L.observe(scene("a(value=2), b(value=0)"), "set", scene("a(value=2), b(value=5)"))
    L.observe(scene("a(value=2), b(value=5)", "p2"), "up", scene("a(value=2), b(value=5)", "p3"))
    return L


def test_split_makes_complementary_pairs_with_their_abstract_rule():
    L = _split_history()
    m = L.model
    assert m.rule("U1").status == "trace"
    got = {r.name: sbl_lang.dumps(r.rule) for r in m.rules() if r.name.startswith("U1.")}
    assert got == {
        "U1.1.1": "rule U1.1.1: (a, %, 0) & (b, <, 5) -> up -> (a, >) | !(b, =).",
        "U1.1.2": "rule U1.1.2: (a, %, 0) & !(b, <, 5) -> up -> !(a, >) & (b, =).",
        "U1.1.X": "abstract rule U1.1.X: (a, %, 0) -> up -> (b, =).",
    }
    assert m.rule("U1.1.1").base == ("p0", "p1") and m.rule("U1.1.2").base == ("p2", "p3")
    assert [r.name for r in m.abstract_rules("up")] == ["U1.1.X"]
    # abstract rules never predict
    assert "U1.1.X" not in [r.name for r in L.predict(scene("a(value=1), b(value=9)"), "up")]


def test_refinement_of_a_pair_and_a_cause_already_in_the_condition():
    from engine.analysis import Analysis, Cause
    from engine.cycle import Cycle
    from engine.refinement import refine

    L = _split_history()
    m = L.model
    # U1.1.1 fires (b=3 < 5) and fails; its base p0 differs from the surprised scene in b only
    L.observe(scene("a(value=1), b(value=3)"), "up", scene("a(value=1), b(value=3)"))
    assert [r.name for r in m.rules("active", "up")] == ["U1.1.1.r1", "U1.1.2.r1"]
    assert sbl_lang.dumps(m.rule("U1.1.1.r1").rule) == (
        "rule U1.1.1.r1: (a, %, 0) & (b, <, 5) & (b, <, 3) -> up -> (a, >) | !(b, =).")
    assert sbl_lang.dumps(m.rule("U1.1.2.r1").rule) == (
        "rule U1.1.2.r1: (a, %, 0) & !((b, <, 5) & (b, <, 3)) -> up -> !(a, >) & (b, =).")
    assert m.rule("U1.1.1.r1").pair.last_failed == "U1.1.1.r1"  # inherited failure
    assert m.rule("U1.1.1.r1").abstract == "U1.1.X"
    # a cause already among the atoms of φ is skipped; the others make pairs
    rs = m.rule("U1.1.1.r1")
    s0, s1 = scene("a(value=0), b(value=1)"), scene("a(value=0), b(value=1)")
    cyc = Cycle(m, 9, s0, "up", s1, scene_dict(s0), scene_dict(s1))
    found = Analysis(3, (Cause(Atom("b", "<", 3), "b", "value"), Cause(Atom("b", "<", 1), "b", "value")))
    ev = refine(m, rs, found, cyc, {"scenes": ("p0", "p1", "p0", "p1"), "surprise": (rs.prediction, None)})
    assert [(e.kind, e.children) for e in ev] == [("refined", ("U1.1.1.r1.r2", "U1.1.2.r1.r2"))]


def test_success_resets_the_consecutive_failure_of_a_pair():
    L = _split_history(LearnerConfig(fail_limit=99))
    m = L.model
    no_b_change = scene("a(value=1), b(value=0)"), scene("a(value=2), b(value=0)")
    # U1.1.1 fails with no cause (same as its base), then succeeds, then U1.1.2 fails
    L.observe(scene("a(value=1), b(value=0)"), "up", scene("a(value=1), b(value=0)"))
    assert m.rule("U1.1.1").pair.last_failed == "U1.1.1"
    L.observe(*no_b_change[:1], "up", no_b_change[1])
    assert m.rule("U1.1.1").pair.last_failed is None
    L.observe(scene("a(value=2), b(value=5)"), "up", scene("a(value=3), b(value=5)"))
    assert m.rule("U1.1.2").status != "rejected"
    # and now U1.1.1 fails right after: consecutive failure
    L.observe(scene("a(value=1), b(value=0)"), "up", scene("a(value=1), b(value=0)"))
    assert m.rule("U1.1.1").status == m.rule("U1.1.2").status == "rejected"
    assert m.rule("U1.1.X").status == "rejected"


def test_contradiction_is_detected_on_a_pair_that_describes_nothing():
    L = Learner()
    m = L.model
    stem = Atom("a", "%", 0)
    cx = Atom("b", "<", 5)
    r1 = RuleState(Rule("P.1", conjoin(stem, cx), "up", Atom("a", ">")), stem=stem, phi=cx,
                   p0=Atom("a", ">"), feature="a.value", base=None, born=0, origin="split")
    r2 = RuleState(Rule("P.2", conjoin(stem, Not(cx)), "up", Atom("a", "<")), stem=stem,
                   phi=Not(cx), p0=Atom("a", ">"), feature="a.value", base=None, born=0,
                   origin="split")
    pair = Pair("P.1", "P.2", stem, Atom("a", ">"), cx, Atom("b", "="), None)
    r1.pair = r2.pair = pair
    m.insert(r1), m.insert(r2)
    before = scene_dict(scene("a(value=1), b(value=1)"))
    assert contradiction(m, pair, before, scene_dict(scene("a(value=1), b(value=1)")))
    assert not contradiction(m, pair, before, scene_dict(scene("a(value=2), b(value=1)")))


def test_consecutive_failing_cycles_flag_a_feature_and_reject_its_rules():
    L = Learner(LearnerConfig(fail_limit=2))
    L.observe(scene("a(value=1), c(value=0)"), "up", scene("a(value=2), c(value=1)"))
    # A1: a grows, C1: c grows; now a stays twice with no difference from the base scene
    ev = L.observe(scene("a(value=1), c(value=0)"), "up", scene("a(value=1), c(value=1)"))
    assert not [e for e in ev if e.kind == "relevance"]
    ev = L.observe(scene("a(value=1), c(value=0)"), "up", scene("a(value=1), c(value=1)"))
    rel = [e for e in ev if e.kind == "relevance"]
    assert [(e.feature, e.action, e.state) for e in rel] == [("a.value", "up", "irrelevant")]
    assert L.model.rule("U1").status == "rejected"
    assert not L.model.relevance.is_relevant("a.value", "up")
    assert L.model.relevance.is_relevant("a.value", "down") is True
    # a flagged feature makes no rule any more for that action (c changing keeps it flagged)
    L.observe(scene("a(value=1), c(value=0)"), "up", scene("a(value=5), c(value=1)"))
    assert [r.name for r in L.model.rules("active")] == ["U2"]  # U2 is c's rule
    assert ("a.value", "up", "irrelevant") in [f[:3] for f in L.model.relevance.flags("up")]


def test_a_constant_feature_is_never_a_cause():
    L = Learner()
    L.observe(scene("a(value=1), k(value=7)"), "up", scene("a(value=2), k(value=7)"))
    # the constant k differs between base and surprised scene, but never changed in a transition
    ev = L.observe(scene("a(value=1), k(value=9)"), "up", scene("a(value=1), k(value=9)"))
    assert [e.kind for e in ev] == ["surprised", "unexplained"]
    assert L.last_surprise.entry("U1").causes == ()


def test_advice_predicts_but_is_not_revised_unless_asked():
    text = "advice never cliff: (cliff, %, 0) -> forward -> (crash, %)."
    L = Learner()
    (ev,) = L.add(sbl_lang.loads(text).statements[0])
    assert ev.kind == "added" and L.model.rule("cliff").status == "advice"
    assert L.model.rule("cliff").weight == "never"
    s = scene("cliff(value=1), a(value=1)")
    assert [r.name for r in L.predict(s, "forward")] == ["cliff"]
    ev = L.observe(s, "forward", scene("cliff(value=1), a(value=2)"))
    assert [e.kind for e in ev] == ["surprised", "created"]  # advice does not block creation
    assert L.model.rule("cliff").status == "advice" and L.model.rule("cliff").failed == 1
    assert L.last_surprise.entry("cliff").outcome == "advice"
    assert sbl_lang.dumps(L.model.rule("cliff").statement()) == text
    L2 = Learner(LearnerConfig(revise_advice=True))
    L2.add(sbl_lang.loads(text).statements[0])
    L2.observe(scene("cliff(value=1), a(value=1)"), "forward",
               scene("cliff(value=1), a(value=2), crash"))  # confirmed: its base
    L2.observe(scene("cliff(value=1), a(value=5)"), "forward", scene("cliff(value=1), a(value=5)"))
    assert L2.model.rule("cliff").status == "trace"


def test_goals_judge_surprises_and_are_kept():
    L = Learner()
    L.add(Goal("g", (Percept("a", (("value", 5),)),)))
    L.observe(scene("a(value=1)"), "up", scene("a(value=2)"))
    L.observe(scene("a(value=4)"), "up", scene("a(value=4)"))
    assert L.last_surprise.judged == "bad"
    L.observe(scene("a(value=6)"), "up", scene("a(value=5)"))  # U1.1.2 said unchanged
    assert L.last_surprise.judged == "good"
    L.model.goals[0] = Goal("g", L.model.goals[0].percepts, successes=2)
    assert "goal g: a(value=5) successes 2 failures 0." in Learner.loads(L.dumps()).dumps()


def test_holds_and_predicted_use_the_model_tolerances():
    L = Learner(LearnerConfig(tolerances={"value": 2}))
    c = sbl_lang.loads("rule r: (a, =, 3) -> up -> (a, =).").rules[0]
    assert L.holds(c.condition, scene("a(value=4)"))
    assert L.predicted(c.prediction, scene("a(value=4)"), scene("a(value=5)"))
    L.set_tolerances({"value": 0})
    assert not L.holds(c.condition, scene("a(value=4)"))


def test_rules_query_and_unknown_rule():
    L = _split_history()
    m = L.model
    assert [r.name for r in m.rules(status="active", action="up", feature="a.value")] == [
        "U1.1.1", "U1.1.2"]
    assert m.rules(action="down") == []
    with pytest.raises(KeyError):
        m.rule("nope")
    assert m.scenes["p0"].name == "p0" and m.rule("U1").surprise == ("p2", "p3")


def test_unnamed_scenes_are_named_by_step_and_shared():
    L = Learner()
    s0, s1 = scene("a(value=1)"), scene("a(value=2)")
    L.observe(s0, "up", s1)
    assert L.model.rule("U1").base == ("t0", "t1")
    L.observe(s1, "up", scene("a(value=2)"))  # U1 surprised on t1 -> t2: t1 is shared
    assert L.model.rule("U1").surprise == ("t1", "t2")
    assert sorted(L.model.scenes) == ["t0", "t1", "t2"]
