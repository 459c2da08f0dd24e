"""The example files (examples/ in the repository), installed with sbl as package data.

``engine/examples`` is a link to the repository's ``examples/`` folder, which setuptools
copies into the package when it builds it, so the examples are where ``example`` looks
whether sbl runs from its repository, an editable install or a wheel, and from any folder.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path


def examples_folder() -> Path:
    """The folder of the examples: advice/, goals/, paper/, sequences/, worlds/."""
    return Path(str(files("engine") / "examples"))


def example(name: str) -> str:
    """The path of an example file, e.g. ``example("worlds/grid_maze.sbl")``.

    >>> Path(example("paper/walkthrough.sbl")).name
    'walkthrough.sbl'
    """
    path = examples_folder() / name
    if not path.is_file():
        have = sorted(str(p.relative_to(examples_folder())) for p in examples_folder().glob("*/*.sbl"))
        raise FileNotFoundError(f"no example '{name}' (the examples: {', '.join(have)})")
    return str(path)
