"""The odometry extension with a bounded place memory (issue 37, item 3): its view map keeps
poses by place, so when the place graph forgets places the view map follows it."""

from __future__ import annotations

import numpy as np

from engine.agent import AgentConfig, PlanConfig
from engine.experiments import run
from engine.given import given_agent
from engine.given.homing import HomingConfig
from worlds import load_world


def test_the_view_map_follows_the_place_graph_when_it_forgets():
    world = load_world(None)
    agent = given_agent("odometry", world, config=AgentConfig(seed=3, plan=PlanConfig(place_capacity=100)),
                        homing=HomingConfig())
    agent.start()
    run(agent, world, steps=90)
    pg = agent.planner.places
    before = {p: rows.copy() for p, rows in agent.homing.view_map.records.items()}
    assert pg.forgotten == 0 and len(before) > 20
    pg.capacity = len(pg)
    new_of = pg.forget()  # what a transition past the capacity does
    after = agent.homing.view_map.records
    want = {int(new_of[p]): rows for p, rows in before.items() if new_of[p] >= 0}
    assert 0 < len(after) < len(before) and sorted(after) == sorted(want)
    assert all(np.array_equal(after[p], want[p]) for p in want)
    run(agent, world, steps=200)  # and the life goes on, within the capacity
    assert len(pg) <= pg.capacity and all(0 <= p < len(pg) for p in agent.homing.view_map.records)
