"""Every ``:`` command, registered in :data:`engine.repl.registry.COMMANDS` on import."""

from __future__ import annotations

from . import model_commands, world_commands  # noqa: F401  (they register their commands)
from .registry import COMMANDS, Command, lookup

__all__ = ["COMMANDS", "Command", "lookup"]
