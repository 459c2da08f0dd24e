"""Where the platform is when homing arrives without the goal signal (not a speed benchmark).

Homing (engine/agent/homing.py) steers to the point where it remembers the signal
came (or to the end of a start's vector), and when it gets there without the
signal it goes round rings about that point (4 and 8 inches). This script runs E5
and, for measuring only, keeps the world's true pose and the platform's true
centre at the moment homing arrives without the signal (the agent never reads
them). It prints how far the platform's centre was, in which direction from the
robot's heading, and how the trial went on: found in the rings, or a miss. The
distance is what the rings must cover; the direction says whether the error has
a side that a search could take first.

    python benchmarks/arrivals.py [WORLD] [--seeds 1,2,...] [--trials N]

docs/agent.md quotes its figures for the built-in water maze (seeds 1-20, 9 trials).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

# the project comes before benchmarks/, whose engine.py would shadow the engine package
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.common import diagnostic_parser, load_moving_world_or_exit
from engine import Learner
from engine.agent import Agent, AgentConfig
from engine.agent.life import learner_config_for

#: the directions of the platform from the robot's heading, by eighths of a turn
DIRECTIONS = ("ahead", "ahead-left", "left", "behind-left", "behind", "behind-right", "right", "ahead-right")


@dataclass
class Arrival:
    """One trial's arrival without the signal: the platform's centre from the robot (inches ahead
    and to its left), whether homing steered by a start's vector, and how the trial went on."""

    seed: int
    trial: int
    ahead: float
    left: float
    by_vector: bool
    found: bool = False
    missed: bool = False

    @property
    def distance(self) -> float:
        return math.hypot(self.ahead, self.left)

    @property
    def direction(self) -> str:
        a = math.degrees(math.atan2(self.left, self.ahead))
        return DIRECTIONS[int(((a + 22.5) % 360) // 45)]


def measure(path: str | None, seed: int, trials: int) -> tuple[list[Arrival], int]:
    """The arrivals without the signal in one run of ``trials`` trials, and how many trials homed."""
    world = load_moving_world_or_exit(path, "arrivals", "the agent does not home there")
    out: list[Arrival] = []
    state: dict = {"homed": set()}
    agent: Agent | None = None

    def log(event: dict) -> None:
        if agent is None or agent.homing is None:
            return
        h, kind, trial = agent.homing, event["kind"], event["trial"]
        if kind == "trial-start":
            state["pose"], state["this"] = world.pose, None
        elif kind == "action":  # logged after the action: the pose before it is the arrival's
            if event["via"] == "home":
                state["homed"].add(trial)
            if event["via"] == "home" and h.searching and state["this"] is None:
                x, y, heading = state["pose"]
                cx, cy = world.platform.centre
                c, s = math.cos(math.radians(heading)), math.sin(math.radians(heading))
                dx, dy = cx - x, cy - y
                state["this"] = Arrival(seed, trial, dx * c + dy * s, -dx * s + dy * c, h.by_vector)
                out.append(state["this"])
            state["pose"] = world.pose
        elif kind == "goal-home-missed" and state["this"] is not None:
            state["this"].missed = True
        elif kind == "trial-end" and state["this"] is not None:
            state["this"].found = event["reached"] and not state["this"].missed

    agent = Agent(world, Learner(learner_config_for(world)), AgentConfig(seed=seed), log=log)
    agent.run_trials(trials)
    return out, len(state["homed"])


def report(arrivals: list[Arrival], homed: int) -> list[str]:
    """The lines of the report."""
    lines = [f"{homed} trials homed; {len(arrivals)} arrived without the signal"]
    if not arrivals:
        return lines
    for name, sel in (("all", arrivals), ("by the map", [a for a in arrivals if not a.by_vector]),
                      ("by a start's vector", [a for a in arrivals if a.by_vector])):
        if not sel:
            continue
        d = np.array([a.distance for a in sel])
        q1, q2, q3 = np.percentile(d, [25, 50, 75])
        lines.append(
            f"  {name}: {len(sel)} arrivals, the platform's centre {q2:.1f} in away "
            f"(quartiles {q1:.1f}, {q3:.1f}); found in the rings {sum(a.found for a in sel)}, "
            f"missed {sum(a.missed for a in sel)}"
        )
    counts = {k: 0 for k in DIRECTIONS}
    for a in arrivals:
        counts[a.direction] += 1
    lines.append("  direction from the heading: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    lines.append(f"  mean offset: {np.mean([a.ahead for a in arrivals]):.1f} in ahead, "
                 f"{np.mean([a.left for a in arrivals]):.1f} in to the left")
    return lines


def main(argv: list[str] | None = None) -> None:
    ap = diagnostic_parser(__doc__, list(range(1, 21)))
    ap.add_argument("--trials", type=int, default=9, help="trials per run (default 9: E5)")
    args = ap.parse_args(argv)
    arrivals: list[Arrival] = []
    homed = 0
    for seed in args.seeds:
        got, n = measure(args.world, seed, args.trials)
        arrivals += got
        homed += n
    print(f"seeds {','.join(map(str, args.seeds))}, {args.trials} trials each")
    print("\n".join(report(arrivals, homed)))


if __name__ == "__main__":
    main()
