"""Runs of the agent that leave files behind: the model, the event log, trials.csv, pictures.

This is a face of the engine (like the cli and the repl): it ties an agent to
a world and to the file system. An output folder receives a run's files as one
set: while the run goes they are written into a hidden staging folder inside
it (``.sbl-run-{pid}-…``, the event log streamed there, the trials' pictures
too); when the run ends (or is interrupted) the old set's ``manifest.json`` is
removed, the files are renamed into place (a symlink is followed: its target is
replaced, the link stays) and a new ``manifest.json``, naming every file of the
set with its size and SHA-256, is written last. A folder holds a whole run's
outputs when its manifest is there and agrees with the files; a run killed
before the end leaves no manifest (or the old one, with the old files), and the
next run in that folder removes what the killed one left (its staging folder
and temporary files: those whose process runs no more).
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import re
import shutil
import signal
import tempfile
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sbl_lang.files import (
    alive,
    remove_stale_temporaries,
    temporary_prefix,
    write_atomic,
    write_bytes_atomic,
)

from .agent import Agent, StepRecord, TrialRecord


class OutputError(ValueError):
    """An output folder that cannot be written."""


#: the files a run writes in its output folder (and ``trial_NN.png``, one a trial)
OUTPUT_FILES = ("model.sbl", "events.jsonl", "trials.csv", "actions.png")
#: written last, naming every file of the set: a folder without it holds no whole run
MANIFEST = "manifest.json"
#: the staging folder of a run (its process's id in the name)
STAGING = re.compile(r"\.sbl-run-(?P<pid>\d+)-[A-Za-z0-9_]+")
#: temporary files the versions before the staging folder left (``.model.sbl.k3j_9x2a.tmp``)
_OLD_TEMPORARY = re.compile(r"\.(?:model\.sbl|events\.jsonl|trials\.csv|actions\.png|"
                            r"trial_\d+\.png)\.[a-z0-9_]{8}\.tmp")

#: an output written by a function given the path to write (into the staging folder)
Writer = Callable[[Path], None]


def remove_stale(p: Path) -> list[Path]:
    """Remove what killed runs left in the output folder ``p``: staging folders and temporary
    files whose process runs no more. Returns what was removed."""
    gone = remove_stale_temporaries(p)
    for e in list(os.scandir(p)):
        m = STAGING.fullmatch(e.name)
        try:
            if m is not None and e.is_dir(follow_symlinks=False) and not alive(int(m["pid"])):
                shutil.rmtree(e.path)
                gone.append(Path(e.path))
            elif _OLD_TEMPORARY.fullmatch(e.name) and e.is_file(follow_symlinks=False):
                os.unlink(e.path)
                gone.append(Path(e.path))
        except OSError:
            pass
    return gone


def prepare_output(path: str | Path) -> Path:
    """Make sure ``path`` is a folder we can write in, before the run starts, and that no
    file the run writes there is in the way (a folder of that name, say). What a killed run
    left there (see :func:`remove_stale`) is removed."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise OutputError(f"{p}: exists and is not a folder")
    if p.is_dir():
        for f in [p / n for n in (*OUTPUT_FILES, MANIFEST)] + sorted(p.glob("trial_*.png")):
            if f.is_dir():
                raise OutputError(f"{f}: is a folder, not a file")
            if f.exists() and not f.is_file():
                raise OutputError(f"{f}: is not a regular file")
    try:
        p.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=temporary_prefix("probe"), suffix=".tmp", dir=p)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise OutputError(f"{p}: cannot write there ({e.strerror or e})") from None
    remove_stale(p)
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
        fd, probe = tempfile.mkstemp(prefix=temporary_prefix("probe"), suffix=".tmp", dir=parent)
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
            fd, self._tmp = tempfile.mkstemp(prefix=temporary_prefix(path.name), suffix=".tmp",
                                             dir=path.parent)
            self._f = os.fdopen(fd, "w", encoding="utf-8", newline="\n")

    def __call__(self, record: dict) -> None:
        self.count += 1
        if self._f is not None:
            self._f.write(json.dumps(record, sort_keys=True, separators=(",", ":")) + "\n")

    def close(self, to: Path | None = None) -> None:
        """Rename the log into place (or to ``to``, a staging folder's file); on failure the
        temporary file goes and OSError is raised."""
        if self._f is not None and self._tmp is not None and self.path is not None:
            try:
                self._f.close()
                os.chmod(self._tmp, 0o644)
                os.replace(self._tmp, to if to is not None else self.path)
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


class TrialRows(EventLog):
    """trials.csv, a row per trial as it ends, streamed to a temporary file beside the target
    like the event log (a long run keeps only its latest trials in memory: ``KEPT_TRIALS``)."""

    def __init__(self, path: Path | None) -> None:
        super().__init__(path)
        if self._f is not None:
            self._f.write(",".join(TRIAL_FIELDS) + "\n")

    def __call__(self, record: TrialRecord) -> None:  # type: ignore[override]
        self.count += 1
        if self._f is not None:
            buf = io.StringIO()
            csv.writer(buf, lineterminator="\n").writerow(_trial_row(record))
            self._f.write(buf.getvalue())


class Staging:
    """A run's output set, written into a hidden folder inside the output folder and put in
    place all at once by :meth:`commit` (the manifest last)."""

    def __init__(self, out: Path) -> None:
        self.out = out
        self.dir = Path(tempfile.mkdtemp(prefix=f".sbl-run-{os.getpid()}-", dir=out))
        self.names: list[str] = []  # what is staged, in the order written

    def path(self, name: str) -> Path:
        return self.dir / name

    def add(self, name: str, write: Writer) -> None:
        """Write ``name`` into the staging folder (``write`` is given the path); OSError if not."""
        p = self.path(name)
        try:
            write(p)
        except BaseException:
            try:
                p.unlink()
            except OSError:
                pass
            raise
        if name not in self.names:
            self.names.append(name)

    def commit(self, complete: bool = True) -> tuple[list[Path], list[str]]:
        """Put the staged files in place, then the manifest; the paths written and the failures.
        ``complete`` false: a file of the set could not be staged (the manifest says so)."""
        failed: list[str] = []
        written: list[Path] = []
        old = _manifest_names(self.out)
        try:
            (self.out / MANIFEST).unlink()  # from here the folder holds no whole set
        except FileNotFoundError:
            pass
        except OSError as e:
            failed.append(f"cannot remove {self.out / MANIFEST} ({e.strerror or e})")
        stale = set(old) | {p.name for p in self.out.glob("trial_*.png")}
        for name in sorted(stale - set(self.names)):  # the old set's files the new one lacks
            if name == MANIFEST or "/" in name or name.startswith("."):
                continue
            try:
                (self.out / name).unlink()
            except FileNotFoundError:
                pass
            except OSError as e:
                failed.append(f"cannot remove {self.out / name} ({e.strerror or e})")
        entries: dict[str, dict[str, Any]] = {}
        for name in self.names:
            src, dest = self.path(name), self.out / name
            try:
                entries[name] = _digest(src)
                _put(src, dest)
            except OSError as e:
                entries.pop(name, None)
                failed.append(f"cannot write {dest} ({e.strerror or e})")
                continue
            written.append(dest)
        manifest = json.dumps({"format": 1, "complete": complete and not failed,
                               "files": entries},
                              indent=1, sort_keys=True) + "\n"
        try:
            write_atomic(self.out / MANIFEST, manifest)
        except OSError as e:
            failed.append(f"cannot write {self.out / MANIFEST} ({e.strerror or e})")
        self.discard()
        return written, failed

    def discard(self) -> None:
        shutil.rmtree(self.dir, ignore_errors=True)


def _digest(p: Path) -> dict[str, Any]:
    h = hashlib.sha256()
    n = 0
    with open(p, "rb") as f:
        while chunk := f.read(1 << 20):
            h.update(chunk)
            n += len(chunk)
    return {"bytes": n, "sha256": h.hexdigest()}


def _put(src: Path, dest: Path) -> None:
    """Rename a staged file into place; a symlink is followed (its target replaced, the link
    kept), and a target on another file system is copied there atomically."""
    target = Path(os.path.realpath(dest)) if os.path.islink(dest) else dest
    if target.is_dir():
        raise IsADirectoryError(21, "Is a directory")
    try:
        mode = target.stat().st_mode & 0o777
    except FileNotFoundError:
        mode = 0o644
    os.chmod(src, mode)
    try:
        os.replace(src, target)
    except OSError as e:
        if e.errno != 18:  # EXDEV: a link out of the folder, onto another file system
            raise
        fd, tmp = tempfile.mkstemp(prefix=temporary_prefix(target.name), suffix=".tmp",
                                   dir=target.parent)
        os.close(fd)
        try:
            shutil.copyfile(src, tmp)
            os.chmod(tmp, mode)
            os.replace(tmp, target)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise


def _manifest_names(out: Path) -> list[str]:
    """The files the folder's manifest names (none when it has none, or an unreadable one)."""
    try:
        files = json.loads((out / MANIFEST).read_text(encoding="utf-8")).get("files", {})
    except (OSError, ValueError, AttributeError):
        return []
    return [n for n in files if isinstance(n, str)] if isinstance(files, dict) else []


def read_manifest(out: str | Path) -> dict[str, Any] | None:
    """The manifest of an output folder if the files agree with it (sizes and SHA-256), else
    None: the folder then holds no whole run."""
    out = Path(out)
    try:
        m = json.loads((out / MANIFEST).read_text(encoding="utf-8"))
        for name, e in m["files"].items():
            data = (out / name).read_bytes()
            if len(data) != e["bytes"] or hashlib.sha256(data).hexdigest() != e["sha256"]:
                return None
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None
    return m


TRIAL_FIELDS = ("trial", "start", "platform", "actions", "oracle", "reached")


#: a run keeps at least its latest this many trial records in memory (``agent.trials``, the
#: run's result and its ``actions.png``) and at most twice as many; trials.csv has every trial
#: and the summary counts every trial (issue 37: a run of any length keeps memory bounded)
KEPT_TRIALS = 10_000


def _trial_row(t: TrialRecord) -> list:
    return [t.trial, t.start, t.platform, t.actions, "" if t.oracle is None else t.oracle,
            "yes" if t.reached else "no"]


def trials_csv(trials: list[TrialRecord]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(TRIAL_FIELDS)
    for t in trials:
        w.writerow(_trial_row(t))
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
    outputs: Mapping[str, Callable[[RunResult], Writer | None]] | None = None,
) -> RunResult:
    """Run the agent and write what it learned. Ctrl-C stops the run and still saves.

    With ``out``, the files go there as one set (the module's docstring says how).
    ``outputs`` adds files to the set: a name and a function that, given the run's result
    when the run has ended, returns a :data:`Writer` of that file (or None for no file);
    a picture of the whole run, say::

        outputs={"actions.png": lambda res: (lambda p: plot(res.trials, p)) if res.trials else None}

    A file that cannot be written (the disk full, the folder changed during the run) does
    not keep the others from being written; :class:`OutputError` says which failed, after.
    """
    with stop_on_ctrl_c() as stop_asked:

        def step(rec: StepRecord) -> None:
            if progress:
                progress(rec)
            if stop_asked():
                raise KeyboardInterrupt  # here, between cycles, where nothing swallows it

        return _run(agent, world, steps, trials, out, save, log, step, on_trial, outputs or {})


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
    outputs: Mapping[str, Callable[[RunResult], Writer | None]],
) -> RunResult:
    failed: list[str] = []
    overhead = "overhead" in getattr(world, "render_modes", ())
    interrupted = False
    try:
        staging = Staging(out) if out is not None else None
        rows = TrialRows(out / "trials.csv") if out is not None else None
    except OSError as e:
        raise OutputError(f"{out}: cannot write there ({e.strerror or e})") from None

    def trial_done(rec: TrialRecord) -> None:
        agent.trials.append(rec)
        if rows is not None:
            rows(rec)
        if len(agent.trials) >= 2 * KEPT_TRIALS:
            agent.drop_trials(KEPT_TRIALS)
        if staging is not None and overhead:
            name = f"trial_{rec.trial:02d}.png"
            data = png_bytes(world.render("overhead"))
            try:
                staging.add(name, lambda p: write_bytes_atomic(p, data))
            except OSError as e:  # a picture that cannot be written does not stop the run
                failed.append(f"cannot write {staging.out / name} ({e.strerror or e})")
        if on_trial:
            on_trial(rec)

    try:
        if trials is not None:
            if agent.scene is None:
                agent.start()
            for i in range(trials):
                if i > 0:
                    agent.next_trial()
                trial_done(agent.run_trial(progress))
        else:
            assert steps is not None
            if agent.scene is None:
                agent.start()
            end = world.step + steps
            while steps and world.step < end:
                rec = agent.run_trial(progress, limit=end - world.step)
                trial_done(rec)
                if world.step >= end or not rec.reached:
                    break
                agent.next_trial()
    except KeyboardInterrupt:
        interrupted = True
    finally:  # what was learned is written, even when the run ends in an error
        result = RunResult(agent.trials, agent.summary(), [], interrupted)
        failed += _write_outputs(agent, staging, save, log, result, outputs, rows)
    if failed:  # every other file is written; the ones that failed left no temporary file
        raise OutputError("; ".join(failed) + "; the run's other files are written")
    return result


def _write_outputs(agent: Agent, staging: Staging | None, save: Path | None,
                   log: EventLog | None, result: RunResult,
                   outputs: Mapping[str, Callable[[RunResult], Writer | None]],
                   rows: TrialRows | None) -> list[str]:
    """Write the model (to ``save`` too), the event log, trials.csv and ``outputs``, each on
    its own: one that cannot be written does not keep the others from being written. Then
    the staged set is put in place, its manifest last (:meth:`Staging.commit`). The written
    paths go to ``result.files``; the failures are returned, said in words.

    To add a file to every run's set, add it here with ``staged(name, writer)``."""
    failed: list[str] = []
    text = agent.learner.dumps() if save is not None or staging is not None else ""
    if save is not None:
        try:
            write_atomic(save, text)
        except OSError as e:
            failed.append(f"cannot write {save} ({e.strerror or e})")
        else:
            result.files.append(save)
    if staging is None:
        if log is not None:
            log.close()
        return failed

    unstaged = len(failed)  # the failures so far are --save's, not the folder's

    def staged(name: str, write: Writer) -> None:
        try:
            staging.add(name, write)
        except OSError as e:
            failed.append(f"cannot write {staging.out / name} ({e.strerror or e})")

    staged("model.sbl", lambda p: write_atomic(p, text))
    if log is not None:
        if log.path is not None:
            staged(log.path.name, lambda p: log.close(to=p))
        else:
            log.close()
    assert rows is not None  # made with the staging folder
    staged("trials.csv", lambda p: rows.close(to=p))  # every trial, streamed as each ended
    for name, make in outputs.items():
        try:
            write = make(result)
        except OSError as e:
            failed.append(f"cannot write {staging.out / name} ({e.strerror or e})")
            continue
        if write is not None:
            staged(name, write)
    written, failed_commit = staging.commit(complete=len(failed) == unstaged)
    result.files.extend(written)
    return failed + failed_commit
