"""What the agent's diagnostics share: loading the world a user names, the agent's frame, seeds and
homing settings from the command line.

Not a benchmark of its own; map_error.py, true_map.py, aliasing.py, homing_snapshot.py,
drives.py, arrivals.py and water_maze.py import it.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import statistics
import sys
from typing import Any

from engine.agent import AgentConfig, PlanConfig
from engine.given.homing import check_settings, setting_from_text
from engine.learner import LearnerConfig
from sbl_lang.errors import SblError
from worlds import load_world


def load_world_or_exit(path: str | None) -> Any:
    """The world in ``path`` (None: the built-in water maze); a file that does not load is
    reported with its file, line and column, and the script exits 2."""
    try:
        return load_world(path)
    except SblError as e:
        print(e.format_all(), file=sys.stderr)
        sys.exit(2)


def load_moving_world_or_exit(path: str | None, script: str, why: str) -> Any:
    """``load_world_or_exit``, for a diagnostic that needs the world's commanded motions: a world
    without them (a scripted one) stops the script, saying ``why`` it cannot run there."""
    world = load_world_or_exit(path)
    if getattr(world, "motions", None) is None:
        sys.exit(f"{script}: world '{world.name}' offers no motions, so {why}")
    return world


def in_frame(pose, origin) -> tuple[float, float, float]:
    """A world pose (inches, degrees) in the agent's frame: the first start at the origin, heading 0."""
    ox, oy, oh = origin
    c, s = math.cos(math.radians(-oh)), math.sin(math.radians(-oh))
    dx, dy = pose[0] - ox, pose[1] - oy
    return (c * dx - s * dy, s * dx + c * dy, math.radians(pose[2] - oh))


def seed_list(text: str) -> list[int]:
    """``--seeds``: whole numbers or ranges (``1-30``) separated by commas, in the order given
    (argparse reports a bad one)."""
    seeds: list[int] = []
    for part in (p.strip() for p in text.split(",")):
        if not part:
            continue
        lo, dash, hi = part.partition("-")
        try:
            seeds.extend(range(int(lo), int(hi) + 1) if dash else [int(part)])
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"seeds must be whole numbers or ranges such as 1-30, separated by commas, not '{part}'")
        if dash and int(hi) < int(lo):
            raise argparse.ArgumentTypeError(f"the range '{part}' is empty: its end is below its start")
    if not seeds:
        raise argparse.ArgumentTypeError("give at least one seed")
    return seeds


def diagnostic_parser(doc: str, seeds: list[int]) -> argparse.ArgumentParser:
    """The arguments the arena diagnostics share: the world (an arena script; none: the built-in
    water maze) and ``--seeds`` (default ``seeds``); the description is the first paragraph of
    the script's ``doc``."""
    ap = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    ap.add_argument("world", nargs="?", default=None, help="an arena script (default: the built-in water maze)")
    run = len(seeds) > 2 and seeds == list(range(seeds[0], seeds[-1] + 1))
    shown = f"{seeds[0]}-{seeds[-1]}" if run else ",".join(map(str, seeds))
    ap.add_argument("--seeds", type=seed_list, default=seeds,
                    help=f"seeds: numbers and ranges such as 1-30, comma-separated (default {shown})")
    return ap


def geometric_mean_t(logs: list[float]) -> tuple[float, float]:
    """Paired comparison from the logs of per-seed ratios (two or more): their geometric mean and
    the t statistic of the mean log (infinite, with its sign, when every log is the same)."""
    m, sd = statistics.mean(logs), statistics.stdev(logs)
    t = m / (sd / math.sqrt(len(logs))) if sd else (math.copysign(math.inf, m) if m else 0.0)
    return math.exp(m), t


#: the keys of a variant that are not homing settings: ``given`` (null: the SBL agent, given
#: nothing; "odometry": the extension of engine/given/), ``places`` (false: the rules
#: planner alone, without the place graph), ``agent``, ``plan`` and ``learner`` (objects of
#: AgentConfig, PlanConfig and LearnerConfig fields whose values are JSON numbers, true/false
#: or strings; ``learner`` replaces fields of the agent's own learner); one tuple
#: with engine/replication/water.py, whose run_one makes the water maze's runs
from engine.replication.water import AGENT_KEYS


def variants(text: str) -> dict[str, dict]:
    """Variants from JSON: an object of names, each an object of settings: ``given``,
    ``places``, ``agent``, ``plan`` and ``learner`` (AGENT_KEYS: the last three objects of
    AgentConfig, PlanConfig and LearnerConfig fields) and HomingConfig fields, each of these
    checked as ``sbl run --homing`` checks it (engine.given.homing.setting_from_text); homing settings need ``"given": "odometry"``
    (or ``--given odometry``)."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise argparse.ArgumentTypeError(f"--variants is not JSON: {e.msg} at line {e.lineno} column {e.colno}")
    if not isinstance(data, dict) or not data or not all(isinstance(v, dict) for v in data.values()):
        raise argparse.ArgumentTypeError('--variants must be an object of named settings, e.g. {"default": {}}')
    out = {}
    for name, settings in data.items():
        try:
            given = settings.get("given")
            if given not in (None, "odometry"):
                raise ValueError(f"given must be null or \"odometry\", not {given!r}")
            places = settings.get("places", True)
            if not isinstance(places, bool):
                raise ValueError(f"places must be true or false, not {places!r}")
            _check_fields(settings, "agent", AgentConfig)
            _check_fields(settings, "plan", PlanConfig)
            _check_fields(settings, "learner", LearnerConfig)
            homing = {key: setting_from_text(key, _as_text(value))
                      for key, value in settings.items() if key not in AGENT_KEYS}
            check_settings(homing)
            out[name] = {**{k: settings[k] for k in AGENT_KEYS if k in settings}, **homing}
        except ValueError as e:
            raise argparse.ArgumentTypeError(f"variant '{name}': {e}")
    return out


def agent_settings(text: str) -> dict:
    """``--agent JSON``: an object of AgentConfig fields for the SBL agent (checked as a
    variant's ``agent`` object is), e.g. ``{"motion": true, "home_sweep": true}``."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise argparse.ArgumentTypeError(f"--agent is not JSON: {e.msg} at line {e.lineno} column {e.colno}")
    try:
        _check_fields({"agent": data}, "agent", AgentConfig)
    except ValueError as e:
        raise argparse.ArgumentTypeError(f"--agent: {e}")
    return data


def _check_fields(settings: dict, key: str, cls: type) -> None:
    """``settings[key]``, if given, must be an object of ``cls``'s scalar fields, typed alike."""
    given = settings.get(key, {})
    if not isinstance(given, dict):
        raise ValueError(f"{key} must be an object of {cls.__name__} fields")
    known = {f.name: f for f in dataclasses.fields(cls)}
    for name, value in given.items():
        f = known.get(name)
        default = getattr(cls(), name, None) if f is not None else None
        optional = f is not None and default is None and ("int" in str(f.type) or "float" in str(f.type))
        number = (int, float) if optional and "float" in str(f.type) else int  # width; max_causes
        if optional and (value is None or (isinstance(value, number) and not isinstance(value, bool))):
            continue
        if f is not None and default is None and "bool" in str(f.type):  # motion and the like: None is auto
            if value is None or isinstance(value, bool):
                continue
            raise ValueError(f"{key}: {name} must be true, false or null, not {value!r}")
        if f is None or not isinstance(default, (bool, int, float, str)):
            raise ValueError(f"{key}: no setting named '{name}' ({', '.join(sorted(known))})")
        kind = (int, float) if isinstance(default, float) else type(default)
        if isinstance(default, bool) != isinstance(value, bool) or not isinstance(value, kind):
            raise ValueError(f"{key}: {name} must be like {default!r}, not {value!r}")


def _as_text(value: Any) -> str:
    """A JSON value as ``--homing`` would be given it: true, 150, 4,8."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return ",".join(map(str, value)) if value else ""
    return str(value)
