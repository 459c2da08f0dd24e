"""Runs of the agent that leave files behind: the model, the event log, trials.csv, pictures.

This is a face of the engine (like the cli and the repl): it ties an agent to
a world and to the file system. Every file is written atomically; the event
log is streamed to a temporary file and renamed into place when the run ends
(or is interrupted), so an output folder never holds half a file.
"""

from __future__ import annotations

import csv
import io
import json
import os
import signal
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sbl_lang.files import write_atomic, write_bytes_atomic

from .agent import Agent, StepRecord, TrialRecord


class OutputError(ValueError):
    """An output folder that cannot be written."""


#: the files a run writes in its output folder (and ``trial_NN.png``, one a trial)
OUTPUT_FILES = ("model.sbl", "events.jsonl", "trials.csv", "actions.png")


def prepare_output(path: str | Path) -> Path:
    """Make sure ``path`` is a folder we can write in, before the run starts, and that no
    file the run writes there is in the way (a folder of that name, say)."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise OutputError(f"{p}: exists and is not a folder")
    if p.is_dir():
        for f in [p / n for n in OUTPUT_FILES] + sorted(p.glob("trial_*.png")):
            if f.is_dir():
                raise OutputError(f"{f}: is a folder, not a file")
            if f.exists() and not f.is_file():
                raise OutputError(f"{f}: is not a regular file")
    try:
        p.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".sbl-probe-", dir=p)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise OutputError(f"{p}: cannot write there ({e.strerror or e})") from None
    return p


def check_writable_file(path: str | Path) -> Path:
    """The folder of ``path`` must exist and be writable; ``path`` must not be a folder."""
    p = Path(path)
    if p.is_dir():
        raise OutputError(f"{p}: is a folder, not a file")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise OutputError(f"{p}: the folder {parent} does not exist")
    try:
        fd, probe = tempfile.mkstemp(prefix=".sbl-probe-", dir=parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise OutputError(f"{p}: cannot write there ({e.strerror or e})") from None
    return p


class EventLog:
    """JSON lines, one object per event, streamed to a temporary file beside the target."""

    def __init__(self, path: Path | None) -> None:
        self.path = path
        self.count = 0
        self._f: io.TextIOWrapper | None = None
        self._tmp: str | None = None
        if path is not None:
            fd, self._tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
            self._f = os.fdopen(fd, "w", encoding="utf-8", newline="\n")

    def __call__(self, record: dict) -> None:
        self.count += 1
        if self._f is not None:
            self._f.write(json.dumps(record, sort_keys=True, separators=(",", ":")) + "\n")

    def close(self) -> None:
        """Rename the log into place; on failure the temporary file goes and OSError is raised."""
        if self._f is not None and self._tmp is not None and self.path is not None:
            try:
                self._f.close()
                os.chmod(self._tmp, 0o644)
                os.replace(self._tmp, self.path)
            except OSError:
                self.discard()
                raise
            self._f = None

    def discard(self) -> None:
        if self._f is not None and self._tmp is not None:
            try:
                self._f.close()
            except OSError:
                pass
            try:
                os.unlink(self._tmp)
            except OSError:
                pass
            self._f = None


TRIAL_FIELDS = ("trial", "start", "platform", "actions", "oracle", "reached")


def trials_csv(trials: list[TrialRecord]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(TRIAL_FIELDS)
    for t in trials:
        w.writerow([t.trial, t.start, t.platform, t.actions, "" if t.oracle is None else t.oracle,
                    "yes" if t.reached else "no"])
    return buf.getvalue()


def png_bytes(image: Any) -> bytes:
    import cv2

    ok, buf = cv2.imencode(".png", image[:, :, ::-1])  # RGB -> BGR for opencv
    if not ok:  # pragma: no cover - opencv encodes any uint8 image
        raise OutputError("could not encode the picture as PNG")
    return buf.tobytes()


@dataclass
class RunResult:
    trials: list[TrialRecord]
    summary: dict[str, Any]
    files: list[Path]
    interrupted: bool = False


def run(
    agent: Agent,
    world: Any,
    *,
    steps: int | None = None,
    trials: int | None = None,
    out: Path | None = None,
    save: Path | None = None,
    log: EventLog | None = None,
    progress: Callable[[StepRecord], None] | None = None,
    on_trial: Callable[[TrialRecord], None] | None = None,
) -> RunResult:
    """Run the agent and write what it learned. Ctrl-C stops the run and still saves.

    A file that cannot be written (the disk full, the folder changed during the run) does
    not keep the others from being written; :class:`OutputError` says which failed, after.
    """
    with stop_on_ctrl_c() as stop_asked:

        def step(rec: StepRecord) -> None:
            if progress:
                progress(rec)
            if stop_asked():
                raise KeyboardInterrupt  # here, between cycles, where nothing swallows it

        return _run(agent, world, steps, trials, out, save, log, step, on_trial)


@contextmanager
def stop_on_ctrl_c() -> Iterator[Callable[[], bool]]:
    """While the block runs, Ctrl-C asks for a stop instead of interrupting; the block asks back.

    A KeyboardInterrupt raised wherever the signal lands could leave the model
    half rewritten (inside ``Learner.observe``) or be lost, so Ctrl-C only sets
    a flag, which the run checks between two cycles. Outside the main thread
    (where signals cannot be caught) Python's default stays and the flag never
    goes up.
    """
    asked = [False]

    def on_sigint(signum: int, frame: Any) -> None:
        asked[0] = True

    try:
        previous = signal.signal(signal.SIGINT, on_sigint)
    except ValueError:  # not the main thread
        yield lambda: False
        return
    try:
        yield lambda: asked[0]
    finally:
        signal.signal(signal.SIGINT, previous)


def _run(
    agent: Agent,
    world: Any,
    steps: int | None,
    trials: int | None,
    out: Path | None,
    save: Path | None,
    log: EventLog | None,
    progress: Callable[[StepRecord], None],
    on_trial: Callable[[TrialRecord], None] | None,
) -> RunResult:
    files: list[Path] = []
    failed: list[str] = []
    overhead = "overhead" in getattr(world, "render_modes", ())
    interrupted = False

    def trial_done(rec: TrialRecord) -> None:
        if out is not None and overhead:
            p = out / f"trial_{rec.trial:02d}.png"
            try:
                write_bytes_atomic(p, png_bytes(world.render("overhead")))
            except OSError as e:  # a picture that cannot be written does not stop the run
                failed.append(f"cannot write {p} ({e.strerror or e})")
            else:
                files.append(p)
        if on_trial:
            on_trial(rec)

    try:
        if trials is not None:
            if agent.scene is None:
                agent.start()
            for i in range(trials):
                if i > 0:
                    agent.next_trial()
                rec = agent.run_trial(progress)
                agent.trials.append(rec)
                trial_done(rec)
        else:
            assert steps is not None
            if agent.scene is None:
                agent.start()
            end = world.step + steps
            while steps and world.step < end:
                rec = agent.run_trial(progress, limit=end - world.step)
                agent.trials.append(rec)
                trial_done(rec)
                if world.step >= end or not rec.reached:
                    break
                agent.next_trial()
    except KeyboardInterrupt:
        interrupted = True
    finally:
        failed += _write_outputs(agent, out, save, log, files)
    if failed:  # every other file is written; the ones that failed left no temporary file
        raise OutputError("; ".join(failed) + "; the run's other files are written")
    return RunResult(agent.trials, agent.summary(), files, interrupted)


def _write_outputs(agent: Agent, out: Path | None, save: Path | None, log: EventLog | None,
                   files: list[Path]) -> list[str]:
    """Write the model, the event log and trials.csv, each on its own: one that cannot be
    written does not keep the others from being written. The failures, said in words."""
    failed: list[str] = []

    def attempt(p: Path, write: Callable[[], None]) -> None:
        try:
            write()
        except OSError as e:
            failed.append(f"cannot write {p} ({e.strerror or e})")
        else:
            files.append(p)

    text = agent.learner.dumps()
    for p in (save, out / "model.sbl" if out is not None else None):
        if p is not None:
            attempt(p, lambda p=p: write_atomic(p, text))
    if log is not None:
        if log.path is not None:
            attempt(log.path, log.close)
        else:
            log.close()
    if out is not None:
        p = out / "trials.csv"
        attempt(p, lambda: write_atomic(p, trials_csv(agent.trials)))
    return failed
