"""How far the robot's drives really go, by how much the view changed (not a speed benchmark).

Homing (engine/given/homing.py) moves its pose guesses by the motion each action
commands, and counts a drive as blocked by a wall, moving nothing, when the view
did not change (a scene distance under ``HomingConfig.blocked``). This script runs
the agent through the first trials of E5 and, for measuring only, keeps the
world's true pose before and after every drive (the agent never reads it). It
prints, for bands of the scene distance between the views before and after, how
many drives there were, how many moved less than 1.5 inches, how many were cut
short (less than 70 % of the commanded length) and the median length travelled
along the heading: the drives a wall cut short that the blocked test took for
free ones are motion the filter sums but the robot never made.

    python benchmarks/drives.py [WORLD] [--seeds 1,2,...] [--trials N]

docs/notes/agent-log.md quotes its figures for the built-in water maze (seeds 1-6, 4 trials).
"""

from __future__ import annotations

import math
import sys
from itertools import pairwise
from pathlib import Path

import numpy as np

# the project comes before benchmarks/, whose engine.py would shadow the engine package
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.common import diagnostic_parser, load_moving_world_or_exit
from engine import Learner
from engine.agent import Witness
from engine.given import OdometryAgent, OdometryConfig
from engine.agent.life import learner_config_for

#: upper edges of the scene-distance bands (the last is open)
BANDS = (0.03, 0.05, 0.08, 0.12, 0.4)
SHORT = 0.7  # a drive that went less than this share of its commanded length was cut short


def measure(path: str | None, seed: int, trials: int) -> list[tuple[str, float, float, float]]:
    """(action, commanded length, scene distance, length travelled along the heading) of every
    drive in the first ``trials`` trials of one run."""
    world = load_moving_world_or_exit(path, "drives", "no drive has a commanded length")
    out: list[tuple[str, float, float, float]] = []
    state: dict = {}
    agent: Agent | None = None

    def log(event: dict) -> None:
        if agent is None:
            return
        if event["kind"] == "trial-start":
            state["pose"], state["scene"] = world.pose, world.scene
        elif event["kind"] == "action":  # logged after the action, before the agent takes the view
            before, after = state["pose"], world.pose
            ahead, turn = world.motions.get(event["action"], (0.0, 0.0))
            if ahead and not turn:
                h = math.radians(before[2])
                along = (after[0] - before[0]) * math.cos(h) + (after[1] - before[1]) * math.sin(h)
                d = agent.planner.places.between(state["scene"], world.scene)
                out.append((event["action"], ahead, float(d), along))
            state["pose"], state["scene"] = after, world.scene

    agent = OdometryAgent(world, Learner(learner_config_for(world)), OdometryConfig(seed=seed), log=log, witness=Witness(world))
    agent.run_trials(trials)
    return out


def table(rows: list[tuple[str, float, float, float]]) -> list[str]:
    """The lines of the report: per action and band of scene distance."""
    lines = []
    edges = (0.0, *BANDS, math.inf)
    for action in sorted({r[0] for r in rows}):
        sel = [r for r in rows if r[0] == action]
        ahead = sel[0][1]
        d = np.array([r[2] for r in sel])
        gone = np.array([abs(r[3]) for r in sel])
        short = gone < SHORT * abs(ahead)
        lines.append(
            f"{action} (commands {abs(ahead):g} in): {len(sel)} drives, {int(short.sum())} cut short"
        )
        lines.append(
            f"  {'scene distance':>16} {'drives':>7} {'under 1.5 in':>13} {'cut short':>10} {'median in':>10}"
        )
        for lo, hi in pairwise(edges):
            m = (d >= lo) & (d < hi)
            if not m.any():
                continue
            band = f"{lo:g}-{hi:g}" if hi < math.inf else f"{lo:g} and over"
            lines.append(
                f"  {band:>16} {int(m.sum()):>7} {int((gone[m] < 1.5).sum()):>13} "
                f"{int(short[m].sum()):>10} {np.median(gone[m]):>10.2f}"
            )
    return lines


def main(argv: list[str] | None = None) -> None:
    ap = diagnostic_parser(__doc__, [1, 2, 3, 4, 5, 6])
    ap.add_argument("--trials", type=int, default=4, help="trials per run (default 4)")
    args = ap.parse_args(argv)
    rows = []
    for seed in args.seeds:
        rows += measure(args.world, seed, args.trials)
    print(f"seeds {','.join(map(str, args.seeds))}, {args.trials} trials each")
    print("\n".join(table(rows)))


if __name__ == "__main__":
    main()
