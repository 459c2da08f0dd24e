"""How soon the search round the remembered goal finds the platform, in free space (not a speed benchmark).

Homing (engine/given/homing.py) drives to where the goal signal came and, when the
signal is not there, searches rings of points round it. Where homing arrives the
platform's centre is a median 11.6 inches away in any direction (quartiles 7.9 and
15.3: ``benchmarks/arrivals.py``, seeds 1-20 of E5), so the order of the points and
the size of the rings decide how many actions a search takes. This script measures
that alone: the agent's own ``Homing`` steers, as in the arena, by its filter moved
by the commanded motions (no views, no walls), while a simulated robot at the same
start moves with the arena's motor noise as measured (a drive 5.98 +- 0.29 inches, a
turn 30.1 +- 2.1 degrees); the platform is the arena's (6 inches square, found when the
robot's disc of 2.5 inches covers any of it), its centre at a distance drawn from the
arrivals (log-normal, median 11.6 inches, the quartiles' spread) in a direction drawn
at random, and the robot's heading at arrival at random. Per variant it prints the
share of searches that found the platform within homing's budget and the mean and
median actions, over all and by the distance to the platform's centre.

    python benchmarks/ring_search.py [--searches N] [--seed S] [--variants JSON]

``--variants`` takes homing settings as ``water_maze.py`` does (default: the defaults
and ``tour``). docs/notes/agent-log.md quotes its figures.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from pathlib import Path

import numpy as np

# the project comes before benchmarks/, whose engine.py would shadow the engine package
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.common import variants as parse_variants
from engine.given.homing import Homing, HomingConfig
from sbl_lang.terms import Percept, Scene
from worlds.physics import motions
from worlds.platform import covers
from worlds.spec import DEFAULT_ACTIONS, PlatformSpec, RobotSpec

ROBOT = RobotSpec()
#: what each of the arena's default actions commands (inches ahead, degrees left), as World.motions
MOTIONS = {a: (m.distance, m.turn) for a, m in motions(ROBOT).items() if a in DEFAULT_ACTIONS}
DRIVE_NOISE = 0.29 / 5.98  # the share of a drive's length, one standard deviation
TURN_NOISE = 2.1 / 30.1  # the share of a turn
MEDIAN, SPREAD = 11.6, math.log(15.3 / 7.9) / 1.349  # the arrivals' median and log-normal sigma
BANDS = ((0, 6), (6, 9), (9, 12), (12, 15), (15, math.inf))
DEFAULT_VARIANTS = '{"default": {}, "tour": {"tour": true}}'


def search(config: HomingConfig, offset: tuple[float, float], heading: float, seed: int) -> int | None:
    """Actions until the platform is covered (None: homing missed it, by its rings or budget)."""
    rng = np.random.default_rng(seed)
    h = Homing(MOTIONS, lambda a, b: a == b, rng, config)
    h.begin_trial(Scene(None, (Percept("wall", (("size", 1),)),)), None)
    h.filter.at((0.0, 0.0, heading))
    h.goal, h.goal_variance = (0.0, 0.0), 1.0
    h._update_estimate(None)
    platform = PlatformSpec(offset)  # the arena's size, 6 inches square
    x, y, th = 0.0, 0.0, heading
    for n in range(config.budget + 1):
        if covers(x, y, ROBOT.radius, platform):
            return n
        action, _missed = h.choose(lambda a: True)
        if action is None:
            return None
        ahead, turn = MOTIONS[action]
        th += math.radians(turn * (1.0 + TURN_NOISE * rng.standard_normal()))
        if ahead:
            d = ahead * (1.0 + DRIVE_NOISE * rng.standard_normal())
            x, y = x + d * math.cos(th), y + d * math.sin(th)
        h.moved_by(action, blocked=False, on_goal=False, place=None)
    return None


def cases(n: int, seed: int) -> list[tuple[tuple[float, float], float, float]]:
    """(platform centre, heading, distance) of each search: the same for every variant."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        r = MEDIAN * math.exp(SPREAD * rng.standard_normal())
        a, heading = rng.uniform(-math.pi, math.pi, size=2)
        out.append(((r * math.cos(a), r * math.sin(a)), float(heading), r))
    return out


def summary(name: str, results: list[int | None], distances: list[float], budget: int) -> list[str]:
    def line(label: str, rs: list[int | None]) -> str:
        found = [r for r in rs if r is not None]
        charged = [r if r is not None else budget for r in rs]
        return (f"  {label:<22} {len(rs):5d} searches, found {len(found) / len(rs):4.0%}, "
                f"actions mean {statistics.mean(charged):5.1f} median {statistics.median(charged):5.1f} "
                f"(a miss counted as the budget, {budget})")
    out = [f"{name}:", line("all", results)]
    for lo, hi in BANDS:
        rs = [r for r, d in zip(results, distances) if lo <= d < hi]
        if rs:
            out.append(line(f"{lo}-{hi:g} inches" if hi < math.inf else f"{lo} inches and more", rs))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--searches", type=int, default=2000, help="searches per variant (default 2000)")
    ap.add_argument("--seed", type=int, default=1, help="the seed of the platforms, headings and noise")
    ap.add_argument("--variants", type=parse_variants, default=parse_variants(DEFAULT_VARIANTS),
                    help=f"homing settings to compare, as JSON (default {DEFAULT_VARIANTS})")
    args = ap.parse_args(argv)
    if args.searches < 1:
        ap.error("--searches must be 1 or more")
    todo = cases(args.searches, args.seed)
    distances = [d for _, _, d in todo]
    for name, settings in args.variants.items():
        config = HomingConfig(**settings)
        results = [search(config, offset, heading, args.seed * 1_000_003 + i)
                   for i, (offset, heading, _) in enumerate(todo)]
        print("\n".join(summary(name, results, distances, config.budget)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
