"""The REPL: inspect, explain and drive a learner interactively (issue 6, STYLE 15).

Plain lines are statements of the language, put into the model; ``:`` lines
are commands (``:help`` lists them). :class:`Session` is the interpreter, pure
enough to be driven by a transcript; :mod:`engine.repl.terminal` adds the
prompt_toolkit terminal (history, completion) and the script reader.

>>> import io
>>> from engine.repl import Session
>>> out = io.StringIO()
>>> s = Session(out=out, err=out)
>>> s.feed("rule F1: (white, %, 0) -> forward -> (white, <).")
>>> s.feed(":rules")
>>> print(out.getvalue(), end="")
added     rule F1 (active)
name  status  fired  failed  rule
F1    active      0       0  (white, %, 0) -> forward -> (white, <)
1 rule: 1 active
"""

from __future__ import annotations

from .explain import explain
from .session import Session
from .why import why

__all__ = ["Session", "explain", "why"]
