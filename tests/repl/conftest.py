"""Fixtures for the REPL tests: the paper's walkthrough model, learned once per worker."""

from __future__ import annotations

from pathlib import Path

import pytest

from engine import Learner

from .helpers import WALKTHROUGH


@pytest.fixture(scope="session")
def walkthrough_text(tmp_path_factory: pytest.TempPathFactory) -> str:
    """The saved model of 'sbl replay examples/paper/walkthrough.sbl --save m.sbl'."""
    from engine.cli import main

    path = tmp_path_factory.mktemp("walkthrough") / "m.sbl"
    assert main(["replay", str(WALKTHROUGH), "--save", str(path), "-q"]) == 0
    return path.read_text()


@pytest.fixture()
def walkthrough(walkthrough_text: str) -> Learner:
    """A fresh learner holding the walkthrough model (tests may change it)."""
    return Learner.loads(walkthrough_text)


@pytest.fixture()
def model_file(walkthrough_text: str, tmp_path: Path) -> Path:
    path = tmp_path / "m.sbl"
    path.write_text(walkthrough_text)
    return path
