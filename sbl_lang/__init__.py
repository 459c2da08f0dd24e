"""The sbl language: scenes, prediction rules, advice, sequences, goals, saved models, worlds.

>>> import sbl_lang
>>> doc = sbl_lang.loads("rule F1: (white, %, 0) -> forward -> (white, <).")
>>> print(sbl_lang.dumps(doc), end="")
rule F1: (white, %, 0) -> forward -> (white, <).
"""

from __future__ import annotations

from .errors import Diagnostic, SblError, SblInputError, SblSyntaxError
from .files import read_source, write_atomic
from .parser import load, loads
from .printer import dumps, format_clause, format_number
from .terms import (
    And,
    Atom,
    Clause,
    Document,
    Event,
    Field,
    Goal,
    Not,
    Or,
    Percept,
    Record,
    Rule,
    Scene,
    SceneRef,
    Sequence,
    Span,
    Step,
    Text,
    Transition,
    Vector,
    Word,
)

__all__ = [
    "And",
    "Atom",
    "Clause",
    "Diagnostic",
    "Document",
    "Event",
    "Field",
    "Goal",
    "Not",
    "Or",
    "Percept",
    "Record",
    "Rule",
    "SblError",
    "SblInputError",
    "SblSyntaxError",
    "Scene",
    "SceneRef",
    "Sequence",
    "Span",
    "Step",
    "Text",
    "Transition",
    "Vector",
    "Word",
    "dumps",
    "format_clause",
    "format_number",
    "load",
    "loads",
    "read_source",
    "write_atomic",
]  # fmt: skip
