"""Tab completion for the terminal: command names, rule names, actions, features, files.

Each command declares what its arguments are (:mod:`engine.repl.registry`),
so the completer asks the session's model and world for the names of that
kind. Statement lines complete keywords at their start, actions after
``->`` and objects after ``(``.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator
from typing import TYPE_CHECKING

from prompt_toolkit.completion import CompleteEvent, Completer, Completion, PathCompleter
from prompt_toolkit.document import Document

from ..model import STATUSES
from . import lineage as LG
from .commands import COMMANDS, lookup

if TYPE_CHECKING:  # pragma: no cover
    from .session import Session

KEYWORDS = ("rule", "scene", "goal", "advice", "example", "plan", "exploration", "experiment",
            "rejected", "trace", "abstract", "tolerance:")
WEIGHTS = ("never", "rarely", "sometimes")
EVENTS = ("flip camera", "swap left right", "swap forward backward", "add action ",
          "remove action ", "add sensor ", "remove sensor ", "drop sensor ", "move platform to ",
          "move robot to ", "move start to ", "move goal to ")
_WORD = re.compile(r"[\w.\-]*$")


class SblCompleter(Completer):
    """Completions from what the session knows now (its model and its world)."""

    def __init__(self, session: Session) -> None:
        self.session = session
        self._paths = PathCompleter(expanduser=True)

    # the names of each kind
    def names(self, kind: str) -> list[str]:
        s = self.session
        model = s.learner.model
        if kind == "rule":
            return LG.names(model)
        if kind == "action":
            return s.actions()
        if kind == "feature":
            return sorted({r.feature for r in model} | set(model.relevance.seen))
        if kind == "status":
            return list(STATUSES) + ["purged", "all"]
        if kind == "scene":
            return list(model.scenes)
        if kind == "goal":
            return [g.name for g in model.goals]
        if kind == "command":
            return list(COMMANDS)
        if kind == "render":
            return ["overhead", "camera"]
        if kind == "all":
            return ["all"]
        return []

    def get_completions(self, document: Document,
                        complete_event: CompleteEvent) -> Iterator[Completion]:
        before = document.text_before_cursor
        first = before.split("\n", 1)[0].lstrip()
        if first.startswith(":") and "\n" not in before:
            yield from self._command(first[1:], complete_event)
        else:
            yield from self._statement(before)

    def _command(self, body: str, event: CompleteEvent) -> Iterator[Completion]:
        if " " not in body:
            for name, cmd in COMMANDS.items():
                if name.startswith(body):
                    yield Completion(name, -len(body), display=":" + name, display_meta=cmd.summary)
            return
        head, _, rest = body.partition(" ")
        cmd = lookup(head)
        if cmd is None:
            return
        if cmd.name == "fault":
            text = rest.lstrip()
            for phrase in EVENTS:
                if phrase.startswith(text) and phrase != text:
                    yield Completion(phrase, -len(text))
            return
        words = rest.lstrip().split(" ") if rest.strip() else [""]
        if rest.endswith(" ") and rest.strip():
            words.append("")
        current = words[-1]
        index = len(words) - 1
        kinds = self._kinds(cmd.name, cmd.args, words, index)
        for kind in kinds:
            if kind == "file":
                yield from self._paths.get_completions(Document(current, len(current)), event)
                continue
            if kind == "filter":
                yield from self._filter(cmd.filters, current)
                continue
            if kind == "option":
                options = {"graph": ["--out"], "plan": ["from"]}.get(cmd.name, [])
                yield from _matching(options, current)
                continue
            yield from _matching(self.names(kind), current)

    def _kinds(self, name: str, args: tuple[str, ...], words: list[str], index: int) -> list[str]:
        if name == "predict" and index == 0:
            return ["scene", "action"]
        if name == "plan":
            prev = words[index - 1] if index > 0 else None
            if prev == "from":
                return ["scene"]
            return ["goal", "option"] if index == 0 else ["option"]
        if index < len(args):
            return [args[index]]
        if args and args[-1] == "filter":
            return ["filter"]
        return []

    def _filter(self, keys: tuple[str, ...], current: str) -> Iterator[Completion]:
        if "=" in current:
            key, _, value = current.partition("=")
            kind = {"action": "action", "feature": "feature", "status": "status"}.get(key)
            if kind:
                yield from _matching(self.names(kind), value)
            return
        yield from _matching([k + "=" for k in keys], current)

    def _statement(self, before: str) -> Iterator[Completion]:
        m = _WORD.search(before)
        word = m.group(0) if m else ""
        head = before[: len(before) - len(word)]
        tail = head.rstrip()
        if tail.endswith("->"):
            yield from _matching(self.names("action"), word)
        elif tail.endswith("("):
            objects = sorted({f.split(".")[0] for f in self.session.learner.model.relevance.seen})
            yield from _matching(objects, word)
        elif not tail or tail.endswith("."):
            yield from _matching(KEYWORDS, word)
        elif tail.split()[-1] == "advice":
            yield from _matching(WEIGHTS, word)
        elif tail.split()[-1] in ("rejected", "trace", "abstract"):
            yield from _matching(["rule"], word)


def _matching(names: Iterable[str], prefix: str) -> Iterator[Completion]:
    for n in names:
        if n.startswith(prefix) and n != prefix:
            yield Completion(n, -len(prefix))
