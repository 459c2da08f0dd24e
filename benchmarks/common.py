"""What the agent's diagnostics share: loading the world a user names, and the agent's frame.

Not a benchmark of its own; map_error.py, true_map.py, aliasing.py, homing_snapshot.py,
drives.py and arrivals.py import it.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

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
    """``--seeds``: whole numbers separated by commas (argparse reports a bad one)."""
    try:
        seeds = [int(s) for s in text.split(",") if s.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"seeds must be whole numbers separated by commas, not '{text}'")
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
    ap.add_argument("--seeds", type=seed_list, default=seeds, help=f"seeds, comma-separated (default {shown})")
    return ap
