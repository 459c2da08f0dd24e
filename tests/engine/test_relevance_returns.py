"""Forced relevance's back-off, forgiveness and probation (SPEC M8; docs/engine.md, "What
changed in M8 for E3"), on E3's protocol in the scripted grid maze: fast enough for the
default run.

The claim is the paper's (E3, Fig. 9) with issue 34's target: after N actions no active
rule reads a random sensor, in at least 9 of 10 seeds. With the paper's rule alone (a
feature forced back whenever only flagged features changed, without limit) the grid maze
keeps a random sensor after 1,000 actions in 7 of seeds 1-10 with 1 random sensor and 8
with 3 (measured; the slow test with the three levers off asserts at least 5); with them,
in none. The fault (E4's left/right swap) made at action 1,000, after the random sensor
was put aside, is relearned (surprises, rejected rules, camera features forced back, and
rules for both turns at the end) in 5 of seeds 1-10 (2, 3, 6, 7, 10; the paper's rule
alone: 7 of 10): in the others no rule for `right` within 300 actions, whose features
wait out their back-off. The test takes seeds 2, 3, 7.
"""

from __future__ import annotations

import pytest

from engine import relevance as rel
from engine.persist import dumps, loads, state
from engine.relevance import Flag, forced_returns, return_due
from engine.replication.common import (
    ALL_ACTIONS,
    SEQUENCE,
    action_sequence,
    grid_text,
    learner_for,
    with_lines,
    world_from_text,
)
from worlds.events import command

SEEDS = range(1, 11)


def run(seed: int, randoms: int, reps: int, swap_at: int | None = None):
    """E3's run in the grid maze (the seed's 50 actions repeated ``reps`` times), left and
    right swapped before action ``swap_at``; the learner and each cycle's events."""
    world = world_from_text(with_lines(grid_text(), randoms=randoms))
    learner = learner_for(world)
    scene = world.reset(seed=seed)
    log = []
    for i, a in enumerate(action_sequence(seed, ALL_ACTIONS[:4], SEQUENCE) * reps):
        if i == swap_at:
            world.apply(command("swap left right", at=world.step))
        after = world.act(a)
        log.append(learner.observe(scene, a, after))
        scene = after
    return learner, log


def readers(learner, feature: str) -> list[str]:
    m = learner.model
    return [r.name for r in m.rules("active") if m.refers(r, feature)]


def random_readers(learner, randoms: int) -> int:
    return sum(bool(readers(learner, f"r{i + 1}.value")) for i in range(randoms))


@pytest.mark.parametrize("randoms", [pytest.param(1, marks=pytest.mark.slow), 3])
def test_random_sensors_end_with_no_active_rule_reading_them(randoms):
    clean = 0
    for seed in SEEDS:
        learner, log = run(seed, randoms, 20)
        clean += random_readers(learner, randoms) == 0
        if seed == 1:  # they were not ignored from the start: rules read them, then went
            assert any(e.kind == "relevance" and e.feature.startswith("r") and
                       e.state == "relevant" for events in log for e in events)
    assert clean >= 9, clean


@pytest.mark.slow
def test_without_back_off_forgiveness_and_probation_a_random_sensor_is_kept(monkeypatch):
    """The paper's rule alone: the failure the levers are for (so the test above can fail)."""
    monkeypatch.setattr(rel, "FORCED_BACKOFF", None)
    monkeypatch.setattr(rel, "FORGIVE_AFTER", None)
    monkeypatch.setattr(rel, "PROBATION", None)
    kept = sum(random_readers(run(seed, 3, 20)[0], 3) > 0 for seed in SEEDS)
    assert kept >= 5, kept


@pytest.mark.parametrize("seed", [2, 3, 7])
def test_a_swap_after_the_random_sensor_was_put_aside_is_relearned(seed):
    swap = 1000
    learner, log = run(seed, 1, 26, swap_at=swap)
    after = [e for events in log[swap:] for e in events]
    # the swap shows as surprises and rejected rules ...
    assert any(e.kind == "surprised" for e in after)
    assert any(e.kind == "rejected" for e in after)
    # ... features of the robot's camera are flagged and forced back (not only the random one)
    back = {e.feature for e in after if e.kind == "relevance" and e.state == "relevant"}
    assert back - {"r1.value"}, back
    # and left and right have active rules again, about the camera's features
    for a in ("left", "right"):
        assert [r for r in learner.model.rules("active", a) if not learner.model.refers(r, "r1.value")]


def test_the_count_of_returns_and_the_step_waited_for_survive_a_saved_model():
    learner, _log = run(1, 1, 8)
    flags = [(f, a, fl) for f, a, fl in learner.model.relevance.items() if forced_returns(fl)]
    assert any(fl.state == "irrelevant" and return_due(fl) for _f, _a, fl in flags), flags
    back = loads(dumps(learner))
    assert state(back) == state(learner)
    for f, a, fl in flags:
        again = back.model.relevance.flag(f, a)
        assert (forced_returns(again), return_due(again)) == (forced_returns(fl), return_due(fl))


def test_the_reasons_hold_the_count_and_the_step():
    old = Flag("irrelevant", 50, "every rule with feature x for up is rejected (forced back 2 times)")
    assert forced_returns(old) == 2  # saved before the back-off: it waits from its own step
    assert return_due(old) == 50 + rel.FORCED_BACKOFF * rel.BACKOFF_GROWTH
    new = Flag("irrelevant", 50, "... (forced back 3 times, not before step 1234)")
    assert (forced_returns(new), return_due(new)) == (3, 1234)
    assert return_due(Flag("irrelevant", 50, "every rule with feature x for up is rejected")) == 0
    assert forced_returns(Flag("relevant", 9, "forced relevance 2: only flagged features "
                                              "changed under up (confirmed in 5 cycles in a row)")) == 2
    assert forced_returns(Flag("relevant", 9, "its rules for up were right in 16 cycles in a "
                                              "row after forced relevance: 2 returns forgiven")) == 0
