"""The interactive terminal: completion, multi-line entry, history (issue 6, items 1 and 3).

One test drives ``sbl repl`` in a pseudo-terminal with pexpect, as a person
would: type a partial command and Tab, see it completed, run it, type a
statement over two lines, quit, and find the history file written. The
completer itself is tested in-process.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pexpect
import pytest
from prompt_toolkit.completion import CompleteEvent
from prompt_toolkit.document import Document

from engine import Learner
from engine.repl import Session
from engine.repl.completion import SblCompleter
from engine.repl.terminal import history_path

from .helpers import WALKTHROUGH_WORLD


def test_typing_completion_and_history_in_a_pseudo_terminal(model_file: Path,
                                                            tmp_path: Path) -> None:
    history = tmp_path / "state" / "history"
    env = dict(os.environ, TERM="xterm", SBL_HISTORY=str(history), PROMPT_TOOLKIT_NO_CPR="1",
               COLUMNS="120", LINES="40")
    env.pop("NO_COLOR", None)
    child = pexpect.spawn(sys.executable, ["-m", "engine", "repl", str(model_file)], env=env,
                          dimensions=(40, 120), encoding="utf-8", timeout=30)
    try:
        child.expect("sbl repl - ")  # the banner, only at a terminal
        child.expect("sbl> ")
        child.send(":expl")
        child.send("\t")  # the one command that starts so is completed in place
        child.expect("ain")
        child.send(" F1.1.")
        child.send("\t")  # several rules start so: a menu lists them
        child.expect(r"F1\.1\.X")
        child.send("1\r")
        child.expect("How it came to be")
        child.expect("Descendants")
        child.expect("sbl> ")
        child.send("rule Q1: (white, %, 0)\r")  # no '.' yet: Enter opens a continuation line
        child.expect(r"\.\.\.>")
        child.send("-> left -> (white, x>).\r")
        child.expect(r"added\s+rule Q1 \(active\)")
        child.expect("sbl> ")
        child.send(":rules action=le\t")
        child.expect("ft")
        child.send("\r")
        child.expect(r"Q1\s+active")
        child.expect("sbl> ")
        child.send(":quit\r")  # rule Q1 is not saved: said once, then :quit again leaves
        child.expect("is not saved: ':save FILE' keeps it")
        child.expect("sbl> ")
        child.send(":quit\r")
        child.expect(pexpect.EOF)
    finally:
        child.close(force=True)
    assert child.exitstatus == 0
    entries = [ln[1:] for ln in history.read_text().splitlines() if ln.startswith("+")]
    assert entries == [":explain F1.1.1", "rule Q1: (white, %, 0)", "-> left -> (white, x>).",
                       ":rules action=left", ":quit"]  # the same line twice is kept once


def test_ctrl_d_with_unsaved_learning_says_so_and_saving_silences_it(tmp_path: Path) -> None:
    env = dict(os.environ, TERM="xterm", SBL_HISTORY="", PROMPT_TOOLKIT_NO_CPR="1",
               COLUMNS="120", LINES="40")
    child = pexpect.spawn(sys.executable, ["-m", "engine", "repl", "--world", str(WALKTHROUGH_WORLD)],
                          env=env, dimensions=(40, 120), encoding="utf-8", timeout=30,
                          cwd=str(tmp_path))
    try:
        child.expect("sbl> ")
        child.send(":step forward\r")
        child.expect("created   F1")
        child.expect("sbl> ")
        child.sendcontrol("d")  # learned and not saved: said, and the REPL stays
        child.expect("is not saved: ':save FILE' keeps it")
        child.expect("sbl> ")
        child.send(":save m.sbl\r")
        child.expect("saved m.sbl")
        child.expect("sbl> ")
        child.sendcontrol("d")  # saved: leaves at once
        child.expect(pexpect.EOF)
        assert "is not saved" not in child.before
    finally:
        child.close(force=True)
    assert child.exitstatus == 0
    assert (tmp_path / "m.sbl").read_text().startswith("model:")


def test_a_long_rule_table_goes_through_the_pager(walkthrough: Learner,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    import io
    import os as _os
    import shutil

    monkeypatch.setattr(shutil, "get_terminal_size", lambda fallback=None: _os.terminal_size((100, 12)))
    out = io.StringIO()
    paged: list[str] = []
    session = Session(walkthrough, out=out, err=out, interactive=True)
    session.pager = paged.append
    session.feed(":rules")
    assert len(paged) == 1 and paged[0].startswith("name ") and "F1.1.1" in paged[0]
    assert out.getvalue() == ""
    session.feed(":rules action=left status=rejected")  # a short table is printed as is
    assert len(paged) == 1 and out.getvalue()
    plain = Session(walkthrough, out=io.StringIO(), interactive=False)  # piped: no pager
    plain.feed(":rules")
    assert plain.out.getvalue().startswith("name ")


def _complete(session: Session, text: str) -> list[str]:
    comp = SblCompleter(session)
    doc = Document(text, len(text))
    return [c.text for c in comp.get_completions(doc, CompleteEvent(completion_requested=True))]


def test_completion_of_commands_rules_actions_features(walkthrough: Learner,
                                                       tmp_path: Path) -> None:
    s = Session(walkthrough)
    assert _complete(s, ":ex") == ["explain"]
    assert set(_complete(s, ":r")) == {"rules", "relevance", "run"}
    rules = _complete(s, ":show F1.1.")
    assert rules[:3] == ["F1.1.1", "F1.1.2", "F1.1.X"] and "F1.1.2.r6" in rules
    assert all(r.startswith("F1.1.") for r in rules)
    assert "L1.1.2" in _complete(s, ":explain L1")  # purged rules too: the lineage knows them
    assert _complete(s, ":rules ") == ["action=", "feature=", "status="]
    assert _complete(s, ":rules action=r") == ["right"]
    assert _complete(s, ":rules action=left feature=white.s") == ["white.size"]
    assert _complete(s, ":rules status=re") == ["rejected"]
    assert _complete(s, ":predict s5") == ["s5a", "s5b", "s5c"]
    assert _complete(s, ":predict s5b fo") == ["forward"]
    assert _complete(s, ":graph F1.1.1 --") == ["--out"]
    assert _complete(s, ":help ex") == ["explain"]
    (tmp_path / "model_one.sbl").write_text("x")
    assert _complete(s, f":load {tmp_path}/model_o") == ["ne.sbl"]
    # statements: keywords at the start, actions after '->', objects after '('
    assert _complete(s, "sc") == ["scene"]
    assert _complete(s, "rule Z: (white, %, 0) -> le") == ["left"]
    assert _complete(s, "rule Z: (wh") == ["white"]
    assert _complete(s, "advice ne") == ["never"]
    assert _complete(s, "rule Z: (white, %, 0)\n  -> ri") == ["right"]


def test_completion_of_world_actions_and_events() -> None:
    from engine.repl.world_commands import load_world

    s = Session(world=load_world(str(WALKTHROUGH_WORLD)))
    assert _complete(s, ":step b") == ["backward"]
    assert _complete(s, ":fault fl") == ["flip camera"]
    assert "move robot to " in _complete(s, ":fault mo")


@pytest.mark.parametrize("env, expected", [
    ({"SBL_HISTORY": "/x/h", "XDG_STATE_HOME": "/s"}, Path("/x/h")),
    ({"XDG_STATE_HOME": "/s"}, Path("/s/sbl/history")),
    ({"HOME": "/home/u"}, Path("/home/u/.local/state/sbl/history")),
    ({"SBL_HISTORY": ""}, None),
])
def test_history_path(monkeypatch: pytest.MonkeyPatch, env: dict, expected: Path | None) -> None:
    for k in ("SBL_HISTORY", "XDG_STATE_HOME"):
        monkeypatch.delenv(k, raising=False)
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    assert history_path() == expected
