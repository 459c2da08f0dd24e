"""The REPL's interpreter: lines in, text out, with no terminal in the way (STYLE 15).

A :class:`Session` holds a learner (and, optionally, a world and the agent that
lives in it) and is fed input a line at a time. A line that starts with ``:``
is a command; any other line is text in the language, collected until the
statement is complete (it parses, or it ends with its terminating ``.``), then
put into the model. Results go to ``out``, errors to ``err`` as one located
line ``<repl>:LINE:COL: error: ...`` (a statement's errors are the language's
own, with the line and a caret). A failure changes nothing and the session goes
on; ``failures`` counts them so a script can exit non-zero.

The terminal (prompt_toolkit) and the script reader in :mod:`engine.repl.terminal`
only move lines between the user and :meth:`Session.feed`, so transcripts test
everything but the key strokes.
"""

from __future__ import annotations

import dataclasses
import os
import re
import sys
from collections.abc import Callable
from typing import Any, TextIO

import sbl_lang
from sbl_lang.errors import Diagnostic, SblError, SblSyntaxError

from ..learner import Learner, LearnerConfig
from ..model import ModelError
from .args import CommandError, Word, did_you_mean, split

SOURCE = "<repl>"
PROMPT, CONTINUATION = "sbl> ", "...> "


class Session:
    """One REPL session over a learner, and a world when one is given.

    ``width`` wraps long explanations (0: no wrapping). ``interactive`` only
    changes what is said (a banner, hints); the behaviour is the same.
    """

    def __init__(
        self,
        learner: Learner | None = None,
        world: Any = None,
        seed: int = 0,
        out: TextIO | None = None,
        err: TextIO | None = None,
        source: str = SOURCE,
        width: int = 100,
        interactive: bool = False,
    ) -> None:
        self.learner = learner if learner is not None else Learner()
        self.out = out if out is not None else sys.stdout
        self.err = err if err is not None else sys.stderr
        self.source = source
        self.width = width
        self.interactive = interactive
        self.seed = seed
        self.world: Any = None
        self.agent: Any = None
        self.notes: list[dict] = []  # world and goal records from the agent, shown after a step
        self.line_no = 0
        self.pending: list[str] = []
        self.pending_start = 0
        self.failures = 0
        self.quit = False
        #: at a terminal, shows a long listing one screen at a time (pydoc.pager); None: printed
        self.pager: Callable[[str], None] | None = None
        if world is not None:
            self.attach(world)
        self.mark_saved()

    # ------------------------------------------------------------------ output
    def say(self, text: str = "") -> None:
        print(text, file=self.out)

    def fail(self, message: str, column: int = 1, line: int | None = None,
             source: str | None = None) -> None:
        """Count a failure and print one located line about it."""
        self.failures += 1
        at = self.line_no if line is None else line
        print(f"{source or self.source}:{at}:{column}: error: {message}", file=self.err)

    def fail_text(self, text: str) -> None:
        """Count a failure whose message is already formatted (a language diagnostic)."""
        self.failures += 1
        print(text, file=self.err)

    def page(self, lines: list[str]) -> None:
        """Say ``lines``, through the pager when there is one and they do not fit the screen."""
        import shutil

        if self.pager is not None and len(lines) > shutil.get_terminal_size().lines - 2:
            self.flush()
            self.pager("\n".join(lines) + "\n")
            return
        for line in lines:
            self.say(line)

    # ------------------------------------------------------------------ saving
    def fingerprint(self) -> tuple:
        """What the model is now, cheaply: it changes with every step, statement and load."""
        m = self.learner.model
        return (id(self.learner), self.learner.step, m.version, len(m),
                m.lineage.number_of_edges(), len(m.scenes), tuple(m.goals),
                tuple(sorted(m.tolerances.items())), len(m.relevance.flags()))

    def mark_saved(self) -> None:
        """The model as it is now is on disk (loaded or saved)."""
        self._saved = self.fingerprint()

    def unsaved(self) -> bool:
        """Has the model changed since it was last loaded or saved?"""
        return self.fingerprint() != self._saved

    def flush(self) -> None:
        for s in (self.out, self.err):
            try:
                s.flush()
            except (OSError, ValueError):
                pass

    # ------------------------------------------------------------------ world
    def attach(self, world: Any) -> None:
        """Live in ``world`` from now on: an agent with this learner, the world reset."""
        from ..agent import Agent, AgentConfig, Witness

        agent = Agent(world, self.learner, AgentConfig(seed=self.seed), log=self._note,
                      witness=Witness(world))
        try:
            agent.start(self.seed)
        except ValueError as e:  # an event due at the start that cannot happen
            raise CommandError(f"the world cannot start: {e}") from None
        self.world, self.agent = world, agent
        self.notes.clear()

    def install(self, learner: Learner) -> None:
        """Use another learner (a loaded model); the world, if any, goes on where it is."""
        self.learner = learner
        if self.world is not None:
            from ..agent import Agent, AgentConfig, Witness

            scene = self.agent.scene if self.agent is not None else None
            self.agent = Agent(self.world, learner, AgentConfig(seed=self.seed), log=self._note,
                               witness=Witness(self.world))
            if scene is None:
                self.agent.start(self.seed)
            else:
                self.agent.scene = scene
            self.notes.clear()

    def _note(self, record: dict) -> None:
        kind = str(record.get("kind", ""))
        if kind in ("world", "oscillation", "trial-start", "trial-end") or kind.startswith("goal"):
            self.notes.append(record)

    def actions(self) -> list[str]:
        """Actions known here: the world's, then any the model has rules for."""
        out = list(self.world.actions) if self.world is not None else []
        out.extend(a for a in self.learner.model.actions() if a not in out)
        return out

    # ------------------------------------------------------------------ input
    @property
    def prompt(self) -> str:
        return CONTINUATION if self.pending else PROMPT

    def feed(self, line: str) -> None:
        """One line of input: a command, a (part of a) statement, a comment or nothing."""
        self.line_no += 1
        line = line.rstrip("\r\n")
        stripped = line.strip()
        if self.pending and not stripped.startswith(":"):
            self.pending.append(line)
            self._statement(final=False)
            return
        if self.pending:  # a command ends an unfinished statement (its error is reported)
            self._statement(final=True)
        if not stripped or stripped.startswith(("#", "%")):
            return
        if stripped.startswith(":"):
            self._guarded(lambda: self.command(line), line)
            return
        self.pending = [line]
        self.pending_start = self.line_no
        self._statement(final=False)

    def feed_block(self, text: str) -> None:
        """Several lines at once (a multi-line entry of the terminal, or a paste)."""
        for line in text.split("\n"):
            if self.quit:
                break
            self.feed(line)

    def finish(self) -> None:
        """The end of input: an unfinished statement is an error."""
        if self.pending:
            self._statement(final=True)

    def cancel(self) -> None:
        """Drop an unfinished statement (Ctrl-C at the terminal)."""
        self.pending = []

    def is_complete(self, text: str) -> bool:
        """Would ``text`` be done when entered (so Enter submits rather than opening a line)?"""
        stripped = text.strip()
        if not stripped or stripped.startswith(":"):
            return True
        if all(not ln.strip() or ln.lstrip()[:1] in "#%" for ln in text.split("\n")):
            return True
        return _state(text, self.source)[0] != "incomplete"

    # ------------------------------------------------------------------ statements
    def _statement(self, final: bool) -> None:
        text = "\n".join(self.pending)
        parsed: list[tuple[str, Any]] = []
        # the parse is guarded too: an exception of the parser is one message, not the end
        self._guarded(lambda: parsed.append(_state(text, self.source)), text)
        if not parsed:  # reported; the statement is dropped
            self.pending = []
            return
        state, result = parsed[0]
        if state == "incomplete" and not final:
            return
        start = self.pending_start
        self.pending = []
        if isinstance(result, SblError):
            self.fail_text(_shifted(result, start - 1))
            return
        self._guarded(lambda: self.put(result.statements, start), text)

    def put(self, statements: tuple[Any, ...], first_line: int = 1) -> None:
        """Put parsed statements into the model; all or nothing."""
        from . import statements as S

        S.put(self, statements, first_line)

    # ------------------------------------------------------------------ commands
    def command(self, line: str) -> None:
        from .commands import COMMANDS, lookup

        at = line.index(":")
        words = split(line, at + 1)
        if not words or line[at + 1:at + 2].isspace():
            raise CommandError("expected a command name right after ':' (try :help)", at + 2)
        head = words[0]
        cmd = lookup(head.text)
        if cmd is None:
            raise CommandError(f"unknown command ':{head.text}'"
                               f"{did_you_mean(':' + head.text, [':' + n for n in COMMANDS])}"
                               " (:help lists the commands)", head.column - 1)
        rest_at = head.column - 1 + len(head.text)
        cmd.run(self, Call(cmd.name, words[1:], line, rest_at, head.column - 1))

    def _guarded(self, action: Callable[[], None], line: str) -> None:
        """Run a command or a statement; every failure becomes one message, never a traceback."""
        try:
            action()
        except CommandError as e:
            self.fail(e.message, e.column)
        except SblSyntaxError as e:
            self.fail_text(e.format_all())
        except SblError as e:
            self.fail_text(e.format_all())
        except ModelError as e:
            self.fail(str(e), _first_column(line))
        except KeyboardInterrupt:
            self.fail("interrupted", _first_column(line))
        except Exception as e:  # no traceback for any input; SBL_DEBUG=1 shows it
            if os.environ.get("SBL_DEBUG"):
                raise
            self.fail(f"internal error ({type(e).__name__}: {e}); please report it with the "
                      "input that caused it", _first_column(line))


@dataclasses.dataclass(frozen=True)
class Call:
    """A command as typed: its name, its argument words, the whole line."""

    name: str
    args: list[Word]
    line: str
    rest_at: int  # index in ``line`` just after the command name
    column: int  # 1-based column of the ':'

    @property
    def rest(self) -> str:
        return self.line[self.rest_at:].strip()

    @property
    def rest_column(self) -> int:
        tail = self.line[self.rest_at:]
        return self.rest_at + (len(tail) - len(tail.lstrip())) + 1

    def end_column(self) -> int:
        return len(self.line.rstrip()) + 1


# ---------------------------------------------------------------------------
# completeness of a statement


def _state(text: str, source: str) -> tuple[str, Any]:
    """``('complete', Document)``, ``('incomplete', error)`` or ``('error', error)``.

    A statement is complete when it parses or ends with its terminating '.';
    otherwise it is *incomplete* (keep reading) when every error is at its
    end ("found the end of the file", "missing '.'"): more text could fix it.
    An error before the end cannot be fixed by more text: it is reported now.
    """
    try:
        return "complete", sbl_lang.loads(text, source)
    except SblError as e:
        code = _code(text)
        if code.rstrip().endswith("."):
            return "error", e
        end = _end(code)
        if all((d.line, d.column) >= end for d in e.diagnostics):
            return "incomplete", e
        return "error", e


def _code(text: str) -> str:
    """The text without comments, line for line (so positions stay)."""
    out = []
    for ln in text.split("\n"):
        if ln.lstrip().startswith("%"):
            out.append("")
            continue
        quoted = False
        cut = len(ln)
        for i, c in enumerate(ln):
            if c == '"':
                quoted = not quoted
            elif c == "#" and not quoted:
                cut = i
                break
        out.append(ln[:cut])
    return "\n".join(out)


def _end(code: str) -> tuple[int, int]:
    """(line, column) just after the last character that is not blank."""
    lines = code.rstrip().split("\n")
    return len(lines), len(lines[-1]) + 1


def _shifted(e: SblError, by: int) -> str:
    """The language's messages, with line numbers counted from the start of the session."""
    def moved(m: re.Match[str]) -> str:
        return f"{m.group(1)}{int(m.group(2)) + by}"

    return "\n".join(
        dataclasses.replace(d, line=d.line + by, message=_LINE_REF.sub(moved, d.message)).format()
        for d in e.diagnostics
    )


_LINE_REF = re.compile(r"(\bat line )(\d+)")


def _first_column(line: str) -> int:
    return len(line) - len(line.lstrip()) + 1


def located(source: str, line_no: int, column: int, message: str, text_line: str) -> str:
    """A diagnostic with the line and a caret, for errors inside a command's argument."""
    return Diagnostic(message, source, line_no, column, text_line).format()


def new_learner(world: Any = None) -> Learner:
    """A fresh learner: in a world, the one ``sbl run`` starts with there (one function for
    both, :func:`engine.agent.life.learner_config_for`: the arena's tolerances for measured
    percepts, exact comparisons for symbolic ones, one pair per surprise); without a world,
    the engine's defaults (every cause kept, as in the paper's worked example)."""
    if world is not None:
        from ..agent.life import learner_config_for

        return Learner(learner_config_for(world))
    return Learner(LearnerConfig())


