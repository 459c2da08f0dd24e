"""Percept sources for the learner: the pymunk arena and scripted worlds.

>>> from worlds import load_world
>>> world = load_world(None)          # the built-in water maze
>>> scene = world.reset(seed=0)
>>> world.actions
('forward', 'backward', 'left', 'right')
"""

from __future__ import annotations

from pathlib import Path

from .base import World
from .events import EventError

__all__ = ["EventError", "World", "load_world", "loads_world"]


def load_world(path: str | Path | None = None) -> World:
    """A world from a file in the language, or the built-in water maze when ``path`` is None.

    The file's ``world`` record says which kind it is: ``world NAME: arena.``
    (an arena script) or ``world NAME: scripted.`` (a scripted world). Every
    mistake raises :class:`sbl_lang.SblError`, located in the file.
    """
    from . import script

    doc, src = script.read_document(path)
    return _build(doc, src)


def loads_world(text: str, name: str = "<text>") -> World:
    """A world from a script held in memory, as :func:`load_world` makes one from a file;
    ``name`` stands for the file in messages."""
    import sbl_lang

    from . import script

    return _build(sbl_lang.loads(text, name), script.Source(text, name))


def _build(doc: object, src: object) -> World:
    from . import script

    _, kind, _ = script.world_kind(doc, src)
    if kind == "arena":
        from .arena import ArenaWorld
        from .arena_script import arena_spec

        return ArenaWorld(arena_spec(doc, src))
    from .scripted import ScriptedWorld
    from .scripted_script import scripted_spec

    return ScriptedWorld(scripted_spec(doc, src))
