"""How much the arena's views tell the agent where it is (not a speed benchmark).

The agent never reads its pose; it knows a place only by what its camera and IR
sensor show. This script measures how well that works in a world: it carries
the robot to random poses (the world's own ``set_pose``, for measuring only),
takes each view, and for every view finds the most similar *other* view in the
agent's place distance (engine/agent/places.py: log sizes, locations over the
image size, values, presence). If views told poses apart, the most similar view
would be from a nearby pose; the figures say how often it is not.

    python benchmarks/aliasing.py [WORLD] [--poses N] [--seed S]

docs/notes/agent-log.md quotes its figures for the built-in water maze (1,500 poses, seed 1).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

# the project comes before benchmarks/, whose engine.py would shadow the engine package
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.common import load_world_or_exit
from engine.agent.places import PlaceGraph

WALLS = ("red", "green", "blue", "yellow")
FAR = 8.0  # inches: more than a forward step (6) away counts as another place


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "world", nargs="?", default=None, help="an arena script (default: the built-in water maze)"
    )
    ap.add_argument(
        "--poses", type=int, default=1500, help="random poses to look from (default 1500)"
    )
    ap.add_argument(
        "--seed", type=int, default=1, help="seed of the poses and of the world's noise (default 1)"
    )
    args = ap.parse_args(argv)

    world = load_world_or_exit(args.world)
    world.reset(seed=args.seed)
    rng = np.random.default_rng(args.seed)
    (w, h), margin = world.spec.size, world.spec.robot.radius + 2.5
    places = PlaceGraph(radius=-1.0)  # every view founds its own place
    poses, walls = [], []
    for _ in range(args.poses):
        pose = (
            rng.uniform(margin, w - margin),
            rng.uniform(margin, h - margin),
            rng.uniform(0, 360),
        )
        scene = world.set_pose(pose)
        places.place_of(scene)
        poses.append(pose)
        walls.append(sum(1 for p in scene.percepts if p.name in WALLS))
    vectors = [
        places.vector(world.set_pose(p)) for p in poses
    ]  # a second look: noise as the agent meets it

    rows = []
    for i, (present, vals) in enumerate(vectors):
        d = places.distances(present, vals)
        own = float(d[i])
        d[i] = math.inf
        j = int(np.argmin(d))
        dx, dy = poses[i][0] - poses[j][0], poses[i][1] - poses[j][1]
        dh = abs((poses[i][2] - poses[j][2] + 180.0) % 360.0 - 180.0)
        rows.append((own, float(d[j]), math.hypot(dx, dy), dh, walls[i]))
    a = np.array(rows)
    print(
        f"{args.poses} poses in {world.name}; the place distance of a second look from the same pose "
        f"(noise): median {np.median(a[:, 0]):.3f}, 95th percentile {np.percentile(a[:, 0], 95):.3f}"
    )
    print("the most similar other view, by its place distance:")
    print(
        f"{'distance':>12} {'views':>6} {'pose error median':>18} {'> 8 in':>7} {'heading error median':>21}"
    )
    for lo, hi in ((0, 0.05), (0.05, 0.1), (0.1, 0.2), (0.2, 0.4), (0.4, math.inf)):
        sel = (a[:, 1] >= lo) & (a[:, 1] < hi)
        if sel.any():
            print(
                f"{lo:>5.2f}-{hi:<6.2f} {int(sel.sum()):>6} {np.median(a[sel, 2]):>15.1f} in "
                f"{np.mean(a[sel, 2] > FAR):>7.0%} {np.median(a[sel, 3]):>17.0f} deg"
            )
    for k in sorted(set(a[:, 4].astype(int))):
        sel = a[:, 4] == k
        print(
            f"views of {k} wall{'s' if k != 1 else ''}: {int(sel.sum())}, the most similar other view "
            f"more than 8 in away in {np.mean(a[sel, 2] > FAR):.0%}"
        )


if __name__ == "__main__":
    main()
