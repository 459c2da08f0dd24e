"""MiniGrid with the SBL agent and the baselines (issue 35 item 4): mean actions per trial.

For each environment (default Empty-6x6, Empty-8x8, DoorKey-5x5, as worlds/gym's MiniGrid
worlds: the egocentric view as blobs, a fixed layout per seed) and each agent (the SBL agent
given nothing, Q-learning, Dyna-Q, random; ``--privileged`` adds Dyna-Q on the true state),
runs ``--trials`` trials per seed and prints the mean actions of trials ``--late`` (5-15),
how many of those trials reached the goal, the oracle's mean, and SBL's mean over
Q-learning's and over the oracle's (the targets: below 1 and at most 3). One process per run,
``--jobs`` at a time.

    python benchmarks/against_rl.py [--envs Empty-6x6,Empty-8x8,DoorKey-5x5] [--seeds 1-5]
        [--trials 15] [--late 5-15] [--agents sbl,q-learning,dyna-q,random] [--jobs 2]
        [--motion | --no-motion] [--agent JSON]

``--agent`` takes AgentConfig fields for the SBL agent, e.g. ``'{"motion": true, "home_sweep": true}'``.
"""

from __future__ import annotations

import argparse
import multiprocessing
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.common import agent_settings, seed_list


def run(job: tuple) -> tuple:
    env, agent, seed, trials, motion, settings = job
    from engine.agent import Agent, AgentConfig, Witness
    from engine.baselines import make_baseline
    from worlds.gym import minigrid_world

    world = minigrid_world(f"MiniGrid-{env}-v0")
    if agent == "sbl":
        own = {} if motion is None else {"motion": motion}  # None: the agent's default
        runner = Agent(world, config=AgentConfig(seed=seed, **{**own, **settings}), witness=Witness(world))
    elif agent == "dyna-q-true":
        runner = make_baseline("dyna-q", world, seed=seed, witness=Witness(world), state="true")
    else:
        runner = make_baseline(agent, world, seed=seed, witness=Witness(world))
    rows = runner.run_trials(trials)
    return env, agent, seed, [r.actions for r in rows], [r.reached for r in rows], [r.oracle for r in rows]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--envs", default="Empty-6x6,Empty-8x8,DoorKey-5x5")
    ap.add_argument("--seeds", default="1-5")
    ap.add_argument("--trials", type=int, default=15)
    ap.add_argument("--late", default="5-15")
    ap.add_argument("--agents", default="sbl,q-learning,dyna-q,random")
    ap.add_argument("--privileged", action="store_true", help="also Dyna-Q on the true state")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--motion", action=argparse.BooleanOptionalAction, default=None,
                    help="the SBL agent with (--motion) or without (--no-motion) its learned "
                         "motion (AgentConfig.motion; default: the agent's, on where percepts are "
                         "measured)")
    ap.add_argument("--agent", type=agent_settings, default={}, metavar="JSON",
                    help='AgentConfig fields for the SBL agent, e.g. \'{"motion": true, "home_sweep": true}\'')
    args = ap.parse_args(argv)
    lo, hi = (int(x) for x in args.late.split("-"))
    agents = args.agents.split(",") + (["dyna-q-true"] if args.privileged else [])
    for env in args.envs.split(","):  # each environment's table as soon as its runs are done
        jobs = [(env, a, s, args.trials, args.motion, args.agent) for a in agents for s in seed_list(args.seeds)]
        if args.jobs > 1:
            with multiprocessing.Pool(args.jobs) as pool:
                results = pool.map(run, jobs)
        else:
            results = [run(j) for j in jobs]
        table: dict[tuple[str, str], list[tuple]] = {}
        for e, agent, _seed, actions, reached, oracle in results:
            table.setdefault((e, agent), []).append((actions[lo - 1:hi], reached[lo - 1:hi], oracle[lo - 1:hi]))
        means = {}
        print(f"{env}, trials {lo}-{hi}, seeds {args.seeds}:")
        for agent in agents:
            runs = table[(env, agent)]
            acts = [x for a, _, _ in runs for x in a]
            got = sum(x for _, r, _ in runs for x in r)
            oracle = [o for _, _, os_ in runs for o in os_ if o is not None]
            means[agent] = statistics.mean(acts)
            label = agent + (" (true state, privileged)" if agent == "dyna-q-true" else "")
            print(f"  {label:34s} mean {statistics.mean(acts):7.1f}  median {statistics.median(acts):6.1f}"
                  f"  reached {got}/{len(acts)}  oracle mean {statistics.mean(oracle):.1f}", flush=True)
        if "sbl" in means and "q-learning" in means:
            o = statistics.mean(o for _, _, os_ in table[(env, 'sbl')] for o in os_ if o is not None)
            print(f"  sbl / q-learning {means['sbl'] / means['q-learning']:.2f} (target below 1); "
                  f"sbl / oracle {means['sbl'] / o:.2f} (target at most 3)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
