"""Saved models: equal state after reload, identical text, located errors for non-models."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import sbl_lang
from engine import Learner, LearnerConfig
from engine.persist import state
from sbl_lang.errors import SblSyntaxError
from sbl_lang.terms import Sequence

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "paper" / "walkthrough.sbl"


def walkthrough(cfg: LearnerConfig | None = None) -> Learner:
    doc = sbl_lang.load(EXAMPLE)
    L = Learner(cfg)
    for seq in doc.of(Sequence):
        cur = doc.scenes[seq.start.name]
        for st in seq.steps:
            nxt = doc.scenes[st.expect.name]
            L.observe(cur, st.action, nxt)
            cur = nxt
    return L


def test_reload_gives_an_equal_state_and_identical_text(tmp_path):
    L = walkthrough()
    L.add(sbl_lang.loads("advice rarely bump: (red, >, 3000) -> forward -> (red, =).").statements[0])
    L.add(sbl_lang.loads("goal home: red(size=3000, x=80) successes 3 failures 1.").statements[0])
    text = L.dumps()
    path = tmp_path / "m.sbl"
    L.save(path)
    assert path.read_text() == text
    L2 = Learner.load(path)
    assert L2.dumps() == text
    a, b = state(L), state(L2)
    assert a == b
    assert a["surprise"] is not None and a["nodes"]["L1"]["status"] == "purged"
    # the reloaded learner goes on exactly like the original
    s = sbl_lang.load(EXAMPLE).scenes
    assert [e.to_dict() for e in L.observe(s["s5b"], "forward", s["s5c"])] == [
        e.to_dict() for e in L2.observe(s["s5b"], "forward", s["s5c"])]
    assert L.dumps() == L2.dumps()


def test_saved_text_is_canonical_language():
    text = walkthrough().dumps()
    assert sbl_lang.dumps(sbl_lang.loads(text)) == text
    lines = text.splitlines()
    assert lines[0].startswith("model: format 1, step 11,")
    assert "tolerance: size 0, x 0, y 0, value 0." in lines
    assert "trace rule F1: (white, %, 0) -> forward -> (white, <)." in lines
    assert ("pair F1.1.1: sibling F1.1.2, stem (white, %, 0), p0 (white, <), cause (red, <, 2500), "
            "px (red, >), abstract F1.1.X, last_failed F1.1.1.") in lines
    assert any(line.startswith("lineage F2.1.1.r1: parent F2.1.1, op refined, step 5, "
                               "scenes s3b s3c s5b s5c") for line in lines)
    assert any(line.startswith("relevance left: white.y relevant 10") for line in lines)


def test_config_and_tolerances_are_saved():
    L = Learner(LearnerConfig(tolerances={"size": 50, "hue": 2}, default_tolerance=1,
                              fail_limit=5, revise_advice=True, create_when_general=False))
    L2 = Learner.loads(L.dumps())
    assert L2.model.tolerances == {"size": 50, "hue": 2} and L2.model.tol.default == 1
    c = L2.config
    assert (c.fail_limit, c.revise_advice, c.create_when_general) == (5, True, False)


@pytest.mark.parametrize("text, where, message", [
    ("rule F1: (a, %, 0) -> f -> (a, <).", (1, 1), "expected a saved model: no 'model' header"),
    (("model: format 2, step 0, fail_limit 3, revise_advice no, create_when_general yes, "
     "default_tolerance 0."), (1, 8), "format 2"),
    (("model: format 1, step 0, fail_limit 3, revise_advice no, create_when_general yes, "
     "default_tolerance 0.\nlineage F9: parent F1, op split, step 1."), (2, 1), "unknown rule"),
    (("model: format 1, step 0, fail_limit 3, revise_advice no, create_when_general yes, "
     "default_tolerance 0.\nrule F1: (a, %, 0) -> f -> (a, <)."), (2, 1), "no 'info'"),
    (("model: format 1, step 0, fail_limit 3, revise_advice no, create_when_general yes, "
     "default_tolerance 0.\nrule F1: (a, %, 0) -> f -> (a, <).\n"
     "info F1: feature a.size, born 1, origin created, base s1 s2."), (3, 50), "unknown scene 's1'"),
    (("model: format 1, step 0, fail_limit 3, revise_advice no, create_when_general yes, "
     "default_tolerance 0.\nwall north: colour red."), (2, 1), "no 'wall' statements"),
    (("model: format 1, step x, fail_limit 3, revise_advice no, create_when_general yes, "
     "default_tolerance 0."), (1, 18), "'step' of 'model' needs one whole number"),
    # issue 37 D4: fail_limit 0 raised LearnerConfig's ValueError before this located check
    (("model: format 1, step 0, fail_limit 0, revise_advice no, create_when_general yes, "
     "default_tolerance 0."), (1, 26), "fail_limit must be at least 1"),
    (("model: format 1, step 0, fail_limit 3, revise_advice no, create_when_general yes, "
     "default_tolerance 0, max_causes 0."), (1, 104), "max_causes must be at least 1"),
    # and a tolerance beyond a float an OverflowError (now the language's own error)
    (("model: format 1, step 0, fail_limit 3, revise_advice no, create_when_general yes, "
     "default_tolerance 0.\ntolerance: size 1" + "0" * 400 + "."), (2, 17), "is too large"),
    (("model: format 1, step 0, fail_limit 3, revise_advice no, create_when_general yes, "
     "default_tolerance 1" + "0" * 400 + "."), (1, 101), "is too large"),
])
def test_not_a_saved_model_is_a_located_error(text, where, message):
    with pytest.raises(SblSyntaxError) as e:
        Learner.loads(text, "m.sbl")
    d = e.value.first
    assert (d.line, d.column) == where and message in d.message and d.source == "m.sbl"
    assert e.value.format_all().startswith(f"m.sbl:{where[0]}:{where[1]}: error:")


def test_same_inputs_give_identical_text_run_after_run(tmp_path):
    """Determinism (M14): separate processes with different hash seeds save the same text."""
    outs = []
    for seed in ("1", "2"):
        out = tmp_path / f"m{seed}.sbl"
        env = dict(os.environ, PYTHONHASHSEED=seed)
        subprocess.run([sys.executable, "-m", "engine", "replay", str(EXAMPLE), "--save", str(out),
                        "-q"], check=True, env=env, cwd=ROOT, capture_output=True)
        outs.append(out.read_text())
    assert outs[0] == outs[1] == walkthrough().dumps()


@pytest.mark.parametrize("values, default", [({"size": 10**400}, 0), ({}, 10**400),
                                             ({"x": float("inf")}, 0), ({}, float("nan"))],
                         ids=["huge size", "huge default", "infinite x", "nan default"])
def test_tolerances_beyond_floats_are_a_value_error(values, default):
    """issue 37 D4: Tolerances built in code with an int beyond a float raised OverflowError."""
    from engine.compare import Tolerances

    with pytest.raises(ValueError, match="a finite number of at least 0"):
        Tolerances(values, default)
