"""Places and routes: the agent's experience abstracted for planning."""

from __future__ import annotations

import math

import sbl_lang
from engine.agent.places import PlaceGraph

S = sbl_lang.loads(
    """
    scene a: red(size=1000, x=20, y=40).
    scene a2: red(size=1010, x=21, y=40).
    scene b: red(size=3000, x=80, y=45).
    scene c: red(size=9000, x=80, y=60), range(value=220).
    scene d: green(size=2000, x=80, y=45).
    """
).scenes


def test_similar_scenes_share_a_place_and_different_ones_do_not():
    pg = PlaceGraph(radius=0.1)
    pa = pg.place_of(S["a"])
    assert pg.place_of(S["a2"]) == pa
    assert pg.place_of(S["b"]) != pa
    assert pg.place_of(S["d"]) not in (pa, pg.place_of(S["b"]))
    assert pg.place_of(S["c"], create=False) is None


def test_route_and_regression_from_the_goal():
    pg = PlaceGraph(radius=0.1)
    pg.add(S["a"], "left", S["b"])
    pg.add(S["b"], "forward", S["c"])
    pg.add(S["a"], "right", S["d"])
    pa, pb, pc, pd = (pg.place_of(S[k], create=False) for k in "abcd")
    assert pg.route(pa, {pc}, ("forward", "left", "right")) == ["left", "forward"]
    dist = pg.steps_to({pc})
    assert dist[pc] == 0 and dist[pb] == 1 and dist[pa] == 2 and pd not in dist
    action, cost = pg.best_action(S["a2"], {pc}, ("forward", "left", "right"))
    assert action == "left" and abs(cost - dist[pa]) < 1e-9  # one step to b, then b's one step
    assert pg.best_action(S["d"], {pc}, ("forward", "left", "right")) is None


def test_unreliable_transitions_cost_more_and_recent_outcomes_win():
    pg = PlaceGraph(radius=0.1, memory=4)
    for _ in range(3):
        pg.add(S["a"], "left", S["b"])
    pg.add(S["a"], "left", S["d"])
    pa, pb, pd = (pg.place_of(S[k], create=False) for k in "abd")
    assert pg.steps_to({pd})[pa] > pg.steps_to({pb})[pa]
    # the world changed (two actions swapped): after a few contradictions the new outcome rules
    for _ in range(4):
        pg.add(S["a"], "left", S["d"])
    assert pg.route(pa, {pb}, ("left",)) is None
    assert pg.route(pa, {pd}, ("left",)) == ["left"]


def test_expected_values_weigh_every_outcome_of_an_action():
    # a -left-> b (goal) half the time and -> d (stranded) otherwise; a -right-> c -forward-> b
    # always. The expected cost of left is 1 + 0.5 * 0 + 0.5 * stranded; of right, 2.
    def graph(values):
        pg = PlaceGraph(radius=0.1, values=values, stranded=10.0)
        pg.add(S["a"], "left", S["b"])
        pg.add(S["a"], "left", S["d"])
        pg.add(S["a"], "right", S["c"])
        pg.add(S["c"], "forward", S["b"])
        return pg, [pg.place_of(S[k], create=False) for k in "abcd"]

    pg, (pa, pb, pc, pd) = graph("expected")
    v = pg.steps_to({pb})
    assert v[pb] == 0 and v[pc] == 1 and v[pa] == 2 and pd not in v
    assert pg.best_action(S["a"], {pb}, ("left", "right", "forward"))[0] == "right"
    # the likely path (Dijkstra at 1 - log p a step) takes the gamble: 1 + log 2 < 2
    pg, (pa, pb, pc, pd) = graph("likely")
    assert abs(pg.steps_to({pb})[pa] - (1 + math.log(2))) < 1e-9


def test_optimism_tries_an_action_never_taken_where_the_known_way_is_longer():
    """a -left-> b -forward-> c -forward-> d (goal), and a -right-> nowhere known yet: without
    optimism the known way leads (3 actions); with an untried action assumed to lead 1
    action from the goal, forward from a (never taken) costs 2 and is tried first. Where the
    known way is shorter than the optimism, it still leads."""
    scenes = sbl_lang.loads(
        """
        scene a: red(size=1000, x=20, y=40).
        scene b: red(size=3000, x=80, y=45).
        scene c: red(size=9000, x=80, y=60).
        scene d: green(size=2000, x=80, y=45).
        """
    ).scenes
    actions = ("forward", "left", "right")
    for optimism, expected in ((0.0, "left"), (1.0, "forward"), (5.0, "left")):
        pg = PlaceGraph(radius=0.1, optimism=optimism)
        pg.add(scenes["a"], "left", scenes["b"])
        pg.add(scenes["b"], "forward", scenes["c"])
        pg.add(scenes["c"], "forward", scenes["d"])
        pg.add(scenes["a"], "right", scenes["a"])
        pd = pg.place_of(scenes["d"], create=False)
        action, _ = pg.best_action(scenes["a"], {pd}, actions)
        assert action == expected, (optimism, action)
