"""Operators, tolerances and scene comparisons (SPEC §1, docs/engine.md)."""

from __future__ import annotations

import pytest

import sbl_lang
from engine.compare import Tolerances, changes, scene_dict
from engine.evaluate import holds, predicted

DOC = sbl_lang.loads("""
scene a: white(size=6000, x=80, y=90), red(size=1000, x=80, y=30), range(value=150).
scene b: white(size=5000, x=80, y=96), red(size=1004, x=80, y=34), range(value=150).
scene gone: red(size=1400, x=70, y=34), range(value=140).
""")
A, B, GONE = (scene_dict(DOC.scenes[n]) for n in ("a", "b", "gone"))
EXACT = Tolerances({"size": 0, "x": 0, "y": 0, "value": 0})
NOISY = Tolerances({"size": 10, "x": 0, "y": 0, "value": 0})


def clause(text: str):
    return sbl_lang.loads(f"rule r: {text} -> act -> (z, %).").rules[0].condition


def pred(text: str):
    return sbl_lang.loads(f"rule r: (z, %, 0) -> act -> {text}.").rules[0].prediction


@pytest.mark.parametrize("text, expected", [
    ("(red, <, 2500)", True), ("(red, <, 1000)", False), ("(red, <=, 1000)", True),
    ("(red, =, 1000)", True), ("(red, >, 999)", True), ("(red, >=, 1001)", False),
    ("(red, y<, 45)", True), ("(red, y<, 30)", False), ("(red, x=, 80)", True),
    ("(range, <, 151)", True), ("(range, =, 150)", True),  # no size: magnitude reads value
    ("(white, %, 0)", True), ("(white, ~, 0)", False), ("(blue, ~, 0)", True),
    ("(blue, <, 10)", False), ("!(blue, <, 10)", True),  # absent object: false, negation true
    ("(white, %, 0) & !(red, <, 1000)", True), ("(blue, %, 0) | (red, y>, 20)", True),
    ("(red.value, <, 5)", False),  # red has no value attribute
])
def test_condition_atoms_on_a_scene(text, expected):
    assert holds(clause(text), A, EXACT) is expected


def test_tolerance_makes_small_differences_equal():
    assert holds(clause("(red, <, 1005)"), A, EXACT)
    assert not holds(clause("(red, <, 1005)"), A, NOISY)  # not below 1005 beyond 10
    assert holds(clause("(red, =, 1005)"), A, NOISY)
    assert not holds(clause("(red, =, 1005)"), A, EXACT)


@pytest.mark.parametrize("text, before, after, expected", [
    ("(white, <)", A, B, True), ("(white, y>)", A, B, True), ("(white, x=)", A, B, True),
    ("(red, >)", A, B, True), ("(range, =)", A, B, True), ("(range, <)", A, GONE, True),
    # disappearance is not a decrease (§4.2.1, Fig. 4)
    ("(white, <)", A, GONE, False), ("(white, ~)", A, GONE, True), ("(white, %)", A, GONE, False),
    ("!(white, <)", A, GONE, True), ("(white, <) | (white, ~)", A, GONE, True),
    ("(red, x<)", A, GONE, True), ("(red, >) & (red, y>)", A, B, True),
])
def test_prediction_atoms_on_a_transition(text, before, after, expected):
    assert predicted(pred(text), before, after, EXACT) is expected


def test_noise_within_tolerance_is_no_change():
    assert predicted(pred("(red, >)"), A, B, EXACT)
    assert not predicted(pred("(red, >)"), A, B, NOISY)
    assert predicted(pred("(red, =)"), A, B, NOISY)


def test_changes_in_engine_order_and_within_tolerance():
    got = [(c.obj, c.attr, c.op) for c in changes(A, GONE, EXACT)]
    assert got == [("white", "exists", "~"), ("red", "size", ">"), ("red", "x", "<"),
                   ("red", "y", ">"), ("range", "value", "<")]
    assert [(c.obj, c.attr) for c in changes(A, B, NOISY)] == [
        ("white", "size"), ("white", "y"), ("red", "y")]


def test_tolerances_reject_nonsense_and_default_unknown_attributes():
    with pytest.raises(ValueError):
        Tolerances({"size": -1})
    t = Tolerances({"size": 3}, default=7)
    assert t["size"] == 3 and t["hue"] == 7
