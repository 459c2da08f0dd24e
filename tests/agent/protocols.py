"""The paper's protocols (E5, E6, faults) as functions the evidence tests share."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

from engine.agent import Agent, AgentConfig, TrialRecord, Witness
from worlds import load_world
from worlds.events import command


@dataclass
class Run:
    trials: list[TrialRecord]
    log: list[dict]
    agent: Agent
    world: object

    def kinds(self, trial: int | None = None, since: int = 0) -> Counter:
        return Counter(r["kind"] for r in self.log[since:] if trial is None or r.get("trial") == trial)

    def planned_in(self, trial: int) -> int:
        return sum(1 for r in self.log if r["kind"] == "action" and r.get("trial") == trial and r["planned"])

    @property
    def actions(self) -> list[int]:
        return [t.actions for t in self.trials]

    def late_ratio(self, first: int = 5, last: int = 9) -> float:
        """Mean actions of trials first..last over the oracle's mean for the same trials."""
        rows = self.trials[first - 1 : last]
        return sum(t.actions for t in rows) / sum(t.oracle for t in rows)


def trials(world: str | None, seed: int, n: int = 9, make=Agent, **kw) -> Run:
    """``n`` trials of an agent (``make``: the SBL agent, or an extension's class) in a world."""
    w = load_world(world)
    log: list[dict] = []
    agent = make(w, config=AgentConfig(seed=seed), log=log.append, witness=Witness(w), **kw)
    agent.run_trials(n)
    return Run(agent.trials, log, agent, w)


def with_fault(world: str | None, seed: int, fault: str, before: int = 6, after: int = 6) -> tuple[Run, int]:
    """``before`` trials, the fault applied between trials, ``after`` more; returns the log index of the fault."""
    run = trials(world, seed, before)
    w = run.world
    mark = len(run.log)
    w.apply(command(fault, at=w.step))
    for _ in range(after):
        run.agent.next_trial()
        run.agent.trials.append(run.agent.run_trial(None))
    return run, mark
