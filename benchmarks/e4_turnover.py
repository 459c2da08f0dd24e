"""Where E4's "max rules" come from: every rule ever active, by how it was made and how it left (a diagnostic).

E4 (engine/replication/e4.py, docs/experiments.md) counts as "max rules" every rule ever
active in a run, and finds ten times the paper's average over it where the paper has 2.8
times. This script runs E4's own runs (the same world, configuration, seed and agent, with
``max_causes`` 1, the default) and splits that count by what made each rule (created from a
surprise, split from a pair, refined from a rule: the model's ``origin``) and by what took it
out of the active model (its lineage node's ``fate``: replaced by its refinement or its split,
rejected as naming an irrelevant feature or on consecutive failure). It also counts the
rules whose statement was made more than once (a purge by forced relevance lifts the block on
re-creating a rule, M8 (4)). ``--quick``: the scripted grid maze, as ``sbl experiment e4
--quick``.

    python benchmarks/e4_turnover.py [--config 1] [--seeds 1-10] [--quick]

docs/experiments.md (E4) quotes its figures for configuration 1, arena seeds 1-10.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from collections import Counter
from pathlib import Path

# the project comes before benchmarks/, whose engine.py would shadow the engine package
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.common import seed_list
from engine.replication import e4
from engine.replication.common import arena_text, grid_text, learner_for, with_lines, world_from_text

#: the columns printed, in order
FIELDS = ("ever_active", "created", "split", "refined", "made_again", "left_refined",
          "left_split", "left_irrelevant", "left_failure", "left_other", "final_active", "avg_active")


def turnover(seed: int, config: int, quick: bool = False) -> dict:
    """One E4 run (``max_causes`` 1) and where its rules came from and went."""
    from engine.agent import Agent, AgentConfig, Witness

    _, constants, randoms, fault = e4.CONFIGS[config]
    events = (f"at trial {e4.FAULT_AT}: {fault}",) if fault else ()
    text = with_lines(grid_text() if quick else arena_text(), constants=constants,
                      randoms=randoms, events=events)
    world = world_from_text(text)
    learner = learner_for(world, 1)
    agent = Agent(world, learner=learner, config=AgentConfig(seed=seed), witness=Witness(world))
    model = learner.model
    origin: dict[str, str] = {}
    statement: dict[str, str] = {}
    left: Counter = Counter()
    prev: set[str] = set()
    active_sum = [0, 0]

    def step(rec) -> None:
        nonlocal prev
        active = model.rules("active")
        now = {r.name for r in active}
        for r in active:
            if r.name not in origin:
                origin[r.name] = r.origin
                statement[r.name] = str(r.rule).split(": ", 1)[1]  # without its name
        for name in prev - now:
            node = model.lineage.nodes[name]
            left[(node.get("status"), (node.get("fate") or {}).get("reason", ""))] += 1
        prev = now
        active_sum[0] += len(active)
        active_sum[1] += 1

    agent.run_trials(e4.TRIALS, step)
    made = Counter(origin.values())
    known = {("trace", "refined"): "left_refined", ("trace", "split"): "left_split",
             ("rejected", "irrelevant feature"): "left_irrelevant",
             ("rejected", "consecutive failure"): "left_failure"}
    out = {"ever_active": len(origin), "created": made["created"], "split": made["split"],
           "refined": made["refined"],
           "made_again": len(statement) - len(set(statement.values())),
           "final_active": len(prev), "avg_active": active_sum[0] / max(1, active_sum[1])}
    for key in known.values():
        out[key] = 0
    out["left_other"] = 0
    for key, n in left.items():
        out[known.get(key, "left_other")] += n
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", type=int, choices=sorted(e4.CONFIGS), default=1,
                    help="E4's configuration (default 1, the paper's 148 / 420)")
    ap.add_argument("--seeds", type=seed_list, default=list(range(1, 11)),
                    help="seeds: numbers and ranges such as 1-10, comma-separated (default 1-10)")
    ap.add_argument("--quick", action="store_true", help="the scripted grid maze")
    args = ap.parse_args(argv)
    rows = []
    print("seed " + " ".join(f"{f:>15}" for f in FIELDS))
    for s in args.seeds:
        r = turnover(s, args.config, args.quick)
        rows.append(r)
        print(f"{s:>4} " + " ".join(f"{r[f]:>15.1f}" if f == "avg_active" else f"{r[f]:>15}"
                                    for f in FIELDS), flush=True)
    print("mean " + " ".join(f"{statistics.mean(r[f] for r in rows):>15.1f}" for f in FIELDS))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
