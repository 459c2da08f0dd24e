"""The water-maze runs of E5 and E6 (paper §5.3): one life of trials of the SBL agent, as
``sbl run WORLD --trials 9 --seed S`` makes it, and the figure in the paper's form (actions
per trial, one line an experiment, the oracle beside). benchmarks/water_maze.py runs the
same function for its variants."""

from __future__ import annotations

import statistics
from typing import Any

import numpy as np

from .common import figure, png

#: the keys of a variant that are not homing settings (benchmarks/common.py checks them)
AGENT_KEYS = ("given", "places", "agent", "plan", "learner")


def run_one(world: str | None, seed: int, settings: dict | None = None, trials: int = 9,
            streams: str = "one") -> dict:
    """One life of ``trials`` trials: actions, oracle, reached, start and platform per trial, and
    the goal-moved and goal-home-missed events per trial. ``settings``: a variant of
    benchmarks/water_maze.py (empty: the SBL agent with its defaults, given nothing)."""
    from engine.agent import AgentConfig, PlanConfig, Witness
    from engine.given import given_agent
    from engine.given.homing import HomingConfig
    from worlds import load_world

    settings = settings or {}
    w = load_world(world)
    counts: dict[int, dict[str, int]] = {}

    def log(e: dict) -> None:
        if e["kind"] in ("goal-moved", "goal-home-missed"):
            c = counts.setdefault(int(e.get("trial") or 0), {})
            c[e["kind"]] = c.get(e["kind"], 0) + 1

    given = settings.get("given")
    homing = {k: v for k, v in settings.items() if k not in AGENT_KEYS}
    if homing and given is None:
        raise ValueError("homing settings need given odometry")
    plan = PlanConfig(**{"use_places": settings.get("places", True), **settings.get("plan", {})})
    config = AgentConfig(**{"seed": seed, "streams": streams, "plan": plan, **settings.get("agent", {})})
    learner = None
    if settings.get("learner"):
        from dataclasses import replace

        from engine.agent.life import learner_config_for
        from engine.learner import Learner

        learner = Learner(replace(learner_config_for(w), **settings["learner"]))
    agent = given_agent(given, w, learner=learner, config=config, log=log, witness=Witness(w),
                        homing=HomingConfig(**homing) if given else None)
    rows = agent.run_trials(trials)
    return {
        "seed": seed,
        "actions": [r.actions for r in rows],
        "oracle": [r.oracle for r in rows],
        "reached": [r.reached for r in rows],
        "start": [r.start for r in rows],
        "platform": [r.platform for r in rows],
        "moved": [counts.get(r.trial, {}).get("goal-moved", 0) for r in rows],
        "missed": [counts.get(r.trial, {}).get("goal-home-missed", 0) for r in rows],
    }


def run_variant(task: dict) -> dict:
    """benchmarks/water_maze.py's task: ``run_one`` of the task's world, seed, variant
    settings, trials and streams, with the variant's name."""
    return {"name": task["name"], "seed": task["seed"],
            "run": run_one(task["world"], task["seed"], task["settings"], task["trials"],
                           task["streams"])}


def csv_row(run: dict) -> dict:
    """A run as a CSV row: lists of numbers (None as -1), starts and platforms as text."""
    return {"seed": run["seed"], "actions": run["actions"],
            "oracle": [-1 if o is None else o for o in run["oracle"]],
            "reached": [int(x) for x in run["reached"]], "moved": run["moved"],
            "starts": " | ".join(run["start"]), "platforms": " | ".join(run["platform"])}


def changed(values: list[str]) -> list[int]:
    """The trials (from 1) whose value differs from the trial before's (trial 1 counts)."""
    return [i + 1 for i, v in enumerate(values) if i == 0 or v != values[i - 1]]


def draw(rows: list[dict], title: str, marks: list[int], mark_label: str) -> bytes:
    """Actions per trial: the first three runs as the paper's three experiments, every other run
    thin, the median, the oracle's median; ``marks``: the trials where start or platform moved."""
    fig, ax = figure(7.5, 4.4)
    n = len(rows[0]["actions"])
    x = np.arange(1, n + 1)
    for r in rows[3:]:
        ax.plot(x, r["actions"], color="grey", alpha=0.25, lw=0.7)
    for i, r in enumerate(rows[:3]):
        ax.plot(x, r["actions"], "o-", color=f"C{i}", lw=1.3, ms=4,
                label=f"experiment {i + 1} (seed {r['seed']})")
    ax.plot(x, [statistics.median(r["actions"][i] for r in rows) for i in range(n)], "k-", lw=2,
            label=f"median of {len(rows)} runs")
    oracle = [statistics.median(o for o in (r["oracle"][i] for r in rows) if o is not None and o >= 0)
              for i in range(n)]
    ax.plot(x, oracle, "s--", color="grey", label="oracle (fewest actions)")
    for m in marks:
        ax.axvline(m, color="k", ls=":", lw=0.8)
    ax.text(0.99, 0.97, mark_label, transform=ax.transAxes, ha="right", va="top", fontsize=8)
    ax.set_yscale("log")
    ax.set_xticks(x)
    ax.set_xlabel("trial")
    ax.set_ylabel("actions (log scale)")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return png(fig)


def as_run(row: dict) -> dict[str, Any]:
    """A CSV row back as a run (for summarise, which gets the rows)."""
    return {"seed": row["seed"], "actions": list(row["actions"]),
            "oracle": [None if o < 0 else o for o in row["oracle"]],
            "reached": [bool(x) for x in row["reached"]], "moved": list(row["moved"]),
            "start": row["starts"].split(" | "), "platform": row["platforms"].split(" | ")}
