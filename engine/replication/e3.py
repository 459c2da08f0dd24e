"""E3, random sensors (paper Fig. 9): rules against actions executed with 1, 2 and 3 random
sensors added, on one fixed action sequence.

As E2 (engine/replication/e2.py), with ``random 0 100`` sensors, and 0 random sensors as
the reference, paired by seed. Three claims: the early explosion (the peak of active rules
in the first ``EARLY`` actions above the reference's), the random features flagged
irrelevant and their rules rejected (after ``N`` actions no active rule names a random
sensor, in at least 9 of 10 seeds: the issue's target for M8), and a tail that grows no
faster than the reference's (the slope of a line through the last third of the curve).
"""

from __future__ import annotations

import statistics

import numpy as np

from .common import figure, label_rules_against_actions, linear_fit, png, sequence_run
from .harness import Claim, Summary

NAME = "e3"
TITLE = "random sensors (Fig. 9): rules against actions with 1, 2, 3 random sensors"
PUBLISHED = ("Fig. 9: with 1, 2 and 3 random sensors the rules first grow fast (more with more "
             "sensors), then contradictions and feature relevance reject them and the random "
             "sensors are ignored; the tail of each curve is about linear (a figure, no numbers)")
#: the sequence of 50 actions repeated: N = 50 * REPS actions
REPS, QUICK_REPS = 20, 6
EARLY = 100
#: share of seeds in which no active rule names a random sensor after N actions
IGNORED_SHARE = 0.9


def tasks(seeds: list[int], quick: bool) -> list[dict]:
    return [{"seed": s, "randoms": k, "quick": quick} for s in seeds for k in range(4)]


def run_task(task: dict) -> dict:
    return sequence_run(task, QUICK_REPS if task["quick"] else REPS)


def tail_slope(curve: list[int]) -> float:
    n = len(curve)
    xs = list(range(n - n // 3, n))
    return linear_fit(xs, curve[n - n // 3:])[0]


def summarise(rows: list[dict], quick: bool) -> Summary:
    seeds = sorted({r["seed"] for r in rows})
    n = rows[0]["actions"]
    by = {(r["seed"], r["randoms"]): r for r in rows}
    data: dict = {"actions": n, "early": EARLY, "by_randoms": {}}
    claims = []
    base_peak = {s: max(by[s, 0]["active"][:EARLY]) for s in seeds}
    base_tail = statistics.mean(tail_slope(by[s, 0]["active"]) for s in seeds)
    base_made = {s: by[s, 0]["explored"][EARLY - 1] for s in seeds}
    for k in (1, 2, 3):
        peaks = [max(by[s, k]["active"][:EARLY]) for s in seeds]
        made = [by[s, k]["explored"][EARLY - 1] for s in seeds]
        above = sum(m > base_made[s] for m, s in zip(made, seeds))
        above_peak = sum(p > base_peak[s] for p, s in zip(peaks, seeds))
        clean = sum(by[s, k]["mention"][-1] == 0 for s in seeds)
        last_named = []
        for s in seeds:
            m = by[s, k]["mention"]
            last = max((i + 1 for i, v in enumerate(m) if v), default=0)
            last_named.append(last)
        slope = statistics.mean(tail_slope(by[s, k]["active"]) for s in seeds)
        data["by_randoms"][k] = {
            "explored_early": statistics.mean(made),
            "reference_explored_early": statistics.mean(base_made.values()),
            "seeds_explored_above_reference": above,
            "peak_early": statistics.mean(peaks), "reference_peak": statistics.mean(base_peak.values()),
            "seeds_peak_above_reference": above_peak, "seeds_clean_at_end": clean,
            "last_action_naming_random_median": statistics.median(last_named),
            "tail_slope": slope, "reference_tail_slope": base_tail,
            "active_at_end": statistics.mean(by[s, k]["active"][-1] for s in seeds)}
        sk = f"{k} random sensor{'s' * (k > 1)}"
        claims.append(Claim(f"{sk}: early explosion", "rules grow fast at first",
                            f"{statistics.mean(made):.0f} rules made in the first {EARLY} actions "
                            f"against {statistics.mean(base_made.values()):.0f} without (more in "
                            f"{above} of {len(seeds)} seeds); active peak "
                            f"{statistics.mean(peaks):.0f} against "
                            f"{statistics.mean(base_peak.values()):.0f}",
                            "holds" if above * 2 > len(seeds) else "differs"))
        claims.append(Claim(f"{sk}: ignored after {n} actions", "random sensors ignored",
                            f"no active rule names one in {clean} of {len(seeds)} seeds (target "
                            f"{IGNORED_SHARE:.0%}); last named at action "
                            f"{statistics.median(last_named):.0f} (median)",
                            "holds" if clean >= IGNORED_SHARE * len(seeds) else "differs"))
        claims.append(Claim(f"{sk}: tail", "about linear",
                            f"slope {slope:+.3f} rules an action over the last third "
                            f"(without random sensors {base_tail:+.3f})"))
    fig, ax = figure(7.5, 4.2)
    x = np.arange(1, n + 1)
    for k, style in zip(range(4), (":", "-", "--", "-.")):
        curves = np.array([by[s, k]["active"] for s in seeds])
        ax.plot(x, curves.mean(axis=0), style, lw=1.3 if k else 1.0,
                color="grey" if k == 0 else f"C{k - 1}",
                label=f"{k} rand." if k else "0 rand. (reference)")
    label_rules_against_actions(ax, seeds, quick, "random sensors")
    return Summary(data, claims, png(fig), [f"a sequence of 50 actions repeated: {n} actions"])
