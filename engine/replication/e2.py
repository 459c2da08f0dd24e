"""E2, constant sensors (paper Fig. 8): rules against actions executed with 1, 2 and 3 constant
sensors added, on one fixed action sequence.

Each seed draws a sequence of 50 actions (forward, backward, left, right) and repeats it
(``REPS`` times; the paper repeats its 50 actions too). The same seed runs with 0, 1, 2 and 3
``constant 5`` sensors, paired: the arena's noise is drawn from the same seed, so only the
sensors differ. The tolerance of "the curves coincide" is the noise of the other sensors,
measured: the same sequence run with 0 constant sensors and the arena's noise drawn from
another seed (``seed + 1000``). Every extra sensor takes a draw from the world's generator
in each scene (worlds/arena.py), so 1, 2 and 3 constant sensors are as many other draws of
that noise: the paper's "slight change ... caused by noisy sensing". The claim holds for a
number of constant sensors when its mean absolute difference from the 0-sensor curve, over
the actions and seeds, is within the noise's mean plus two standard errors (over the seeds),
and no active rule ever names a constant sensor.
"""

from __future__ import annotations

import statistics

import numpy as np

from .common import figure, label_rules_against_actions, png, sequence_run
from .harness import Claim, Summary

NAME = "e2"
TITLE = "constant sensors (Fig. 8): rules against actions with 1, 2, 3 constant sensors"
PUBLISHED = ("Fig. 8: the curves of rules against actions executed for 1, 2 and 3 constant "
             "sensors are almost identical; the slight differences come from the noise of the "
             "other sensors; constant sensors never enter a rule (a figure, no numbers)")
REPS, QUICK_REPS = 6, 4
NOISE_SEED = 1000


def tasks(seeds: list[int], quick: bool) -> list[dict]:
    out = []
    for s in seeds:
        out += [{"seed": s, "constants": c, "quick": quick} for c in range(4)]
        out.append({"seed": s, "constants": 0, "world_seed": s + NOISE_SEED, "quick": quick})
    return out


def run_task(task: dict) -> dict:
    return sequence_run(task, QUICK_REPS if task["quick"] else REPS)


def mean_abs(a: list[int], b: list[int]) -> float:
    return float(np.mean(np.abs(np.asarray(a, float) - np.asarray(b, float))))


def summarise(rows: list[dict], quick: bool) -> Summary:
    seeds = sorted({r["seed"] for r in rows})
    base = {r["seed"]: r for r in rows if r["constants"] == 0 and r["world_seed"] == r["seed"]}
    noise = {r["seed"]: r for r in rows if r["world_seed"] != r["seed"]}
    per_seed = [mean_abs(noise[s]["active"], base[s]["active"]) for s in seeds]
    noise_diff = statistics.mean(per_seed)
    se = statistics.stdev(per_seed) / len(per_seed) ** 0.5 if len(per_seed) > 1 else 0.0
    tolerance = noise_diff + 2 * se
    data: dict = {"actions": rows[0]["actions"], "noise": noise_diff, "noise_se": se,
                  "tolerance": tolerance, "by_constants": {}}
    claims = [Claim("tolerance: the noise of the other sensors", "(not given)",
                    f"{noise_diff:.2f} ± {se:.2f} rules (mean |difference| ± its standard error: "
                    f"0 constant sensors, the arena's noise from another seed); tolerance "
                    f"{tolerance:.2f}")]
    for c in (1, 2, 3):
        runs = {r["seed"]: r for r in rows if r["constants"] == c}
        diff = statistics.mean(mean_abs(runs[s]["active"], base[s]["active"]) for s in seeds)
        named = max(max(runs[s]["mention"]) for s in seeds)
        same = sum(runs[s]["active"] == base[s]["active"] for s in seeds)
        data["by_constants"][c] = {"mean_abs_difference": diff, "max_rules_naming_constant": named,
                                   "identical_runs": same}
        ok = diff <= tolerance and named == 0
        claims.append(Claim(f"{c} constant sensor{'s' * (c > 1)} against 0",
                            "almost identical; never in a rule",
                            f"mean |difference| {diff:.2f} rules; identical in {same} of "
                            f"{len(seeds)} seeds; {named} rules name one",
                            "holds" if ok else "differs"))
    fig, ax = figure(7.5, 4.2)
    n = rows[0]["actions"]
    x = np.arange(1, n + 1)
    for c, style in zip(range(4), ("-", "--", "-.", ":")):
        curves = np.array([r["active"] for r in rows if r["constants"] == c and r["world_seed"] == r["seed"]])
        ax.plot(x, curves.mean(axis=0), style, lw=1.4,
                label=f"{c} const." if c else "0 const. (reference)")
    nc = np.array([noise[s]["active"] for s in seeds])
    ax.plot(x, nc.mean(axis=0), color="grey", lw=0.8, alpha=0.7, label="0 const., other noise")
    label_rules_against_actions(ax, seeds, quick, "constant sensors")
    return Summary(data, claims, png(fig), [f"a sequence of 50 actions repeated: {n} actions"])
