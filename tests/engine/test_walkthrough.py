"""Golden test: the worked example of §4.2.1 (SPEC §4, Figs. 3-6), steps 1 to 5.

Every rule below is written by hand from the paper's text and SPEC §4, using
the templates M2 (creation), M5 (split), M6 (abstraction), M7 (refinement)
and the rules of M8/M9 -- not copied from the program's output. The scenes are
those of ``examples/paper/walkthrough.sbl`` (SPEC §4's table, floor listed
first; s5a, s6a-s6f are ours, see that file).

Cycles: 1 = step 1 (3b->3c); 2, 3 = steps 2, 3 (4a->4b->4c); 4 = the right
turn s5a->5b; 5 = step 4 (5b->5c); 6-9 = step 5 (Fig. 6, with the left turn);
10, 11 = forced relevance and relearning.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import sbl_lang
from engine import Learner
from sbl_lang.terms import Atom, Rule, Sequence

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "paper" / "walkthrough.sbl"


def rules(text: str) -> list[Rule]:
    return list(sbl_lang.loads(text).rules)


def atoms(text: str) -> list[Atom]:
    """'(red, <, 2500) (red, y<, 45)' -> the atoms, in order."""
    doc = sbl_lang.loads(f"info x: a {text}.")
    return list(doc.statements[0].fields[0].values)


def refined_pair(rule: str, sibling: str, k: int, c0: str, phi: str, cx: str, pred: str,
                 sib_pred: str) -> str:
    """M7 by hand: ``C0 & φ & Cx -> a -> ηP`` and ``C0 & !(φ & Cx) -> a -> !ηP``."""
    return (f"rule {rule}.r{k}: {c0} & {phi} & {cx} -> forward -> {pred}.\n"
            f"rule {sibling}.r{k}: {c0} & !({phi} & {cx}) -> forward -> {sib_pred}.\n")


# ---- step 1 (Fig. 3): creation ----------------------------------------------
STEP1 = """
rule F1: (white, %, 0) -> forward -> (white, <).
rule F2: (white, %, 0) -> forward -> (white, y>).
rule F3: (red, %, 0) -> forward -> (red, >).
rule F4: (red, %, 0) -> forward -> (red, y>).
"""

# ---- step 2 (Fig. 4a->4b): F1 and F2 split, as printed in the paper ---------
STEP2_SPLIT = """
rule F1.1.1: (white, %, 0) & (red, <, 2500) -> forward -> (white, <) | !(red, >).
rule F1.1.2: (white, %, 0) & !(red, <, 2500) -> forward -> !(white, <) & (red, >).
abstract rule F1.1.X: (white, %, 0) -> forward -> (red, >).
rule F1.2.1: (white, %, 0) & (red, y<, 45) -> forward -> (white, <) | !(red, y>).
rule F1.2.2: (white, %, 0) & !(red, y<, 45) -> forward -> !(white, <) & (red, y>).
abstract rule F1.2.X: (white, %, 0) -> forward -> (red, y>).
rule F2.1.1: (white, %, 0) & (red, <, 2500) -> forward -> (white, y>) | !(red, >).
rule F2.1.2: (white, %, 0) & !(red, <, 2500) -> forward -> !(white, y>) & (red, >).
abstract rule F2.1.X: (white, %, 0) -> forward -> (red, >).
rule F2.2.1: (white, %, 0) & (red, y<, 45) -> forward -> (white, y>) | !(red, y>).
rule F2.2.2: (white, %, 0) & !(red, y<, 45) -> forward -> !(white, y>) & (red, y>).
abstract rule F2.2.X: (white, %, 0) -> forward -> (red, y>).
"""
# Every rule that predicted at step 2 (F1-F4) was general, so creation runs after the
# analysis (§4.2.1 "safe practice") on 4a->4b: red's growth and descent repeat F3 and F4
# (not created again); the floor's disappearance and the range's rise are new.
STEP2_CREATED = """
rule F5: (white, %, 0) -> forward -> (white, ~).
rule F6: (range, %, 0) -> forward -> (range, >).
"""

# ---- step 3 (Fig. 4b->4c): F3, F4 (and F6, made at step 2) split on (white,%,0) ------
STEP3_SPLIT = """
rule F3.1.1: (red, %, 0) & (white, %, 0) -> forward -> (red, >) | (white, %).
rule F3.1.2: (red, %, 0) & !(white, %, 0) -> forward -> !(red, >) & (white, ~).
abstract rule F3.1.X: (red, %, 0) -> forward -> (white, ~).
rule F4.1.1: (red, %, 0) & (white, %, 0) -> forward -> (red, y>) | (white, %).
rule F4.1.2: (red, %, 0) & !(white, %, 0) -> forward -> !(red, y>) & (white, ~).
abstract rule F4.1.X: (red, %, 0) -> forward -> (white, ~).
rule F6.1.1: (range, %, 0) & (white, %, 0) -> forward -> (range, >) | (white, %).
rule F6.1.2: (range, %, 0) & !(white, %, 0) -> forward -> !(range, >) & (white, ~).
abstract rule F6.1.X: (range, %, 0) -> forward -> (white, ~).
"""

# ---- the right turn s5a -> 5b: the first right ever ------------------------------
RIGHT = """
rule R1: (white, %, 0) -> right -> (white, x>).
rule R2: (red, %, 0) -> right -> (red, x<).
"""

# ---- step 4 (Fig. 5b->5c): the six ordinary causes of 3b vs 5b, in our order -------
SIX = "(white, >, 3000) (white, x<, 85) (white, y<, 100) (red, <, 2000) (red, x>, 60) (red, y<, 40)"
# F2.1.1 and its sibling refined for each cause, as the paper prints them (its slips mended)
STEP4_F2_1 = """
rule F2.1.1.r1: (white, %, 0) & (red, <, 2500) & (white, >, 3000) -> forward -> (white, y>) | !(red, >).
rule F2.1.2.r1: (white, %, 0) & !((red, <, 2500) & (white, >, 3000)) -> forward -> !(white, y>) & (red, >).
rule F2.1.1.r2: (white, %, 0) & (red, <, 2500) & (white, x<, 85) -> forward -> (white, y>) | !(red, >).
rule F2.1.2.r2: (white, %, 0) & !((red, <, 2500) & (white, x<, 85)) -> forward -> !(white, y>) & (red, >).
rule F2.1.1.r3: (white, %, 0) & (red, <, 2500) & (white, y<, 100) -> forward -> (white, y>) | !(red, >).
rule F2.1.2.r3: (white, %, 0) & !((red, <, 2500) & (white, y<, 100)) -> forward -> !(white, y>) & (red, >).
rule F2.1.1.r4: (white, %, 0) & (red, <, 2500) & (red, <, 2000) -> forward -> (white, y>) | !(red, >).
rule F2.1.2.r4: (white, %, 0) & !((red, <, 2500) & (red, <, 2000)) -> forward -> !(white, y>) & (red, >).
rule F2.1.1.r5: (white, %, 0) & (red, <, 2500) & (red, x>, 60) -> forward -> (white, y>) | !(red, >).
rule F2.1.2.r5: (white, %, 0) & !((red, <, 2500) & (red, x>, 60)) -> forward -> !(white, y>) & (red, >).
rule F2.1.1.r6: (white, %, 0) & (red, <, 2500) & (red, y<, 40) -> forward -> (white, y>) | !(red, >).
rule F2.1.2.r6: (white, %, 0) & !((red, <, 2500) & (red, y<, 40)) -> forward -> !(white, y>) & (red, >).
"""
# On 5b the stem (white,%,0) holds and red is 2000 < 2500 and y 40 < 45, so F1.1.1, F1.2.1 and
# F2.2.1 fire too; each predicts no change for red or the floor's shrinking/descent, and red
# grows and descends while the floor vanishes: all three are surprised and refined the same way.
CAUSES = [c.strip() + ")" for c in SIX.split(")") if c.strip()]
STEP4_OTHERS = "".join(
    refined_pair(rule, sib, k, "(white, %, 0)", phi, cx, pred, sib_pred)
    for rule, sib, phi, pred, sib_pred in (
        ("F1.1.1", "F1.1.2", "(red, <, 2500)", "(white, <) | !(red, >)", "!(white, <) & (red, >)"),
        ("F1.2.1", "F1.2.2", "(red, y<, 45)", "(white, <) | !(red, y>)", "!(white, <) & (red, y>)"),
        ("F2.2.1", "F2.2.2", "(red, y<, 45)", "(white, y>) | !(red, y>)",
         "!(white, y>) & (red, y>)"),
    )
    for k, cx in enumerate(CAUSES, 1)
)

# ---- step 5 (Fig. 6, scripted with the left turn) ---------------------------------
LEFT_CREATED = "rule L1: (white, %, 0) -> left -> (white, y<)."
LEFT_SPLIT = """
rule L1.1.1: (white, %, 0) & (red, <, 2400) -> left -> (white, y<) | !(red, =).
rule L1.1.2: (white, %, 0) & !(red, <, 2400) -> left -> !(white, y<) & (red, =).
abstract rule L1.1.X: (white, %, 0) -> left -> (red, =).
"""
LEFT_RELEARNED = "rule L2: (white, %, 0) -> left -> (white, y<)."


@pytest.fixture(scope="module")
def run():
    """Replay the example cycle by cycle; keep each cycle's events and surprise report."""
    doc = sbl_lang.load(EXAMPLE)
    scenes = doc.scenes
    learner = Learner()
    for rec in doc.records("tolerance"):
        learner.add(rec)
    cycles = [None]
    snapshots = [None]
    for seq in doc.of(Sequence):
        cur = scenes[seq.start.name]
        for st in seq.steps:
            nxt = scenes[st.expect.name]
            events = learner.observe(cur, st.action, nxt)
            cycles.append((events, learner.last_surprise))
            snapshots.append({r.name: (r.rule, r.status) for r in learner.model})
            cur = nxt
    return learner, cycles, snapshots


def kinds(events, kind):
    return [e for e in events if e.kind == kind]


def test_the_example_file_sets_every_difference_significant():
    doc = sbl_lang.load(EXAMPLE)
    (tol,) = doc.records("tolerance")
    assert {f.key: f.values for f in tol.fields} == {a: (0,) for a in ("size", "x", "y", "value")}
    assert len(doc.of(Sequence)) == 9


def test_step1_creates_the_four_rules_of_fig3(run):
    learner, cycles, _snaps = run
    events, surprise = cycles[1]
    assert surprise is None
    made = [Rule(e.rule, e.condition, e.action, e.prediction) for e in kinds(events, "created")]
    assert made == rules(STEP1)  # nothing for x or range: unchanged
    assert [e.kind for e in events] == ["created"] * 4
    for name in ("F1", "F2", "F3", "F4"):
        assert learner.model.rule(name).base == ("s3b", "s3c")


def test_step2_causes_are_exactly_red_size_and_y(run):
    _, cycles, _ = run
    events, surprise = cycles[2]
    assert [e.rule for e in kinds(events, "surprised")] == ["F1", "F2"]
    assert surprise.before == "s4a" and surprise.after == "s4b"
    for name in ("F1", "F2"):
        entry = surprise.entry(name)
        assert entry.tier == 2
        assert set(entry.causes) == set(atoms("(red, <, 2500) (red, y<, 45)"))
        assert entry.outcome == "split"


def test_step2_splits_f1_and_f2_as_the_paper_prints(run):
    learner, cycles, snaps = run
    events, _ = cycles[2]
    splits = [(e.rule, e.children, e.cause, e.px) for e in kinds(events, "split")]
    a = atoms("(red, <, 2500) (red, y<, 45) (red, >) (red, y>)")
    assert splits == [
        ("F1", ("F1.1.1", "F1.1.2"), a[0], a[2]),
        ("F1", ("F1.2.1", "F1.2.2"), a[1], a[3]),
        ("F2", ("F2.1.1", "F2.1.2"), a[0], a[2]),
        ("F2", ("F2.2.1", "F2.2.2"), a[1], a[3]),
    ]
    for r in rules(STEP2_SPLIT) + rules(STEP2_CREATED):
        assert snaps[2][r.name] == (r, r.status)
    assert snaps[2]["F1"][1] == snaps[2]["F2"][1] == "trace"
    assert snaps[2]["F3"][1] == snaps[2]["F4"][1] == "active"  # red grew and descended
    created = [e.rule for e in kinds(events, "created")]
    assert created == ["F5", "F6"]
    assert all(e.reason == "all general" for e in kinds(events, "created"))
    # the first rule of a pair keeps the split rule's base, the second takes the surprised scenes
    m = learner.model
    assert m.rule("F1.1.1").base == ("s3b", "s3c") and m.rule("F1.1.2").base == ("s4a", "s4b")
    assert m.rule("F1.1.1").sibling == "F1.1.2" and m.rule("F1.1.1").abstract == "F1.1.X"
    assert [a.name for a in m.abstract_rules("forward")][:4] == ["F1.1.X", "F1.2.X", "F2.1.X", "F2.2.X"]


def test_step3_cause_is_exactly_the_floor_presence(run):
    _, cycles, snaps = run
    events, surprise = cycles[3]
    assert [e.rule for e in kinds(events, "surprised")] == ["F3", "F4", "F6"]
    for name in ("F3", "F4", "F6"):
        entry = surprise.entry(name)
        assert entry.tier == 1
        assert list(entry.causes) == atoms("(white, %, 0)")
    for r in rules(STEP3_SPLIT):
        assert snaps[3][r.name] == (r, r.status)
    # 4b -> 4c changes nothing, so the "all general" creation finds nothing to create
    assert kinds(events, "created") == []
    assert sorted(n for n, (_, s) in snaps[3].items() if s == "trace") == [
        "F1", "F2", "F3", "F4", "F6"]


def test_the_right_turn_creates_r1_r2(run):
    _, cycles, _snaps = run
    events, _ = cycles[4]
    made = [Rule(e.rule, e.condition, e.action, e.prediction) for e in kinds(events, "created")]
    assert made == rules(RIGHT)


def test_step4_f2_1_1_fires_and_is_refined_into_six_pairs(run):
    learner, cycles, snaps = run
    events, surprise = cycles[5]
    assert [e.rule for e in kinds(events, "surprised")] == ["F1.1.1", "F1.2.1", "F2.1.1", "F2.2.1"]
    six = atoms(SIX)
    for name in ("F1.1.1", "F1.2.1", "F2.1.1", "F2.2.1"):
        entry = surprise.entry(name)
        assert entry.tier == 3 and list(entry.causes) == six and entry.outcome == "refined"
    f2 = surprise.entry("F2.1.1")
    assert f2.predicted == sbl_lang.loads("rule x: (a, %, 0) -> f -> (white, y>) | !(red, >).").rules[0].prediction
    expected = rules(STEP4_F2_1) + rules(STEP4_OTHERS)
    assert len(expected) == 48
    for r in expected:
        assert snaps[5][r.name] == (r, "active")
    new = [n for n in snaps[5] if n not in snaps[4]]
    assert sorted(new) == sorted(r.name for r in expected)
    for old in ("F1.1.1", "F1.1.2", "F1.2.1", "F1.2.2", "F2.1.1", "F2.1.2", "F2.2.1", "F2.2.2"):
        assert snaps[5][old][1] == "trace"
    # refined rules keep the base scenes of the rules they replace
    m = learner.model
    assert m.rule("F2.1.1.r1").base == ("s3b", "s3c") and m.rule("F2.1.2.r1").base == ("s4a", "s4b")
    assert m.rule("F2.1.1.r3").sibling == "F2.1.2.r3"
    # F1.1.1 was specialised, so no "all general" creation
    assert kinds(events, "created") == []
    # every other forward rule that fired (F3.1.1, F4.1.1, F5, F6.1.1) was right
    assert all(snaps[5][n][1] == "active" for n in ("F3.1.1", "F4.1.1", "F5", "F6.1.1"))


def test_step5_consecutive_failure_rejects_the_pair_and_its_abstract_rule(run):
    _learner, cycles, snaps = run
    ev6, _ = cycles[6]
    assert [Rule(e.rule, e.condition, e.action, e.prediction) for e in kinds(ev6, "created")] == rules(LEFT_CREATED)
    _ev7, s7 = cycles[7]
    assert list(s7.entry("L1").causes) == atoms("(red, <, 2400)") and s7.entry("L1").tier == 2
    for r in rules(LEFT_SPLIT):
        assert snaps[7][r.name] == (r, r.status)
    # L1.1.1 fails where nothing differs from its base scene: no cause, no change
    ev8, s8 = cycles[8]
    assert [e.kind for e in ev8] == ["surprised", "unexplained"]
    assert s8.entry("L1.1.1").outcome == "unexplained"
    assert {n: s for n, (_, s) in snaps[8].items()} == {n: s for n, (_, s) in snaps[7].items()}
    # the next left turn uses the pair again and its other member fails: both are rejected
    ev9, s9 = cycles[9]
    assert [(e.rule, e.reason) for e in kinds(ev9, "rejected")] == [
        ("L1.1.1", "consecutive failure"), ("L1.1.2", "consecutive failure"),
        ("L1.1.X", "consecutive failure")]
    assert s9.entry("L1.1.2").outcome == "rejected"
    for name in ("L1.1.1", "L1.1.2", "L1.1.X"):
        assert snaps[9][name][1] == "rejected"
    # relevance (§4.5 scenario 2): every left rule about white.y is rejected
    (rel,) = kinds(ev9, "relevance")
    assert (rel.feature, rel.action, rel.state) == ("white.y", "left", "irrelevant")
    assert "rejected" in rel.reason


def test_forced_relevance_purges_the_reminders_and_l2_is_relearned(run):
    learner, cycles, _snaps = run
    ev10, _ = cycles[10]
    (rel,) = kinds(ev10, "relevance")
    assert (rel.feature, rel.action, rel.state) == ("white.y", "left", "relevant")
    assert [(e.rule, e.status) for e in kinds(ev10, "purged")] == [
        ("L1", "trace"), ("L1.1.1", "rejected"), ("L1.1.2", "rejected"), ("L1.1.X", "rejected")]
    assert kinds(ev10, "created") == []  # white.y was still irrelevant during cycle 10
    ev11, _ = cycles[11]
    made = [Rule(e.rule, e.condition, e.action, e.prediction) for e in kinds(ev11, "created")]
    assert made == rules(LEFT_RELEARNED)
    m = learner.model
    assert "L1" not in m and m.lineage.nodes["L1"]["status"] == "purged"
    assert m.relevance.is_relevant("white.y", "left")


def test_final_model_and_lineage(run):
    learner, _, _snaps = run
    m = learner.model
    statuses = {}
    for r in m:
        statuses[r.status] = statuses.get(r.status, 0) + 1
    # active: F5, F3.1.x, F4.1.x, F6.1.x (7), R1, R2, 48 refined, L2; trace: F1-F4, F6 and the
    # 8 refined-away pair members; abstract: F1.1.X ... F6.1.X
    assert statuses == {"active": 58, "trace": 13, "abstract": 7}
    g = m.lineage
    assert g.edges["F2", "F2.1.1"]["op"] == "split" and g.edges["F2", "F2.1.1"]["step"] == 2
    assert g.edges["F2", "F2.1.1"]["cause"] == atoms("(red, <, 2500)")[0]
    assert g.edges["F2", "F2.1.1"]["scenes"] == ("s3b", "s3c", "s4a", "s4b")
    e = g.edges["F2.1.1", "F2.1.1.r2"]
    assert (e["op"], e["step"], e["cause"]) == ("refined", 5, atoms("(white, x<, 85)")[0])
    assert e["surprise"][0] == m.rule("F2.1.1").prediction
    assert g.edges["F2.1.2", "F2.1.2.r2"]["surprised"] == "F2.1.1"
    assert g.edges["F3.1.1", "F3.1.X"]["op"] == "abstracted"
    assert g.nodes["L1.1.1"]["fate"]["reason"] == "consecutive failure"
    # constants are never used: red and the range are always present
    flags = m.relevance.flags()
    assert ("red.exists", "*", "constant") in [f[:3] for f in flags]
    assert ("range.exists", "*", "constant") in [f[:3] for f in flags]
