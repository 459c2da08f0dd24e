"""Helpers shared by the REPL tests: transcripts run in-process, the example files."""

from __future__ import annotations

import io
import re
from dataclasses import dataclass
from pathlib import Path

from engine import Learner
from engine.repl import Session

ROOT = Path(__file__).resolve().parents[2]
WALKTHROUGH = ROOT / "examples" / "paper" / "walkthrough.sbl"
WALKTHROUGH_WORLD = ROOT / "examples" / "worlds" / "walkthrough.sbl"


@dataclass
class Transcript:
    out: str
    err: str
    session: Session

    @property
    def failures(self) -> int:
        return self.session.failures

    def flat(self) -> str:
        """The output with its line breaks and runs of blanks made single blanks."""
        return re.sub(r"\s+", " ", self.out)


def run(text: str, learner: Learner | None = None, world=None, session: Session | None = None,
        width: int = 0) -> Transcript:
    """Feed ``text`` line by line to a session (a new one unless given), then end the input."""
    out, err = io.StringIO(), io.StringIO()
    if session is None:
        session = Session(learner, world, out=out, err=err, width=width)
    else:
        session.out, session.err = out, err
    for line in text.split("\n"):
        if session.quit:
            break
        session.feed(line)
    session.finish()
    return Transcript(out.getvalue(), err.getvalue(), session)
