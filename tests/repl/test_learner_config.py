"""`sbl repl --world` learns what `sbl run` learns (issue 36, item 7): one learner for both."""

from __future__ import annotations

import io
from pathlib import Path

from engine.agent.life import AGENT_MAX_CAUSES, ARENA_TOLERANCES
from engine.cli import main
from engine.cli.run import make_learner
from engine.repl import Session
from engine.repl.session import new_learner
from engine.repl.world_commands import load_world

from .helpers import ROOT

MAZE = str(ROOT / "examples" / "worlds" / "grid_maze.sbl")


def test_the_repl_and_run_start_with_the_same_learner() -> None:
    for spec in (MAZE, "arena"):
        world = load_world(spec)
        repl, run = new_learner(world).config, make_learner(world, None).config
        assert repl == run
        assert repl.max_causes == AGENT_MAX_CAUSES
    assert new_learner(load_world("arena")).config.tolerances == ARENA_TOLERANCES
    assert new_learner(load_world(MAZE)).config.tolerances == {"size": 0, "x": 0, "y": 0, "value": 0}


def test_run_in_the_repl_learns_the_model_sbl_run_learns(tmp_path: Path, capsys) -> None:
    world = load_world(MAZE)
    out = io.StringIO()
    session = Session(new_learner(world), world, seed=3, out=out, err=out)
    session.feed(":run 71")
    assert session.failures == 0, out.getvalue()
    saved = tmp_path / "run.sbl"
    assert main(["run", MAZE, "--steps", "71", "--seed", "3", "-q", "--save", str(saved)]) == 0
    capsys.readouterr()
    assert session.learner.dumps() == saved.read_text()
