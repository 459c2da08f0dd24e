"""The acting side of SBL: the life cycle in a world, goal scenes, planning, exploration, advice."""

from __future__ import annotations

from .body import Body, Witness
from .goals import GoalEvent, GoalList, Similarity
from .life import ARENA_TOLERANCES, Agent, AgentConfig, StepRecord, TrialRecord
from .planner import Plan, PlanConfig, Planner

__all__ = [
    "ARENA_TOLERANCES", "Agent", "AgentConfig", "Body", "GoalEvent", "GoalList", "Plan", "PlanConfig",
    "Planner", "Similarity", "StepRecord", "TrialRecord", "Witness",
]  # fmt: skip
