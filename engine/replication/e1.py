"""E1, scalability in actions (paper Fig. 7): rules at convergence against the number of actions.

The actions are added one by one, in the paper's order (forward, backward, left, right,
large_left, large_right); with the first k of them the learner (the SBL agent's, given
nothing) is fed random actions, drawn from the seed, until no surprise has come for
``WINDOW`` actions in a row (convergence) or ``CAP`` actions have been taken; its active
rules then are the point of k. A line is fitted through the points of each seed and through
all of them (pooled), with R². ``--quick``: the scripted grid maze, its four actions.
"""

from __future__ import annotations

import statistics

import numpy as np

from .common import (
    ALL_ACTIONS,
    Counter,
    arena_text,
    figure,
    fmt,
    grid_text,
    learner_for,
    linear_fit,
    png,
    with_lines,
    world_from_text,
)
from .harness import Claim, Summary

NAME = "e1"
TITLE = "scalability in actions (Fig. 7): rules at convergence against the number of actions"
PUBLISHED = ("Fig. 7: the number of rules grows linearly with the number of actions, as "
             "forward, backward, left, right, large left and large right are added in turn "
             "(a figure, no numbers)")
#: no surprise for this many actions in a row is convergence; at most CAP actions
WINDOW, CAP = 50, 800
QUICK_WINDOW, QUICK_CAP = 40, 600
#: the claim holds when the pooled fit's R² is at least this and its slope positive
R2_LINEAR = 0.8


def tasks(seeds: list[int], quick: bool) -> list[dict]:
    n = 4 if quick else len(ALL_ACTIONS)
    return [{"seed": s, "actions": k, "quick": quick} for s in seeds for k in range(1, n + 1)]


def run_task(task: dict) -> dict:
    seed, k, quick = task["seed"], task["actions"], task["quick"]
    actions = ALL_ACTIONS[:k]
    text = with_lines(grid_text() if quick else arena_text(), actions=actions)
    world = world_from_text(text)
    learner = learner_for(world)
    window, cap = (QUICK_WINDOW, QUICK_CAP) if quick else (WINDOW, CAP)
    rng = np.random.default_rng([seed, k, 1])
    scene = world.reset(seed=seed)
    count = Counter(learner)
    quiet = steps = 0
    while steps < cap and quiet < window:
        a = actions[int(rng.integers(k))]
        after = world.act(a)
        events = learner.observe(scene, a, after)
        scene = after
        steps += 1
        quiet = 0 if any(e.kind == "surprised" for e in events) else quiet + 1
        count()
    active, explored, _ = count()
    return {"seed": seed, "actions": k, "rules": active, "explored": explored,
            "steps": steps, "converged": quiet >= window}


def summarise(rows: list[dict], quick: bool) -> Summary:
    seeds = sorted({r["seed"] for r in rows})
    ks = sorted({r["actions"] for r in rows})
    per_seed = {}
    for s in seeds:
        pts = sorted((r["actions"], r["rules"]) for r in rows if r["seed"] == s)
        a, b, r2 = linear_fit([p[0] for p in pts], [p[1] for p in pts])
        per_seed[s] = {"slope": a, "intercept": b, "r2": r2}
    a, b, r2 = linear_fit([r["actions"] for r in rows], [r["rules"] for r in rows])
    means = {k: statistics.mean(r["rules"] for r in rows if r["actions"] == k) for k in ks}
    a_m, b_m, r2_m = linear_fit(list(means), list(means.values()))
    converged = sum(r["converged"] for r in rows)
    r2s = [v["r2"] for v in per_seed.values() if v["r2"] == v["r2"]]
    data = {"window": QUICK_WINDOW if quick else WINDOW, "cap": QUICK_CAP if quick else CAP,
            "mean_rules": means, "pooled": {"slope": a, "intercept": b, "r2": r2},
            "means_fit": {"slope": a_m, "intercept": b_m, "r2": r2_m},
            "per_seed": per_seed, "converged": converged, "runs": len(rows)}
    holds = a > 0 and r2_m >= R2_LINEAR
    claims = [
        Claim("rules against actions", "linear (Fig. 7)",
              f"slope {a:.1f} rules an action; R² {r2_m:.2f} of the means, {r2:.2f} pooled",
              "holds" if holds else "differs"),
        Claim("R² per seed", "(not given)",
              f"median {statistics.median(r2s):.2f}, min {min(r2s):.2f}" if r2s else "n/a"),
        Claim("runs converged", "(every run, by its definition)",
              f"{converged} of {len(rows)} (no surprise in {data['window']} actions, "
              f"cap {data['cap']})"),
    ]
    fig, ax = figure(6.5, 4.2)
    for s in seeds:
        pts = sorted((r["actions"], r["rules"]) for r in rows if r["seed"] == s)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "-", color="grey", alpha=0.35, lw=0.8)
    ax.plot(ks, [means[k] for k in ks], "o", color="C0", label=f"mean of {len(seeds)} seeds")
    xs = np.array([ks[0], ks[-1]], float)
    ax.plot(xs, a_m * xs + b_m, "--", color="C1", label=f"linear fit, R² {r2_m:.2f}")
    names = ["fwd", "+bwd", "+left", "+right", "+large L", "+large R"]
    ax.set_xticks(ks, [f"{k}\n{names[k - 1]}" for k in ks])
    ax.set_xlabel("number of actions")
    ax.set_ylabel("active rules at convergence")
    ax.set_title(("grid maze (quick)" if quick else "arena") + ": scalability in actions")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    notes = [(f"grey: each seed; convergence: no surprise in {data['window']} actions (at most "
              f"{data['cap']})")]
    return Summary(data, claims, png(fig), notes)


__all__ = ["NAME", "PUBLISHED", "TITLE", "fmt", "run_task", "summarise", "tasks"]
