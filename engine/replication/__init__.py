"""The paper's experiments (SPEC §6, E1-E7), each one command: ``sbl experiment NAME``.

An experiment is a module of this package, named in :data:`EXPERIMENTS`, that exposes

- ``NAME`` (``"e1"``), ``TITLE`` (one line) and ``PUBLISHED`` (what the paper shows: the
  figure or table, in words, with its numbers where it gives any);
- ``tasks(seeds: list[int], quick: bool) -> list[dict]``: the runs to make, one a seed and
  configuration; each task is a dict of plain values (picklable: it travels to a dask worker)
  and holds its ``seed``;
- ``run_task(task: dict) -> dict``: one run, pure and seeded from ``task["seed"]``: the same
  task gives the same row in any process. A row is a dict of numbers, strings, booleans or
  lists of numbers (a curve); lists go to the CSV as space-separated values;
- ``summarise(rows: list[dict], quick: bool) -> Summary``: the rows (in task order) made
  into the summary JSON, the published-vs-measured table and the figure (PNG bytes).

To add an experiment: write ``engine/replication/eN.py`` with these five names and add one
line ``"eN": "engine.replication.eN"`` to :data:`EXPERIMENTS`. The harness
(:mod:`engine.replication.harness`) does the rest: seeds, the executor (dask's
``LocalCluster`` by default, ``--scheduler ADDRESS``, or serial), the progress bar, the
atomic CSV/JSON/PNG files and the printed table. docs/experiments.md says what each
experiment measures and what it found.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from .harness import Claim, ExperimentError, Summary

__all__ = ["EXPERIMENTS", "Claim", "ExperimentError", "Summary", "experiment"]

#: experiment name -> module (imported when asked for)
EXPERIMENTS: dict[str, str] = {
    "e1": "engine.replication.e1",
    "e2": "engine.replication.e2",
    "e3": "engine.replication.e3",
    "e4": "engine.replication.e4",
    "e5": "engine.replication.e5",
    "e6": "engine.replication.e6",
    "e7": "engine.replication.e7",
}


def experiment(name: str) -> ModuleType:
    """The module of experiment ``name``; ExperimentError names the known ones otherwise."""
    module = EXPERIMENTS.get(name)
    if module is None:
        raise ExperimentError(
            f"no experiment named '{name}' (known: {', '.join(sorted(EXPERIMENTS))})")
    return importlib.import_module(module)
