"""The table of ``:`` commands: name, usage, help and what their arguments are (for completion).

Commands are data, so ``:help``, completion and the docs are read off one
table, and a new command is one decorated function.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from .args import CommandError, Word

if TYPE_CHECKING:  # pragma: no cover
    from .session import Call, Session

#: argument kinds the completer knows: rule, action, feature, status, scene, goal, file,
#: command, filter (key=value), event, option (a literal word such as --out)


@dataclass(frozen=True)
class Command:
    name: str
    usage: str
    summary: str
    help: str
    example: str
    run: Callable[[Session, Call], None]
    args: tuple[str, ...] = ()
    aliases: tuple[str, ...] = ()
    world: bool = False  # needs a world
    filters: tuple[str, ...] = ()  # key=value filters it takes


COMMANDS: dict[str, Command] = {}
_ALIASES: dict[str, str] = {}


def command(name: str, usage: str, summary: str, help: str, example: str = "",
            args: tuple[str, ...] = (), aliases: tuple[str, ...] = (), world: bool = False,
            filters: tuple[str, ...] = ()) -> Callable[[Callable], Callable]:
    """Register a command; the decorated function does it."""

    def register(fn: Callable[[Session, Call], None]) -> Callable[[Session, Call], None]:
        def run(session: Session, call: Call) -> None:
            if world and session.world is None:
                raise CommandError(f":{name} needs a world: start with 'sbl repl --world WORLD' "
                                   "(or load one with :world FILE)", call.column)
            fn(session, call)

        COMMANDS[name] = Command(name, usage, summary, help, example, run, args, aliases, world,
                                 filters)
        for a in aliases:
            _ALIASES[a] = name
        return fn

    return register


def lookup(name: str) -> Command | None:
    return COMMANDS.get(name) or COMMANDS.get(_ALIASES.get(name, ""))


def arity(call: Call, least: int, most: int | None, usage: str) -> list[Word]:
    """The argument words, or an error pointing at the first missing or extra one."""
    args = call.args
    if len(args) < least:
        raise CommandError(f"missing argument: usage {usage}", call.end_column())
    if most is not None and len(args) > most:
        extra = args[most]
        raise CommandError(f"unexpected '{extra.text}': usage {usage}", extra.column)
    return args
