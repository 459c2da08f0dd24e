"""The SBL learner (pure: scenes in, rule rewrites out) and its faces (cli, repl, agent).

>>> from engine import Learner, LearnerConfig
>>> import sbl_lang
>>> doc = sbl_lang.loads("scene a: white(size=6000). scene b: white(size=5000).")
>>> L = Learner(LearnerConfig())
>>> [e.describe() for e in L.observe(doc.scenes["a"], "forward", doc.scenes["b"])]
['created   F1: (white, %, 0) -> forward -> (white, <)']
"""

from __future__ import annotations

from .events import Event
from .learner import Learner, LearnerConfig, SurpriseEntry, SurpriseReport
from .model import Model, ModelError, Pair, RuleState
from .relevance import RelevanceTable

__all__ = [
    "Event", "Learner", "LearnerConfig", "Model", "ModelError", "Pair", "RelevanceTable",
    "RuleState", "SurpriseEntry", "SurpriseReport",
]  # fmt: skip
