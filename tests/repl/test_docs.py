"""docs/repl.md: every ``repl`` block is a transcript that the REPL reproduces line for line.

A block starts with ``$ sbl repl [m.sbl] [--world FILE]`` (``m.sbl`` is the walkthrough's
saved model), then ``sbl> `` / ``...> `` input lines, each followed by what the REPL printed
(results and errors in one stream, as a terminal shows them).
"""

from __future__ import annotations

import io
import re
from pathlib import Path

import pytest

from engine import Learner
from engine.repl import Session
from engine.repl.session import new_learner
from engine.repl.world_commands import load_world

from .helpers import ROOT

DOC = ROOT / "docs" / "repl.md"
BLOCKS = re.findall(r"^```repl\n(.*?)^```", DOC.read_text(encoding="utf-8"), re.MULTILINE | re.DOTALL)


def test_the_page_has_transcripts_of_the_commands() -> None:
    assert len(BLOCKS) >= 10
    typed = " ".join(ln for b in BLOCKS for ln in b.splitlines() if ln.startswith("sbl> :"))
    for cmd in ("explain", "rules", "show", "why", "predict", "relevance", "goals", "plan",
                "graph", "save", "step", "fault", "run", "help"):
        assert f":{cmd}" in typed, cmd


@pytest.mark.parametrize("k", range(len(BLOCKS)))
def test_every_transcript_replays(k: int, walkthrough_text: str, tmp_path: Path,
                                  monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # ':save m2.sbl' writes here
    lines = BLOCKS[k].rstrip("\n").split("\n")
    header = lines[0].split()
    assert header[:3] == ["$", "sbl", "repl"]
    args = header[3:]
    world = load_world(str(ROOT / args[args.index("--world") + 1])) if "--world" in args else None
    # the learner `sbl repl` starts with: the saved model, else the one `sbl run` uses there
    learner = Learner.loads(walkthrough_text) if "m.sbl" in args else new_learner(world)
    out = io.StringIO()
    session = Session(learner, world, out=out, err=out, width=100)
    got = [lines[0]]
    for line in lines[1:]:
        if line.startswith(("sbl> ", "...> ")):
            got.append(session.prompt + line[5:])
            session.feed(line[5:])
            text = out.getvalue()
            out.seek(0)
            out.truncate()
            got.extend(text.rstrip("\n").split("\n") if text else [])
    assert got == lines


def test_the_python_example_runs(walkthrough_text: str, tmp_path: Path,
                                 monkeypatch: pytest.MonkeyPatch,
                                 capsys: pytest.CaptureFixture[str]) -> None:
    (code,) = re.findall(r"^```python\n(.*?)^```", DOC.read_text(encoding="utf-8"), re.MULTILINE | re.DOTALL)
    (tmp_path / "m.sbl").write_text(walkthrough_text)
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "docs/repl.md", "exec"), {})  # noqa: S102 - the docs' own example
    printed = capsys.readouterr().out
    assert "R1    active" in printed and "R1 was created at step 4" in printed
    assert printed.rstrip().endswith(" 0")  # no failures


@pytest.mark.parametrize("name", ["engine.repl", "engine.repl.words"])
def test_doctests(name: str) -> None:
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(name))
    assert result.attempted > 0 and result.failed == 0
