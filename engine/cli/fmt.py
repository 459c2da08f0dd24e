"""``sbl fmt FILE...``: print, check or rewrite files in canonical form."""

from __future__ import annotations

import argparse
import sys

from sbl_lang import dumps, loads, read_source
from sbl_lang.errors import SblError
from sbl_lang.files import write_atomic
from sbl_lang.layout import format_text


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "fmt",
        help="print files in canonical form (or check / rewrite them)",
        description=(
            "Print the canonical text of each FILE: one statement a line, the comments "
            "kept where they were (a comment inside a statement goes just before it), "
            "one blank line where the file had blank lines. With --check, print nothing "
            "and exit 1 if a file is not canonical; with --write, rewrite each file in "
            "place (atomically: a temporary file, then a rename). A file with an error "
            "is reported and left as it is (exit 2). --drop-comments gives the bare "
            "canonical form of sbl_lang.dumps: statements only."
        ),
    )
    p.add_argument("files", nargs="+", metavar="FILE", help="files in the sbl language")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true", help="exit 1 when a file is not canonical")
    mode.add_argument("--write", action="store_true", help="rewrite files in place")
    p.add_argument(
        "--drop-comments",
        action="store_true",
        help="leave comments and blank lines out (the bare canonical form)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    errors = 0
    different = 0
    for path in args.files:
        try:
            text = read_source(path)
            canonical = dumps(loads(text, source=path)) if args.drop_comments else format_text(text, path)
        except SblError as e:
            errors += 1
            print(e.format_all(), file=sys.stderr)
            continue
        if args.check:
            if canonical != text:
                different += 1
                print(f"{path}: not canonical (run 'sbl fmt --write {path}')", file=sys.stderr)
        elif args.write:
            if canonical == text:
                continue
            try:
                write_atomic(path, canonical)
            except OSError as e:  # a read-only directory, a full disk: the file is unchanged
                errors += 1
                print(
                    f"{path}:1:1: error: cannot be rewritten ({e.strerror or e})", file=sys.stderr
                )
                continue
            print(f"{path}: rewritten")
        else:
            sys.stdout.write(canonical)
    if errors:
        return 2
    return 1 if different else 0
