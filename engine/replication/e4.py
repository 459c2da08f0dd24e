"""E4, fault tolerance (paper Table 1): five configurations of sensors and faults; max rules,
average active rules, average actions.

Each run is the SBL agent (given nothing) in the water maze (``--quick``: the scripted grid
maze) for ``TRIALS`` trials; a trial ends when the agent stands on the hidden platform, a
target it tracks through the goal scenes it recorded (our stopping rule for the paper's
"successful tracking of several randomly assigned targets": ``TRIALS`` targets reached from
the world's starts, which move at trials 1 and 4). The configurations: (1) the camera's
existence, size and location and the IR range; (2) + a constant sensor; (3) + a constant and
a random sensor; (4) as 3, the camera flipped 180 degrees at the start of trial ``FAULT_AT``
(after a good model); (5) as 3, left and right swapped at trial ``FAULT_AT``.

Max rules: every rule ever active (rejected and purged ones included); average rules: the
active rules averaged over the run's actions; actions: all the run's actions. Every
configuration runs both ways of ``max_causes``: 1 (``AGENT_MAX_CAUSES``, one pair per
surprise: the strongest cause) and none (SPEC M5/M7: one pair for every cause). A run whose
model passes ``BLOWUP`` active rules (``QUICK_BLOWUP`` with ``--quick``) is stopped there and
reported as exploded.
"""

from __future__ import annotations

import statistics

import numpy as np

from .common import arena_text, figure, grid_text, learner_for, png, with_lines, world_from_text
from .harness import Claim, Summary

NAME = "e4"
TITLE = "fault tolerance (Table 1): five configurations, max and average rules, actions"
PUBLISHED = ("Table 1: configuration 1 (existence, size, location, range) averages 148 active "
             "rules with 420 explored; configurations 2-5 add a constant sensor, a random "
             "sensor, a camera flipped 180 degrees, left and right swapped; each run ends after "
             "the robot tracks several assigned targets; SBL recovers from both faults")
PAPER_AVG, PAPER_MAX = 148, 420
TRIALS, FAULT_AT = 6, 4
BLOWUP, QUICK_BLOWUP = 5000, 1000
CONFIGS = {
    1: ("minimal", 0, 0, None),
    2: ("+ constant", 1, 0, None),
    3: ("+ constant + random", 1, 1, None),
    4: ("+ camera flipped", 1, 1, "flip camera"),
    5: ("+ left/right swapped", 1, 1, "swap left right"),
}
CAUSES = {"1": 1, "all": None}


class _Blowup(Exception):
    pass


def tasks(seeds: list[int], quick: bool) -> list[dict]:
    return [{"seed": s, "config": c, "max_causes": m, "quick": quick}
            for m in CAUSES for c in CONFIGS for s in seeds]


def run_task(task: dict) -> dict:
    from engine.agent import Agent, AgentConfig, Witness

    seed, c, quick = task["seed"], task["config"], task["quick"]
    _, constants, randoms, fault = CONFIGS[c]
    events = (f"at trial {FAULT_AT}: {fault}",) if fault else ()
    text = with_lines(grid_text() if quick else arena_text(), constants=constants,
                      randoms=randoms, events=events)
    world = world_from_text(text)
    learner = learner_for(world, CAUSES[task["max_causes"]])
    agent = Agent(world, learner=learner, config=AgentConfig(seed=seed), witness=Witness(world))
    model = learner.model
    ever: set[str] = set()
    active_sum = [0, 0]

    def step(rec) -> None:
        active = model.rules("active")
        ever.update(r.name for r in active)
        active_sum[0] += len(active)
        active_sum[1] += 1
        if len(active) > (QUICK_BLOWUP if quick else BLOWUP):
            raise _Blowup

    exploded = False
    try:
        agent.run_trials(TRIALS, step)
    except _Blowup:
        exploded = True
    trials = agent.trials
    acts = [t.actions for t in trials]
    after = [t for t in trials if t.trial >= FAULT_AT]
    return {
        "seed": seed, "config": c, "max_causes": task["max_causes"], "exploded": exploded,
        "max_rules": len(ever), "avg_rules": active_sum[0] / max(1, active_sum[1]),
        "actions": active_sum[1], "trials": len(trials),
        "reached": sum(t.reached for t in trials), "trial_actions": acts,
        "oracle": [t.oracle if t.oracle is not None else -1 for t in trials],
        "recovered": (not exploded and len(after) == TRIALS - FAULT_AT + 1
                      and all(t.reached for t in after) and after[-1].actions < trials[0].actions),
    }


def summarise(rows: list[dict], quick: bool) -> Summary:
    blowup = QUICK_BLOWUP if quick else BLOWUP
    data: dict = {"trials": TRIALS, "fault_at": FAULT_AT, "blowup": blowup, "by": {}}
    claims = []
    table = {}
    for m in CAUSES:
        for c in CONFIGS:
            rs = [r for r in rows if r["config"] == c and r["max_causes"] == m]
            if not rs:
                continue
            ok = [r for r in rs if not r["exploded"]]
            d = {"runs": len(rs), "exploded": len(rs) - len(ok),
                 "max_rules": statistics.mean(r["max_rules"] for r in rs),
                 "avg_rules": statistics.mean(r["avg_rules"] for r in rs),
                 "actions": statistics.mean(r["actions"] for r in ok) if ok else None,
                 "reached_all": sum(r["reached"] == TRIALS for r in rs),
                 "recovered": sum(r["recovered"] for r in rs)}
            data["by"][f"{c} max_causes {m}"] = d
            table[m, c] = d
    for m in CAUSES:
        d1 = table.get((m, 1))
        if d1 is None:
            continue
        how = "one pair a surprise" if m == "1" else "a pair for every cause"
        if d1["exploded"]:
            measured = (f"exploded in {d1['exploded']} of {d1['runs']} runs (over {blowup} "
                        f"active rules, max {d1['max_rules']:.0f})")
            verdict = "differs"
        else:
            measured = f"avg {d1['avg_rules']:.0f}, max {d1['max_rules']:.0f}"
            within = (PAPER_AVG / 3 <= d1["avg_rules"] <= PAPER_AVG * 3
                      and PAPER_MAX / 3 <= d1["max_rules"] <= PAPER_MAX * 3)
            verdict = "holds" if within else "differs"
        claims.append(Claim(f"config 1, max_causes {m} ({how})",
                            f"avg {PAPER_AVG}, max {PAPER_MAX}", measured + " (magnitude: within 3x)",
                            "" if quick else verdict))
    for m in CAUSES:
        rows_m = [table.get((m, c)) for c in CONFIGS]
        if any(d is None for d in rows_m):
            continue
        claims.append(Claim(f"configs 1-5, max_causes {m}: avg / max rules, actions",
                            "(the paper's table gives config 1 only)",
                            "; ".join(f"{c}: {d['avg_rules']:.0f}/{d['max_rules']:.0f}/"
                                      f"{'-' if d['actions'] is None else round(d['actions'])}"
                                      for c, d in zip(CONFIGS, rows_m))))
        d2, d1 = table[m, 2], table[m, 1]
        if not d1["exploded"] and not d2["exploded"]:
            claims.append(Claim(f"constant sensor ignored (2 vs 1), max_causes {m}",
                                "no effect on learning", f"avg rules {d2['avg_rules']:.0f} vs "
                                f"{d1['avg_rules']:.0f}",
                                "holds" if abs(d2["avg_rules"] - d1["avg_rules"]) <= 0.1 * d1["avg_rules"] + 1
                                else "differs"))
        for c, what in ((4, "camera flip"), (5, "left/right swap")):
            d = table[m, c]
            claims.append(Claim(f"recovers from the {what}, max_causes {m}", "recovers",
                                f"{d['recovered']} of {d['runs']} runs (every trial after the "
                                f"fault reached, the last in fewer actions than trial 1)",
                                "holds" if d["recovered"] * 2 > d["runs"] else "differs"))
    fig, axes = figure(11, 4.2, cols=2)
    width = 0.38
    for i, m in enumerate(CAUSES):
        cs = [c for c in CONFIGS if (m, c) in table]
        x = np.array(cs, float) + (i - 0.5) * width
        axes[0].bar(x, [table[m, c]["avg_rules"] for c in cs], width,
                    label=f"average active, max_causes {m}", color=f"C{i}")
        axes[0].scatter(x, [table[m, c]["max_rules"] for c in cs], marker="_", s=200,
                        color=f"C{i}", label=f"max (explored), max_causes {m}")
        acts = [table[m, c]["actions"] or 0 for c in cs]
        axes[1].bar(x, acts, width, color=f"C{i}", label=f"max_causes {m}")
    axes[0].axhline(PAPER_AVG, color="k", ls=":", lw=1, label=f"paper, config 1: avg {PAPER_AVG}")
    axes[0].axhline(PAPER_MAX, color="k", ls="--", lw=1, label=f"paper, config 1: max {PAPER_MAX}")
    axes[0].set_yscale("log")
    axes[0].set_ylabel("rules (log scale)")
    axes[1].set_ylabel(f"actions in {TRIALS} trials (runs not exploded)")
    for ax in axes:
        ax.set_xticks(list(CONFIGS), [f"{c}\n{CONFIGS[c][0]}" for c in CONFIGS], fontsize=7)
        ax.grid(True, alpha=0.3, axis="y")
        ax.legend(fontsize=7)
    axes[0].set_title(("grid maze (quick)" if quick else "water maze") + ": Table 1, rules")
    axes[1].set_title("Table 1, actions")
    notes = [(f"{TRIALS} trials a run, faults at trial {FAULT_AT}; a run over {blowup} active "
              "rules is stopped and counted as exploded")]
    return Summary(data, claims, png(fig), notes)
