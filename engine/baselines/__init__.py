"""Reinforcement-learning baselines in the SBL agent's harness (SPEC E7): tabular Q-learning,
Dyna-Q and a random agent, on the same worlds and the same trial protocol.

>>> from worlds import load_world
>>> from engine.baselines import make_baseline
>>> world = load_world("examples/worlds/grid_maze.sbl")
>>> agent = make_baseline("dyna-q", world, seed=1)
>>> [t.reached for t in agent.run_trials(3)]
[True, True, True]
"""

from __future__ import annotations

from .tabular import (
                      BASELINES,
                      BaselineConfig,
                      DynaQ,
                      QLearning,
                      RandomAgent,
                      SceneKey,
                      TabularAgent,
                      make_baseline,
)

__all__ = ["BASELINES", "BaselineConfig", "DynaQ", "QLearning", "RandomAgent", "SceneKey",
           "TabularAgent", "make_baseline"]
