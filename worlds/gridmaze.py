"""A water maze as a scripted world: a grid of places, four headings, coloured walls.

The arena's experiments (E5, E6, faults) in a world that runs in microseconds,
for tests and quick studies. The robot stands on a cell of a ``width`` x
``height`` grid facing north, east, south or west; ``forward`` and
``backward`` move one cell (a wall stops it), ``left`` and ``right`` turn by
90 degrees. What it sees is computed once per state from the geometry, with
the arena's percept names: the wall it faces (its colour; its size shrinks
with distance, its x shifts with the lateral position), the side walls it is
close to (at the image edges), the white floor (gone when it faces a wall
from the next cell, like the arena's camera that loses the floor near a
wall) and the IR ``range`` (high only against a wall). Some cells hold the
hidden platform; the goal signal is on in them, whatever the heading.

    python -m worlds.gridmaze --goal 3,3 --move 4:0,3 --move 7:3,0 > maze_moved.sbl
"""

from __future__ import annotations

import argparse
import sys

import sbl_lang
from sbl_lang.terms import Event, Field, Percept, Record, Scene, Text, Transition, Vector, Word

HEADINGS = ("n", "e", "s", "w")
_STEP = {"n": (0, 1), "e": (1, 0), "s": (0, -1), "w": (-1, 0)}
#: the wall each heading faces, as in the arena (north red, east green, south blue, west yellow)
WALLS = {"n": "red", "e": "green", "s": "blue", "w": "yellow"}
IMAGE = (160, 120)


def state_name(x: int, y: int, h: str) -> str:
    return f"c{x}_{y}{h}"


def _left(h: str) -> str:
    return HEADINGS[(HEADINGS.index(h) - 1) % 4]


def _right(h: str) -> str:
    return HEADINGS[(HEADINGS.index(h) + 1) % 4]


def view(x: int, y: int, h: str, width: int, height: int) -> tuple[Percept, ...]:
    """What the robot sees from cell (x, y) facing h."""
    # cells between the robot and the wall it faces
    ahead = {"n": height - 1 - y, "s": y, "e": width - 1 - x, "w": x}[h]
    left_h, right_h = _left(h), _right(h)
    lat = {"n": (x, width - 1 - x), "s": (width - 1 - x, x),
           "e": (height - 1 - y, y), "w": (y, height - 1 - y)}[h]  # (to the left wall, to the right wall)
    span = width if h in "ns" else height
    out = []
    d = ahead + 0.5
    size = round(12000 / d)
    shift = (lat[0] - lat[1]) / max(span - 1, 1)  # -1 (at the left wall) .. 1 (at the right wall)
    out.append(Percept(WALLS[h], (("size", size), ("x", round(80 - 30 * shift)), ("y", round(40 + 20 / d)))))
    # side walls come into view at the image edges when they are no farther than the wall ahead
    if lat[0] <= ahead:
        out.append(Percept(WALLS[left_h], (("size", round(3000 / (lat[0] + 0.5))), ("x", 8), ("y", 40))))
    if lat[1] <= ahead:
        out.append(Percept(WALLS[right_h], (("size", round(3000 / (lat[1] + 0.5))), ("x", 152), ("y", 40))))
    if ahead >= 1:
        out.append(Percept("white", (("size", 2500 * min(ahead, 4)), ("x", 80), ("y", round(110 - 4 * min(ahead, 4))))))
    out.append(Percept("range", (("value", 220 if ahead == 0 else 150),)))
    return tuple(out)


def grid_maze_text(
    width: int = 4,
    height: int = 4,
    goal: tuple[int, int] = (3, 3),
    start: tuple[int, int, str] = (0, 0, "n"),
    moves: tuple[tuple[int, tuple[int, int]], ...] = (),
    starts: tuple[tuple[int, tuple[int, int, str]], ...] = (),
    title: str | None = None,
    name: str = "grid_maze",
) -> str:
    """The script of a grid water maze (canonical text of the language).

    ``moves`` lists ``(trial, (x, y))``: the platform moves to that cell at
    that trial; ``starts`` lists ``(trial, (x, y, heading))``: the start moves.
    """
    if width < 2 or height < 2:
        raise ValueError("a grid maze needs at least 2 x 2 cells")
    for cx, cy in [goal] + [c for _, c in moves] + [(s[0], s[1]) for _, s in starts] + [start[:2]]:
        if not (0 <= cx < width and 0 <= cy < height):
            raise ValueError(f"cell ({cx}, {cy}) is outside the {width} x {height} grid")
    statements: list = [
        Record("world", name, (
            Field("scripted"),
            Field("title", (Text(title or f"grid water maze {width} x {height}"),)),
            Field("image", (Vector(IMAGE),)),
        )),
        Record("actions", None, tuple(Field(a) for a in ("forward", "backward", "left", "right"))),
    ]
    for y in range(height):
        for x in range(width):
            for h in HEADINGS:
                statements.append(Scene(state_name(x, y, h), view(x, y, h, width, height)))
    for y in range(height):
        for x in range(width):
            for h in HEADINGS:
                if (x, y) == goal:
                    statements.append(Record("state", state_name(x, y, h), (Field("goal"),)))
    statements.append(Record("start", None, (Field("state", (Word(state_name(*start)),)),)))
    for y in range(height):
        for x in range(width):
            for h in HEADINGS:
                here = state_name(x, y, h)
                dx, dy = _STEP[h]
                fwd = (x + dx, y + dy)
                back = (x - dx, y - dy)
                if 0 <= fwd[0] < width and 0 <= fwd[1] < height:
                    statements.append(Transition(here, "forward", ((state_name(fwd[0], fwd[1], h), None),)))
                if 0 <= back[0] < width and 0 <= back[1] < height:
                    statements.append(Transition(here, "backward", ((state_name(back[0], back[1], h), None),)))
                statements.append(Transition(here, "left", ((state_name(x, y, _left(h)), None),)))
                statements.append(Transition(here, "right", ((state_name(x, y, _right(h)), None),)))
    for trial, (sx, sy, sh) in starts:
        statements.append(Event("trial", trial, (Word("move"), Word("start"), Word("to"), Word(state_name(sx, sy, sh)))))
    for trial, (gx, gy) in moves:
        words = [Word("move"), Word("goal"), Word("to")] + [Word(state_name(gx, gy, h)) for h in HEADINGS]
        statements.append(Event("trial", trial, tuple(words)))
    return sbl_lang.dumps(statements)


def _cell(text: str) -> tuple[int, int]:
    a, b = text.split(",")
    return int(a), int(b)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m worlds.gridmaze", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--width", type=int, default=4)
    ap.add_argument("--height", type=int, default=4)
    ap.add_argument("--goal", type=_cell, default=(3, 3), metavar="X,Y")
    ap.add_argument("--move", action="append", default=[], metavar="TRIAL:X,Y",
                    help="move the platform at a trial (repeatable)")
    ap.add_argument("--start", default="0,0,n", metavar="X,Y,H")
    ap.add_argument("--move-start", action="append", default=[], metavar="TRIAL:X,Y,H")
    ap.add_argument("--name", default="grid_maze")
    args = ap.parse_args(argv)
    sx, sy, sh = args.start.split(",")
    moves = tuple((int(t), _cell(c)) for t, c in (m.split(":") for m in args.move))
    starts = []
    for m in args.move_start:
        t, c = m.split(":")
        x, y, h = c.split(",")
        starts.append((int(t), (int(x), int(y), h)))
    sys.stdout.write(grid_maze_text(args.width, args.height, args.goal, (int(sx), int(sy), sh), moves,
                                    tuple(starts), name=args.name))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
