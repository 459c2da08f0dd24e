"""Where the REPL's lines come from: a prompt_toolkit terminal, or a script on standard input.

At a terminal: a prompt with history kept across sessions (a file, see
:func:`history_path`), Tab completion, and multi-line entry (Enter opens a new
line while a statement lacks its closing '.'). Otherwise standard input is
read line by line, results are printed without prompts or colours, and the
exit status is 1 when any line failed, so a transcript can be tested.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import BinaryIO

from .session import CONTINUATION, PROMPT, Session


def history_path() -> Path | None:
    """``$SBL_HISTORY`` (empty: no history file), else ``$XDG_STATE_HOME/sbl/history``.

    ``XDG_STATE_HOME`` defaults to ``~/.local/state``, as the XDG base
    directory specification says; history is state, not configuration.
    """
    env = os.environ.get("SBL_HISTORY")
    if env is not None:
        return Path(env).expanduser() if env.strip() else None
    state = os.environ.get("XDG_STATE_HOME") or str(Path.home() / ".local" / "state")
    return Path(state) / "sbl" / "history"


def run_script(session: Session, stream: BinaryIO) -> int:
    """Feed every line of ``stream`` to the session; 1 if any failed, else 0."""
    for raw in stream:
        try:
            line = raw.decode("utf-8")
        except UnicodeDecodeError as e:
            session.line_no += 1
            session.fail(f"this line is not UTF-8 text (byte {e.start} cannot be decoded); it is "
                         "skipped", e.start + 1)
            continue
        session.feed(line.lstrip("\ufeff") if session.line_no == 0 else line)
        session.flush()
        if session.quit:
            break
    session.finish()
    session.flush()
    return 1 if session.failures else 0


def run_terminal(session: Session, banner: str = "") -> int:
    """The interactive loop on prompt_toolkit."""
    from prompt_toolkit import PromptSession
    from prompt_toolkit.auto_suggest import AutoSuggestFromHistory
    from prompt_toolkit.history import FileHistory, History, InMemoryHistory
    from prompt_toolkit.key_binding import KeyBindings
    from prompt_toolkit.styles import Style

    from .completion import SblCompleter

    history: History = InMemoryHistory()
    path = history_path()
    if path is not None:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.touch(exist_ok=True)
            history = FileHistory(str(path))
        except OSError as e:
            print(f"sbl repl: history is not kept: cannot write {path} ({e.strerror or e})",
                  file=sys.stderr)

    keys = KeyBindings()

    @keys.add("enter")
    def _enter(event) -> None:  # type: ignore[no-untyped-def]
        buf = event.current_buffer
        if buf.complete_state is not None:  # Enter picks the highlighted completion
            buf.complete_state = None
            return
        if session.is_complete(buf.text):
            buf.validate_and_handle()
        else:
            buf.insert_text("\n")

    prompt = PromptSession(
        history=history,
        completer=SblCompleter(session),
        auto_suggest=AutoSuggestFromHistory(),
        multiline=True,
        key_bindings=keys,
        prompt_continuation=lambda width, line, wrap: CONTINUATION.rjust(width),
        style=Style.from_dict({"prompt": "ansicyan bold"}),
        complete_while_typing=False,
    )
    if banner:
        print(banner)
    warned = False
    while True:
        try:
            text = prompt.prompt([("class:prompt", PROMPT)])
        except KeyboardInterrupt:  # Ctrl-C: drop what was being typed
            session.cancel()
            continue
        except EOFError:  # Ctrl-D
            session.quit = True
        else:
            session.feed_block(text)
            session.finish()
            session.flush()
        if not session.quit:
            continue
        if session.unsaved() and not warned:  # say it once; leaving again leaves
            warned = True
            session.quit = False
            print(UNSAVED)
            continue
        return 0


#: what leaving with unsaved learning says, once
UNSAVED = ("The model has changed since it was loaded or saved, and is not saved: ':save FILE' "
           "keeps it. Ctrl-D or :quit again leaves without saving.")


def main(model: str | None, world_spec: str | None, seed: int, width: int | None) -> int:
    """``sbl repl``: build the session, then read from the terminal or from standard input."""
    import sbl_lang

    from ..learner import Learner
    from .model_commands import summary
    from .session import new_learner
    from .statements import put
    from .world_commands import load_world

    world = load_world(world_spec) if world_spec is not None else None
    interactive = sys.stdin.isatty() and sys.stdout.isatty()
    if width is None:
        width = 100
        if interactive:
            try:
                width = min(max(os.get_terminal_size().columns - 1, 40), 120)
            except OSError:
                pass
    learner = new_learner(world)
    text = None
    if model is not None:
        text = sbl_lang.read_source(model)
        doc = sbl_lang.loads(text, model)
        if doc.records("model"):
            learner = Learner.loads(text, model)
            text = None
    from .args import CommandError

    try:
        session = Session(learner, world, seed, width=width, interactive=interactive)
    except CommandError as e:
        print(f"sbl repl: error: {e.message}", file=sys.stderr)
        return 2
    if text is not None:
        assert model is not None
        doc = sbl_lang.loads(text, model)
        if not put(session, doc.statements, 1, source=model, quiet=True):
            return 2
    session.mark_saved()  # the statements of MODEL are what was loaded, not learned
    if not interactive:
        return run_script(session, sys.stdin.buffer)
    import pydoc

    session.pager = pydoc.pager
    where = f"{model}: " if model else "a new model: "
    lines = [f"sbl repl - {where}{summary(session.learner)}"]
    if world is not None:
        lines.append(f"world {world.name}: {world.describe_state()}; actions "
                     f"{', '.join(world.actions)}")
    lines.append("Type statements of the language, or :help for the commands; :quit leaves.")
    return run_terminal(session, "\n".join(lines))
