"""The ``sbl`` command: one subcommand a module, each registering its own parser.

Subcommand modules import their heavy dependencies (pymunk, opencv) inside
their ``run`` function, so ``sbl check`` starts fast.
"""

from __future__ import annotations

import argparse
import importlib
import math
import re
import sys
from collections.abc import Sequence
from typing import Any

from sbl_lang.errors import SblError

#: subcommand modules, in the order ``sbl --help`` lists them
COMMANDS = ("demo", "run", "world", "replay", "repl", "explain", "check", "fmt", "experiment")

EXIT_OK, EXIT_DIFFERENT, EXIT_USAGE = 0, 1, 2


class UsageError(Exception):
    """A mistake in how a command was called (bad flag values, conflicting options)."""


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        # A value that starts with '-' and a digit is a value, not an option ('--pose
        # -100,-100,0'); argparse before 3.13 took only '-1' and '-1.5' so. No option of
        # ours looks like a negative number.
        self._negative_number_matcher = re.compile(r"^-\.?[0-9]")

    def error(self, message: str) -> None:  # one line, exit 2, no traceback
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


# ---- argument types: checked at the edge, a one-line message and exit 2 (through argparse)

_ASCII_WHOLE = re.compile(r"[0-9]+")
_ASCII_NUMBER = re.compile(r"[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?")


def seed_arg(text: str) -> int:
    """``--seed S``: a whole number of 0 or more, in ASCII digits (numpy takes no other)."""
    if not _ASCII_WHOLE.fullmatch(text.strip()):
        raise argparse.ArgumentTypeError(f"a seed is a whole number of 0 or more, not '{text}'")
    return int(text)


def path_arg(text: str) -> str:
    """A file or folder to write: an empty one is refused rather than ignored or read as '.'."""
    if not text.strip():
        raise argparse.ArgumentTypeError("expected a path, not an empty one")
    return text


def finite_number(text: str) -> float:
    """A finite number in ASCII digits; ValueError otherwise (float() also takes '٣', 'inf',
    'nan', '1_0' and '1e999')."""
    t = text.strip()
    if not _ASCII_NUMBER.fullmatch(t):
        raise ValueError(f"'{text}' is not a number")
    v = float(t)
    if not math.isfinite(v):
        raise ValueError(f"'{text}' is not a finite number")
    return v


def _version() -> str:
    """The installed distribution's version (pyproject.toml), else 'unknown'."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("sbl")
    except PackageNotFoundError:  # pragma: no cover - run from a tree that is not installed
        return "unknown"


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="sbl",
        description=(
            "Surprise-Based Learning: an agent that learns prediction rules from its "
            "surprises, in a simulated robot arena or a scripted world."
        ),
        epilog="Run 'sbl COMMAND --help' for the options of one command.",
    )
    parser.add_argument("--version", action="version", version=f"sbl {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"engine.cli.{name}")
        except ModuleNotFoundError as e:
            if e.name == f"engine.cli.{name}":
                continue  # a command not built yet
            raise
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_USAGE
    try:
        return int(args.func(args) or 0)
    except SblError as e:
        print(e.format_all(), file=sys.stderr)
        return EXIT_USAGE
    except UsageError as e:
        print(f"sbl {args.command}: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
