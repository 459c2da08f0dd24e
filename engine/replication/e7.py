"""E7, SBL against reinforcement learning (paper §5.3, SPEC E7): actions per trial.

The SBL agent (given nothing) and three baselines of engine/baselines — tabular Q-learning,
Dyna-Q (50 planning updates a step) and a random agent, each keyed on the hashed scene —
live the same trial protocol (600 actions at most a trial, 10 random actions after each
success) in the same worlds, seeded alike: the scripted grid maze and the arena's water maze,
each with a fixed platform and with the platform moved at trials 4 and 7, and two MiniGrid
environments (Empty-6x6, DoorKey-5x5: its egocentric view as blobs, worlds/gym). Dyna-Q keyed
on the true state (privileged: the world's own state, where it offers one) is reported apart.
``--quick``: the scripted worlds and Empty-6x6 only, 15 trials.

The paper's claim: SBL tracks the hidden goal "with far less training" than RL, "especially
when the hidden platform was relocated". Measured per world: the mean actions per trial of
the late trials (5 on) and, in the moved worlds, of the trials after a move (4-6 and 7-9).
"""

from __future__ import annotations

import statistics
from typing import Any

import numpy as np

from .common import GRID_MAZE, GRID_MAZE_MOVED, figure, fmt, png
from .harness import Claim, Summary

NAME = "e7"
TITLE = "SBL against Q-learning, Dyna-Q and a random agent (§5.3): actions per trial"
PUBLISHED = ("§5.3: SBL tracks the hidden platform with far less training than reinforcement "
             "learning, especially when the platform is relocated (words; no figures). SPEC E7's "
             "anchor: on an 8 x 8 x 4 grid Q-learning needs about 110 trials to settle within "
             "1.5x of the best path and under the move protocol stays at about 200 actions a trial")
TRIALS, QUICK_TRIALS = 30, 15
AGENTS = ("sbl", "q-learning", "dyna-q", "random")
PRIVILEGED = "dyna-q (true state)"
#: world name -> (kind, what): scripted and arena worlds by file, MiniGrid ids
WORLDS = {
    "grid maze": ("file", str(GRID_MAZE)),
    "grid maze, moved": ("file", str(GRID_MAZE_MOVED)),
    "water maze": ("file", None),
    "water maze, moved": ("sbl", "water_maze_moved"),
    "MiniGrid Empty-6x6": ("minigrid", "MiniGrid-Empty-6x6-v0"),
    "MiniGrid DoorKey-5x5": ("minigrid", "MiniGrid-DoorKey-5x5-v0"),
}
QUICK_WORLDS = ("grid maze", "grid maze, moved", "MiniGrid Empty-6x6")
#: the trials after a move in the moved worlds (the platform moves at trials 4 and 7)
AFTER_MOVE = (4, 5, 6, 7, 8, 9)
LATE_FROM = 5


def make_world(name: str) -> Any:
    kind, what = WORLDS[name]
    if kind == "file":
        from worlds import load_world

        return load_world(what)
    if kind == "sbl":
        from worlds.gym.env import make_world as built_in

        return built_in(what)
    from worlds.gym import minigrid_world

    return minigrid_world(what)


def tasks(seeds: list[int], quick: bool) -> list[dict]:
    names = QUICK_WORLDS if quick else tuple(WORLDS)
    trials = QUICK_TRIALS if quick else TRIALS
    out = []
    for world in names:
        # the worlds that offer a true state: the scripted ones and MiniGrid (not the arena)
        privileged = WORLDS[world][0] == "minigrid" or world.startswith("grid maze")
        for agent in AGENTS + ((PRIVILEGED,) if privileged else ()):
            out += [{"seed": s, "world": world, "agent": agent, "trials": trials} for s in seeds]
    return out


def run_task(task: dict) -> dict:
    from engine.agent import Agent, AgentConfig, Witness
    from engine.baselines import make_baseline

    world = make_world(task["world"])
    seed, agent = task["seed"], task["agent"]
    if agent == "sbl":
        # ``motion``: the learned motion (engine/agent/motion.py) on or off, benchmarks/e7_world.py
        # --motion / --no-motion (None or absent: the agent's default); ``settings``: more
        # AgentConfig fields (its --agent)
        own = {} if task.get("motion") is None else {"motion": bool(task["motion"])}
        settings = {**own, **task.get("settings", {})}
        runner: Any = Agent(world, config=AgentConfig(seed=seed, **settings), witness=Witness(world))
    elif agent == PRIVILEGED:
        runner = make_baseline("dyna-q", world, seed=seed, witness=Witness(world), state="true")
    else:
        runner = make_baseline(agent, world, seed=seed, witness=Witness(world))
    rows = runner.run_trials(task["trials"])
    return {"world": task["world"], "agent": agent, "seed": seed,
            "actions": [r.actions for r in rows],
            "oracle": [-1 if r.oracle is None else r.oracle for r in rows],
            "reached": [int(r.reached) for r in rows],
            "platforms": " | ".join(r.platform for r in rows)}


def _mean_of(rows: list[dict], trials: tuple[int, ...]) -> float:
    vals = [r["actions"][t - 1] for r in rows for t in trials if t <= len(r["actions"])]
    return statistics.mean(vals) if vals else float("nan")


def summarise(rows: list[dict], quick: bool) -> Summary:
    by: dict[str, dict[str, list[dict]]] = {}
    for r in rows:
        by.setdefault(r["world"], {}).setdefault(r["agent"], []).append(r)
    data: dict[str, Any] = {"worlds": {}}
    claims: list[Claim] = []
    for world, agents in by.items():
        n = len(next(iter(agents.values()))[0]["actions"])
        late = tuple(range(LATE_FROM, n + 1))
        entry: dict[str, Any] = {}
        for agent, rs in agents.items():
            oracle = [o for r in rs for o in r["oracle"][LATE_FROM - 1:] if o >= 0]
            entry[agent] = {
                "runs": len(rs),
                "late_mean": _mean_of(rs, late),
                "after_move_mean": _mean_of(rs, AFTER_MOVE) if "moved" in world else None,
                "reached": sum(sum(r["reached"]) for r in rs) / (len(rs) * n),
                "median_actions": [statistics.median(r["actions"][i] for r in rs) for i in range(n)],
                "oracle_mean": statistics.mean(oracle) if oracle else None,
            }
        data["worlds"][world] = entry
        s, q, d = entry.get("sbl"), entry.get("q-learning"), entry.get("dyna-q")
        if not (s and q and d):
            continue
        o = s["oracle_mean"]
        if "moved" in world:
            ok = s["after_move_mean"] <= q["after_move_mean"] / 4 and s["after_move_mean"] < d["after_move_mean"]
            claims.append(Claim(
                f"{world}: trials after a move (4-9)", "SBL far below RL",
                f"SBL {fmt(s['after_move_mean'])}, Q-learning {fmt(q['after_move_mean'])}, "
                f"Dyna-Q {fmt(d['after_move_mean'])} mean actions",
                "holds" if ok else "differs"))
        else:
            ok = s["late_mean"] < q["late_mean"] and (o is None or s["late_mean"] <= 3 * o)
            claims.append(Claim(
                f"{world}: trials {LATE_FROM}-{n}", "SBL below RL (far less training)",
                f"SBL {fmt(s['late_mean'])}, Q-learning {fmt(q['late_mean'])}, Dyna-Q "
                f"{fmt(d['late_mean'])}, random {fmt(entry['random']['late_mean'])}"
                + (f", oracle {fmt(o)}" if o else "") + " mean actions",
                "holds" if ok else "differs"))
        if PRIVILEGED in entry:
            claims.append(Claim(f"{world}: Dyna-Q on the true state (privileged)", "",
                                f"{fmt(entry[PRIVILEGED]['late_mean'])} mean actions, trials "
                                f"{LATE_FROM}-{n}"))
    note = ("late trials: 5 on; after a move: trials 4-9 of the moved worlds (moves at 4 and 7); "
            "the verdict: SBL below Q-learning and at most 3x the oracle (fixed), at most 1/4 of "
            "Q-learning's and below Dyna-Q's (moved)")
    return Summary(data, claims, _draw(data), [note])


def _draw(data: dict) -> bytes:
    worlds = list(data["worlds"])
    cols = min(3, len(worlds))
    rows_n = (len(worlds) + cols - 1) // cols
    fig, _ = figure(4.2 * cols, 3.4 * rows_n, cols=1)
    fig.clf()
    for k, world in enumerate(worlds):
        ax = fig.add_subplot(rows_n, cols, k + 1)
        for i, (agent, e) in enumerate(data["worlds"][world].items()):
            med = e["median_actions"]
            ax.plot(np.arange(1, len(med) + 1), np.maximum(med, 1), "-", color=f"C{i}", lw=1.4,
                    label=agent)
        ax.set_yscale("log")
        ax.set_title(world, fontsize=9)
        ax.set_xlabel("trial", fontsize=8)
        ax.set_ylabel("median actions", fontsize=8)
        ax.grid(True, alpha=0.3)
        if "moved" in world:
            for m in (4, 7):
                ax.axvline(m, color="k", ls=":", lw=0.8)
        if k == 0:
            ax.legend(fontsize=7)
    return png(fig)
