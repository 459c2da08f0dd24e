"""The oracle's answers are kept for the process, across worlds (issue 37, item 4): the runs
of a benchmark or a test over many seeds each build a world, and each searched the same
starts and platforms again."""

from __future__ import annotations

import worlds.oracle as O
from worlds import load_world


def test_a_second_world_of_the_same_arena_does_not_search_again(monkeypatch):
    monkeypatch.setattr(O, "_ANSWERS", {})
    searched = []
    real = O.ArenaOracle._search

    def counting(self, pose, platform, actions):
        searched.append(pose)
        return real(self, pose, platform, actions)

    monkeypatch.setattr(O.ArenaOracle, "_search", counting)
    answers = []
    for seed in (1, 2):  # the seed moves nothing of the start or the platform
        w = load_world(None)
        w.reset(seed=seed)
        answers.append(w.oracle())
    assert answers[0] == answers[1] is not None
    assert len(searched) == 1


def test_the_process_keeps_at_most_kept_answers(monkeypatch):
    monkeypatch.setattr(O, "_ANSWERS", {})
    monkeypatch.setattr(O, "KEPT", 2)
    monkeypatch.setattr(O.ArenaOracle, "_search", lambda self, pose, platform, actions: 7)
    o = O.ArenaOracle(load_world(None).spec)
    for x in (10.0, 11.0, 12.0):
        assert o.fewest((x, 10.0, 0.0), None, ("forward",)) == 7
    assert len(O._ANSWERS) == 2
