"""A bounded place memory (issue 37, item 3: a life of any length keeps time per step bounded).

Past ``capacity`` the place graph forgets the places visited longest ago, with the edges
from and to them, and renumbers the rest in their order. Here the graph after forgetting
is checked against a reference: the same graph's state before, restricted to the places
kept and renumbered by hand; its kept values against recomputing them; and an agent with
a small capacity keeps nothing by a place that no longer exists.
"""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from engine.agent import Agent, AgentConfig, PlanConfig
from engine.agent.places import PlaceGraph
from engine.experiments import run
from sbl_lang.terms import Percept, Scene
from worlds import load_world

from .test_places_cache import random_scene, ref_distances, ref_likely


def scene(i: int) -> Scene:
    return Scene(None, (Percept("red", (("x", 20.0 * (i % 8)), ("y", 30.0 * (i // 8)))),))


def test_forgetting_drops_the_least_recently_visited_and_renumbers_the_rest_in_order():
    pg = PlaceGraph(radius=0.01)
    seq = [0, 1, 2, 3, 4, 5, 1, 2, 6, 7, 2, 8]
    for a, b in zip(seq, seq[1:]):
        pg.add(scene(a), "go", scene(b))
    n = len(pg)
    last = list(pg._last)
    before_edges = {k: Counter(v) for k, v in pg.edges.items()}
    before_present, before_vals = pg._present.copy(), pg._vals.copy()
    pg.capacity, pg.forget_share = n, 0.3
    protect = {0}
    pg.protected = lambda: protect
    seen: list[np.ndarray] = []
    pg.renumbered.append(seen.append)
    new_of = pg.forget()
    # the reference: the oldest visits go first, place 0 protected, ties to the older place
    k = int(n * 0.3)
    order = sorted((p for p in range(n) if p not in protect), key=lambda p: (last[p], p))
    gone = set(order[:k])
    kept = [p for p in range(n) if p not in gone]
    assert len(seen) == 1 and seen[0] is new_of
    assert [int(new_of[p]) for p in kept] == list(range(len(kept)))
    assert all(new_of[p] == -1 for p in gone)
    assert len(pg) == len(kept) and pg.forgotten == k
    assert 0 in kept
    np.testing.assert_array_equal(pg._present, before_present[kept])
    np.testing.assert_array_equal(pg._vals, before_vals[kept])
    want = {}
    for (p, a), out in before_edges.items():
        if p in gone:
            continue
        c = Counter({int(new_of[q]): m for q, m in out.items() if q not in gone})
        if c:
            want[(int(new_of[p]), a)] = c
    assert pg.edges == want
    assert list(pg.edges) == list(want)  # the edges' order kept
    for key, recent in pg._recent.items():
        assert Counter(q for q, _ in recent) == pg.edges[key]


def test_a_bounded_graph_stays_bounded_and_its_kept_values_match_a_recomputation():
    rng = np.random.default_rng(5)
    pg = PlaceGraph(radius=0.2, capacity=40, forget_share=0.25)
    before = random_scene(rng, 0)
    for step in range(1, 400):
        after = random_scene(rng, step)
        pg.add(before, ("a", "b", "c")[step % 3], after)
        assert len(pg) <= 40
        for (p, _a), out in pg.edges.items():
            assert 0 <= p < len(pg) and all(0 <= q < len(pg) for q in out)
        if step % 37 == 0:
            np.testing.assert_array_equal(pg._scene_distances(after), ref_distances(pg, after))
            targets = {int(rng.integers(0, len(pg)))}
            assert pg.steps_to(targets) == ref_likely(pg, targets)
        before = after
    assert pg.forgotten > 300


def test_an_agent_with_a_small_place_memory_keeps_nothing_by_a_forgotten_place():
    world = load_world("examples/worlds/grid_maze.sbl")
    config = AgentConfig(seed=3, plan=PlanConfig(place_capacity=24))
    agent = Agent(world, config=config)
    rows = agent.run_trials(4)
    pg = agent.planner.places
    n = len(pg)
    assert pg.forgotten > 0 and n <= 24
    assert any(r.reached for r in rows)
    held = set(agent._searched) | set(agent._alike) | set(agent._visits)
    held |= {p for ps in agent.goal_places.values() for p in ps}
    held |= {p for p, _a in agent._goal_edges}
    assert all(0 <= p < n for p in held)
    # the goal's places are never forgotten: every goal scene met on the goal has one
    assert agent.goal_places and all(agent.goal_places.values())


def test_a_bounded_run_is_the_same_run_again():
    def run() -> tuple[list[int], str]:
        world = load_world("examples/worlds/grid_maze.sbl")
        agent = Agent(world, config=AgentConfig(seed=4, plan=PlanConfig(place_capacity=20)))
        rows = agent.run_trials(3)
        return [r.actions for r in rows], str(sorted(agent.planner.places.edges.items()))

    assert run() == run()


@pytest.mark.slow
def test_an_arena_life_keeps_its_place_memory_bounded():
    """In the arena nearly every action founds a place; with a capacity the graph, its
    edges and what the agent keeps by place stay within it over a life many times longer
    (benchmarks/soak.py measures the time per step this bounds)."""
    world = load_world(None)
    agent = Agent(world, config=AgentConfig(seed=2, plan=PlanConfig(place_capacity=120)))
    agent.start()
    pg = agent.planner.places
    sizes = []
    for _ in range(6):
        run(agent, world, steps=250)
        sizes.append((len(pg), len(pg.edges), len(agent._visits) + len(agent._searched)))
    assert pg.forgotten > 500, sizes
    actions = len(world.actions)
    for places, edges, held in sizes[1:]:
        assert places <= 120 and edges <= places * actions and held <= 2 * places, sizes


@pytest.mark.parametrize("bad", [0, 3, -1, 2.5, True, "100"])
def test_a_place_capacity_that_cannot_hold_a_transition_is_refused(bad):
    with pytest.raises(ValueError, match="place_capacity"):
        PlanConfig(place_capacity=bad)
    assert PlanConfig(place_capacity=None).place_capacity is None


def test_goal_places_are_kept_even_past_the_capacity():
    pg = PlaceGraph(radius=0.01, capacity=4)
    pg.protected = lambda: range(len(pg))  # every place a goal's
    for i in range(6):
        pg.add(scene(i), "go", scene(i + 1))
    assert len(pg) == 7 and pg.forgotten == 0


def test_the_similar_places_follow_a_forgetting():
    # each place keeps the known places it was founded near (engine/agent/history.py backs off
    # to them); a forgetting drops the forgotten ones and renumbers the rest
    pg = PlaceGraph(radius=0.01, similar_radius=10.0)
    for a, b in zip(range(7), range(1, 8)):
        pg.add(scene(a), "go", scene(b))
    assert len(pg.similar) == len(pg) and pg.similar[0] == ()
    assert all(q < p and d <= 10.0 for p, near in enumerate(pg.similar) for q, d in near)
    before = list(pg.similar)
    pg.capacity, pg.forget_share = len(pg), 0.3
    new_of = pg.forget()
    assert len(pg.similar) == len(pg)
    for old, near in enumerate(before):
        if new_of[old] >= 0:
            want = tuple((int(new_of[q]), d) for q, d in near if new_of[q] >= 0)
            assert pg.similar[new_of[old]] == want
