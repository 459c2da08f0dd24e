"""The ``sbl`` command: one subcommand a module, each registering its own parser.

Subcommand modules import their heavy dependencies (pymunk, opencv) inside
their ``run`` function, so ``sbl check`` starts fast.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from sbl_lang.errors import SblError

#: subcommand modules, in the order ``sbl --help`` lists them
COMMANDS = ("demo", "run", "world", "replay", "repl", "explain", "check", "fmt")

EXIT_OK, EXIT_DIFFERENT, EXIT_USAGE = 0, 1, 2


class UsageError(Exception):
    """A mistake in how a command was called (bad flag values, conflicting options)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2, no traceback
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="sbl",
        description=(
            "Surprise-Based Learning: an agent that learns prediction rules from its "
            "surprises, in a simulated robot arena or a scripted world."
        ),
        epilog="Run 'sbl COMMAND --help' for the options of one command.",
    )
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
