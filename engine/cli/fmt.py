"""``sbl fmt FILE...``: print, check or rewrite files in canonical form."""

from __future__ import annotations

import argparse
import sys

from sbl_lang import dumps, load, read_source
from sbl_lang.errors import SblError
from sbl_lang.files import write_atomic


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "fmt",
        help="print files in canonical form (or check / rewrite them)",
        description=(
            "Print the canonical text of each FILE: one statement a line, comments "
            "dropped. With --check, print nothing and exit 1 if a file is not "
            "canonical; with --write, rewrite each file in place (atomically)."
        ),
    )
    p.add_argument("files", nargs="+", metavar="FILE")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true", help="exit 1 when a file is not canonical")
    mode.add_argument("--write", action="store_true", help="rewrite files in place")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    errors = 0
    different = 0
    for path in args.files:
        try:
            text = read_source(path)
            doc = load(path)
        except SblError as e:
            errors += 1
            print(e.format_all(), file=sys.stderr)
            continue
        canonical = dumps(doc)
        if args.check:
            if canonical != text:
                different += 1
                print(f"{path}: not canonical (run 'sbl fmt --write {path}')", file=sys.stderr)
        elif args.write:
            if canonical != text:
                write_atomic(path, canonical)
                print(f"{path}: rewritten")
        else:
            sys.stdout.write(canonical)
    if errors:
        return 2
    return 1 if different else 0
