"""``parse(print(t)) == t`` for generated terms of every kind (issue 2, item 6).

Each property also checks that the canonical text is a fixed point: printing
what was parsed gives the same text again.
"""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from sbl_lang import dumps, loads
from sbl_lang import terms as T
from sbl_lang.printer import format_clause, format_value

from . import strategies as S

EXAMPLES = 200


def _one(text: str) -> T.Statement:
    doc = loads(text)
    assert len(doc) == 1, text
    return doc.statements[0]


def _round_trip(term: T.Statement) -> None:
    text = dumps(term)
    back = _one(text)
    assert back == term, text
    assert dumps(back) == text


# ---- atoms and clauses, in each place they can stand


@settings(max_examples=EXAMPLES)
@given(S.condition_atoms(), S.prediction_atoms())
def test_atoms_round_trip_in_a_rule(cond: T.Atom, pred: T.Atom) -> None:
    rule = _one(f"rule R: {format_clause(cond)} -> a -> {format_clause(pred)}.")
    assert rule.condition == cond
    assert rule.prediction == pred
    assert rule.condition.value is not None and rule.prediction.value is None


@settings(max_examples=EXAMPLES)
@given(S.conditions)
def test_condition_clauses_round_trip(cond: T.Clause) -> None:
    rule = _one(f"rule R: {format_clause(cond)} -> a -> (x, <).")
    assert rule.condition == cond, format_clause(cond)


@settings(max_examples=EXAMPLES)
@given(S.predictions)
def test_prediction_clauses_round_trip(pred: T.Clause) -> None:
    rule = _one(f"rule R: (x, %, 0) -> a -> {format_clause(pred)}.")
    assert rule.prediction == pred, format_clause(pred)


@settings(max_examples=EXAMPLES)
@given(S.record_clauses)
def test_clauses_round_trip_as_record_values(c: T.Clause) -> None:
    rec = _one(f"model: c {dumps(c)}, d 1.")
    assert rec.fields[0].values == (c,)


def test_explicit_attributes_and_every_operator_are_generated() -> None:
    """The strategies reach what the language allows (no property is vacuous)."""
    seen_ops: set[str] = set()
    seen_attr = False

    @settings(max_examples=300)
    @given(st.one_of(S.condition_atoms(), S.prediction_atoms()))
    def collect(a: T.Atom) -> None:
        nonlocal seen_attr
        seen_ops.add(a.op)
        seen_attr = seen_attr or a.attr is not None

    collect()
    assert seen_ops == set(T.OPERATORS)
    assert seen_attr


# ---- statements


@settings(max_examples=EXAMPLES)
@given(S.percepts())
def test_percepts_round_trip(p: T.Percept) -> None:
    scene = _one(f"scene s: {dumps(p)}.")
    assert scene.percepts == (p,)


@settings(max_examples=EXAMPLES)
@given(S.scenes())
def test_scenes_round_trip(scene: T.Scene) -> None:
    _round_trip(scene)


@settings(max_examples=EXAMPLES)
@given(S.rules())
def test_rules_round_trip(rule: T.Rule) -> None:
    _round_trip(rule)


@settings(max_examples=EXAMPLES)
@given(S.rule_shaped_advice())
def test_rule_shaped_advice_round_trips(adv: T.Sequence) -> None:
    _round_trip(adv)
    assert T.rule_shaped_advice(adv) is not None


@settings(max_examples=EXAMPLES)
@given(S.multi_step_advice())
def test_multi_step_advice_round_trips(adv: T.Sequence) -> None:
    _round_trip(adv)


@settings(max_examples=EXAMPLES)
@given(S.sequences())
def test_sequences_round_trip(seq: T.Sequence) -> None:
    _round_trip(seq)


@settings(max_examples=EXAMPLES)
@given(S.goals())
def test_goals_round_trip(goal: T.Goal) -> None:
    _round_trip(goal)


@settings(max_examples=EXAMPLES)
@given(S.events())
def test_events_round_trip(event: T.Event) -> None:
    _round_trip(event)


@settings(max_examples=EXAMPLES)
@given(S.transitions())
def test_transitions_round_trip(tr: T.Transition) -> None:
    _round_trip(tr)


@settings(max_examples=EXAMPLES)
@given(S.records())
def test_records_round_trip(rec: T.Record) -> None:
    _round_trip(rec)


@settings(max_examples=EXAMPLES)
@given(S.texts)
def test_strings_round_trip(text: T.Text) -> None:
    rec = _one(f"world: title {format_value(text)}.")
    assert rec.fields[0].values == (text,)


@settings(max_examples=100)
@given(S.documents)
def test_documents_round_trip(doc: T.Document) -> None:
    text = dumps(doc)
    back = loads(text)
    assert back == doc
    assert dumps(back) == text


# ---- fixed examples: the shapes of SPEC §2, and equalities the spec implies


SPEC_2 = """\
scene s3b: red(size=1000, x=80, y=30), white(size=6000, x=80, y=90), range(value=150).
rule F1: (white, %, 0) -> forward -> (white, <).
rule F1.1.1: (white, %, 0) & (red, <, 2500) -> forward -> (white, <) | !(red, >).
rule F1.1.2: (white, %, 0) & !(red, <, 2500) -> forward -> !(white, <) & (red, >).
rejected rule F5.1.1: (white, %, 0) & (red, <, 900) -> right -> (white, y<) | !(red, >).
abstract rule F3.1.X: (red, %, 0) -> forward -> (white, ~).
advice never cliff: (cliff, %, 0) -> forward -> (destruction, %).
example fig3: s3b -> forward -> s3c.
plan to_red: s3b -> forward -> (red, >) -> forward -> (white, ~).
goal g1: red(size=3000, x=80), white(size=1500) successes 3 failures 1.
"""


def test_the_statements_of_spec_2_are_canonical_already() -> None:
    assert dumps(loads(SPEC_2)) == SPEC_2


def test_spec_2_parses_to_the_terms_it_describes() -> None:
    doc = loads(SPEC_2)
    white_present = T.Atom("white", "%", 0)
    red_small = T.Atom("red", "<", 2500)
    assert doc.rules[2] == T.Rule(
        "F1.1.2",
        T.And((white_present, T.Not(red_small))),
        "forward",
        T.And((T.Not(T.Atom("white", "<")), T.Atom("red", ">"))),
    )
    assert doc.rules[3].status == "rejected" and doc.rules[4].status == "abstract"
    cliff = doc.statements[6]
    assert isinstance(cliff, T.Sequence) and cliff.weight == "never" and cliff.kind == "advice"
    assert T.rule_shaped_advice(cliff) == T.Rule(
        "cliff", T.Atom("cliff", "%", 0), "forward", T.Atom("destruction", "%")
    )
    plan = doc.statements[8]
    assert plan.start == T.SceneRef("s3b")
    assert [s.action for s in plan.steps] == ["forward", "forward"]
    goal = doc.statements[9]
    assert (goal.successes, goal.failures) == (3, 1)


def test_precedence_not_binds_tightest_then_and_then_or() -> None:
    a, b, c = (T.Atom(n, "%", 0) for n in "abc")
    cond = loads("rule R: !(a, %, 0) & (b, %, 0) | (c, %, 0) -> f -> (a, <).").rules[0].condition
    assert cond == T.Or((T.And((T.Not(a), b)), c))
    cond = loads("rule R: (a, %, 0) | (b, %, 0) & !(c, %, 0) -> f -> (a, <).").rules[0].condition
    assert cond == T.Or((a, T.And((b, T.Not(c)))))
    cond = loads("rule R: !((a, %, 0) | (b, %, 0)) -> f -> (a, <).").rules[0].condition
    assert cond == T.Not(T.Or((a, b)))


def test_presence_condition_values_are_normalised_to_zero() -> None:
    rule = loads("rule R: (white, %, 7) & (red, ~) -> f -> (a, <).").rules[0]
    assert rule.condition == T.And((T.Atom("white", "%", 0), T.Atom("red", "~", 0)))


def test_scenes_compare_as_sets_but_keep_their_order() -> None:
    a = loads("scene s: red(size=1), white(size=2).").statements[0]
    b = loads("scene s: white(size=2), red(size=1).").statements[0]
    assert a == b and hash(a) == hash(b)
    assert a.objects == ("red", "white") and b.objects == ("white", "red")
    assert dumps(b) == "scene s: white(size=2), red(size=1)."


def test_attributes_are_printed_in_canonical_order() -> None:
    assert dumps(loads("scene s: red(y=3, zeta=1, x=2, size=1, alpha=0).")) == (
        "scene s: red(size=1, x=2, y=3, alpha=0, zeta=1).\n"
    )


def test_numbers_print_in_their_shortest_exact_form() -> None:
    text = "model: a 2500.0, b 0.1, c -1e-05, d 1e+16, e 007, f -0.0."
    assert dumps(loads(text)) == "model: a 2500, b 0.1, c -1e-05, d 1e+16, e 7, f 0.\n"


def test_spans_do_not_take_part_in_equality() -> None:
    a = loads("rule R: (a, %, 0) -> f -> (a, <).").rules[0]
    b = loads("\n\n   rule   R :(a,%,0)->f->(a,<)   .").rules[0]
    assert a == b and hash(a) == hash(b)
    assert a.span != b.span
    assert (a.span.line, a.span.column) == (1, 1) and (b.span.line, b.span.column) == (3, 4)
