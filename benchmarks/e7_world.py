"""E7 in one world: the SBL agent against the baselines, for a row of docs/experiments.md.

``sbl experiment e7`` runs all six worlds with every agent, hours on a 2-core machine for the
arena's; this runs the same tasks (engine/replication/e7.py: the same worlds, trial protocol,
seeds and baselines) for one world and the agents asked, and prints E7's measure: the mean
actions a trial of the late trials (5 on) in a fixed world, of the trials after a move (4-9)
in a moved one, per seed and over the seeds.

    python benchmarks/e7_world.py ["water maze, moved"] [--seeds 1-3]
                                  [--agents sbl,q-learning,dyna-q] [--trials 30] [--save FILE]
                                  [--motion | --no-motion] [--agent JSON]

``--agent`` takes AgentConfig fields for the SBL agent, e.g. ``'{"motion": true, "home_sweep": true}'``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main() -> None:
    from tqdm import tqdm

    from benchmarks.common import agent_settings
    from engine.replication import e7
    from engine.replication.harness import parse_seeds

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("world", nargs="?", default="water maze, moved",
                    help=f"one of: {', '.join(e7.WORLDS)} (default: water maze, moved)")
    ap.add_argument("--seeds", default="1-3", help="numbers and ranges, comma-separated (default 1-3)")
    ap.add_argument("--agents", default="sbl,q-learning,dyna-q",
                    help=f"comma-separated, of: {', '.join(e7.AGENTS + (e7.PRIVILEGED,))}")
    ap.add_argument("--trials", type=int, default=e7.TRIALS, help=f"trials a run (default {e7.TRIALS})")
    ap.add_argument("--save", metavar="FILE", help="write every run to FILE (JSON)")
    ap.add_argument("--motion", action=argparse.BooleanOptionalAction, default=None,
                    help="the SBL agent with (--motion) or without (--no-motion) its learned "
                         "motion (AgentConfig.motion; default: the agent's, on where percepts are "
                         "measured)")
    ap.add_argument("--agent", type=agent_settings, default={}, metavar="JSON",
                    help='AgentConfig fields for the SBL agent, e.g. \'{"motion": true, "home_sweep": true}\'')
    args = ap.parse_args()
    if args.world not in e7.WORLDS:
        ap.error(f"unknown world {args.world!r}; one of: {', '.join(e7.WORLDS)}")
    agents = [a.strip() for a in args.agents.split(",") if a.strip()]
    bad = [a for a in agents if a not in e7.AGENTS + (e7.PRIVILEGED,)]
    if bad or not agents:
        ap.error(f"unknown agent {bad[0]!r}" if bad else "no agent given")
    try:
        seeds = parse_seeds(args.seeds)
    except ValueError as e:
        ap.error(str(e))
    if args.trials < 9:
        ap.error(f"--trials must be at least 9 (the trials after the moves), not {args.trials}")

    moved = "moved" in args.world
    measured = e7.AFTER_MOVE if moved else tuple(range(e7.LATE_FROM, args.trials + 1))
    what = "trials 4-9 (after the moves)" if moved else f"trials {e7.LATE_FROM}-{args.trials}"
    rows = []
    tasks = [{"seed": s, "world": args.world, "agent": a, "trials": args.trials, "motion": args.motion,
              "settings": args.agent}
             for s in seeds for a in agents]
    for task in tqdm(tasks, desc="e7", unit="run"):
        row = e7.run_task(task)
        rows.append(row)
        mean = statistics.mean(row["actions"][t - 1] for t in measured)
        tqdm.write(f"seed {row['seed']} {row['agent']}: {mean:.1f} a trial over {what}; "
                   f"trials {' '.join(map(str, row['actions']))}")
        if args.save:
            Path(args.save).write_text(json.dumps(rows))
    print(f"\n{args.world}, seeds {args.seeds}, {args.trials} trials: mean actions a trial over {what}")
    means = {}
    for a in agents:
        vals = [r["actions"][t - 1] for r in rows if r["agent"] == a for t in measured]
        means[a] = statistics.mean(vals)
        per = [statistics.mean(r["actions"][t - 1] for t in measured) for r in rows if r["agent"] == a]
        print(f"  {a:>20}: {means[a]:7.1f}   (per seed {', '.join(f'{m:.1f}' for m in per)})")
    if "sbl" in means and moved and "q-learning" in means and "dyna-q" in means:
        ok = means["sbl"] <= means["q-learning"] / 4 and means["sbl"] < means["dyna-q"]
        print(f"  E7's claim (SBL at most 1/4 of Q-learning's and below Dyna-Q's): "
              f"{'holds' if ok else 'does not hold'} "
              f"({means['sbl'] / means['q-learning']:.2f} of Q-learning's)")


if __name__ == "__main__":
    main()
