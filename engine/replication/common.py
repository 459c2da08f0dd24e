"""Building blocks of the experiments: their worlds, a learner fed a fixed action sequence,
rule counts, line fits and the figure's canvas.

The worlds are the arena of the built-in water maze (``worlds/data/water_maze.sbl``) and,
for ``--quick``, the scripted grid water maze (``examples/worlds/grid_maze.sbl``), each with
the actions and extra sensors (``sensor c1: constant 5.``, ``sensor r1: random 0 100.``) and
faults of a configuration appended to the script's text.
"""

from __future__ import annotations

import io
import math
from dataclasses import replace
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

ALL_ACTIONS = ("forward", "backward", "left", "right", "large_left", "large_right")
#: the scripted grid maze of --quick (the repository's example; its actions are the first four)
GRID_MAZE = Path(__file__).resolve().parents[2] / "examples" / "worlds" / "grid_maze.sbl"
GRID_MAZE_MOVED = GRID_MAZE.with_name("grid_maze_moved.sbl")


def arena_text() -> str:
    return resources.files("worlds").joinpath("data", "water_maze.sbl").read_text(encoding="utf-8")


def grid_text() -> str:
    return GRID_MAZE.read_text(encoding="utf-8")


def with_lines(text: str, *, actions: tuple[str, ...] | None = None, constants: int = 0,
               randoms: int = 0, events: tuple[str, ...] = ()) -> str:
    """The world's script with its ``actions:`` line replaced and sensors and events appended."""
    lines = text.splitlines()
    if actions is not None:
        lines = [ln for ln in lines if not ln.startswith("actions:")]
        lines.append(f"actions: {', '.join(actions)}.")
    lines += [f"sensor c{i + 1}: constant 5." for i in range(constants)]
    lines += [f"sensor r{i + 1}: random 0 100." for i in range(randoms)]
    lines += [f"{e}." for e in events]
    return "\n".join(lines) + "\n"


def world_from_text(text: str, name: str = "<experiment>") -> Any:
    """A world from a script held in memory (worlds.load_world reads files)."""
    from worlds import loads_world

    return loads_world(text, name)


def learner_for(world: Any, max_causes: int | None | str = "agent") -> Any:
    """The learner the SBL agent starts with in ``world`` (engine.agent.life), with its cap on
    causes (``"agent"``: the agent's default, AGENT_MAX_CAUSES)."""
    from engine.agent.life import learner_config_for
    from engine.learner import Learner

    cfg = learner_config_for(world)
    if max_causes != "agent":
        cfg = replace(cfg, max_causes=max_causes)
    return Learner(cfg)


class Counter:
    """Counts of a learner's rules after each cycle: active ones, rules explored so far (every
    rule ever active, those rejected or purged since included; trace copies and abstract
    rules not), and active ones that mention one of ``sensors``."""

    def __init__(self, learner: Any, sensors: tuple[str, ...] = ()) -> None:
        self.learner = learner
        self.sensors = set(sensors)
        self.ever: set[str] = set()

    def __call__(self) -> tuple[int, int, int]:
        active = self.learner.model.rules("active")
        self.ever.update(r.name for r in active)
        mention = sum(1 for r in active if r.objects() & self.sensors) if self.sensors else 0
        return len(active), len(self.ever), mention


def action_sequence(seed: int, actions: tuple[str, ...], length: int) -> list[str]:
    """``length`` actions drawn uniformly from ``actions`` by a generator seeded with ``seed``."""
    rng = np.random.default_rng([seed, 50])
    return [actions[i] for i in rng.integers(len(actions), size=length)]


def feed(world: Any, learner: Any, sequence: list[str], seed: int,
         sensors: tuple[str, ...] = ()) -> dict[str, list[int]]:
    """Run ``sequence`` in ``world`` (reset with ``seed``) through ``learner``; after each
    action the active rules, the explored ones, the active ones naming ``sensors``, and
    whether the cycle had a surprise."""
    scene = world.reset(seed=seed)
    out: dict[str, list[int]] = {"active": [], "explored": [], "mention": [], "surprised": []}
    count = Counter(learner, sensors)
    for a in sequence:
        after = world.act(a)
        events = learner.observe(scene, a, after)
        scene = after
        act, exp, men = count()
        out["active"].append(act)
        out["explored"].append(exp)
        out["mention"].append(men)
        out["surprised"].append(int(any(e.kind == "surprised" for e in events)))
    return out


def linear_fit(xs: list[float], ys: list[float]) -> tuple[float, float, float]:
    """Least squares ``y = a x + b``: (a, b, R²); R² is nan when y does not vary."""
    x, y = np.asarray(xs, float), np.asarray(ys, float)
    a, b = np.polyfit(x, y, 1)
    ss = float(((y - y.mean()) ** 2).sum())
    r2 = 1 - float(((y - (a * x + b)) ** 2).sum()) / ss if ss else math.nan
    return float(a), float(b), r2


def figure(width: float = 10, height: float = 4.2, cols: int = 1) -> tuple[Any, Any]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, cols, figsize=(width, height), dpi=100)
    return fig, axes


def label_rules_against_actions(ax: Any, seeds: Any, quick: bool, what: str) -> None:
    """The axes of Figs. 8 and 9 (E2, E3): active rules, a mean over seeds, against the
    actions executed."""
    ax.set_xlabel("actions executed")
    ax.set_ylabel(f"active rules (mean of {len(seeds)} seeds)")
    ax.set_title(("grid maze (quick)" if quick else "arena") + f": scalability in {what}")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)


def png(fig: Any) -> bytes:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()


def fmt(x: float, digits: int = 1) -> str:
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"


#: E2 and E3 feed one sequence of 50 actions, drawn from the seed, repeated (the paper's)
SEQUENCE = 50


def sequence_run(task: dict, reps: int) -> dict:
    """E2/E3's run: the seed's 50-action sequence repeated ``reps`` times in the arena (the
    grid maze with ``quick``) with ``constants`` and ``randoms`` extra sensors; the world's
    own noise drawn from ``world_seed`` (the seed unless given). The curves of active rules,
    explored rules and active rules naming an extra sensor, one value an action."""
    seed, quick = task["seed"], task["quick"]
    c, r = task.get("constants", 0), task.get("randoms", 0)
    text = with_lines(grid_text() if quick else arena_text(), constants=c, randoms=r)
    world = world_from_text(text)
    learner = learner_for(world)
    sequence = action_sequence(seed, ALL_ACTIONS[:4], SEQUENCE) * reps
    extra = tuple(f"c{i + 1}" for i in range(c)) + tuple(f"r{i + 1}" for i in range(r))
    curves = feed(world, learner, sequence, task.get("world_seed", seed), extra)
    return {"seed": seed, "constants": c, "randoms": r, "world_seed": task.get("world_seed", seed),
            "actions": len(sequence), "active": curves["active"], "explored": curves["explored"],
            "mention": curves["mention"]}
