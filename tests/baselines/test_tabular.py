"""The RL baselines (engine/baselines): seeded, the same trial protocol as the SBL agent."""

from __future__ import annotations

from pathlib import Path

import pytest

from engine.agent import Witness
from engine.baselines import BaselineConfig, DynaQ, QLearning, make_baseline
from sbl_lang.terms import Percept, Scene
from worlds import load_world

ROOT = Path(__file__).resolve().parents[2]
GRID = str(ROOT / "examples" / "worlds" / "grid_maze.sbl")


def _run(kind: str, seed: int, trials: int = 9, **settings) -> list:
    world = load_world(GRID)
    return make_baseline(kind, world, seed=seed, witness=Witness(world), **settings).run_trials(trials)


@pytest.mark.parametrize("kind", ["q-learning", "dyna-q", "random"])
def test_a_seed_gives_the_same_run_and_records_like_the_sbl_agents(kind):
    a, b = _run(kind, 3), _run(kind, 3)
    assert [t.actions for t in a] == [t.actions for t in b]
    assert all(t.oracle is not None and t.start for t in a)  # the witness filled them
    assert [t.trial for t in a] == list(range(1, 10))
    # the protocol: each success is followed by 10 random actions, outside the count
    assert all(t.last_step - t.first_step + 1 == t.actions + (10 if t.reached else 0) for t in a)


def test_the_q_learning_update_is_watkins():
    world = load_world(GRID)
    q = QLearning(world, BaselineConfig(alpha=0.5, gamma=0.9))
    q.start()
    s = Scene(None, (Percept("a", (("value", 1),)),))
    t = Scene(None, (Percept("a", (("value", 2),)),))
    ks, kt = q.key(s), q.key(t)
    q.learn(ks, "left", 1.0, kt, True)  # terminal: no bootstrap
    assert q.q[(ks, "left")] == 0.5
    q.q[(kt, "right")] = 0.8
    q.learn(ks, "right", 0.0, kt, False)
    assert q.q[(ks, "right")] == pytest.approx(0.5 * 0.9 * 0.8)


def test_dyna_q_plans_from_its_model_and_learns_in_fewer_actions_than_q_learning():
    late = lambda rows: sum(t.actions for t in rows[4:9])
    dyna = sum(late(_run("dyna-q", s)) for s in (1, 2, 3))
    plain = sum(late(_run("q-learning", s)) for s in (1, 2, 3))
    rnd = sum(late(_run("random", s)) for s in (1, 2, 3))
    assert dyna < plain < rnd


def test_the_true_state_is_privileged_and_only_where_a_world_offers_it():
    world = load_world(GRID)
    agent = DynaQ(world, BaselineConfig(state="true"))
    agent.start()
    assert agent.key(agent.scene) == world.state and "privileged" in agent.label
    from tests.gym.test_world import Corridor
    from worlds.gym import box_world

    with pytest.raises(ValueError, match="offers no true state"):
        DynaQ(box_world(Corridor()), BaselineConfig(state="true"))


def test_measured_percepts_are_binned_over_the_declared_span():
    world = load_world(None)  # the arena: 160 x 120 pixels
    q = QLearning(world, BaselineConfig(bins=8))
    a = Scene(None, (Percept("red", (("size", 1100), ("x", 81), ("y", 40))),))
    b = Scene(None, (Percept("red", (("size", 1500), ("x", 85), ("y", 44))),))
    c = Scene(None, (Percept("red", (("size", 1100), ("x", 101), ("y", 40))),))
    assert q.key(a) == q.key(b) != q.key(c)  # 20 pixels wide bins, areas by octaves


def test_bad_settings_are_named():
    with pytest.raises(ValueError, match="alpha is a number from 0 to 1"):
        BaselineConfig(alpha=2.0)
    with pytest.raises(ValueError, match="unknown baseline 'sarsa'"):
        make_baseline("sarsa", load_world(GRID))
