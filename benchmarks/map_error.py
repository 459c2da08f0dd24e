"""How far the agent's own map of views is from the truth (not a speed benchmark).

Homing (engine/given/homing.py) localises the robot in a map the agent builds
from its own pose estimates: for each place, the poses where it was seen. This
script runs the agent through the first trials of E5 and, for measuring only,
keeps the world's true pose after every action (the agent never reads it). At
the end it compares each pose in the map with the true pose of the step that
recorded it, in the agent's frame (the first start at the origin, heading 0),
and the remembered goal position with the platform's centre.

    python benchmarks/map_error.py [WORLD] [--trials N] [--seed S] [--limit A]

docs/notes/agent-log.md quotes its figures for the built-in water maze (6 trials, seed 20).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

# the project comes before benchmarks/, whose engine.py would shadow the engine package
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.common import in_frame, load_moving_world_or_exit
from engine import Learner
from engine.agent import Witness
from engine.given import OdometryAgent, OdometryConfig
from engine.agent.life import learner_config_for

BLOCK = 100  # actions per line of the table


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "world", nargs="?", default=None, help="an arena script (default: the built-in water maze)"
    )
    ap.add_argument("--trials", type=int, default=6, help="trials to run (default 6)")
    ap.add_argument("--seed", type=int, default=20, help="the agent's seed (default 20)")
    ap.add_argument(
        "--limit",
        type=int,
        default=None,
        help="at most this many actions per trial (default: the trial budget)",
    )
    args = ap.parse_args(argv)

    world = load_moving_world_or_exit(args.world, "map_error", "the agent keeps no map")
    truth: dict[int, tuple[float, float, float]] = {}
    skip: set[int] = set()  # a trial's first pose shares its step with the last trial's last one
    agent: Agent | None = None

    def log(event: dict) -> None:
        h = agent.homing if agent is not None else None
        if h is None:
            return
        if event["kind"] == "trial-start":
            skip.add(h.steps)
        elif event["kind"] == "action":  # logged after the action, before the map takes the view
            truth[h.steps + 1] = in_frame(world.pose, origin)

    agent = OdometryAgent(world, Learner(learner_config_for(world)), OdometryConfig(seed=args.seed), log=log, witness=Witness(world))
    agent.start()
    origin = world.pose
    actions = []
    for i in range(args.trials):
        if i:
            agent.next_trial()
        rec = agent.run_trial(None, args.limit)
        agent.trials.append(rec)
        actions.append(rec.actions)
    h = agent.homing
    assert h is not None

    rows = []
    for records in h.view_map.records.values():
        for x, y, heading, _, step, _ in records:
            t = truth.get(int(step))
            if t is None or int(step) in skip:
                continue
            dh = math.degrees(math.atan2(math.sin(heading - t[2]), math.cos(heading - t[2])))
            rows.append((int(step), math.hypot(x - t[0], y - t[1]), abs(dh), x, y, t[0], t[1]))
    print(f"{world.name}, seed {args.seed}: actions per trial {' '.join(map(str, actions))}")
    if not rows:
        print("the map is empty")
        return
    a = np.array(rows, dtype=float)
    print(
        f"{len(a)} poses in the map of {len(h.view_map.records)} places: position error median "
        f"{np.median(a[:, 1]):.1f} in (90th percentile {np.percentile(a[:, 1], 90):.1f}), heading "
        f"error median {np.median(a[:, 2]):.0f} deg (90th percentile {np.percentile(a[:, 2], 90):.0f})"
    )
    print(f"{'recorded at actions':>20} {'poses':>6} {'position error median':>22}")
    for lo in range(0, int(a[:, 0].max()) + 1, BLOCK):
        sel = (a[:, 0] >= lo) & (a[:, 0] < lo + BLOCK)
        if sel.any():
            print(
                f"{lo:>9}-{lo + BLOCK - 1:<10} {int(sel.sum()):>6} {np.median(a[sel, 1]):>19.1f} in"
            )
    turn, shift = rigid_fit(a[:, 3:5], a[:, 5:7])
    fitted = a[:, 3:5] @ rotation(turn).T + shift
    after = np.hypot(*(fitted - a[:, 5:7]).T)
    print(
        f"the map turned by {math.degrees(turn):.1f} deg and shifted by ({shift[0]:.1f}, "
        f"{shift[1]:.1f}) in to fit the truth best (least squares): position error median "
        f"{np.median(after):.1f} in (90th percentile {np.percentile(after, 90):.1f})"
    )
    platform = world.platform
    if h.goal is not None and platform is not None:
        px, py, _ = in_frame((*platform.centre, 0.0), origin)
        print(
            f"the goal remembered at ({h.goal[0]:.1f}, {h.goal[1]:.1f}), the platform's centre at "
            f"({px:.1f}, {py:.1f}): {math.hypot(h.goal[0] - px, h.goal[1] - py):.1f} in apart"
        )
        gx, gy = rotation(turn) @ np.array(h.goal) + shift
        print(f"  with the map's fit applied to the goal: {math.hypot(gx - px, gy - py):.1f} in apart")


def rotation(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def rigid_fit(points: np.ndarray, truth: np.ndarray) -> tuple[float, np.ndarray]:
    """The turn (radians) and shift that bring ``points`` nearest ``truth`` in least squares
    (the 2-D Procrustes problem without scaling: Kabsch 1976)."""
    mp, mt = points.mean(axis=0), truth.mean(axis=0)
    p, t = points - mp, truth - mt
    angle = math.atan2(float((p[:, 0] * t[:, 1] - p[:, 1] * t[:, 0]).sum()), float((p * t).sum()))
    return angle, mt - rotation(angle) @ mp


if __name__ == "__main__":
    main()
