"""E5, the water maze with a fixed platform (paper Figs. 10, 11): actions per trial.

Each run is ``sbl run`` of the built-in water maze (``--quick``: the scripted grid maze,
examples/worlds/grid_maze.sbl) for 9 trials, the SBL agent given nothing; the start moves at
trials 1, 4 and 7; 10 random actions follow each success. The paper's claim, judged per run:
"after about four trials the robot goes to the platform directly" — we call a trial direct
when it takes at most ``DIRECT`` times the oracle's fewest actions from its start, and the
claim met by a run when trials 5-9 are direct on the whole (their actions over the oracle's,
summed, at most ``DIRECT``), the measure docs/agent.md reports. The paper reports no
statistics and no oracle.
"""

from __future__ import annotations

import math
import statistics

from .common import GRID_MAZE
from .harness import Claim, Summary
from .water import as_run, changed, csv_row, draw, run_one

NAME = "e5"
TITLE = "water maze, fixed platform (Figs. 10, 11): actions per trial"
PUBLISHED = ("Fig. 10: 3 experiments x 9 trials, the start moved at trials 1, 4 and 7; the "
             "actions per trial fall, and after about four trials the robot goes to the "
             "platform directly (a figure; no statistics, no oracle)")
TRIALS = 9
DIRECT = 2.0
LATE = (5, 9)


def tasks(seeds: list[int], quick: bool) -> list[dict]:
    return [{"seed": s, "world": str(GRID_MAZE) if quick else None, "quick": quick} for s in seeds]


def run_task(task: dict) -> dict:
    return csv_row(run_one(task["world"], task["seed"], {}, TRIALS))


def late_ratio(run: dict) -> float:
    lo, hi = LATE
    oracle = run["oracle"][lo - 1:hi]
    if any(o is None for o in oracle) or not sum(oracle):
        return float("nan")
    return sum(run["actions"][lo - 1:hi]) / sum(oracle)


def summarise(rows: list[dict], quick: bool) -> Summary:
    runs = [as_run(r) for r in rows]
    n = len(runs)
    ratios = [late_ratio(r) for r in runs]
    direct = sum(x <= DIRECT for x in ratios if not math.isnan(x))
    first_direct = []
    for r in runs:
        ok = [i + 1 for i in range(TRIALS) if r["oracle"][i] and r["actions"][i] <= DIRECT * r["oracle"][i]]
        # the first trial from which every later trial is direct
        k = next((t for t in range(1, TRIALS + 1) if all(u in ok for u in range(t, TRIALS + 1))), None)
        first_direct.append(k)
    below = sum(statistics.mean(r["actions"][4:]) < r["actions"][0] for r in runs)
    reached = sum(all(r["reached"]) for r in runs)
    fd = [k for k in first_direct if k is not None]
    data = {"runs": n, "direct": DIRECT, "late": LATE, "late_over_oracle": ratios,
            "late_over_oracle_median": statistics.median(ratios),
            "runs_direct_late": direct, "first_direct_trial": first_direct,
            "mean_actions": [statistics.mean(r["actions"][i] for r in runs) for i in range(TRIALS)],
            "median_actions": [statistics.median(r["actions"][i] for r in runs) for i in range(TRIALS)],
            "runs_late_below_trial_1": below, "runs_every_trial_reached": reached}
    claims = [
        Claim("direct after about four trials",
              "3 of 3 experiments (Fig. 10, by eye)",
              f"trials 5-9 within {DIRECT:g}x the oracle in {direct} of {n} runs (median "
              f"{statistics.median(ratios):.2f}x)", "holds" if direct * 2 > n else "differs"),
        Claim("the trial from which every trial is direct", "about 4",
              f"median {statistics.median(fd):g}, in {len(fd)} of {n} runs" if fd
              else f"none in {n} runs"),
        Claim("actions per trial fall", "yes",
              f"trials 5-9 below trial 1 (their mean) in {below} of {n} runs",
              "holds" if below * 2 > n else "differs"),
        Claim("every trial reached the platform", "yes", f"{reached} of {n} runs"),
        Claim("median actions per trial", "(a figure)",
              " ".join(f"{x:g}" for x in data["median_actions"])),
    ]
    marks = [t for t in changed(runs[0]["start"]) if t > 1]
    fig = draw(runs, ("grid maze (quick)" if quick else "water maze") + ": fixed platform (E5)",
               marks, "dotted: the start moved")
    return Summary(data, claims, fig, [f"a trial is direct within {DIRECT:g}x the oracle's fewest actions"])
