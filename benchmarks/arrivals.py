"""Where the platform is when homing arrives without the goal signal (not a speed benchmark).

Homing (engine/given/homing.py) steers to the point where it remembers the signal
came (or to the end of a start's vector), and when it gets there without the
signal it goes round rings about that point (4 and 8 inches). This script runs E5
and, for measuring only, keeps the world's true pose and the platform's true
centre at the moment homing arrives without the signal (the agent never reads
them). It prints how far the platform's centre was, in which direction from the
robot's heading, and how the trial went on: found in the rings, or a miss. The
distance is what the rings must cover; the direction says whether the error has
a side that a search could take first.

By trial it also prints two errors in the agent's frame (the first start at the
origin, heading 0; the platform's centre put in it by the world's first start
pose): the remembered goal's distance from the platform's centre when the trial
begins, and, at an arrival by the map, the distance between the agent's pose
estimate and the robot's true pose. A small pose error beside a large goal error
says the filter knew where the robot was and the goal was wrong.

    python benchmarks/arrivals.py [WORLD] [--seeds 1,2,...] [--trials N]

docs/notes/agent-log.md quotes its figures for the built-in water maze (seeds 1-20, 9 trials).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

# the project comes before benchmarks/, whose engine.py would shadow the engine package
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.common import diagnostic_parser, in_frame, load_moving_world_or_exit
from engine import Learner
from engine.agent import Witness
from engine.given import OdometryAgent, OdometryConfig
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
    #: inches between the agent's pose estimate and the true pose (None: homing steered by a
    #: start's vector, on the commanded motion alone)
    pose_error: float | None = None

    @property
    def distance(self) -> float:
        return math.hypot(self.ahead, self.left)

    @property
    def direction(self) -> str:
        a = math.degrees(math.atan2(self.left, self.ahead))
        return DIRECTIONS[int(((a + 22.5) % 360) // 45)]


def measure(path: str | None, seed: int, trials: int) -> tuple[list[Arrival], int, dict[int, float]]:
    """The arrivals without the signal in one run of ``trials`` trials, how many trials homed, and
    for each trial that began with a remembered goal, its distance from the platform's centre in
    the agent's frame (inches)."""
    world = load_moving_world_or_exit(path, "arrivals", "the agent does not home there")
    out: list[Arrival] = []
    goal_errors: dict[int, float] = {}
    state: dict = {"homed": set(), "origin": None}
    agent: Agent | None = None

    def log(event: dict) -> None:
        if agent is None or agent.homing is None:
            return
        h, kind, trial = agent.homing, event["kind"], event["trial"]
        if kind == "trial-start":  # the world is at the trial's start, and homing has begun it
            state["pose"], state["this"] = world.pose, None
            if state["origin"] is None:
                state["origin"] = world.pose
            if h.goal is not None and world.platform is not None:  # a world may have no platform
                cx, cy = world.platform.centre
                goal_errors[trial] = math.dist(h.goal, in_frame((cx, cy, 0.0), state["origin"])[:2])
        elif kind == "action":  # logged after the action: the pose before it is the arrival's;
            # homing has not taken the action in yet, so its estimate is still the arrival's
            if event["via"] == "home":
                state["homed"].add(trial)
            if event["via"] == "home" and h.searching and state["this"] is None:
                x, y, heading = state["pose"]
                cx, cy = world.platform.centre
                c, s = math.cos(math.radians(heading)), math.sin(math.radians(heading))
                dx, dy = cx - x, cy - y
                state["this"] = Arrival(seed, trial, dx * c + dy * s, -dx * s + dy * c, h.by_vector)
                if not h.by_vector:
                    true = in_frame(state["pose"], state["origin"])[:2]
                    state["this"].pose_error = math.dist((h.x, h.y), true)
                out.append(state["this"])
            state["pose"] = world.pose
        elif kind == "goal-home-missed" and state["this"] is not None:
            state["this"].missed = True
        elif kind == "trial-end" and state["this"] is not None:
            state["this"].found = event["reached"] and not state["this"].missed

    agent = OdometryAgent(world, Learner(learner_config_for(world)), OdometryConfig(seed=seed), log=log, witness=Witness(world))
    agent.run_trials(trials)
    return out, len(state["homed"]), goal_errors


def by_trial(arrivals: list[Arrival], goal_errors: list[dict[int, float]]) -> list[str]:
    """Per trial (over the runs): the median distance of the platform's centre at an arrival, the
    median goal error in the frame at the trial's start, and the median pose error at an arrival
    by the map."""
    trials = sorted({t for g in goal_errors for t in g} | {a.trial for a in arrivals})
    lines = [("  by trial (medians, inches): arrivals, platform's centre; goal off in the frame; "
             "pose estimate off at an arrival by the map")]
    for t in trials:
        here = [a for a in arrivals if a.trial == t]
        goals = [g[t] for g in goal_errors if t in g]
        poses = [a.pose_error for a in here if a.pose_error is not None]
        centre = f"{np.median([a.distance for a in here]):.1f}" if here else "-"
        goal = f"{np.median(goals):.1f} ({len(goals)} runs)" if goals else "-"
        pose = f"{np.median(poses):.1f} ({len(poses)})" if poses else "-"
        lines.append(f"    trial {t}: {len(here)} arrivals, {centre}; goal {goal}; pose {pose}")
    return lines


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
    goal_errors: list[dict[int, float]] = []
    homed = 0
    for seed in args.seeds:
        got, n, goals = measure(args.world, seed, args.trials)
        arrivals += got
        homed += n
        goal_errors.append(goals)
    print(f"seeds {','.join(map(str, args.seeds))}, {args.trials} trials each")
    print("\n".join(report(arrivals, homed) + by_trial(arrivals, goal_errors)))


if __name__ == "__main__":
    main()
