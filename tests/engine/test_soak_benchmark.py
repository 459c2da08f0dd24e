"""benchmarks/soak.py's life is a run's: a trial ends where a whole run would end it.

The soak runs the agent in chunks between faults; a trial that spent the agent's budget
went on in the world chunk after chunk (the world keeping its path: the arena soak's RSS
rose 2.7 MB a decile, issue 37), where a run gives it up and begins the next.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

from engine.agent import Agent, AgentConfig
from engine.repl.session import new_learner
from worlds import load_world

ROOT = Path(__file__).resolve().parents[2]


def test_the_soak_ends_a_trial_at_the_agents_budget_and_counts_every_step(capsys):
    from benchmarks.soak import soak

    world = load_world(str(ROOT / "examples" / "worlds" / "corridor.sbl"))
    world.reset(seed=1)
    budget = 7
    agent = Agent(world, new_learner(world), AgentConfig(seed=1, trial_budget=budget))
    rows = soak(world, agent, 300, 40, ("flip camera",), 1, "corridor")
    assert len(rows) == 10 and rows[-1]["steps"] == 300 == world.step
    span: dict[int, list[int]] = defaultdict(list)
    for rec in agent.trials:
        span[rec.trial] += [rec.first_step, rec.last_step]
    longest = max(max(s) - min(s) + 1 for s in span.values())
    assert longest <= budget + agent.config.random_after_goal, longest
    assert len(span) >= 300 // (budget + agent.config.random_after_goal)
    assert "decile" in capsys.readouterr().out
