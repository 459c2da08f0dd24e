"""What a map without error would buy homing (a diagnostic, not a speed benchmark).

Homing (engine/given/homing.py) localises the robot in a map of views that the
agent builds from its own pose estimates, and those estimates drift, so the map
is wrong by inches (benchmarks/map_error.py measures by how much). This script
asks how much of what is left comes from that: it runs the same trials twice
with the same seed, once as the agent is and once with every pose that enters
its map replaced by the world's true pose (in the agent's frame: the first
start at the origin, heading 0). The true pose is read for this diagnostic only;
everything else (the particle filter, the start poses, the goal position, the
choice of actions) stays the agent's own.

For each run it prints the actions per trial, trials 5-9 over the oracle (the
E5 figure), and for each trial the median distance between the filter's pose
and the true one, and at the end the remembered goal's distance from the
platform's centre.

    python benchmarks/true_map.py [WORLD] [--trials N] [--seeds S,S,...] [--similar D]

docs/notes/agent-log.md quotes its figures for the built-in water maze (seeds 1-10).
"""

from __future__ import annotations

import math
import statistics
import sys
from dataclasses import replace
from pathlib import Path

# the project comes before benchmarks/, whose engine.py would shadow the engine package
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.common import (
    diagnostic_parser,
    in_frame,
    load_moving_world_or_exit,
    load_world_or_exit,
)
from engine import Learner
from engine.agent import Witness
from engine.given import OdometryAgent, OdometryConfig
from engine.agent.life import learner_config_for
from engine.given.localise import ViewMap


class TrueViewMap(ViewMap):
    """A map of views whose poses are the true ones: ``truth()`` gives the pose now, in the
    agent's frame, and replaces the estimate the agent records (with a half-inch spread)."""

    def __init__(self, truth, keep: int) -> None:
        super().__init__(keep=keep)
        self.truth = truth

    def add(self, place: int, x: float, y: float, h: float, var: float, step: int = 0, node: int = -1) -> None:
        tx, ty, th = self.truth()
        super().add(place, tx, ty, th, 0.25, step)  # no node: the metric map does not move a true pose


def run(world_file: str | None, seed: int, trials: int, true_map: bool, similar: float | None = None) -> dict:
    """One run: actions and oracle per trial, the filter's median error per trial, the goal's error.
    ``similar``: the homing option of that name (None: the default)."""
    world = load_moving_world_or_exit(world_file, "true_map", "the agent keeps no map")
    world.reset(seed=seed)  # the first start, the agent's origin (the agent resets the same way)
    origin = world.pose
    errors: dict[int, list[float]] = {}
    last: list = [None]
    agent: Agent | None = None

    def truth() -> tuple[float, float, float]:
        return in_frame(world.pose, origin)

    def log(event: dict) -> None:
        h = agent.homing if agent is not None else None
        if h is None:
            return
        if event["kind"] == "trial-start":
            last[0] = truth()
        elif event["kind"] == "action" and last[0] is not None:
            # logged after the action, before the filter takes it: its pose is still the one before
            errors.setdefault(event["trial"], []).append(math.dist((h.x, h.y), last[0][:2]))
            last[0] = truth()

    config = OdometryConfig(seed=seed)
    if similar is not None:
        config.homing = replace(config.homing, similar=similar)
    agent = OdometryAgent(world, Learner(learner_config_for(world)), config, log=log, witness=Witness(world))
    if true_map:
        assert agent.homing is not None
        agent.homing.view_map = TrueViewMap(truth, agent.homing.view_map.keep)
    records = agent.run_trials(trials)
    h = agent.homing
    goal_error = None
    platform = world.platform
    if h is not None and h.goal is not None and platform is not None:
        px, py, _ = in_frame((*platform.centre, 0.0), origin)
        goal_error = math.dist(h.goal, (px, py))
    return {
        "actions": [r.actions for r in records],
        "oracle": [r.oracle or 0 for r in records],
        "error": [statistics.median(errors.get(r.trial, [math.nan])) for r in records],
        "goal": goal_error,
    }


def late(result: dict) -> float:
    """Trials 5-9 (or 5 on) over the oracle, the E5 figure."""
    oracle = sum(result["oracle"][4:])
    return sum(result["actions"][4:]) / oracle if oracle else math.nan


def main(argv: list[str] | None = None) -> None:
    ap = diagnostic_parser(__doc__, [1])
    ap.add_argument("--trials", type=int, default=9, help="trials per run (default 9, as in E5)")
    ap.add_argument(
        "--similar",
        type=float,
        default=None,
        help="the homing option 'similar': a view not mapped yet weighs the guesses by the mapped "
        "places within this scene distance (default: the agent's default, off)",
    )
    args = ap.parse_args(argv)
    if args.trials < 1:
        ap.error("--trials must be at least 1")
    load_world_or_exit(args.world)  # a file that does not load stops here, before any run

    figures = {"the agent's map": [], "the true map": []}
    for seed in args.seeds:
        for label, true_map in (("the agent's map", False), ("the true map", True)):
            r = run(args.world, seed, args.trials, true_map, args.similar)
            figures[label].append(late(r))
            goal = "no goal" if r["goal"] is None else f"goal {r['goal']:.1f} in from the platform"
            e5 = (f"trials 5-{args.trials} over the oracle {late(r):.2f}" if args.trials >= 5
                  else "fewer than 5 trials, so no E5 figure")
            print(f"seed {seed}, {label}: {e5}; {goal}")
            print(f"  actions  {' '.join(f'{a:>4}' for a in r['actions'])}")
            print(f"  oracle   {' '.join(f'{o:>4}' for o in r['oracle'])}")
            print(f"  error in {' '.join(f'{e:>4.0f}' for e in r['error'])}  (the filter's, median)")
    if len(args.seeds) > 1:
        for label, values in figures.items():
            finite = [v for v in values if not math.isnan(v)]
            if finite:
                print(
                    f"{label}: mean {statistics.mean(finite):.2f}, median "
                    f"{statistics.median(finite):.2f} over {len(finite)} seeds"
                )


if __name__ == "__main__":
    main()
