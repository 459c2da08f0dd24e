"""How fast the language parses: a generated document of 10,000 rules.

Rules are shaped like the paper's: created rules (one condition atom), split
pairs (two), refined pairs (three, with a negated conjunction), over the
actions and features of the arena. The last line printed is rules per second.

    python benchmarks/parse.py [--rules N]
"""

from __future__ import annotations

import argparse
import random
import time

import sbl_lang
from sbl_lang.parser import get_parser

OBJECTS = ["red", "green", "blue", "yellow", "white", "range"]
ACTIONS = ["forward", "backward", "left", "right", "large_left", "large_right"]
LETTERS = {"forward": "F", "backward": "B", "left": "L", "right": "R", "large_left": "LL", "large_right": "LR"}
OPS = ["<", ">", "=", "y<", "y>", "x<", "x>", "<=", ">="]


def atom(rng: random.Random) -> str:
    return f"({rng.choice(OBJECTS)}, {rng.choice(OPS)}, {rng.randint(1, 9000)})"


def pred(rng: random.Random) -> str:
    return f"({rng.choice(OBJECTS)}, {rng.choice(OPS + ['%', '~'])})"


def generate(n: int, seed: int = 0) -> str:
    rng = random.Random(seed)
    lines = []
    for i in range(n):
        action = rng.choice(ACTIONS)
        stem = f"({rng.choice(OBJECTS)}, %, 0)"
        name = f"{LETTERS[action]}{i}"
        kind = i % 3
        p0, px = pred(rng), pred(rng)
        if kind == 0:
            lines.append(f"rule {name}: {stem} -> {action} -> {p0}.")
        elif kind == 1:
            c = atom(rng)
            lines.append(f"rule {name}.1.1: {stem} & {c} -> {action} -> {p0} | !{px}.")
        else:
            c, d = atom(rng), atom(rng)
            lines.append(f"rule {name}.1.2.r1: {stem} & !({c} & {d}) -> {action} -> !{p0} & {px}.")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rules", type=int, default=10_000)
    ap.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    args = ap.parse_args()
    text = generate(args.rules)
    get_parser()  # build the parser outside the timing
    best = float("inf")
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        doc = sbl_lang.loads(text)
        best = min(best, time.perf_counter() - t0)
    assert len(doc.rules) == args.rules
    t0 = time.perf_counter()
    sbl_lang.dumps(doc)
    printing = time.perf_counter() - t0
    print(f"document: {args.rules} rules, {len(text) / 1e6:.2f} MB")
    print(f"parse + transform + checks: {best:.3f} s (best of {args.repeat})")
    print(f"canonical printing: {args.rules / printing:,.0f} rules/s")
    print(f"parsing: {args.rules / best:,.0f} rules/s")


if __name__ == "__main__":
    main()
