"""What the planner would do if it knew where it was (a diagnostic, not a speed benchmark).

The agent knows a place only by its view, and views alias (benchmarks/aliasing.py).
To tell how much of the arena's E5 shortfall is aliasing and how much is the
rest of the planning, this script runs the same agent, seeds and protocol as
``sbl run --trials 9``, with one change: its places are cells of the robot's
*true* pose (``--cell`` inches by ``--heading`` degrees), read from the world.
That is cheating, on purpose and for measuring only: nothing in the library
does it. It prints the actions per trial and trials 5-9 over the oracle, next
to the same run with the agent's own places. Both run without homing
(engine/given/homing.py), which would localise on these places too: the
diagnostic measures the place layer.

    python benchmarks/perfect_places.py [--seeds 1,2,3,4] [--cell 4] [--heading 30] [--values likely]

docs/notes/agent-log.md quotes its figures.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

# the project comes before benchmarks/, whose engine.py would shadow the engine package
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from engine import Learner
from engine.agent import Witness
from engine.given import OdometryAgent, OdometryConfig
from engine.given.homing import HomingConfig
from engine.agent.life import learner_config_for
from engine.agent.places import PlaceGraph
from engine.agent.planner import PlanConfig
from worlds import load_world


class PosePlaces(PlaceGraph):
    """Places keyed by a cell of the world's true pose instead of by the view."""

    def __init__(self, world, cell: float, heading: float, **kw) -> None:
        super().__init__(**kw)
        self.world, self.cell, self.heading = world, cell, heading
        self.index: dict[tuple[int, int, int], int] = {}
        self.before: tuple[int, int, int] | None = None
        act = world.act

        def act_and_remember(action):  # the pose before the action keys the edge's source
            self.before = self.key()
            return act(action)

        world.act = act_and_remember

    def key(self) -> tuple[int, int, int]:
        x, y, h = tuple(self.world.physics.pose)[:3]
        return (
            int(x // self.cell),
            int(y // self.cell),
            int(((h + self.heading / 2) % 360) // self.heading),
        )

    def __len__(self) -> int:
        return len(self.visits)

    def _id(self, key, create: bool) -> int | None:
        if key not in self.index:
            if not create:
                return None
            self.index[key] = len(self.visits)
            self.visits.append(0)
            self._last.append(self._clock)
        return self.index[key]

    def place_of(self, scene, create: bool = True) -> int | None:
        return self._id(self.key(), create)

    def near(self, scene, radius: float) -> list[int]:
        return []  # goals given as scenes are not part of this diagnostic

    def add(self, before, action, after) -> tuple[int, int]:
        self._clock += 1  # no capacity: every cell is kept
        p = self._id(self.before if self.before is not None else self.key(), True)
        q = self._id(self.key(), True)
        return self.link(p, action, q)

    def best_action(self, scene, targets, actions, neighbours=5, reach=1.0, allowed=None):
        """The action with the fewest expected actions to the goal from the true cell."""
        if not targets:
            return None
        here = self.place_of(scene, create=False)
        if here is None or here in targets:
            return None
        dist = self.steps_to(targets)
        best = None
        for a in actions:
            out = self.edges.get((here, a))
            if (allowed is not None and not allowed(a)) or not out:
                continue
            total = sum(out.values())
            exp = sum(n / total * dist.get(q, math.inf) for q, n in out.items())
            if not math.isinf(exp) and (best is None or 1 + exp < best[1]):
                best = (a, 1 + exp)
        return best


def run(seed: int, cell: float | None, heading: float, values: str = "likely") -> list:
    world = load_world(None)
    # the place layer alone, as before homing existed: homing would localise on these places too
    config = OdometryConfig(seed=seed, plan=PlanConfig(place_values=values), homing=HomingConfig(enabled=False))
    agent = OdometryAgent(world, Learner(learner_config_for(world)), config, witness=Witness(world))
    if cell is not None:
        agent.planner.places = PosePlaces(
            world, cell, heading, features=agent.planner.features, values=values
        )
    return agent.run_trials(9)


def late(trials) -> float:
    return sum(t.actions for t in trials[4:]) / sum(t.oracle for t in trials[4:])


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", default="1,2,3,4", help="comma-separated seeds (default 1,2,3,4)")
    ap.add_argument("--cell", type=float, default=4.0, help="cell side in inches (default 4)")
    ap.add_argument(
        "--heading", type=float, default=30.0, help="cell width in degrees of heading (default 30)"
    )
    ap.add_argument(
        "--values",
        choices=("likely", "expected"),
        default="likely",
        help="how places are valued (PlanConfig.place_values; default likely)",
    )
    args = ap.parse_args(argv)
    seeds = [int(s) for s in args.seeds.split(",")]
    print(
        f"E5 in the built-in water maze, trials 5-9 over the oracle; true-pose cells {args.cell:g} in x "
        f"{args.heading:g} deg"
    )
    own, perfect = [], []
    for seed in seeds:
        a, b = (
            run(seed, None, args.heading, args.values),
            run(seed, args.cell, args.heading, args.values),
        )
        own.append(late(a))
        perfect.append(late(b))
        print(
            f"seed {seed}: own places {' '.join(str(t.actions) for t in a)} ({own[-1]:.1f}); "
            f"true-pose places {' '.join(str(t.actions) for t in b)} ({perfect[-1]:.1f})",
            flush=True,
        )
    print(
        f"mean: own places {sum(own) / len(own):.1f}, true-pose places {sum(perfect) / len(perfect):.1f}"
    )


if __name__ == "__main__":
    main()
