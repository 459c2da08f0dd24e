"""A whole run near the world's floor: an arena run's cycles/s against the world's own cycle.

Issue 37 (item 4): a whole ``sbl demo --seed 1`` ran at 16-26 cycles/s, about 5x the
arena world's floor. This runs, in one process, pinned to one CPU and OpenCV to one
thread (as benchmarks/world.py):

- **the world alone**: ``world.act`` on a seeded random walk (mean shift, physics,
  render, IR: what any agent pays per action), best of ``--repeat``;
- **a 9-trial run** of the SBL agent (given nothing) and of ``--given odometry``, as
  ``sbl run --seed S`` runs it (the harness's witness, hence the oracle, included: the
  trial table's ratio needs it), its wall clock split into the world's ``act``, the
  oracle's searches and the rest (the agent: choosing, learning, homing, the map).

The ratio printed is the world's cycles/s over the run's (1.0: the agent costs nothing
beyond its world; the target is at most 1.5), with and without the oracle's time, and
the same of CPU time (this process's: steadier than the wall clock on a machine shared
with other work). The world alone is measured before and after the runs, the best kept.

    python benchmarks/agent.py [--seed 2] [--trials 9] [--given none,odometry]
                               [--world-cycles 300] [--profile FILE] [--life STEPS]

``--life 2000`` adds a life of 2,000 actions in ten deciles: the world's and the agent's
CPU ms a step as the agent's places grow (the arena soak's growth, split).
"""

from __future__ import annotations

import argparse
import cProfile
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.world import one_core


class Timed:
    """Wall-clock and CPU time spent in a callable (a world's ``act``, its oracle)."""

    def __init__(self, fn):
        self.fn, self.seconds, self.cpu, self.calls = fn, 0.0, 0.0, 0

    def __call__(self, *a, **kw):
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            return self.fn(*a, **kw)
        finally:
            self.seconds += time.perf_counter() - t0
            self.cpu += time.process_time() - c0
            self.calls += 1


def world_rate(cycles: int, repeat: int, seed: int) -> tuple[float, float]:
    """The world's own cycles/s, of wall-clock and of this process's CPU time (best runs)."""
    from worlds import load_world

    w = load_world(None)
    wall = cpu = float("inf")
    for _ in range(repeat):
        w.reset(seed=seed)
        pick = np.random.default_rng(seed)
        acts = w.actions
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(cycles):
            w.act(acts[pick.integers(len(acts))])
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return cycles / wall, cycles / cpu


def run_rate(given: str | None, seed: int, trials: int, profile: str | None) -> dict[str, float]:
    from engine.agent import AgentConfig, Witness
    from engine.experiments import run
    from engine.given import given_agent
    from engine.given.homing import HomingConfig
    from engine.repl.session import new_learner
    from worlds import load_world

    world = load_world(None)
    world.reset(seed=seed)
    act = world.act = Timed(world.act)
    oracle = world.oracle = Timed(world.oracle)
    agent = given_agent(given, world, new_learner(world), AgentConfig(seed=seed),
                        witness=Witness(world),
                        homing=HomingConfig() if given == "odometry" else None)
    prof = cProfile.Profile() if profile else None
    t0, c0 = time.perf_counter(), time.process_time()
    if prof:
        prof.enable()
    agent.start(seed)
    res = run(agent, world, trials=trials)
    if prof:
        prof.disable()
        prof.dump_stats(profile)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return {"actions": res.summary["actions"], "cycles": act.calls, "wall": wall, "cpu": cpu,
            "world": act.seconds, "oracle": oracle.seconds, "world_cpu": act.cpu,
            "oracle_cpu": oracle.cpu, "reached": sum(t.reached for t in res.trials)}


def life(steps: int, seed: int) -> None:
    """A life of ``steps`` actions (no trials, no witness) in ten deciles: CPU ms a step of the
    world's ``act`` and of the rest (the agent), and the places the agent has made."""
    from engine.agent import AgentConfig
    from engine.experiments import run
    from engine.given import given_agent
    from engine.repl.session import new_learner
    from worlds import load_world

    world = load_world(None)
    world.reset(seed=seed)
    act = world.act = Timed(world.act)
    agent = given_agent(None, world, new_learner(world), AgentConfig(seed=seed))
    agent.start(seed)
    print(f"\na life of {steps} actions (seed {seed}), the SBL agent; CPU ms a step")
    print("  decile  steps   world   the rest   places")
    for d in range(10):
        c0, w0, n0 = time.process_time(), act.cpu, act.calls
        run(agent, world, steps=steps // 10)
        n = max(act.calls - n0, 1)
        world_ms = 1000 * (act.cpu - w0) / n
        rest_ms = 1000 * (time.process_time() - c0) / n - world_ms
        print(f"  {d + 1:6d} {act.calls:6d} {world_ms:7.2f} {rest_ms:10.2f} {len(agent.planner.places):8d}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, default=2)
    ap.add_argument("--trials", type=int, default=9)
    ap.add_argument("--given", default="none,odometry",
                    help="comma-separated: none (the SBL agent) and/or odometry")
    ap.add_argument("--world-cycles", type=int, default=300)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--profile", metavar="FILE",
                    help="cProfile the runs to FILE.<given> (read with python -m pstats)")
    ap.add_argument("--life", type=int, default=0, metavar="STEPS",
                    help="also a life of STEPS actions in ten deciles: the world's and the "
                         "agent's CPU ms a step as its places grow (0: not run)")
    args = ap.parse_args()
    print(one_core())
    floor, floor_cpu = world_rate(args.world_cycles, args.repeat, args.seed)
    print(f"world alone: {floor:.1f} cycles/s, {floor_cpu:.1f} per CPU second "
          f"({args.world_cycles} random actions, best of {args.repeat})")
    runs = {}
    for g in args.given.split(","):
        given = None if g == "none" else g
        runs[g] = run_rate(given, args.seed, args.trials,
                           f"{args.profile}.{g}" if args.profile else None)
    # the floor again after the runs (best of both): a machine shared with other work is
    # measured at its quietest, as the runs' CPU time is
    again, again_cpu = world_rate(args.world_cycles, args.repeat, args.seed)
    floor, floor_cpu = max(floor, again), max(floor_cpu, again_cpu)
    print(f"world alone again: {again:.1f} cycles/s, {again_cpu:.1f} per CPU second; "
          f"the floor: {floor:.1f} and {floor_cpu:.1f}")
    for g, r in runs.items():
        rate = r["cycles"] / r["wall"]
        rest = r["wall"] - r["world"] - r["oracle"]
        no_oracle = r["cycles"] / (r["wall"] - r["oracle"])
        name = "SBL agent (given nothing)" if g == "none" else f"--given {g}"
        print(f"\n{name}: {r['actions']} actions, {r['cycles']} world cycles in "
              f"{args.trials} trials ({r['reached']} reached), {r['wall']:.1f} s "
              f"({r['cpu']:.1f} s of CPU)")
        print(f"  world act {r['world']:.1f} s ({100 * r['world'] / r['wall']:.0f} %; "
              f"{1000 * r['world'] / r['cycles']:.1f} ms a cycle, alone {1000 / floor:.1f}), "
              f"oracle {r['oracle']:.1f} s ({100 * r['oracle'] / r['wall']:.0f} %), "
              f"the rest {rest:.1f} s ({100 * rest / r['wall']:.0f} %)")
        print(f"  {rate:.1f} cycles/s: {floor / rate:.2f}x the world's floor "
              f"({floor / no_oracle:.2f}x without the oracle's searches; target <= 1.5x); "
              f"of CPU time {floor_cpu * r['cpu'] / r['cycles']:.2f}x "
              f"({floor_cpu * (r['cpu'] - r['oracle_cpu']) / r['cycles']:.2f}x without the oracle; "
              f"CPU: world act {r['world_cpu']:.1f} s, oracle {r['oracle_cpu']:.1f} s, the rest "
              f"{r['cpu'] - r['world_cpu'] - r['oracle_cpu']:.1f} s)")
    if args.life:
        life(args.life, args.seed)


if __name__ == "__main__":
    os.environ.setdefault("PYTHONHASHSEED", "0")
    main()
