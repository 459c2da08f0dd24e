"""sbl_lang.files: what users' files are read as, and atomic writes (a temporary file, a rename)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from sbl_lang.errors import SblInputError
from sbl_lang.files import read_source, write_atomic, write_bytes_atomic


@pytest.mark.parametrize("write", [write_atomic, write_bytes_atomic], ids=["text", "bytes"])
def test_a_write_through_a_symlink_replaces_the_target_and_keeps_the_link(
    tmp_path: Path, write
) -> None:
    """issue 37: the rename replaced the symlink itself with a regular file."""
    real_dir = tmp_path / "real"
    real_dir.mkdir()
    target = real_dir / "model.sbl"
    target.write_text("old\n")
    target.chmod(0o600)
    link = tmp_path / "link.sbl"
    link.symlink_to(target)
    write(link, "new\n" if write is write_atomic else b"new\n")
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_text() == "new\n" and (target.stat().st_mode & 0o777) == 0o600
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.sbl", "real"]
    assert [p.name for p in real_dir.iterdir()] == ["model.sbl"]  # no temporary file left


def test_a_dangling_symlink_gets_its_target_written(tmp_path: Path) -> None:
    link = tmp_path / "link.sbl"
    link.symlink_to(tmp_path / "new.sbl")
    write_atomic(link, "x\n")
    assert link.is_symlink() and (tmp_path / "new.sbl").read_text() == "x\n"
    assert ((tmp_path / "new.sbl").stat().st_mode & 0o777) == 0o644


def test_a_relative_symlink_is_followed_from_its_own_folder(tmp_path: Path) -> None:
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "t.sbl").write_text("old\n")
    link = tmp_path / "l.sbl"
    link.symlink_to(Path("d") / "t.sbl")
    cwd = os.getcwd()
    os.chdir(tmp_path / "d")  # the link's target is relative to the link, not to here
    try:
        write_atomic(link, "new\n")
    finally:
        os.chdir(cwd)
    assert (tmp_path / "d" / "t.sbl").read_text() == "new\n" and link.is_symlink()


@pytest.mark.parametrize(
    "data", [b"\xef\xbb\xbf", b"\xef\xbb\xbf  \n\t\n"], ids=["mark", "mark and blanks"]
)
def test_a_file_of_only_a_byte_order_mark_is_empty(tmp_path: Path, data: bytes) -> None:
    """issue 37: a lone byte-order mark passed 'sbl check', while an empty file is an error."""
    p = tmp_path / "bom.sbl"
    p.write_bytes(data)
    with pytest.raises(SblInputError, match="is empty"):
        read_source(p)
