"""``sbl repl`` fed a script on standard input: plain text, no prompts, exit status (item 3)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

from .helpers import WALKTHROUGH, WALKTHROUGH_WORLD

SBL = [sys.executable, "-m", "engine"]


def repl(args: list[str], script: str | bytes) -> subprocess.CompletedProcess:
    env = dict(os.environ, SBL_HISTORY="", NO_COLOR="1")
    data = script.encode() if isinstance(script, str) else script
    return subprocess.run(SBL + ["repl", *args], check=False, input=data, capture_output=True, timeout=60,
                          env=env)


def test_a_good_script_exits_0_with_plain_output(model_file: Path, tmp_path: Path) -> None:
    saved = tmp_path / "out.sbl"
    res = repl([str(model_file)], f":rules action=right\nrule R9: (red, %, 0) -> right -> "
               f"(red, y<).\n:rules action=right\n:save {saved}\n:quit\n:rules\n")
    out = res.stdout.decode()
    assert res.returncode == 0, res.stderr
    assert res.stderr == b""
    assert out.splitlines() == [
        "name  status  fired  failed  rule",
        "R1    active      0       0  (white, %, 0) -> right -> (white, x>)",
        "R2    active      0       0  (red, %, 0) -> right -> (red, x<)",
        "2 rules: 2 active",
        "added     rule R9 (active)",
        "name  status  fired  failed  rule",
        "R1    active      0       0  (white, %, 0) -> right -> (white, x>)",
        "R2    active      0       0  (red, %, 0) -> right -> (red, x<)",
        "R9    active      0       0  (red, %, 0) -> right -> (red, y<)",
        "3 rules: 3 active",
        f"saved {saved}: step 11, 79 rules (59 active, 13 trace, 7 abstract)",
    ]  # nothing after :quit, no prompt, no escape sequences
    assert "R9" in saved.read_text()


def test_a_failing_line_makes_the_exit_status_1_and_the_rest_still_runs(model_file: Path) -> None:
    res = repl([str(model_file)], ":show F9\nrule B1: (red, %, 0) -> backward (red, <).\n"
               ":rules action=right\n")
    assert res.returncode == 1
    err = res.stderr.decode().splitlines()
    assert err[0] == "<repl>:1:7: error: unknown rule 'F9'"
    assert err[1].startswith("<repl>:2:34: error: expected '->'")
    assert err[3].strip() == "^"
    assert "R2    active" in res.stdout.decode()
    assert b"Traceback" not in res.stderr


def test_multi_line_statement_and_unfinished_end(tmp_path: Path) -> None:
    res = repl([], "rule F1: (white, %, 0)\n  -> forward\n  -> (white, <).\n:rules\nrule F2: (red")
    assert res.returncode == 1
    out = res.stdout.decode()
    assert "added     rule F1 (active)" in out and "F1    active" in out
    assert res.stderr.decode().startswith("<repl>:5:")


def test_start_from_a_file_of_statements_and_a_world(tmp_path: Path) -> None:
    res = repl([str(WALKTHROUGH), "--world", str(WALKTHROUGH_WORLD), "--seed", "3"],
               ":rules action=left\n:step right\n")
    assert res.returncode == 0, res.stderr
    out = res.stdout.decode()
    lines = out.splitlines()
    assert lines[1].split()[:2] == ["L2", "active"]  # the walkthrough was replayed, quietly
    assert "step 1 (trial 1, model step 12): right (given); world now s3b" in lines


def test_bad_model_or_world_exits_2_with_a_located_message(tmp_path: Path) -> None:
    bad = tmp_path / "bad.sbl"
    bad.write_text("rule F1: (white, %, 0) -> forward (white, <).\n")
    res = repl([str(bad)], ":rules\n")
    assert res.returncode == 2
    assert res.stderr.decode().startswith(f"{bad}:1:35: error:")
    res = repl(["--world", str(tmp_path / "none.sbl")], ":rules\n")
    assert res.returncode == 2
    assert res.stderr.decode() == f"{tmp_path / 'none.sbl'}:1:1: error: no such file\n"


def test_bytes_that_are_not_utf8_are_one_error(model_file: Path) -> None:
    res = repl([str(model_file)], b":rules action=right\n\xff\xfe\n:rules action=left\n")
    assert res.returncode == 1
    assert res.stderr.decode().startswith("<repl>:2:1: error: this line is not UTF-8 text")
    assert len(re.findall(r"^name +status", res.stdout.decode(), re.MULTILINE)) == 2


def test_help_of_the_commands() -> None:
    for cmd in ("repl", "explain"):
        res = subprocess.run(SBL + [cmd, "--help"], check=False, capture_output=True, text=True, timeout=60)
        assert res.returncode == 0
        assert "example" in res.stdout and f"usage: sbl {cmd}" in res.stdout
