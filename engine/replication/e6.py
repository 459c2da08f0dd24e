"""E6, the water maze with the platform moved (paper Figs. 12, 13): actions per trial.

Each run is ``sbl run examples/worlds/water_maze_moved.sbl --trials 9`` (``--quick``:
grid_maze_moved.sbl), the SBL agent given nothing; the platform moves at trials 4 and 7.
The paper's claim, judged per move: after a move SBL tries its goal scenes, concludes the
platform moved, and finds the new place in fewer actions than the first discovery (trial 1,
made knowing nothing). The paper's run took 42 random actions to the first discovery.
"""

from __future__ import annotations

import statistics

from .common import GRID_MAZE_MOVED
from .harness import Claim, Summary
from .water import as_run, changed, csv_row, draw, run_one

NAME = "e6"
TITLE = "water maze, platform moved (Figs. 12, 13): actions per trial"
PUBLISHED = ("Fig. 12: the platform moved at trials 4 and 7; the first discovery took 42 random "
             "actions; after a move the robot tries its goal scenes, concludes the platform "
             "moved and finds the new place with fewer actions than the first time (a figure)")
TRIALS = 9
PAPER_FIRST = 42


def world_path(quick: bool) -> str:
    from pathlib import Path

    if quick:
        return str(GRID_MAZE_MOVED)
    return str(Path(GRID_MAZE_MOVED).with_name("water_maze_moved.sbl"))


def tasks(seeds: list[int], quick: bool) -> list[dict]:
    return [{"seed": s, "world": world_path(quick), "quick": quick} for s in seeds]


def run_task(task: dict) -> dict:
    return csv_row(run_one(task["world"], task["seed"], {}, TRIALS))


def summarise(rows: list[dict], quick: bool) -> Summary:
    runs = [as_run(r) for r in rows]
    n = len(runs)
    moves = [t for t in changed(runs[0]["platform"]) if t > 1]
    sooner = {t: sum(r["actions"][t - 1] < r["actions"][0] for r in runs) for t in moves}
    concluded = {t: sum(r["moved"][t - 1] > 0 for r in runs) for t in moves}
    every = sum(all(r["actions"][t - 1] < r["actions"][0] for t in moves) for r in runs)
    first = [r["actions"][0] for r in runs]
    total = n * len(moves)
    data = {"runs": n, "moves": moves, "sooner": sooner, "concluded_moved": concluded,
            "runs_sooner_after_every_move": every, "first_discovery": first,
            "median_actions": [statistics.median(r["actions"][i] for r in runs) for i in range(TRIALS)]}
    got = sum(sooner.values())
    claims = [
        Claim("first discovery (trial 1)", f"{PAPER_FIRST} actions (one run)",
              f"median {statistics.median(first):g} (range {min(first)}-{max(first)})"),
        Claim("new place found in fewer actions than trial 1", "yes, after each move",
              f"{got} of {total} moves (" + ", ".join(f"trial {t}: {sooner[t]}" for t in moves)
              + f"); after every move in {every} of {n} runs",
              "holds" if got * 2 > total else "differs"),
        Claim("concluded the platform moved (goal-moved)", "yes",
              f"in the trial of the move {sum(concluded.values())} of {total} times"),
        Claim("median actions per trial", "(a figure)",
              " ".join(f"{x:g}" for x in data["median_actions"])),
    ]
    fig = draw(runs, ("grid maze (quick)" if quick else "water maze") + ": platform moved (E6)",
               moves, "dotted: the platform moved")
    return Summary(data, claims, fig, [])
