"""Reading and writing the files users give us, with one-line messages for the unreadable.

Writes are atomic: a temporary file beside the target, then a rename, so a
failure never leaves half a file behind.
"""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path

from .errors import Diagnostic, SblInputError


def _fail(path: str | Path, message: str) -> SblInputError:
    return SblInputError(Diagnostic(message, str(path), 1, 1))


def read_source(path: str | Path) -> str:
    """The text of a language file, or :class:`SblInputError` saying why not."""
    p = Path(path)
    if not p.exists():
        raise _fail(path, "no such file")
    if p.is_dir():
        raise _fail(path, "is a directory, not a file")
    if not p.is_file():  # a FIFO or a device (/dev/zero) could block or never end
        raise _fail(path, "is not a regular file")
    try:
        data = p.read_bytes()
    except PermissionError:
        raise _fail(path, "permission denied") from None
    except OSError as e:
        raise _fail(path, f"cannot be read ({e.strerror or e})") from None
    if b"\x00" in data:
        raise _fail(path, "is a binary file, not text in the sbl language")
    try:
        text = data.decode("utf-8-sig")  # a byte-order mark, as some editors write, is dropped
    except UnicodeDecodeError as e:
        raise _fail(path, f"is not UTF-8 text (byte {e.start} cannot be decoded)") from None
    if not text.strip():  # nothing but blanks, after the mark if there is one
        raise _fail(path, "is empty")
    return text


#: a temporary file of ours: ``.{name}.sbl-{pid}-{random}.tmp`` (the pid of the writer)
TEMPORARY = re.compile(r"\.(?P<name>.+)\.sbl-(?P<pid>\d+)-[A-Za-z0-9_]+\.tmp")


def temporary_prefix(name: str) -> str:
    """The prefix of a temporary file for ``name`` written by this process."""
    return f".{name}.sbl-{os.getpid()}-"


def alive(pid: int) -> bool:
    """Is a process of that id running (so that what it is writing is not stale)?"""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return pid > 0  # someone else's process, or no process at all
    return True


def remove_stale_temporaries(directory: str | Path, name: str | None = None) -> list[Path]:
    """Remove the temporary files of ours in ``directory`` (of ``name`` only, if given) that a
    killed writer left behind: those whose writer runs no more. Returns what was removed."""
    gone: list[Path] = []
    try:
        entries = list(os.scandir(directory))
    except OSError:
        return gone
    for e in entries:
        m = TEMPORARY.fullmatch(e.name)
        if m is None or (name is not None and m["name"] != name) or alive(int(m["pid"])):
            continue
        try:
            if e.is_file(follow_symlinks=False):
                os.unlink(e.path)
                gone.append(Path(e.path))
        except OSError:
            pass
    return gone


def write_atomic(path: str | Path, text: str) -> None:
    """Write text to path (UTF-8, newlines as given) through a temporary file and a rename."""
    _write(path, text.encode("utf-8"))


def write_bytes_atomic(path: str | Path, data: bytes) -> None:
    """Binary twin of :func:`write_atomic` (PNG renders, plots)."""
    _write(path, data)


def _write(path: str | Path, data: bytes) -> None:
    """The temporary file goes beside the file finally written: a symlink is followed (its
    target is replaced, the link stays), and a new file gets mode 0644, an old one keeps its own.
    A writer killed before the rename leaves its temporary file, named by :data:`TEMPORARY`;
    :func:`remove_stale_temporaries` removes it, as the next write of the same file does."""
    p = Path(os.path.realpath(path)) if os.path.islink(path) else Path(path)
    directory = p.parent if str(p.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=temporary_prefix(p.name), suffix=".tmp", dir=directory)
    remove_stale_temporaries(directory, p.name)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        try:
            mode = p.stat().st_mode & 0o777
        except FileNotFoundError:
            mode = 0o644
        os.chmod(tmp, mode)
        os.replace(tmp, p)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
