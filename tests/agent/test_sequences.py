"""Prediction sequences executed in a world (SPEC M13): a surprise as soon as a scene does not match."""

from __future__ import annotations

import sbl_lang
from engine.agent import Agent, AgentConfig
from engine.agent.sequences import run_sequence
from engine.cli.run import load_sequences
from worlds import load_world

WORLD = "examples/worlds/walkthrough.sbl"


def _agent():
    w = load_world(WORLD)
    a = Agent(w, config=AgentConfig(seed=0))
    a.start()
    return w, a


def test_the_example_file_runs_plan_experiment_and_example_in_order():
    w, a = _agent()
    seqs = load_sequences(["examples/sequences/walkthrough.sbl"], w)
    results = [run_sequence(seq, a, scenes) for seq, scenes in seqs]
    assert [(r.kind, r.outcome.split(":")[0], r.surprised_at) for r in results] == [
        ("plan", "completed", None),  # s3b -> s3c -> s4a: white shrank, red grew
        ("experiment", "confirmed", 1),  # s4a -> s4b: white vanished, not shrank
        ("example", "completed", None),  # s4b -> s4c as recorded
    ]
    assert w.describe_state() == "s4c"
    # the learner learned from every step: F1 was created at the first forward, then split
    assert a.learner.step == 4
    assert any(r.name.startswith("F1.") for r in a.learner.model.rules("active"))


def test_a_plan_is_surprised_as_soon_as_a_scene_does_not_match():
    w, a = _agent()
    seq = sbl_lang.loads(
        "plan wrong: (white, %, 0) -> forward -> (white, <) -> forward -> (white, >) -> forward -> (red, >)."
    ).statements[0]
    r = run_sequence(seq, a)
    assert r.surprised_at == 2 and r.steps == 2 and r.outcome == "surprised"
    assert w.describe_state() == "s4a"  # the third action was never taken


def test_a_sequence_that_does_not_start_here_is_not_run():
    _w, a = _agent()
    seq = sbl_lang.loads("plan p: (white, ~, 0) -> forward -> (red, >).").statements[0]
    r = run_sequence(seq, a)
    assert r.surprised_at == 0 and r.steps == 0 and a.learner.step == 0


def test_an_example_with_recorded_scenes_is_surprised_by_a_different_scene():
    _w, a = _agent()
    doc = sbl_lang.loads("scene not_s3c: white(size=100, x=80, y=96), red(size=1400, x=80, y=34).\n"
                         "example e: {white(size=6000, x=80, y=90), red(size=1000, x=80, y=30), "
                         "range(value=150)} -> forward -> not_s3c.")
    r = run_sequence(doc.of(sbl_lang.Sequence)[0], a, doc.scenes)
    assert r.surprised_at == 1
