"""docs/tutorial.md runs as written (issue 36, item 2).

Every fenced block is taken in order, in one temporary folder: ```sbl NAME``` blocks are
written to the file NAME; in ```console``` blocks every ``$ COMMAND`` is run (``sbl ...``
in-process through ``engine.cli.main``, anything else with bash; ``cd DIR`` moves the
folder), it must succeed, and the lines shown after it must appear in its output in that
order (``...`` marks lines left out). For ``$ sbl repl ...`` the ``sbl> `` lines are its
input, read as a script, and the other lines what it printed.
"""

from __future__ import annotations

import io
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from engine.cli import main

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "tutorial.md"
BLOCKS = re.findall(r"^```([^\n]*)\n(.*?)^```", DOC.read_text(encoding="utf-8"),
                    re.MULTILINE | re.DOTALL)


def _commands(body: str) -> list[tuple[str, list[str], list[str]]]:
    """(command, input lines, expected output lines) of a console block."""
    out: list[tuple[str, list[str], list[str]]] = []
    for line in body.rstrip("\n").split("\n"):
        if line.startswith("$ "):
            out.append((line[2:], [], []))
        elif line.startswith("sbl> "):
            out[-1][1].append(line[5:])
        elif line.strip() != "...":
            out[-1][2].append(line.rstrip())
    return out


def _subsequence(expected: list[str], actual: list[str]) -> str | None:
    """None when every expected line is in ``actual`` in order, else the first one missing."""
    it = iter(actual)
    for line in expected:
        if not any(a == line for a in it):
            return line
    return None


def _sbl(argv: list[str], stdin: str, capsys: pytest.CaptureFixture[str],
         monkeypatch: pytest.MonkeyPatch) -> tuple[int, list[str]]:
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(stdin.encode("utf-8"))))
    try:
        code = main(argv)
    except SystemExit as e:  # argparse's own exits
        code = int(e.code or 0)
    out, err = capsys.readouterr()
    return code, out.splitlines() + err.splitlines()


def test_the_tutorial_runs_as_written(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                      monkeypatch: pytest.MonkeyPatch) -> None:
    here = tmp_path
    monkeypatch.chdir(here)
    ran = files = 0
    for info, body in BLOCKS:
        words = info.split()
        if words[:1] == ["sbl"] and len(words) == 2:
            (here / words[1]).write_text(body, encoding="utf-8")
            files += 1
            continue
        if words != ["console"]:
            continue
        for command, stdin, expected in _commands(body):
            ran += 1
            for part in (p.strip() for p in command.split("&&")):
                if part.startswith("cd "):
                    here = here / part[3:].strip()
                    monkeypatch.chdir(here)
                    continue
                argv = shlex.split(part)
                if argv[0] == "sbl":
                    code, lines = _sbl(argv[1:], "\n".join(stdin) + "\n" if stdin else "",
                                       capsys, monkeypatch)
                else:
                    res = subprocess.run(["bash", "-c", part], cwd=here, capture_output=True,
                                         text=True, check=False)
                    code, lines = res.returncode, (res.stdout + res.stderr).splitlines()
                assert code == 0, f"$ {command}\n" + "\n".join(lines)
            missing = _subsequence(expected, lines)
            assert missing is None, (f"$ {command}: the tutorial shows\n  {missing}\nbut sbl "
                                     "printed\n" + "\n".join(lines))
    assert files >= 5 and ran >= 10  # the page has not lost its examples
