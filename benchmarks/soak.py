"""A long life, bounded: RSS, model size and ms/step per decile, with a fault every 1,000 steps.

Issue 37 (item 3, D10, D11): before, a 50,000-step corridor life kept 10,379 scenes and
7,691 purged records (a 5.04 MB model, 13.3 s to load), and in the arena the time per
step grew without bound (every trial's end re-solved the whole life's pose graph:
31.6 ms/step early, 791 ms/step by step 1,750, with --given odometry).

Each soak runs the agent for N steps in ten deciles; every ``--fault-every`` steps a
fault drawn from the world's list (seeded) is applied. After each decile it prints the
process's resident memory, the saved model's size, the scenes and purged records the
model holds, its live rules, the agent's places and the decile's ms/step (CPU time of this
process, so that other processes on the machine do not count; split into the world's
``act`` and the agent's rest, and the wall clock's beside it), and under it the model's KB
by kind of statement (what a growing model holds). The verdict compares deciles 3-10
with the second (the first holds the warm-up): each within ``--bound`` (1.2x).

    python benchmarks/soak.py [--scripted-steps 1000000] [--arena-steps 20000]
                              [--given none,odometry] [--fault-every 1000] [--seed 1]
                              [--slam-window POSES]

``--scripted-steps 0`` or ``--arena-steps 0`` skips that soak.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.agent import Timed  # the CPU time spent in the world's act

ROOT = Path(__file__).resolve().parents[1]
CORRIDOR = ROOT / "examples" / "worlds" / "corridor.sbl"

#: the faults drawn, per kind of world (those a world refuses are skipped, and said)
SCRIPTED_FAULTS = ("flip camera", "swap forward backward", "drop sensor range for 5",
                   "drop sensor c1 for 20", "move goal to wall", "move goal to mid",
                   "move robot to far")
ARENA_FAULTS = ("flip camera", "swap forward backward", "swap left right",
                "drop sensor ir for 5", "move platform to (14, 34)", "move platform to (34, 14)",
                "move platform to (24, 24)")


def rss_mb() -> float:
    """The process's resident memory now (not its peak), in MB."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except OSError:  # not Linux: the peak instead
        import resource

        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def model_kinds(text: str) -> dict[str, float]:
    """The saved model's KB by kind of statement (a statement is a line, its first word the
    kind: scene, lineage, info, purged, goal, ...), to tell what a growing model holds."""
    out: dict[str, float] = {}
    for line in text.splitlines():
        kind = line.split(" ", 1)[0] if line[:1].isalpha() else "(other)"
        out[kind] = out.get(kind, 0.0) + (len(line.encode()) + 1) / 1024
    return out


def timed_world(world):
    """The world with its ``act`` timed (before an agent takes hold of it)."""
    world.act = Timed(world.act)
    return world


def soak(world, agent, steps: int, fault_every: int, faults: tuple[str, ...], seed: int,
         label: str) -> list[dict[str, float]]:
    from engine.experiments import run
    from worlds import EventError
    from worlds.events import command

    rng = np.random.default_rng(seed)
    decile = max(1, steps // 10)
    rows: list[dict[str, float]] = []
    refused: set[str] = set()
    agent.start(seed)
    done = 0
    trial_no, trial_first = world.trial, world.step
    print(f"\n{label}: {steps} steps, a fault every {fault_every}")
    print(f"{'decile':>6} {'steps':>9} {'ms/step':>8} {'world':>6} {'agent':>6} {'wall ms':>8} "
          f"{'RSS MB':>7} {'model KB':>9} {'scenes':>7} {'purged':>7} {'rules':>6} {'places':>6} "
          f"{'trials':>7}", flush=True)
    act = world.act if isinstance(world.act, Timed) else None
    for d in range(10):
        t0, c0 = time.perf_counter(), time.process_time()
        w0 = act.cpu if act is not None else 0.0
        end = done + decile
        while done < end:
            chunk = min(end, (done // fault_every + 1) * fault_every) - done
            # no further than the current trial's budget left (a run's trial ends there)
            chunk = max(1, min(chunk, agent.config.trial_budget - (world.step - trial_first)))
            before = world.step
            run(agent, world, steps=chunk)
            moved = world.step - before
            if moved <= 0:  # the run made no progress: the next trial (and no fault again)
                agent.next_trial()
                continue
            # A chunk ends mid-trial (at a fault); the trial goes on in the next chunk. But
            # a trial reached, or one that has spent the agent's trial budget, ends here as
            # a whole run's would (the world then drops its record of the trial's path).
            last = agent.trials[-1] if agent.trials else None
            if world.trial == trial_no and (
                (last is not None and last.reached)
                or world.step - trial_first >= agent.config.trial_budget
            ):
                agent.next_trial()
            if world.trial != trial_no:  # the run began the latest trial: its record says where
                trial_no = world.trial
                trial_first = world.step if last is None or last.trial != trial_no else last.first_step - 1
            done += moved
            if done % fault_every == 0:
                text = faults[int(rng.integers(len(faults)))]
                try:
                    world.apply(command(text))
                except EventError:
                    refused.add(text)
        ms = 1000 * (time.process_time() - c0) / decile
        world_ms = 1000 * (act.cpu - w0) / decile if act is not None else float("nan")
        wall = 1000 * (time.perf_counter() - t0) / decile
        model = agent.learner.model
        text = agent.learner.dumps()
        purged = sum(1 for _, s in model.lineage.nodes(data="status") if s == "purged")
        places = len(agent.planner.places)
        row = {"decile": d + 1, "steps": done, "ms": ms, "world": world_ms, "agent": ms - world_ms,
               "wall": wall, "rss": rss_mb(), "model": len(text.encode()) / 1024,
               "scenes": len(model.scenes), "purged": purged, "rules": len(model),
               "places": places, "trials": getattr(agent, "trials_dropped", 0) + len(agent.trials)}
        rows.append(row)
        print(f"{d + 1:>6} {done:>9} {ms:>8.3f} {world_ms:>6.2f} {ms - world_ms:>6.2f} {wall:>8.3f} "
              f"{row['rss']:>7.1f} {row['model']:>9.1f} {row['scenes']:>7} {purged:>7} "
              f"{row['rules']:>6} {places:>6} {row['trials']:>7}", flush=True)
        kinds = sorted(model_kinds(text).items(), key=lambda kv: (-kv[1], kv[0]))
        print("         model KB by kind: " + ", ".join(f"{k} {v:.1f}" for k, v in kinds[:8]), flush=True)
    if refused:
        print(f"  faults this world refused: {', '.join(sorted(refused))}")
    return rows


def verdict(rows: list[dict[str, float]], bound: float) -> bool:
    ok = True
    base = rows[1]
    for key, what in (("ms", "ms/step"), ("agent", "the agent's ms/step (the world's act aside)"),
                      ("rss", "RSS"), ("model", "model size")):
        if any(r[key] != r[key] for r in rows):  # not measured (NaN)
            continue
        worst = max(r[key] for r in rows[2:])
        ratio = worst / base[key] if base[key] else float("inf")
        good = ratio <= bound
        ok &= good
        print(f"  {what}: the worst of deciles 3-10 is {ratio:.2f}x the second "
              f"({'within' if good else 'beyond'} {bound}x)")
    return ok


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scripted-steps", type=int, default=1_000_000)
    ap.add_argument("--arena-steps", type=int, default=20_000)
    ap.add_argument("--given", default="none,odometry",
                    help="the arena soak's agents: none (the SBL agent) and/or odometry")
    ap.add_argument("--fault-every", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--bound", type=float, default=1.2)
    ap.add_argument("--slam-window", type=int, default=None, metavar="POSES",
                    help="--given odometry: the poses its map solves (default: its own, 6,000); a "
                         "smaller window shows the bound in a shorter soak")
    args = ap.parse_args()
    if min(args.scripted_steps, args.arena_steps) < 0 or args.fault_every < 1:
        ap.error("step counts must be >= 0 and --fault-every >= 1")
    if args.slam_window is not None and args.slam_window < 1:
        ap.error(f"--slam-window must be at least 1, not {args.slam_window}")

    from engine.agent import Agent, AgentConfig
    from engine.given import given_agent
    from engine.given.homing import HomingConfig
    from engine.given.slam import SlamConfig
    from engine.repl.session import new_learner
    from worlds import load_world

    results = {}
    if args.scripted_steps >= 10:
        world = timed_world(load_world(str(CORRIDOR)))
        world.reset(seed=args.seed)
        agent = Agent(world, new_learner(world), AgentConfig(seed=args.seed))
        results["corridor (scripted)"] = soak(world, agent, args.scripted_steps, args.fault_every,
                                              SCRIPTED_FAULTS, args.seed, "corridor (scripted)")
    if args.arena_steps >= 10:
        for g in args.given.split(","):
            given = None if g == "none" else g
            world = timed_world(load_world(None))
            world.reset(seed=args.seed)
            homing = None
            if given:
                homing = (HomingConfig() if args.slam_window is None
                          else HomingConfig(metric=SlamConfig(window=args.slam_window)))
            agent = given_agent(given, world, new_learner(world), AgentConfig(seed=args.seed),
                                homing=homing)
            label = f"arena, {'the SBL agent' if given is None else '--given ' + given}"
            if given and args.slam_window is not None:
                label += f" (a window of {args.slam_window} poses)"
            results[label] = soak(world, agent, args.arena_steps, args.fault_every,
                                  ARENA_FAULTS, args.seed, label)
    print()
    for label, rows in results.items():
        print(label)
        verdict(rows, args.bound)


if __name__ == "__main__":
    main()
