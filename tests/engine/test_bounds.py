"""Bounded over a lifetime (issue 37, item 3, D11): scenes nothing refers to are dropped,
purged records are capped at :data:`engine.model.PURGED_KEPT`.

Before: a 50,000-step corridor run kept 10,379 scenes and 7,691 purged records for 78
live rules (a 5.04 MB model).
"""

from __future__ import annotations

import pytest

import engine.model as M
from engine import Learner
from engine.agent import Agent, AgentConfig
from engine.experiments import run
from engine.persist import state
from worlds import load_world

CORRIDOR = "examples/worlds/corridor.sbl"


def _referenced_present(L: Learner) -> None:
    model = L.model
    missing = (model.referenced_scenes() | L.surprise_scenes()) - set(model.scenes)
    assert not missing, f"scenes referred to but dropped: {sorted(missing)[:5]}"


def _corridor(steps: int, seed: int = 1, **settings) -> tuple[Agent, object]:
    world = load_world(CORRIDOR)
    world.reset(seed=seed)
    agent = Agent(world, config=AgentConfig(seed=seed, **settings))
    run(agent, world, steps=steps)
    return agent, world


# with the learned motion the corridor's life differs, and in it a cycle's forced relevance
# purges past the cap a rule its own surprise named: the saved report named a rule the file
# no longer held ("'surprise' names an unknown rule"), so the model did not load back
@pytest.mark.parametrize("motion", [None, True])
def test_scenes_nothing_refers_to_are_dropped_and_purged_records_capped(monkeypatch, motion):
    monkeypatch.setattr(M, "SCENE_SLACK", 16)  # collect often
    monkeypatch.setattr(M, "PURGED_KEPT", 5)
    agent, world = _corridor(1500, motion=motion)
    L = agent.learner
    model = L.model
    assert world.step >= 1500
    _referenced_present(L)
    held = len(model.referenced_scenes() | L.surprise_scenes())
    # collected: at most twice what it kept at the last collection plus the slack (the scenes
    # held now may be fewer than then: rules purged since), far below a scene a step
    assert len(model.scenes) <= model.scenes_due <= 2 * len(model.scenes) + 16
    assert held <= len(model.scenes) and model.scenes_due < world.step // 4
    for status in M.STATUSES:  # the store's counts of each status, by which a status none has
        assert model.rules(status) == [r for r in model if r.rule.status == status]  # is quick
    purged = [n for n, s in model.lineage.nodes(data="status") if s == "purged"]
    assert len(purged) == 5, "the corridor purges more than five rules in 1,500 steps"
    steps = sorted(model.lineage.nodes[n]["purged"]["step"] for n in purged)
    # the saved model holds only what is referred to and the newest purged, and loads back equal
    text = L.dumps()
    assert text.count("\npurged ") == 5
    L2 = Learner.loads(text)
    assert state(L2) == state(L) and L2.dumps() == text
    assert set(L2.model.scenes) <= set(model.scenes)
    assert not L2.model.droppable_scenes(L2.surprise_scenes())
    # a file holding more than the cap (written by an older version) loads with the cap's newest
    monkeypatch.setattr(M, "PURGED_KEPT", 2)
    L3 = Learner.loads(text)
    kept = [n for n, s in L3.model.lineage.nodes(data="status") if s == "purged"]
    assert sorted(L3.model.lineage.nodes[n]["purged"]["step"] for n in kept) == steps[-2:]


def test_a_scene_a_user_named_is_never_dropped():
    from sbl_lang import loads

    L = Learner()
    doc = loads("scene mine: red(size=3).\nscene t7: red(size=4).\nscene t7_2x: red(size=5).")
    for sc in doc.scenes.values():
        L.model.store_scene(sc, sc.name)
    L.model.collect_scenes()
    assert sorted(L.model.scenes) == ["mine", "t7_2x"]  # t7 is a name the engine gives


@pytest.mark.slow
def test_a_long_corridor_life_stays_bounded():
    """Model size and scenes flat over a long life: the last quarter's model is no bigger
    than 1.2x the second quarter's (the bound the soak benchmark checks on longer runs)."""
    world = load_world(CORRIDOR)
    world.reset(seed=4)
    agent = Agent(world, config=AgentConfig(seed=4))
    agent.start()
    sizes, scenes = [], []
    for _ in range(4):
        run(agent, world, steps=6000)
        sizes.append(len(agent.learner.dumps()))
        scenes.append(len(agent.learner.model.scenes))
    assert sizes[3] <= 1.2 * sizes[1] + 20_000, sizes
    assert scenes[3] <= 2 * scenes[1] + M.SCENE_SLACK, scenes


def test_a_long_run_keeps_its_latest_trials_in_memory_and_every_trial_in_trials_csv(tmp_path, monkeypatch):
    """A run keeps between KEPT_TRIALS and twice as many trial records; trials.csv, streamed
    as each trial ends, and the summary have every trial, as a run that keeps them all."""
    import engine.experiments as X

    def life(out, kept):
        monkeypatch.setattr(X, "KEPT_TRIALS", kept)
        world = load_world(CORRIDOR)
        world.reset(seed=2)
        agent = Agent(world, config=AgentConfig(seed=2))
        res = run(agent, world, steps=600, out=X.prepare_output(out))
        return agent, res, (out / "trials.csv").read_text()

    agent, res, text = life(tmp_path / "kept", 4)
    whole, res_all, text_all = life(tmp_path / "all", 10**9)
    n = len(whole.trials)
    assert n > 20 and 4 <= len(agent.trials) < 8 and agent.trials == whole.trials[-len(agent.trials):]
    assert text == text_all == X.trials_csv(whole.trials)
    assert res.summary["trials"] == res_all.summary["trials"] == n
    assert res.summary["trials reached"] == sum(t.reached for t in whole.trials)
    assert not [p for p in (tmp_path / "kept").iterdir() if p.name.startswith(".")]  # no temporary left


def test_the_compiled_functions_kept_are_bounded_and_letting_them_go_changes_nothing(monkeypatch):
    # the clauses of every rule a long life made, most of them long purged, were compiled and
    # kept for ever, a long life's purged rules' too; past
    # FN_SLACK plus FN_PER_RULE a rule they are let go, and the life is the same, run for run
    kept, _ = _corridor(1500)
    monkeypatch.setattr(M, "FN_SLACK", 8)  # let them go all the time
    monkeypatch.setattr(M, "FN_PER_RULE", 0)
    seen: list[tuple[int, int, int]] = []
    real = M.Model._trim_fns

    def spy(self):
        before = self._fn_count()
        real(self)
        seen.append((before, self._fn_count(), 8))

    monkeypatch.setattr(M.Model, "_trim_fns", spy)
    trimmed, _ = _corridor(1500)
    assert any(after < before for before, after, _ in seen)  # they were let go, often
    assert all(after <= limit for _, after, limit in seen)
    assert trimmed.learner.dumps() == kept.learner.dumps()
    assert [t.actions for t in trimmed.trials] == [t.actions for t in kept.trials]
