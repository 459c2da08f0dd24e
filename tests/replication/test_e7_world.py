"""benchmarks/e7_world.py (a row of E7 in one world, docs/experiments.md) runs E7's own tasks
and prints E7's measure of them; a user's mistake is a one-line error."""

import re
import statistics
import subprocess
import sys
from pathlib import Path

from engine.replication import e7

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "e7_world.py"


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), *args], check=False, capture_output=True, text=True, timeout=600)


def test_the_row_is_e7s_measure_of_e7s_own_run(tmp_path):
    out = run("grid maze, moved", "--seeds", "2", "--trials", "9", "--agents", "sbl",
              "--save", str(tmp_path / "runs.json"))
    assert out.returncode == 0, out.stderr
    row = e7.run_task({"seed": 2, "world": "grid maze, moved", "agent": "sbl", "trials": 9})
    want = statistics.mean(row["actions"][t - 1] for t in e7.AFTER_MOVE)
    got = re.search(r"^\s+sbl:\s+([\d.]+)", out.stdout, re.MULTILINE)
    assert got and float(got.group(1)) == round(want, 1)
    assert (tmp_path / "runs.json").read_text().count('"agent": "sbl"') == 1


def test_bad_arguments_are_one_line_errors():
    for args in (["no such world"], ["--agents", "sarsa"], ["--seeds", "3-1"], ["--trials", "4"],
                 ["--agent", '{"motio": true}'], ["--agent", "{"], ["--agent", '{"motion": 1}']):
        out = run(*args)
        assert out.returncode == 2 and "Traceback" not in out.stderr, args
        assert out.stderr.strip().splitlines()[-1].startswith("usage:") is False


def test_agent_settings_reach_the_sbl_agent(tmp_path):
    """``--agent JSON`` (AgentConfig fields) runs the SBL agent with them: the row is E7's
    task with those settings, and ``{"motion": true}`` is ``--motion``."""
    out = run("grid maze, moved", "--seeds", "2", "--trials", "9", "--agents", "sbl",
              "--agent", '{"motion": true, "home_sweep": true}', "--save", str(tmp_path / "runs.json"))
    assert out.returncode == 0, out.stderr
    task = {"seed": 2, "world": "grid maze, moved", "agent": "sbl", "trials": 9}
    row = e7.run_task({**task, "settings": {"motion": True, "home_sweep": True}})
    want = statistics.mean(row["actions"][t - 1] for t in e7.AFTER_MOVE)
    got = re.search(r"^\s+sbl:\s+([\d.]+)", out.stdout, re.MULTILINE)
    assert got and float(got.group(1)) == round(want, 1)
    assert e7.run_task({**task, "settings": {"motion": True}})["actions"] == \
        e7.run_task({**task, "motion": True})["actions"]
