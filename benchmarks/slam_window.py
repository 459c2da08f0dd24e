"""The odometry extension's map solve over a long life: CPU ms a solve as the life grows.

Issue 37 (D10): each trial's end re-solved the whole life's pose graph (3.1 s at trial 8,
19.3 s at trial 65). The map now solves the last ``SlamConfig.window`` poses (past it, the
last ``span`` poses, with the whole window every half window of new poses; ``--span 0``:
the whole window at every solve) and drops the nodes older than the window. This drives
the synthetic robot of tests/given/test_slam.py (trials of 100 random actions from one
start in a 48-inch box, its corners' bearings and the goal signal seen) and solves the map
after every trial, as the agent does; it prints the mean CPU time of a solve per block of
trials, the nodes the map keeps, and the last block against the first full-window one.

    python benchmarks/slam_window.py [--trials 160] [--window 500] [--block 20] [--seed 3]
                                     [--actions 100] [--span POSES]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main() -> None:
    from engine.given.slam import Slam, SlamConfig
    from tests.given.test_slam import _drive

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--trials", type=int, default=160)
    ap.add_argument("--window", type=int, default=500)
    ap.add_argument("--block", type=int, default=20)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--actions", type=int, default=100, help="actions a trial")
    ap.add_argument("--span", type=int, default=None, metavar="POSES",
                    help="SlamConfig.span (default: its own; 0: the whole window at every solve)")
    args = ap.parse_args()
    if min(args.trials, args.window, args.block, args.actions) < 1 or args.trials < 2 * args.block:
        ap.error("--trials, --window, --block and --actions must be at least 1, and --trials at "
                 "least two blocks")
    if args.span is not None and args.span < 0:
        ap.error(f"--span must be at least 0, not {args.span}")
    rng = np.random.default_rng(args.seed)
    config = SlamConfig(window=args.window)
    if args.span is not None:
        config.span = args.span
    slam = Slam(config)
    times, blocks = [], []
    print(f"{'poses':>7} {'kept':>6} {'ms a solve':>11}")
    for k in range(args.trials):
        _drive(rng, slam, (0.0, 0.0, 0.0), args.actions, goal=(8.0, 8.0))
        c0 = time.process_time()
        slam.solve()
        times.append(time.process_time() - c0)
        if (k + 1) % args.block == 0:
            blocks.append((slam.dropped + len(slam.guess), 1000 * float(np.mean(times[-args.block:]))))
            print(f"{blocks[-1][0]:>7} {len(slam.guess):>6} {blocks[-1][1]:>11.0f}", flush=True)
    full = next((b for b in blocks if b[0] >= 2 * args.window), blocks[0])
    print(f"the last block against the first past twice the window ({full[0]} poses): "
          f"{blocks[-1][1] / full[1]:.2f}x")


if __name__ == "__main__":
    main()
