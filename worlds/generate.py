"""Scripted worlds for scaling studies: N objects, M actions, K constant and random sensors.

The generated world is a ring of ``states`` places. Action ``a{k}`` moves a
fixed number of places around the ring (+1, -1, +2, -2, ...), so every action
has a regular effect a learner can find; with ``noise`` it sometimes goes one
place further. Object ``o{j}`` is seen from an arc of the ring around its own
centre: the nearer the centre, the larger it looks; its x tells which side of
the centre the place is, its y how far. Constant sensors ``c{k}`` always read
their value, random sensors ``r{k}`` read uniformly in 0..100. One state is the
goal. Everything is drawn from one seeded generator, and the world is written
as a script of the language (so it can be saved, read and edited) and read back.

    python -m worlds.generate --objects 5 --actions 6 --constant 2 --random 2 > big.sbl
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

import sbl_lang
from sbl_lang.terms import Field, Percept, Record, Scene, Text, Transition, Vector, Word

from .base import check_seed
from .scripted import ScriptedWorld

IMAGE = (160, 120)


def generate_text(
    objects: int = 3,
    actions: int = 4,
    constant: int = 1,
    random: int = 1,
    states: int | None = None,
    noise: float = 0.0,
    seed: int = 0,
) -> str:
    """The script of a generated scripted world (canonical text of the language)."""
    if objects < 1 or actions < 1 or constant < 0 or random < 0:
        raise ValueError("a generated world needs at least one object and one action")
    if not 0.0 <= noise < 1.0:
        raise ValueError(f"noise is a probability below 1, not {noise}")
    n = states if states is not None else max(24, 2 * actions + 4)
    if n < 2 * ((actions + 1) // 2) + 2:
        raise ValueError(f"{actions} actions need at least {2 * ((actions + 1) // 2) + 2} states")
    check_seed(seed)
    rng = np.random.default_rng(seed)
    offsets = [((k // 2) + 1) * (1 if k % 2 == 0 else -1) for k in range(actions)]
    centres = rng.integers(0, n, size=objects)
    widths = rng.uniform(n / 8, n / 3, size=objects)
    sizes = rng.integers(500, 3000, size=objects)
    values = rng.integers(0, 101, size=constant)
    goal = int(rng.integers(0, n))

    title = f"generated: {objects} objects, {actions} actions, {constant} constant, {random} random"
    out: list = [
        Record("world", f"generated_{seed}", (
            Field("scripted"), Field("title", (Text(title),)), Field("image", (Vector(IMAGE),)),
        )),
    ]  # fmt: skip
    w, h = IMAGE
    for i in range(n):
        percepts = []
        for j in range(objects):
            d = (i - int(centres[j]) + n // 2) % n - n // 2  # signed distance around the ring
            if abs(d) <= widths[j]:
                near = 1.0 - abs(d) / (widths[j] + 1.0)
                x = min(w - 1, max(0, round(w / 2 + 0.45 * w * d / widths[j])))
                y = min(h - 1, max(0, round(h / 2 + 0.3 * h * (1.0 - near))))
                percepts.append(
                    Percept(
                        f"o{j + 1}", (("size", round(sizes[j] * (0.5 + near))), ("x", x), ("y", y))
                    )
                )
        out.append(Scene(f"s{i}", tuple(percepts)))
    for i in range(n):
        for k, off in enumerate(offsets):
            target = f"s{(i + off) % n}"
            if noise > 0:
                slip = f"s{(i + off + (1 if off > 0 else -1)) % n}"
                outcomes = ((target, round(1.0 - noise, 6)), (slip, None))
            else:
                outcomes = ((target, None),)
            out.append(Transition(f"s{i}", f"a{k + 1}", outcomes))
    out.append(Record("actions", None, tuple(Field(f"a{k + 1}") for k in range(actions))))
    out.append(Record("start", None, (Field("state", (Word("s0"),)),)))
    out.append(Record("state", f"s{goal}", (Field("goal"),)))
    for k in range(constant):
        out.append(Record("sensor", f"c{k + 1}", (Field("constant", (int(values[k]),)),)))
    for k in range(random):
        out.append(Record("sensor", f"r{k + 1}", (Field("random", (0, 100)),)))
    return sbl_lang.dumps(out)


def generate(
    objects: int = 3,
    actions: int = 4,
    constant: int = 1,
    random: int = 1,
    states: int | None = None,
    noise: float = 0.0,
    seed: int = 0,
) -> ScriptedWorld:
    """A generated scripted world, read from its script like any other."""
    from . import script
    from .scripted_script import scripted_spec

    text = generate_text(objects, actions, constant, random, states, noise, seed)
    name = f"<generated {seed}>"
    doc = sbl_lang.loads(text, name)
    return ScriptedWorld(scripted_spec(doc, script.Source(text, name)))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m worlds.generate", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("--objects", type=int, default=3)
    ap.add_argument("--actions", type=int, default=4)
    ap.add_argument("--constant", type=int, default=1)
    ap.add_argument("--random", type=int, default=1)
    ap.add_argument("--states", type=int, default=None)
    ap.add_argument("--noise", type=float, default=0.0)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    try:
        text = generate_text(a.objects, a.actions, a.constant, a.random, a.states, a.noise, a.seed)
    except ValueError as e:
        print(f"python -m worlds.generate: error: {e}", file=sys.stderr)
        return 2
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
