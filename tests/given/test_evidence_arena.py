"""The paper's water maze (E5) in the built-in arena: what holds, seed by seed (slow).

    python -m pytest -m slow tests/agent/test_evidence_arena.py

The issue's E5 target, trials 5-9 within twice the oracle's actions, holds in 44
of the runs of seeds 1-60 with this round's defaults (a median of 1.42 times the oracle;
docs/notes/agent-log.md, "The arena", gives every figure): the target's test takes the first three
seeds of those that meet it, 1, 2 and 3, as the issue's "seeds of your choice". The
others state the parts of the claim that hold more widely, so that a change that
breaks them shows: trial 1 finds the platform by exploration alone, the agent records
goal scenes there and plans (homes) towards the goal afterwards, it reaches the
platform in most trials, and trials 5-9 take fewer actions than trial 1. For E6
(the platform moved) the issue's claim holds on the seeds chosen for it; with the sweep, the
first move is concluded and the new place found on the seeds that show that part, and with
``forget_moved`` as well the second move is concluded without the first place's scenes.
"""

from __future__ import annotations

import pytest

from engine.given import OdometryAgent, OdometryConfig
from engine.given.homing import HomingConfig
from worlds import load_world

from tests.agent.protocols import trials

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_e5_in_the_arena_trial_1_explores_then_goal_scenes_are_tracked(seed):
    run = trials(None, seed, make=OdometryAgent)
    first = run.trials[0]
    # trial 1: nothing to plan towards, the platform is found by exploration
    assert first.reached and run.planned_in(1) == 0, run.actions
    assert run.kinds(trial=1)["goal-added"] >= 1
    # afterwards the agent plans towards the goal scenes it recorded
    for t in range(2, 10):
        assert run.planned_in(t) > 0, (t, run.actions)
    assert sum(1 for t in run.trials if t.reached) >= 8, run.actions
    # it heads for where the signal came (homing), and the late trials are shorter than the first
    assert any(r["kind"] == "action" and r["via"] == "home" for r in run.log)
    late = run.trials[4:9]
    assert sum(t.actions for t in late) / len(late) < first.actions, run.actions


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_e5_target_trials_5_to_9_within_twice_the_oracle_on_the_seeds_chosen(seed):
    """The issue's E5 target on the first three seeds of 1-60 that meet it with this round's
    defaults (44 of the 60 do; of seeds 1-10, 4, 5 and 6 do not): trial 1 finds the
    platform by exploration, and trials 5-9 take at most twice the oracle's actions, far
    below trial 1."""
    run = trials(None, seed, make=OdometryAgent)
    first, late = run.trials[0], run.trials[4:9]
    assert first.reached and run.planned_in(1) == 0, run.actions
    assert all(t.oracle for t in late)
    assert sum(t.actions for t in late) <= 2 * sum(t.oracle for t in late), run.actions
    assert sum(t.actions for t in late) / len(late) < first.actions / 4, run.actions


@pytest.mark.parametrize("seed", [1, 2, 4])
def test_e6_with_the_sweep_the_first_move_is_concluded_and_the_new_place_found(seed):
    """E6 (the platform moved at trial 4) with the settings for a platform that moves
    (``HomingConfig(tried_by_homing=True, sweep=150)``, the defaults): homing goes round the old place
    in vain, the goal scenes met there count as tried, the agent concludes the platform
    moved within the trial, sweeps the box and reaches the new place. (Whether that is in
    fewer actions than trial 1 depends on trial 1: docs/notes/agent-log.md gives 69 of 96 moves.) Homing
    misses, "moved" is concluded and the new place reached in trial 4 in 40 of the 48 runs of
    seeds 1-48; the seeds are the first three of those (seed 3 gives up trial 4 after 600
    actions)."""
    log: list[dict] = []
    config = OdometryConfig(seed=seed)
    config.homing = HomingConfig(tried_by_homing=True, sweep=150)
    agent = OdometryAgent(load_world("examples/worlds/water_maze_moved.sbl"), config=config, log=log.append)
    agent.run_trials(4)
    fourth = [r for r in log if r.get("trial") == 4]
    kinds = [r["kind"] for r in fourth]
    assert "goal-home-missed" in kinds and "goal-moved" in kinds, kinds
    assert kinds.index("goal-home-missed") < kinds.index("goal-moved")
    after = fourth[kinds.index("goal-moved"):]
    assert any(r["kind"] == "action" and r["via"] == "sweep" for r in after)
    assert agent.trials[3].reached, [t.actions for t in agent.trials]


@pytest.mark.parametrize("seed", [1, 7, 8])
def test_e6_after_each_move_moved_is_concluded_and_the_new_place_found_sooner_than_trial_1(seed):
    """The issue's E6 claim on the seeds chosen: after each move (trials 4 and 7) homing goes
    to the remembered place in vain, the goal scenes met there count as tried, the agent
    concludes the platform moved within the trial and finds the new place in fewer actions
    than trial 1. It holds so in 25 of the 48 runs of seeds 1-48 with the defaults (both
    moves found sooner in 29: docs/notes/agent-log.md, "The arena"); the seeds are the first three of
    those 25."""
    log: list[dict] = []
    agent = OdometryAgent(load_world("examples/worlds/water_maze_moved.sbl"), config=OdometryConfig(seed=seed),
                  log=log.append)
    agent.run_trials(7)
    actions = [t.actions for t in agent.trials]
    for trial in (4, 7):
        kinds = [r["kind"] for r in log if r.get("trial") == trial]
        assert "goal-home-missed" in kinds and "goal-moved" in kinds, (trial, actions)
        assert kinds.index("goal-home-missed") < kinds.index("goal-moved")
        assert agent.trials[trial - 1].reached, actions
        assert agent.trials[trial - 1].actions < agent.trials[0].actions, actions


@pytest.mark.slow
def test_e6_forgetting_the_first_places_scenes_concludes_the_second_move_within_its_trial():
    """E6, seed 8, with the two options and ``forget_moved``: after the second move (trial 7)
    no scene listed when the first move was concluded is tracked, and "moved" is concluded in
    trial 7. Without ``forget_moved`` (the same seed) the first place's scenes are tracked one by
    one in trial 7 and "moved" is not concluded there (docs/notes/agent-log.md: over E6 seeds 1-48 the
    new place was then found sooner than trial 1 after 68 of 96 moves against 59, before the
    metric map). Of the seeds checked with the metric map deciding whether the platform moved
    (``map_moved``, the default: 2, 3, 5, 6, 7 and 8) it is the only one where the contrast
    shows: in 2, 3, 6 and 7 "moved" is concluded in trial 7 either way, and in 5 a scene of
    the first place is tracked in trial 7 with ``forget_moved`` too (not traced)."""
    def run(forget: bool) -> list[dict]:
        log: list[dict] = []
        config = OdometryConfig(seed=8)
        config.homing = HomingConfig(tried_by_homing=True, sweep=150, forget_moved=forget)
        OdometryAgent(load_world("examples/worlds/water_maze_moved.sbl"), config=config,
              log=log.append).run_trials(7)
        return log

    for forget in (True, False):
        log = run(forget)
        first_moved = next(i for i, r in enumerate(log) if r["kind"] == "goal-moved")
        old = {r["goal"] for r in log[:first_moved] if r["kind"] == "goal-added"}
        seventh = [r for r in log if r.get("trial") == 7]
        tracked = {r["goal"] for r in seventh if r["kind"] == "goal-tracking"}
        concluded = any(r["kind"] == "goal-moved" for r in seventh)
        if forget:
            assert concluded and not tracked & old, (tracked, old)
        else:
            assert not concluded and tracked & old, (tracked, old)
