"""``sbl check`` and ``sbl fmt`` (issue 2, item 9): exit codes, messages, atomic rewrites.

Most tests call ``engine.cli.main`` in-process; two run the installed ``sbl``
entry point to make sure the real command behaves the same.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from engine.cli import main
from sbl_lang import dumps, loads

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "examples" / "paper"

GOOD = "rule F1: (white, %, 0) -> forward -> (white, <).\n"
NOT_CANONICAL = "rule  F1 :(white,%,0)->forward->(white,<) .\nscene s: red( y=3,size=1 ).\n"
BAD = "rule F1: (white, %, 0) -> forward (white, <).\nrule F2: (red, <) -> forward -> (red, >).\n"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return code, out, err


def write(tmp_path: Path, name: str, content: str | bytes) -> Path:
    p = tmp_path / name
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content, encoding="utf-8")
    return p


# ---- sbl check


def test_check_accepts_good_files(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "check", str(PAPER / "rules.sbl"), str(PAPER / "scenes.sbl"))
    assert code == 0 and err == ""
    assert "rules.sbl: ok (27 statements)" in out


def test_check_reports_every_error_of_every_file(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    a = write(tmp_path, "a.sbl", BAD)
    b = write(tmp_path, "b.sbl", "scene s: red(size=1), red(size=2).\n")
    good = write(tmp_path, "good.sbl", GOOD)
    code, out, err = run(capsys, "check", str(a), str(good), str(b))
    assert code == 2
    assert f"{a}:1:35: error: expected '->'" in err
    assert f"{a}:2:10: error: a condition atom needs a value" in err
    assert f"{b}:1:23: error: object 'red' appears twice" in err
    assert f"{good}: ok" in out


@pytest.mark.parametrize(
    ("name", "content", "words"),
    [
        ("missing.sbl", None, "no such file"),
        ("a_directory", "dir", "is a directory"),
        ("binary.sbl", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "binary"),
        ("empty.sbl", "", "is empty"),
        ("blank.sbl", "  \n\n", "is empty"),
        ("bom_only.sbl", b"\xef\xbb\xbf", "is empty"),  # issue 37: passed 'sbl check'
        ("bom_blank.sbl", b"\xef\xbb\xbf \n", "is empty"),
        ("latin1.sbl", "scene caf\xe9: red.\n".encode("latin-1"), "not UTF-8"),
        ("/dev/zero", "device", "not a regular file"),
    ],
)
def test_unreadable_files_get_one_line_and_exit_2(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, name: str, content: object, words: str
) -> None:
    path = tmp_path / name  # an absolute name stays as it is
    if content == "dir":
        path.mkdir()
    elif content is not None and content != "device":
        write(tmp_path, name, content)  # type: ignore[arg-type]
    for command in ("check", "fmt"):
        code, out, err = run(capsys, command, str(path))
        assert code == 2 and out == ""
        lines = err.strip().split("\n")
        assert len(lines) == 1, err
        assert lines[0].startswith(f"{path}:") and words in lines[0]


def test_an_integer_beyond_floats_is_located_not_a_traceback(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """issue 37 D1: a probability of 401 digits raised OverflowError in check and fmt."""
    p = write(tmp_path, "huge.sbl", "transition a -> f -> b 1" + "0" * 400 + ".\n")
    for argv in (["check", str(p)], ["fmt", str(p)], ["fmt", "--check", str(p)]):
        code, out, err = run(capsys, *argv)
        assert code == 2 and out == ""
        assert err.startswith(f"{p}:1:24: error: the number 1000") and "too large" in err


def test_a_byte_order_mark_is_not_an_error(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    p = write(tmp_path, "bom.sbl", b"\xef\xbb\xbf" + GOOD.encode())
    assert run(capsys, "check", str(p))[0] == 0
    assert run(capsys, "fmt", "--check", str(p))[0] == 0  # the mark is encoding, not text


def test_check_without_files_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["check"])
    assert info.value.code == 2
    assert "the following arguments are required: FILE" in capsys.readouterr().err


# ---- sbl fmt


def test_fmt_prints_canonical_text(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    p = write(tmp_path, "r.sbl", NOT_CANONICAL)
    code, out, err = run(capsys, "fmt", str(p))
    assert code == 0 and err == ""
    assert out == "rule F1: (white, %, 0) -> forward -> (white, <).\nscene s: red(size=1, y=3).\n"
    assert p.read_text() == NOT_CANONICAL


def test_fmt_check_exits_1_for_a_file_that_is_not_canonical(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    ugly = write(tmp_path, "ugly.sbl", NOT_CANONICAL)
    fine = write(tmp_path, "fine.sbl", GOOD)
    assert run(capsys, "fmt", "--check", str(fine)) == (0, "", "")
    code, out, err = run(capsys, "fmt", "--check", str(fine), str(ugly))
    assert code == 1 and out == ""
    assert f"{ugly}: not canonical" in err and str(fine) not in err


def test_fmt_check_exits_2_when_a_file_has_an_error(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code, _, err = run(
        capsys,
        "fmt",
        "--check",
        str(write(tmp_path, "u.sbl", NOT_CANONICAL)),
        str(write(tmp_path, "b.sbl", BAD)),
    )
    assert code == 2 and "b.sbl:1:35: error:" in err


def test_fmt_write_rewrites_atomically(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    p = write(tmp_path, "r.sbl", NOT_CANONICAL)
    p.chmod(0o640)
    code, out, err = run(capsys, "fmt", "--write", str(p))
    assert (code, out, err) == (0, f"{p}: rewritten\n", "")
    assert p.read_text() == dumps(loads(NOT_CANONICAL))
    assert loads(p.read_text()) == loads(NOT_CANONICAL)
    assert sorted(os.listdir(tmp_path)) == ["r.sbl"]  # no temporary file left behind
    assert p.stat().st_mode & 0o777 == 0o640
    assert run(capsys, "fmt", "--check", str(p))[0] == 0


def test_fmt_write_leaves_a_file_with_an_error_untouched(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    bad = write(tmp_path, "bad.sbl", BAD)
    ugly = write(tmp_path, "ugly.sbl", NOT_CANONICAL)
    code, out, err = run(capsys, "fmt", "--write", str(bad), str(ugly))
    assert code == 2 and f"{bad}:1:35: error:" in err and out == f"{ugly}: rewritten\n"
    assert bad.read_text() == BAD
    assert ugly.read_text() == dumps(loads(NOT_CANONICAL))  # the good one is still rewritten
    assert sorted(os.listdir(tmp_path)) == ["bad.sbl", "ugly.sbl"]


def test_fmt_write_keeps_comments_in_their_places(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    commented = ("% the paper's F1\nrule F1: (white,%,0) -> forward\n  # split later\n"
                 "  -> (white,<).  # created\n\n\n% the end\n")
    p = write(tmp_path, "c.sbl", commented)
    code, out, err = run(capsys, "fmt", "--write", str(p))
    assert (code, out, err) == (0, f"{p}: rewritten\n", "")
    # own-line comments stay, a comment inside a statement goes before it, a trailing one
    # stays on its statement's line, blank lines become one
    assert p.read_text() == ("% the paper's F1\n# split later\n"
                             "rule F1: (white, %, 0) -> forward -> (white, <).  # created\n"
                             "\n% the end\n")
    assert run(capsys, "fmt", "--check", str(p))[0] == 0  # a fixed point
    code, _, _ = run(capsys, "fmt", "--write", "--drop-comments", str(p))
    assert code == 0 and p.read_text() == GOOD
    # a '#' inside a string is not a comment, nor is the '%' operator
    s = write(tmp_path, "s.sbl", 'world:  title "maze #1".\n')
    assert run(capsys, "fmt", "--write", str(s))[0] == 0
    assert s.read_text() == 'world: title "maze #1".\n'


def test_fmt_write_failure_leaves_the_file_and_no_temporary(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    p = write(tmp_path, "r.sbl", NOT_CANONICAL)

    def refuse(src: str, dst: str) -> None:
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(os, "replace", refuse)
    code, _, err = run(capsys, "fmt", "--write", str(p))
    assert code == 2 and "cannot be rewritten (Permission denied)" in err
    assert p.read_text() == NOT_CANONICAL
    assert sorted(os.listdir(tmp_path)) == ["r.sbl"]


def test_fmt_of_every_paper_file_is_a_fixed_point(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    for src in sorted(PAPER.glob("*.sbl")):
        p = tmp_path / src.name
        shutil.copy(src, p)
        assert run(capsys, "fmt", "--write", str(p))[0] == 0
        assert run(capsys, "fmt", "--check", str(p))[0] == 0
        assert loads(p.read_text()) == loads(src.read_text())
        comment_lines = [ln.strip() for ln in src.read_text().splitlines()
                         if ln.strip().startswith(("%", "#"))]
        kept = [ln.strip() for ln in p.read_text().splitlines()]
        assert all(c in kept for c in comment_lines)  # every comment line is kept
        assert run(capsys, "fmt", "--write", "--drop-comments", str(p))[0] == 0
        assert run(capsys, "fmt", "--check", "--drop-comments", str(p))[0] == 0
        assert p.read_text() == dumps(loads(src.read_text()))


# ---- help


@pytest.mark.parametrize("argv", [["--help"], ["check", "--help"], ["fmt", "--help"]])
def test_help(capsys: pytest.CaptureFixture[str], argv: list[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: sbl")
    if argv[0] == "--help":
        assert "check" in out and "fmt" in out
    else:
        assert "FILE" in out


# ---- the real entry point


def _sbl() -> list[str]:
    exe = shutil.which("sbl", path=str(Path(sys.executable).parent))
    return [exe] if exe else [sys.executable, "-m", "engine"]


def test_the_installed_command_checks_files(tmp_path: Path) -> None:
    bad = write(tmp_path, "bad.sbl", BAD)
    r = subprocess.run(
        [*_sbl(), "check", str(bad), str(PAPER / "rules.sbl")],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert f"{bad}:1:35: error: expected '->' and a prediction after the action" in r.stderr
    assert f"{bad}:2:10: error:" in r.stderr
    assert "rules.sbl: ok" in r.stdout


def test_the_installed_command_formats_and_helps(tmp_path: Path) -> None:
    p = write(tmp_path, "r.sbl", NOT_CANONICAL)
    r = subprocess.run(
        [*_sbl(), "fmt", str(p)], capture_output=True, text=True, timeout=60, check=False
    )
    assert (r.returncode, r.stdout) == (0, dumps(loads(NOT_CANONICAL)))
    r = subprocess.run([*_sbl(), "--help"], capture_output=True, text=True, timeout=60, check=False)
    assert r.returncode == 0 and "usage: sbl" in r.stdout
