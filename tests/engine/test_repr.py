"""A rule in the model shows its text (issue 36, item 6), in the simplest form people read."""

from __future__ import annotations

from engine.learner import Learner
from sbl_lang import loads


def test_a_rule_state_repr_is_its_rule_text() -> None:
    learner = Learner()
    doc = loads("rule F1: !(!(white, %, 0)) -> forward -> (white, <).")
    learner.add(doc.statements[0])
    states = list(learner.model.rules())
    assert states, "the rule was not added"
    text = repr(states[0])
    assert text == "<rule F1: (white, %, 0) -> forward -> (white, <).>", text
