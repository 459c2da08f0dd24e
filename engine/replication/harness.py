"""What every experiment shares: seeds, the executor, the output files and the printed table.

The runs of an experiment are tasks (one a seed and configuration) run by an executor:
:class:`DaskExecutor` on ``dask.distributed`` (a ``LocalCluster`` of one worker process per
core by default, or the scheduler at an address) or :class:`SerialExecutor` in this process.
A task is pure and seeded, so both give the same rows, run for run; the rows come back in
task order whatever order the workers finish in. A task whose worker dies (killed, out of
memory) is run again on another worker by the scheduler (``distributed.scheduler.allowed-
failures``, 3 by default), not lost.

The files (``NAME.csv``, ``NAME.json``, ``NAME.png``) are made in memory after the last run,
written to temporary files beside their targets and renamed into place, so an output folder
holds every file whole or none of them.
"""

from __future__ import annotations

import csv
import io
import json
import logging
import math
import os
import re
import sys
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any


class ExperimentError(ValueError):
    """Bad input to an experiment: said in one line, nothing run or written."""


@dataclass(frozen=True)
class Claim:
    """One line of the published-vs-measured table.

    ``verdict``: ``"holds"``, ``"differs"`` or ``""`` (nothing to judge: the paper gives no
    number to compare)."""

    quantity: str
    published: str
    measured: str
    verdict: str = ""


@dataclass
class Summary:
    """What ``summarise`` makes of an experiment's rows."""

    data: dict[str, Any]
    claims: list[Claim]
    figure: bytes
    notes: list[str] = field(default_factory=list)


# ---- seeds

_RANGE = re.compile(r"([0-9]+)(?:-([0-9]+))?")


def parse_seeds(text: str) -> list[int]:
    """``1-10``, ``3``, ``1,4,7-9``: whole numbers and ranges, in the order given, each once."""
    seeds: list[int] = []
    for part in (p.strip() for p in text.split(",")):
        m = _RANGE.fullmatch(part)
        if not m:
            raise ExperimentError(
                f"--seeds: '{part}' is not a seed or a range such as 1-10 (whole numbers, "
                "comma-separated)")
        lo = int(m.group(1))
        hi = int(m.group(2)) if m.group(2) is not None else lo
        if hi < lo:
            raise ExperimentError(f"--seeds: the range '{part}' is empty (its end is below its start)")
        if hi - lo >= 100_000:
            raise ExperimentError(f"--seeds: the range '{part}' is too long (at most 100000 seeds)")
        seeds.extend(range(lo, hi + 1))
    if len(set(seeds)) != len(seeds):
        raise ExperimentError(f"--seeds: '{text}' names a seed twice")
    return seeds


# ---- executors


class SerialExecutor:
    """Every task in this process, one after the other."""

    name = "serial"

    def map(self, fn: Callable[[dict], dict], tasks: Sequence[dict],
            done: Callable[[int, dict], None] | None = None) -> list[dict]:
        """``fn`` of every task, in task order; ``done(i, row)`` as each task ends."""
        rows = []
        for i, t in enumerate(tasks):
            rows.append(fn(t))
            if done:
                done(i, rows[-1])
        return rows

    def close(self) -> None:
        pass

    def __enter__(self):  # the executor itself
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class DaskExecutor:
    """Tasks on dask.distributed: a LocalCluster (``workers`` processes, default one a core,
    one thread each) or the scheduler at ``address`` (``tcp://HOST:PORT``).

    An address that cannot be reached within ``timeout`` seconds is an ExperimentError."""

    def __init__(self, address: str | None = None, workers: int | None = None,
                 timeout: float = 5.0) -> None:
        from distributed import Client, LocalCluster

        self.cluster = None
        quiet = logging.ERROR
        try:
            if address is None:
                n = workers or os.cpu_count() or 1
                self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                            dashboard_address=":0", silence_logs=quiet)
                self.client = Client(self.cluster, timeout=timeout)
                self.name = f"dask LocalCluster, {n} worker{'s' * (n != 1)}"
            else:
                for lg in ("distributed", "distributed.client", "distributed.comm"):
                    logging.getLogger(lg).setLevel(logging.CRITICAL)
                self.client = Client(address, timeout=timeout)
                self.name = f"dask scheduler {address}"
        except (OSError, TimeoutError, ValueError, TypeError) as e:
            self.close()
            what = f"the scheduler {address}" if address else "a local dask cluster"
            detail = " ".join(str(e).split()) or type(e).__name__
            raise ExperimentError(f"cannot reach {what}: {detail}") from None

    def map(self, fn: Callable[[dict], dict], tasks: Sequence[dict],
            done: Callable[[int, dict], None] | None = None) -> list[dict]:
        """``fn`` of every task, in task order; ``done(i, row)`` as each task ends (in the
        order they end)."""
        from distributed import as_completed

        futures = self.client.map(fn, list(tasks), pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        rows: list[Any] = [None] * len(futures)
        try:
            for f in as_completed(futures):
                i = index[f.key]
                rows[i] = f.result()
                if done:
                    done(i, rows[i])
        finally:
            for f in futures:
                f.release()
        return rows

    def close(self) -> None:
        client = getattr(self, "client", None)
        if client is not None:
            client.close()
        if self.cluster is not None:
            self.cluster.close()
            self.cluster = None

    def __enter__(self):  # the executor itself
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# ---- files


def check_out(out: str | Path) -> Path:
    """The output folder must be a folder (or not exist yet, under a folder we can write in):
    checked before any run, created only when the files are written."""
    p = Path(out)
    if not str(out).strip():
        raise ExperimentError("--out: expected a folder, not an empty path")
    if p.exists() and not p.is_dir():
        raise ExperimentError(f"--out {p}: exists and is not a folder")
    probe_dir = p
    while not probe_dir.exists():
        probe_dir = probe_dir.parent
    if not probe_dir.is_dir():
        raise ExperimentError(f"--out {p}: {probe_dir} is not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".sbl-probe-", dir=probe_dir)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise ExperimentError(f"--out {p}: cannot write in {probe_dir} ({e.strerror or e})") from None
    return p


def csv_text(rows: Sequence[dict]) -> str:
    """Every row, the columns in the order they first appear; a list as space-separated values."""
    columns: dict[str, None] = {}
    for r in rows:
        columns.update(dict.fromkeys(r))
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([_cell(r.get(c)) for c in columns])
    return buf.getvalue()


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (list, tuple)):
        return " ".join(_cell(x) for x in v)
    if isinstance(v, float):
        return f"{v:.6g}" if math.isfinite(v) else ""
    return str(v)


_NUMBER = re.compile(r"-?[0-9]+(\.[0-9]*)?([eE][+-]?[0-9]+)?")


def rows_from_csv(text: str) -> list[dict]:
    """The rows of a CSV written by :func:`csv_text`: numbers, ``yes``/``no``, lists of
    numbers (space-separated; one number is read as a number), text; empty cells go. Nothing
    in the file is executed."""
    rows = []
    for rec in csv.DictReader(io.StringIO(text)):
        row: dict[str, Any] = {}
        for k, v in rec.items():
            if v is None or v == "":
                continue
            parts = v.split(" ")
            if all(_NUMBER.fullmatch(p) for p in parts):
                nums = [float(p) if any(c in p for c in ".eE") else int(p) for p in parts]
                row[k] = nums[0] if len(nums) == 1 else nums
            elif v in ("yes", "no"):
                row[k] = v == "yes"
            else:
                row[k] = v
        rows.append(row)
    return rows


def write_all(out: Path, files: dict[str, bytes]) -> list[Path]:
    """Write every file whole or none: all to temporary files first, then renamed in turn."""
    out.mkdir(parents=True, exist_ok=True)
    temps: list[tuple[str, Path]] = []
    try:
        for name, data in files.items():
            target = out / name
            if target.is_dir():
                raise ExperimentError(f"--out {out}: {target} is a folder, not a file")
            fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".tmp", dir=out)
            temps.append((tmp, target))
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.chmod(tmp, 0o644)
        for tmp, target in temps:
            os.replace(tmp, target)
    except OSError as e:
        raise ExperimentError(f"--out {out}: cannot write there ({e.strerror or e})") from None
    finally:
        for tmp, _ in temps:
            if os.path.exists(tmp):
                os.unlink(tmp)
    return [t for _, t in temps]


def table_text(claims: Sequence[Claim]) -> str:
    """The published-vs-measured table, in aligned columns."""
    head = ("quantity", "paper", "measured", "verdict")
    rows = [head] + [(c.quantity, c.published, c.measured, c.verdict) for c in claims]
    widths = [max(len(r[i]) for r in rows) for i in range(3)]
    lines = []
    for k, r in enumerate(rows):
        lines.append("  ".join(r[i].ljust(widths[i]) for i in range(3)) + "  " + r[3])
        if k == 0:
            lines.append("  ".join("-" * w for w in widths) + "  " + "-" * 7)
    return "\n".join(line.rstrip() for line in lines)


def json_default(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if hasattr(v, "item"):  # numpy scalars
        return v.item()
    if isinstance(v, (set, tuple)):
        return list(v)
    raise TypeError(f"not JSON: {type(v).__name__}")


def _finite(v: Any) -> Any:
    """NaN and infinity as null: JSON has neither."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _finite(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_finite(x) for x in v]
    return v


# ---- one experiment


@dataclass
class Result:
    name: str
    rows: list[dict]
    summary: Summary
    files: list[Path]


def replot(module: ModuleType, out: Path, quick: bool = False) -> Result:
    """The summary, table and figure made again from ``out/NAME.csv`` (no run): after a change
    to ``summarise`` or the figure. The seeds are those of the CSV's rows."""
    path = out / f"{module.NAME}.csv"
    try:
        rows = rows_from_csv(path.read_text(encoding="utf-8"))
    except OSError as e:
        raise ExperimentError(f"--replot: cannot read {path} ({e.strerror or e})") from None
    except (csv.Error, UnicodeDecodeError) as e:
        raise ExperimentError(f"--replot: {path} is not a CSV of runs ({e})") from None
    if not rows or any("seed" not in r for r in rows):
        raise ExperimentError(f"--replot: {path} holds no runs")
    seeds = list(dict.fromkeys(r["seed"] for r in rows))
    try:
        summary = module.summarise(rows, quick)
    except (KeyError, TypeError, ValueError, IndexError, ZeroDivisionError) as e:
        raise ExperimentError(f"--replot: {path} is not a CSV of {module.NAME}'s runs "
                              f"({type(e).__name__}: {e})") from None
    return _write(module, rows, summary, seeds, quick, out)


def _write(module: ModuleType, rows: list[dict], summary: Summary, seeds: Sequence[int],
           quick: bool, out: Path | None) -> Result:
    files: list[Path] = []
    if out is not None:
        doc = {
            "experiment": module.NAME,
            "title": module.TITLE,
            "published": module.PUBLISHED,
            "seeds": list(seeds),
            "quick": quick,
            "runs": len(rows),
            "summary": _finite(summary.data),
            "claims": [c.__dict__ for c in summary.claims],
            "notes": summary.notes,
        }
        text = json.dumps(doc, indent=1, default=json_default, allow_nan=False) + "\n"
        files = write_all(out, {
            f"{module.NAME}.csv": csv_text(rows).encode(),
            f"{module.NAME}.json": text.encode(),
            f"{module.NAME}.png": summary.figure,
        })
    return Result(module.NAME, rows, summary, files)


def run_experiment(module: ModuleType, seeds: Sequence[int], *, quick: bool = False,
                   out: Path | None = None, executor: Any = None, progress: bool = False
                   ) -> Result:
    """Every task of ``module`` on ``executor`` (serial by default), summarised, and written to
    ``out`` (``NAME.csv``, ``NAME.json``, ``NAME.png``) when given."""
    tasks = module.tasks(list(seeds), quick)
    executor = executor or SerialExecutor()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(tasks), unit="run", desc=f"sbl experiment {module.NAME}",
                   file=sys.stderr, disable=None)
    try:
        rows = executor.map(module.run_task, tasks,
                            (lambda i, row: bar.update()) if bar is not None else None)
    finally:
        if bar is not None:
            bar.close()
    summary = module.summarise(rows, quick)
    return _write(module, rows, summary, seeds, quick, out)
