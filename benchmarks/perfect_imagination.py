"""What the rules planner would do if it imagined perfectly (a diagnostic, not a speed benchmark).

The rules planner (engine/agent/planner.py) imagines each action's outcome from the
predictions of the learned rules that fire. To tell how much of the grid maze's shortfall
with the rules planner alone is the imagination and how much the greedy search on the
tracked goal scene's view, this script runs the same agent, seeds and protocol with one
change: the planner's imagination is the world's own transition from the scene imagined
(read from the scripted world's states: cheating, on purpose and for measuring only;
nothing in the library does it). It prints trials 5-9 over the oracle per seed and their
median, with the place graph off, at the look-ahead ``--depth``.

    python benchmarks/perfect_imagination.py [--seeds 1-16] [--depth 3] [--jobs 2]

docs/notes/planner.md quotes its figures (depth 3: 14.2, depth 5: 6.0 over seeds 1-16).
"""

from __future__ import annotations

import argparse
import multiprocessing
import statistics
import sys
from pathlib import Path

# the project comes before benchmarks/, whose engine.py would shadow the engine package
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.common import seed_list
from engine.agent import Agent, AgentConfig, PlanConfig, Witness
from engine.agent.planner import to_dict
from worlds import load_world

MAZE = str(Path(__file__).resolve().parents[1] / "examples" / "worlds" / "grid_maze.sbl")


def _key(sd) -> frozenset:
    return frozenset((o, tuple(sorted((k, float(v)) for k, v in a.items()))) for o, a in sd.items())


def transitions(world) -> dict:
    """(scene, action) -> the scene after, for every state of a scripted world."""
    world.reset(seed=0)
    out = {}
    for state in world.spec.states:
        world.set_state(state)
        before = to_dict(world.scene)
        for action in world.actions:
            world.set_state(state)
            out[(_key(before), action)] = to_dict(world.act(action))
    return out


def run(args: tuple[int, int]) -> tuple[int, float, list[int]]:
    seed, depth = args
    truth = transitions(load_world(MAZE))
    world = load_world(MAZE)
    agent = Agent(world, config=AgentConfig(seed=seed, plan=PlanConfig(use_places=False, depth=depth)),
                  witness=Witness(world))
    agent.planner.imagine = lambda sd, action: (
        None if (after := truth.get((_key(sd), action))) is None else (after, ()))
    trials = agent.run_trials(9)
    late = sum(t.actions for t in trials[4:]) / sum(t.oracle for t in trials[4:])
    return seed, late, [t.actions for t in trials]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=seed_list, default=list(range(1, 17)), help="seeds (default 1-16)")
    ap.add_argument("--depth", type=int, default=3, help="the planner's look-ahead (default 3)")
    ap.add_argument("--jobs", type=int, default=2, help="processes (default 2)")
    a = ap.parse_args()
    with multiprocessing.Pool(a.jobs) as pool:
        rows = pool.map(run, [(s, a.depth) for s in a.seeds])
    for seed, late, actions in rows:
        print(f"seed {seed:3d}  trials 5-9 over the oracle {late:6.2f}  actions {' '.join(map(str, actions))}")
    print(f"median {statistics.median(r[1] for r in rows):.2f} over {len(rows)} seeds (depth {a.depth})")


if __name__ == "__main__":
    main()
