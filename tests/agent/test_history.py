"""Places told apart by how they were entered (engine/agent/history.py, ``AgentConfig.history``).

Look-alike views send a way planned over places wrong: in MiniGrid's empty rooms 144 poses
give 86 views. The history graph's nodes are entries (the place before, the action, the
place after), so two poses with one view are told apart by how the agent came to them; where
an entry has no record of an action, its place's record stands in (back-off).
"""

from __future__ import annotations

import statistics
from pathlib import Path

import numpy as np
import pytest

from engine.agent import Agent, AgentConfig
from engine.agent.history import HistoryGraph

ROOT = Path(__file__).resolve().parents[2]


def _walk(h: HistoryGraph, start: int, steps: list[tuple[str, int]], signal_last: bool = True) -> int:
    """Record a way from a trial's start place: (action, place after) per step; the goal
    signal on the last step."""
    node = h.node(None, None, start)
    before = start
    for i, (action, place) in enumerate(steps):
        nxt = h.node(before, action, place)
        h.record(node, action, nxt, signal_last and i == len(steps) - 1)
        node, before = nxt, place
    return node


def test_one_place_entered_two_ways_is_two_nodes_with_their_own_ways():
    h = HistoryGraph()
    # place 2 looks the same entered from place 0 by "a" and from place 1 by "b" (two poses,
    # one view); from the first pose "x" brings the signal and "y" does not, from the second
    # the other way round
    _walk(h, 0, [("a", 2), ("x", 9)])
    _walk(h, 1, [("b", 2), ("y", 9)])
    via_a, via_b = h.node(0, "a", 2), h.node(1, "b", 2)
    h.record(via_a, "y", h.node(2, "y", 8), False)
    h.record(via_b, "x", h.node(2, "x", 8), False)
    assert via_a != via_b
    assert h.best_action(via_a, ["x", "y"]) == ("x", 1.0)
    assert h.best_action(via_b, ["x", "y"]) == ("y", 1.0)
    # the start of a trial is an entry of its own
    assert h.entry(h.node(None, None, 0)) == (None, None, 0)


def test_an_entry_with_no_record_of_an_action_backs_off_to_its_place():
    h = HistoryGraph()
    _walk(h, 0, [("a", 2), ("x", 9)])
    new = h.node(5, "c", 2)  # place 2, entered a third way, never acted from
    assert h.best_action(new, ["x", "y"]) == ("x", 1.0)
    # once this entry's own "x" is known to bring nothing, the place's record no longer speaks
    h.record(new, "x", h.node(2, "x", 7), False)
    assert h.best_action(new, ["x"]) is None


def test_a_rare_outcome_believed_is_tried_and_then_corrected():
    # "likely" costs: the way the costs were computed is the way chosen, so the agent takes
    # the action whose rare outcome made it look cheap, and its record then corrects it (an
    # expectation over the outcomes instead chose another action and went round for ever)
    h = HistoryGraph()
    _walk(h, 3, [("g", 9)])
    near = h.node(None, None, 3)
    assert h.best_action(near, ["g"]) == ("g", 1.0)
    n = h.node(0, "a", 1)
    usual = h.node(1, "l", 4)
    for q in (near, usual, usual, usual):  # the latest four outcomes of "l" from n
        h.record(n, "l", q, False)
    assert h.costs()[n] == pytest.approx(1.0 + (1.0 + np.log(4)))  # via the rare outcome
    assert h.best_action(n, ["l"])[0] == "l"
    h.record(n, "l", usual, False)  # taken: the usual outcome again, the rare one forgotten
    assert n not in h.costs()
    assert h.best_action(n, ["l"]) is None


def test_a_way_that_stops_bringing_the_signal_is_not_believed():
    h = HistoryGraph()
    end = _walk(h, 0, [("a", 1), ("x", 9)])
    at = h.node(0, "a", 1)
    assert h.expects_signal(at, "x") and h.knows_signal
    h.record(at, "x", end, False)  # the goal moved (or this was a look-alike)
    assert not h.expects_signal(at, "x") and not h.knows_signal
    assert h.best_action(at, ["x"]) is None
    h.record(at, "x", end, True)  # it brings it again
    assert h.expects_signal(at, "x")


def test_optimism_values_an_action_never_taken_from_a_place():
    h = HistoryGraph(optimism=6.0)
    _walk(h, 0, [("a", 1), ("x", 9)])
    at = h.node(0, "a", 1)
    assert h.best_action(at, ["x", "z"]) == ("x", 1.0)  # the known way is cheaper
    far = h.node(None, None, 5)
    h.record(far, "x", h.node(5, "x", 6), False)
    assert h.best_action(far, ["x", "z"]) == ("z", 7.0)  # nothing known leads on: try "z"


def test_a_place_founded_near_a_known_one_takes_its_record_where_it_has_none():
    # the arena's noise founds a new place for a view a little off a known one (place 4
    # here, 0.2 from place 1, 0.5 from place 3): where neither the entry nor the place has a
    # record of an action, the nearest similar place's within ``similar_radius`` stands in
    near = {4: ((1, 0.2), (3, 0.5))}
    h = HistoryGraph(similar=lambda p: near.get(p, ()), similar_radius=0.36)
    _walk(h, 0, [("a", 1), ("x", 9)])
    _walk(h, 2, [("b", 3), ("y", 9)])
    new = h.node(7, "c", 4)
    assert h.best_action(new, ["x", "y"]) == ("x", 1.0)  # place 1's record, not place 3's
    assert h.expects_signal(new, "x") and not h.expects_signal(new, "y")
    # place 4's own record, once it has one, speaks for it (and place 1's no more)
    h.record(new, "x", h.node(4, "x", 8), False)
    assert h.best_action(new, ["x"]) is None
    other = h.node(5, "d", 4)
    assert not h.expects_signal(other, "x")
    # beyond the radius a similar place says nothing
    far = HistoryGraph(similar=lambda p: near.get(p, ()), similar_radius=0.1)
    _walk(far, 0, [("a", 1), ("x", 9)])
    assert far.best_action(far.node(7, "c", 4), ["x", "y"]) is None


def test_an_action_taken_from_a_near_place_is_not_untried():
    # optimism (R-max) values an action never taken from a place; a place founded near a
    # known one (within ``untried_radius``) counts that place's actions as tried, so that
    # noise does not make every view new again
    near = {5: ((1, 0.3),)}
    for radius, untried in ((0.0, True), (0.36, False), (0.2, True)):
        h = HistoryGraph(optimism=6.0, similar=lambda p: near.get(p, ()), untried_radius=radius)
        _walk(h, 0, [("a", 1), ("x", 9)])
        at = h.node(0, "a", 1)
        for a in ("a", "z"):  # place 1 has tried every action known: "a", "x" and "z"
            h.record(at, a, h.node(1, a, 6), False)
        fresh = h.node(None, None, 5)
        assert h._optimistic(fresh) is untried, radius
        assert (fresh in h.costs()) is untried, radius


def test_forgotten_places_take_their_entries_with_them():
    h = HistoryGraph()
    _walk(h, 0, [("a", 1), ("x", 2)])
    _walk(h, 3, [("b", 1), ("y", 2)])
    new_of = np.array([-1, 0, 1, 2])  # place 0 forgotten, the others renumbered down
    keep = h.renumber(new_of)
    assert all(h.entry(n)[2] in (0, 1, 2) for n in keep.values())
    assert len(h) == len(keep) == 4  # (None, None, 0) and (0, "a", 1) went with place 0
    at = h.node(2, "b", 0)  # what was (3, "b", 1)
    assert len(h) == 4 and at in keep.values()
    assert list(h.signal[(at, "y")]) == [True]  # its way kept, in the new numbers
    assert h.best_action(at, ["y"]) == ("y", 1.0)
    assert (h.node(1, "a", 1) is not None) and len(h) == 5  # a new entry is made as before


def _late(env: str, seed: int, history: bool) -> float:
    from worlds.gym import minigrid_world

    # random exploration before the first goal (the life as traced): heading for the place
    # graph's edge instead (``explore_frontier``, on in MiniGrid) finds seed 4's goal soon
    # enough that the entries make no difference there (17 a trial without them)
    config = AgentConfig(seed=seed, history=history, explore_frontier=False)
    agent = Agent(minigrid_world(f"MiniGrid-{env}-v0"), config=config)
    return statistics.mean(t.actions for t in agent.run_trials(15)[4:])


def test_minigrid_empty_8x8_is_learned_with_the_entries_and_not_without():
    pytest.importorskip("minigrid", reason="the minigrid extra")
    # seed 4: trials 5-15 took 270 actions on mean without the entries (the oracle 11)
    with_entries, without = _late("Empty-8x8", 4, True), _late("Empty-8x8", 4, False)
    assert with_entries <= 3 * 11, with_entries  # issue 35's target: at most 3x the oracle
    assert without > 100, without  # the entries are what makes the difference here


def test_the_costs_kept_as_records_change_are_those_computed_afresh():
    # the graph keeps what its Dijkstra walks as each record changes (issue 37: time per step
    # bounded); a rebuild from the records must give the same costs, bit for bit
    rng = np.random.default_rng(7)
    near = {p: tuple((int(q), 0.1 * (1 + k)) for k, q in enumerate(rng.choice(p, min(p, 3), replace=False)))
            for p in range(1, 12)}
    def similar_of(p):
        return near.get(p, ())

    for optimism, similar in ((0.0, None), (6.0, None), (6.0, similar_of), (0.0, similar_of)):
        h = HistoryGraph(optimism=optimism, similar=similar, similar_radius=0.25, untried_radius=0.35)
        node = h.node(None, None, 0)
        before = 0
        for step in range(600):
            action = "abc"[int(rng.integers(3))]
            place = int(rng.integers(12))
            nxt = h.node(before, action, place)
            h.record(node, action, nxt, bool(place == 11 and rng.random() < 0.7))
            node, before = nxt, place
            if step % 97 == 0:
                h.forget_signal() if step % 2 else None
            if step % 50 == 0:
                kept = dict(h.costs())
                h._rebuild()
                assert h.costs() == kept


def _records_on_goal(world) -> tuple[int, int]:
    """(records made from a state on the goal, records in all) over one trial and its random
    actions after the goal."""
    agent = Agent(world, config=AgentConfig(seed=1))
    made = []
    real = agent.history.record

    def spy(node, action, to, signal):
        made.append(agent._was_on_goal)
        real(node, action, to, signal)

    agent.history.record = spy
    agent.run_trials(1)
    return sum(made), len(made)


def test_the_actions_after_the_goal_teach_the_ways_back_onto_it_but_an_ended_episode_nothing():
    from worlds import load_world

    # the grid maze: the 10 random actions after the goal turn and step on and off it
    on_goal, total = _records_on_goal(load_world(str(ROOT / "examples" / "worlds" / "grid_maze.sbl")))
    assert 0 < on_goal < total
    pytest.importorskip("minigrid", reason="the minigrid extra")
    from worlds.gym import minigrid_world

    # MiniGrid: the episode ends on the goal and holds still, so nothing is learned there
    on_goal, total = _records_on_goal(minigrid_world("MiniGrid-Empty-6x6-v0"))
    assert on_goal == 0 and total > 0


def test_a_trials_first_step_from_a_start_never_seen_is_recorded_from_the_start_entry():
    # the start scene founds its place only once the first action is remembered; that step
    # was lost, so the next trial from the same start knew nothing of it and its optimism
    # tried another way (grid maze seed 73, trial 5: 15 actions where trial 4 had taken 4)
    from worlds import load_world

    agent = Agent(load_world(str(ROOT / "examples" / "worlds" / "grid_maze.sbl")),
                  config=AgentConfig(seed=73))
    agent.start()
    assert agent._entry is None  # no place yet for the first scene
    first = agent.scene
    rec = agent.cycle()
    start = agent.planner.places.place_of(first, create=False)
    assert start is not None
    node = agent.history.node(None, None, start)  # the trial's start entry
    assert (node, rec.action) in agent.history.edges


def test_a_bounded_graph_forgets_the_entries_met_longest_ago_but_not_the_ways_to_the_signal():
    h = HistoryGraph(capacity=40)
    seen: list[dict] = []
    h.renumbered.append(seen.append)
    end = _walk(h, 0, [("a", 1), ("x", 2)])  # the way to the signal, lived first
    at = h.node(0, "a", 1)
    rng = np.random.default_rng(3)
    here = {"node": h.node(None, None, 5)}  # the walker's node follows a forgetting, as the agent's
    h.renumbered.append(lambda keep: here.update(node=keep.get(here["node"])))
    before = 5
    for _ in range(400):  # a long wander far from it
        action, place = "abc"[int(rng.integers(3))], int(rng.integers(5, 60))
        nxt = h.node(before, action, place)
        assert here["node"] is not None  # the latest entry is never the one met longest ago
        h.record(here["node"], action, nxt, False)
        here["node"], before = nxt, place
    assert len(h) <= 40 and h.forgotten > 0 and seen
    # the entry whose own record brought the signal is kept, renumbered, with its way
    at = h.node(0, "a", 1)
    assert h.expects_signal(at, "x") and h.best_action(at, ["x"]) == ("x", 1.0)
    assert end is not None
    kept = dict(h.costs())
    h._rebuild()
    assert h.costs() == kept


def test_similar_places_back_off_only_where_the_sensors_measure():
    # the back-off is for a world whose noise founds near places (the arena declares its
    # percepts measured); in a symbolic world a view a little off another is another view
    from engine.experiments import run
    from worlds import load_world

    arena = load_world(None)
    agent = Agent(arena, config=AgentConfig(seed=1))
    run(agent, arena, steps=60)
    assert agent.history.similar is not None
    assert any(agent.planner.places.similar)
    radius = agent.config.history_similar * agent.config.plan.place_radius
    assert all(d <= radius for near in agent.planner.places.similar for _, d in near)
    grid = load_world(str(ROOT / "examples" / "worlds" / "grid_maze.sbl"))
    assert Agent(grid, config=AgentConfig(seed=1)).history.similar is None
    off = Agent(load_world(None), config=AgentConfig(seed=1, history_similar=0))
    assert off.history.similar is None
    with pytest.raises(ValueError, match="history_similar"):
        AgentConfig(history_similar=-1)
