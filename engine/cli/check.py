"""``sbl check FILE...``: parse every file and report every error."""

from __future__ import annotations

import argparse
import sys

from sbl_lang import load
from sbl_lang.errors import SblError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "check",
        help="check files in the sbl language and report every error",
        description=(
            "Parse each FILE (rules, scenes, advice, sequences, goals, saved models, "
            "world scripts) and report every error as FILE:LINE:COL: error: MESSAGE. "
            "Exit 0 when every file is fine, 2 otherwise."
        ),
    )
    p.add_argument("files", nargs="+", metavar="FILE", help="files to check")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing for good files")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    bad = 0
    for path in args.files:
        try:
            doc = load(path)
        except SblError as e:
            bad += 1
            print(e.format_all(), file=sys.stderr)
            continue
        if not args.quiet:
            print(f"{path}: ok ({len(doc)} statement{'s' if len(doc) != 1 else ''})")
    return 2 if bad else 0
