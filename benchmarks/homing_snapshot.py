"""Homing settings compared from one learned state (a diagnostic, not a speed benchmark).

A whole E5 run is chaotic: one different action in trial 1 changes the model and
every trial after it, so two homing settings compared over whole runs differ
mostly by the spread of the runs (docs/notes/agent-log.md). This script learns trials 1-4
once per seed, as the agent is by default, and then replays trials 5-9 from that
state for each variant (HomingConfig fields, as JSON) and each replica. A replica
runs in a fork of the process, so the runs share nothing; replica 0 keeps the
generators as they are (the run the agent would have had), replica k > 0 reseeds
the agent's and the world's from (seed, k), so the motor noise and the agent's
draws differ while the learned state is the same. Replica k of every variant uses
the same generators, and the comparison is paired by seed and replica.

Per variant it prints trials 5-9 over the oracle (mean, median, the share at 2 or
below), the mean actions per trial and where they went: lost (a new start, before
homing), approach (homing, the remembered point not reached yet), rings (homing,
searching round it), after a miss (homing gave up; the goal scenes lead) and the
rest (not homing, the filter not sure). Against the first variant it prints the
geometric mean of the paired ratios and its t statistic over the seeds.

    python benchmarks/homing_snapshot.py [WORLD] [--seeds S,S,...] [--replicas R]
        [--variants JSON] [--learn N] [--trials M]

for example ``--variants '{"default": {}, "rings 3": {"rings": [4, 8, 12],
"ring_points": [4, 8, 12]}}'``. POSIX only (it forks). docs/notes/agent-log.md quotes its
figures for the built-in water maze.
"""

from __future__ import annotations

import json
import math
import os
import statistics
import sys
from collections import Counter
from dataclasses import replace
from pathlib import Path

import numpy as np

# the project comes before benchmarks/, whose engine.py would shadow the engine package
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.common import (
    diagnostic_parser,
    geometric_mean_t,
    load_moving_world_or_exit,
    load_world_or_exit,
    variants,
)
from engine import Learner
from engine.agent import Witness
from engine.given import OdometryAgent, OdometryConfig
from engine.agent.life import learner_config_for

PHASES = ("lost", "approach", "rings", "after a miss", "rest")


def learned(world_file: str | None, seed: int, learn: int) -> Agent:
    """The agent after ``learn`` trials with the default settings."""
    world = load_moving_world_or_exit(world_file, "homing_snapshot", "the agent does not home")
    agent = OdometryAgent(world, Learner(learner_config_for(world)), OdometryConfig(seed=seed), witness=Witness(world))
    agent.run_trials(learn)
    return agent


def replay(agent: Agent, settings: dict, seed: int, replica: int, trials: int) -> dict:
    """Run ``trials`` more trials with these homing settings: actions, oracle, misses, phases."""
    if replica:
        # the agent's one generator and the world's (its motor and camera noise)
        for k, g in enumerate((agent.rng, getattr(agent.world, "_rng", None))):
            if g is not None:
                g.bit_generator.state = np.random.default_rng([seed, replica, k]).bit_generator.state
    h = agent.homing
    assert h is not None
    h.config = agent.config.homing = replace(h.config, **settings)
    phases: list[Counter] = []
    homed = [False]
    cycle = agent.cycle

    def counted(*args, **kw):
        record = cycle(*args, **kw)
        if not kw.get("explore_only"):
            if agent.via == "home":
                homed[0] = True
                target = h._control()[1]
                phases[-1]["approach" if target is not None and tuple(target) in h._todo else "rings"] += 1
            elif h.missed:
                phases[-1]["after a miss"] += 1
            elif not homed[0] and h.start is not None and h.start.trials == 0:
                phases[-1]["lost"] += 1
            else:
                phases[-1]["rest"] += 1
        return record

    agent.cycle = counted
    actions, oracle, misses = [], [], 0
    for _ in range(trials):
        agent.next_trial()
        phases.append(Counter())
        homed[0] = False
        r = agent.run_trial(None)
        agent.trials.append(r)
        actions.append(r.actions)
        oracle.append(r.oracle or 0)
        misses += int(h.missed)
    return {"actions": actions, "oracle": oracle, "misses": misses, "phases": [dict(p) for p in phases]}


def forked(agent: Agent, settings: dict, seed: int, replica: int, trials: int) -> dict:
    """``replay`` in a child process, so that the learned state stays as it was for the next run."""
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: run, send the result, leave without the parent's clean-up
        os.close(read)
        code = 0
        try:
            out = json.dumps(replay(agent, settings, seed, replica, trials)).encode()
        except BaseException as e:  # noqa: BLE001 - reported by the parent
            out, code = json.dumps({"error": f"{type(e).__name__}: {e}"}).encode(), 1
        with os.fdopen(write, "wb") as f:
            f.write(out)
        os._exit(code)
    os.close(write)
    with os.fdopen(read, "rb") as f:
        data = f.read()
    os.waitpid(pid, 0)
    result = json.loads(data) if data else {"error": "the replay ended without a result"}
    if "error" in result:
        sys.exit(f"homing_snapshot: seed {seed}, replica {replica}: {result['error']}")
    return result


def ratio(result: dict) -> float:
    oracle = sum(result["oracle"])
    return sum(result["actions"]) / oracle if oracle else math.nan


def report(runs: dict[str, dict[tuple[int, int], dict]], trials: int) -> list[str]:
    """The lines the script prints: one block per variant, the first the baseline."""
    lines = []
    names = list(runs)
    base = runs[names[0]]
    for name in names:
        rs = runs[name]
        ratios = [ratio(r) for r in rs.values()]
        finite = [x for x in ratios if not math.isnan(x)]
        n = len(rs)
        lines.append(
            f"{name}: {n} runs, trials over the oracle mean {statistics.mean(finite):.2f}, median "
            f"{statistics.median(finite):.2f}, at 2 or below {sum(x <= 2 for x in finite)} "
            f"({sum(x <= 2 for x in finite) / len(finite):.0%}); misses per run "
            f"{sum(r['misses'] for r in rs.values()) / n:.2f}" if finite else f"{name}: {n} runs, no oracle")
        per_trial = [statistics.mean(r["actions"][i] for r in rs.values()) for i in range(trials)]
        lines.append("  actions per trial " + " ".join(f"{a:.1f}" for a in per_trial))
        spent = Counter()
        for r in rs.values():
            for p in r["phases"]:
                spent.update(p)
        lines.append("  per run: " + ", ".join(f"{p} {spent[p] / n:.1f}" for p in PHASES))
        if name != names[0]:
            by_seed: dict[int, list[float]] = {}
            for key, r in rs.items():
                if key in base and ratio(r) > 0 and ratio(base[key]) > 0:
                    by_seed.setdefault(key[0], []).append(math.log(ratio(r) / ratio(base[key])))
            logs = [statistics.mean(v) for v in by_seed.values()]
            if len(logs) > 1:
                geo, t = geometric_mean_t(logs)
                lines.append(f"  against {names[0]}: geometric mean of the ratios {geo:.3f} "
                             f"(t {t:.2f} over {len(logs)} seeds)")
    return lines


def main(argv: list[str] | None = None) -> None:
    ap = diagnostic_parser(__doc__, list(range(1, 11)))
    ap.add_argument("--replicas", type=int, default=3, help="runs per seed and variant (default 3)")
    ap.add_argument("--variants", type=variants, default={"default": {}},
                    help='homing settings to compare, as JSON: {"name": {"field": value, ...}, ...}; '
                         "the first is the baseline (default: the default settings alone)")
    ap.add_argument("--learn", type=int, default=4, help="trials learned before the snapshot (default 4)")
    ap.add_argument("--trials", type=int, default=5, help="trials replayed after it (default 5: trials 5-9)")
    args = ap.parse_args(argv)
    if args.replicas < 1 or args.learn < 1 or args.trials < 1:
        ap.error("--replicas, --learn and --trials must be at least 1")
    if not hasattr(os, "fork"):
        sys.exit("homing_snapshot: this script forks, which this system cannot")
    load_world_or_exit(args.world)  # a file that does not load stops here, before any run

    runs: dict[str, dict[tuple[int, int], dict]] = {name: {} for name in args.variants}
    for seed in args.seeds:
        agent = learned(args.world, seed, args.learn)
        for name, settings in args.variants.items():
            for replica in range(args.replicas):
                r = forked(agent, settings, seed, replica, args.trials)
                runs[name][(seed, replica)] = r
                print(f"seed {seed} {name} replica {replica}: {' '.join(map(str, r['actions']))} "
                      f"(oracle {' '.join(map(str, r['oracle']))})", flush=True)
    print()
    print("\n".join(report(runs, args.trials)))


if __name__ == "__main__":
    main()
