"""Parsing and error recovery are linear in the input: time per KB from 1 KB to 1 MB.

Issue 37 (D9) found error recovery quadratic in the '.'s of a comment line (a 160 KB
comment took 2.1 s, 1 MB over 120 s). Each input below is grown to each size and
parsed (``sbl_lang.loads``, every error reported); the time per KB should stay flat.
The pathological ones hold a single line as long as the input:

- ``rules``: well-formed rules, one a line (benchmarks/parse.py's document);
- ``rules, errors``: the same with a broken rule every 40 lines (50 errors at most);
- ``% comment of '.'s``: one '%' comment line of '.'s, then a broken statement;
- ``# comment of '.'s``: a rule with a '#' comment of '. ' after it, then a broken one;
- ``line of atoms``: one rule of ``&``-joined atoms on one line, its '.' missing;
- ``line of scenes``: scenes on one line, every 50th broken.

The last lines printed are, per input, the time per KB at 1 MB over that at 16 KB (1.0:
linear; a quadratic cost would give 64).

    python benchmarks/parse_scaling.py [--max-kb 1024] [--repeat 3]
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import sbl_lang
from sbl_lang.parser import get_parser

BROKEN = "rule X: (a, %, 0) -> f (a, <).\n"


def _grow(unit: Callable[[int], str], size: int) -> str:
    parts, n, i = [], 0, 0
    while n < size:
        piece = unit(i)
        parts.append(piece)
        n += len(piece)
        i += 1
    return "".join(parts)


def rules(size: int) -> str:
    from benchmarks.parse import generate

    per_rule = len(generate(200)) / 200
    return generate(max(1, round(size / per_rule)))


def rules_with_errors(size: int) -> str:
    def unit(i: int) -> str:
        if i % 40 == 39:
            return f"rule E{i}: (red, %, 0) -> forward (red, <).\n"
        return f"rule F{i}: (red, %, 0) & (white, <, {i}) -> forward -> (red, <) | !(white, >).\n"

    return _grow(unit, size)


def percent_comment(size: int) -> str:
    return "% " + "." * max(0, size - 2 - len(BROKEN)) + "\n" + BROKEN


def hash_comment(size: int) -> str:
    head = "rule F0: (a, %, 0) -> f -> (a, <). # "
    return head + ". " * max(0, (size - len(head) - len(BROKEN)) // 2) + "\n" + BROKEN


def line_of_atoms(size: int) -> str:
    body = _grow(lambda i: f" & (o{i % 97}.size, <, {i})", size - 40)
    return "rule R: (a, %, 0)" + body + " -> f -> (a, <)\n"


def line_of_scenes(size: int) -> str:
    def unit(i: int) -> str:
        if i % 50 == 49:
            return f"scene s{i}: red(size=1) white. "
        return f"scene s{i}: red(size={i}), white(x=1, y=2). "

    return _grow(unit, size) + "\n"


INPUTS: dict[str, Callable[[int], str]] = {
    "rules": rules,
    "rules, errors": rules_with_errors,
    "% comment of '.'s": percent_comment,
    "# comment of '.'s": hash_comment,
    "line of atoms": line_of_atoms,
    "line of scenes": line_of_scenes,
}


def parse_seconds(text: str, repeat: int) -> tuple[float, int]:
    """Best of ``repeat`` parses, and how many errors were reported."""
    best, errors = float("inf"), 0
    for _ in range(repeat):
        t0 = time.perf_counter()
        try:
            sbl_lang.loads(text, "<bench>")
            errors = 0
        except sbl_lang.SblError as e:
            errors = len(e.diagnostics)
        best = min(best, time.perf_counter() - t0)
    return best, errors


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--max-kb", type=int, default=1024,
                    help="the largest input, in KB (default 1024)")
    ap.add_argument("--repeat", type=int, default=3, help="best of this many parses (default 3)")
    args = ap.parse_args()
    sizes = [kb for kb in (1, 4, 16, 64, 256, 1024, 4096) if kb <= args.max_kb]
    get_parser()  # build the parser outside the timing
    print(f"{'input':<20} {'KB':>6} {'seconds':>9} {'ms/KB':>8} {'errors':>6}")
    per_kb: dict[str, dict[int, float]] = {}
    for name, make in INPUTS.items():
        for kb in sizes:
            text = make(kb * 1024)
            seconds, errors = parse_seconds(text, args.repeat)
            ms = 1000 * seconds / (len(text) / 1024)
            per_kb.setdefault(name, {})[kb] = ms
            print(f"{name:<20} {len(text) / 1024:>6.0f} {seconds:>9.4f} {ms:>8.4f} {errors:>6}",
                  flush=True)
    low, high = (16 if 16 in sizes else sizes[0]), sizes[-1]
    print(f"\ntime per KB at {high} KB over that at {low} KB (1.0: linear):")
    for name, ms in per_kb.items():
        print(f"  {name:<20} {ms[high] / ms[low]:.2f}")


if __name__ == "__main__":
    main()
