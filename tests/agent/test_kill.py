"""An output folder survives a ``kill -9`` of the run writing it (issue 37, item 5).

Before: 23 temporary files were left in 14 of 20 killed output folders, and one folder
mixed a new model with an old trials.csv. Now a run writes its set into a staging folder
and puts it in place with ``manifest.json`` last: whenever the process dies, the folder
either has no manifest or one that agrees with every file it names, and the next run
there removes what the killed one left.
"""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from engine import Learner
from engine.experiments import MANIFEST, read_manifest

ROOT = Path(__file__).resolve().parents[2]
WORLD = str(ROOT / "examples" / "worlds" / "walkthrough.sbl")  # a fast scripted world


def _sbl(*args: str) -> subprocess.Popen:
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen([sys.executable, "-m", "engine", "run", WORLD, *args, "-q"], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


def _leftovers(out: Path) -> list[str]:
    return sorted(p.name for p in out.iterdir() if p.name.startswith("."))


def _whole_or_marked(out: Path) -> None:
    """No manifest (the folder holds no whole run), or one the files agree with."""
    if (out / MANIFEST).exists():
        m = read_manifest(out)
        assert m is not None, "the manifest disagrees with the files"
        assert {"model.sbl", "events.jsonl", "trials.csv"} <= set(m["files"])
        Learner.load(out / "model.sbl")


def _kill_during(out: Path, steps: int, delay: float) -> None:
    p = _sbl("--steps", str(steps), "--seed", "1", "--out", str(out))
    deadline = time.monotonic() + 120  # the staging folder appears once the run has begun
    while p.poll() is None and time.monotonic() < deadline and not any(
            n.startswith(".sbl-run-") for n in _leftovers(out)):
        time.sleep(0.02)
    time.sleep(delay)
    p.send_signal(signal.SIGKILL)
    p.communicate(timeout=60)


def _check_kills(tmp_path: Path, delays: list[float], steps: int) -> None:
    out = tmp_path / "D"
    p = _sbl("--steps", "40", "--seed", "3", "--out", str(out))  # an old, whole set first
    assert p.wait(timeout=120) == 0, p.communicate()[1]
    old = read_manifest(out)
    assert old is not None and old["complete"]
    for delay in delays:
        _kill_during(out, steps, delay)
        _whole_or_marked(out)
    p = _sbl("--steps", "30", "--seed", "2", "--out", str(out))  # the next run cleans up
    _, err = p.communicate(timeout=120)
    assert p.returncode == 0, err
    assert _leftovers(out) == [], "what the killed runs left is removed"
    m = read_manifest(out)
    assert m is not None and m["complete"]
    # with the actions-per-trial plot of a world with a goal (issue 36)
    assert sorted(m["files"]) == ["actions.png", "events.jsonl", "model.sbl", "trials.csv"]
    assert Learner.load(out / "model.sbl").step == 30  # the new set, not a mix with an old one
    events = (out / "events.jsonl").read_text().splitlines()
    assert all(json.loads(e)["step"] <= 30 for e in events)


def test_a_run_killed_mid_run_leaves_no_mixed_set_and_the_next_run_cleans_up(tmp_path):
    _check_kills(tmp_path, [0.5], steps=1_000_000)


@pytest.mark.slow
def test_runs_killed_at_random_times_leave_no_mixed_set(tmp_path):
    """Kills spread over a short run's life: while running, while writing, after."""
    rng = random.Random(37)
    _check_kills(tmp_path, [rng.uniform(0.0, 3.0) for _ in range(8)], steps=400)


def test_a_staged_file_follows_a_symlink(tmp_path):
    """Putting the set in place follows a link in the folder: its target is replaced."""
    out = tmp_path / "D"
    out.mkdir()
    target = tmp_path / "elsewhere.sbl"
    target.write_text("old\n")
    (out / "model.sbl").symlink_to(target)
    p = _sbl("--steps", "20", "--out", str(out))
    assert p.wait(timeout=120) == 0, p.communicate()[1]
    assert (out / "model.sbl").is_symlink()
    assert Learner.load(target).step == 20
    assert read_manifest(out) is not None
