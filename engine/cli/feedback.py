"""What ``sbl run`` and ``sbl demo`` say while the agent lives: a bar that moves per action, a
line per trial, and at the end which goals were reached, which advice applied and which
objects a goal or advice file names that no scene had.

It only watches: the agent's step records, its event records (passed on to the log
unchanged) and the scenes it met. Nothing here changes what the agent does.
"""

from __future__ import annotations

import sys
from collections import Counter
from dataclasses import dataclass, field
from typing import Any, TextIO

from sbl_lang import terms as T


@dataclass
class Given:
    """A statement a user gave in a file (a goal or an advice), with where it was written."""

    path: str
    statement: Any

    @property
    def line(self) -> int:
        sp = getattr(self.statement, "span", None)
        return sp.line if sp else 1

    @property
    def column(self) -> int:
        sp = getattr(self.statement, "span", None)
        return sp.column if sp else 1

    def objects(self) -> list[str]:
        """The objects the statement names, in order, once each, and for a goal the attributes
        it gives them (``lamp.size``)."""
        st = self.statement
        names: list[str] = []
        if isinstance(st, T.Goal):
            for p in st.percepts:
                names.append(p.name)
                names.extend(f"{p.name}.{k}" for k, _ in p.attrs)
        elif isinstance(st, T.Rule):
            names = [a.obj for a in T.atoms_of(st.condition) + T.atoms_of(st.prediction)]
        elif isinstance(st, T.Sequence):
            rule = T.rule_shaped_advice(st)
            if rule is not None:
                names = [a.obj for a in T.atoms_of(rule.condition) + T.atoms_of(rule.prediction)]
        return list(dict.fromkeys(names))


def goal_state(rec: Any, agent: Any) -> str:
    """The goal part of the bar's postfix: on the goal, searching, heading for the goal (the
    way lived to where the signal came, engine/agent/history.py), homing to the goal (the path
    integrated in the learned motion's units, engine/agent/motion.py, or on the motions given
    with ``--given odometry``), babbling (the learned motion's first actions), tracking NAME,
    exploring."""
    if rec.goal:
        return "on the goal"
    goals = getattr(agent, "goals", None)
    if goals is not None and goals.moved:
        return "goal moved, searching"
    via = getattr(agent, "via", None)
    if rec.planned and via == "history":
        return "heading for the goal"
    if rec.planned and via == "home":
        return "homing to the goal"
    if via == "babble":
        return "babbling"
    if rec.target:
        return f"tracking {rec.target}"
    return "exploring"


@dataclass
class Feedback:
    """The watcher of one run. ``log`` is the run's event log (or None); pass
    :meth:`record` to the agent as its log, :meth:`on_step` and :meth:`on_trial` to the run."""

    agent: Any = None
    log: Any = None
    trials: int | None = None
    steps: int | None = None
    quiet: bool = False
    #: whether the world gives a goal signal (else a trial line says only what given goals it reached)
    signal: bool = True
    given: list[Given] = field(default_factory=list)
    out: TextIO | None = None
    bar: Any = None
    seen: set[str] = field(default_factory=set)
    reached: dict[str, tuple[int, int]] = field(default_factory=dict)  # goal -> (trial, step)
    met: Counter = field(default_factory=Counter)  # goal scene -> times met on the goal signal
    applied: Counter = field(default_factory=Counter)  # advice name -> scenes where it held
    _before: T.Scene | None = None

    # ---- the bar
    def open(self, disable: bool = False) -> None:
        from tqdm import tqdm

        self.bar = tqdm(total=self.steps, unit=" actions", disable=self.quiet or disable or None,
                        file=sys.stderr, dynamic_ncols=True, leave=False,
                        desc=self._desc(1))
        self.watch()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()

    def _desc(self, trial: int) -> str:
        return f"trial {trial}/{self.trials}" if self.trials is not None else f"trial {trial}"

    def watch(self) -> None:
        """Note the scene the agent is in now (the start, or after the sequences)."""
        scene = getattr(self.agent, "scene", None)
        if scene is not None:
            for p in scene.percepts:
                self.seen.add(p.name)
                self.seen.update(f"{p.name}.{k}" for k, _ in p.attrs)
        self._before = scene

    # ---- what the run calls
    def record(self, rec: dict) -> None:
        """The agent's log: tally goal events, then pass the record on."""
        kind = rec.get("kind")
        name = rec.get("goal")
        if kind == "goal-reached" and name and name not in self.reached:
            self.reached[name] = (rec.get("trial", 0), rec.get("step", 0))
        elif kind in ("goal-added", "goal-success") and name:
            self.met[name] += 1
        if self.log is not None:
            self.log(rec)

    def on_step(self, rec: Any) -> None:
        before = self._before
        if before is not None:
            learner = self.agent.learner
            for r in learner.model.rules(status="advice"):
                if learner.holds(r.condition, before):
                    self.applied[r.name] += 1
        self.watch()
        if self.bar is not None:
            self.bar.set_description_str(self._desc(rec.trial), refresh=False)
            rules = len(self.agent.learner.model.rules("active"))
            self.bar.set_postfix_str(f"step {rec.step}, {rules} rules, {goal_state(rec, self.agent)}",
                                     refresh=False)
            self.bar.update(1)  # refreshes at most every tenth of a second (tqdm's mininterval)

    def on_trial(self, rec: Any) -> None:
        if self.quiet:
            return
        if self.signal:
            line = trial_line(rec)
        else:
            got = [n for n, (t, _) in self.reached.items() if t == rec.trial]
            line = f"trial {rec.trial}: {rec.actions} actions" + (
                f", reached {', '.join(got)}" if got else "")
        if self.bar is not None:
            self.bar.write(line, file=self.out or sys.stdout)
        else:
            print(line, file=self.out or sys.stdout)

    # ---- the end
    def summary(self) -> dict[str, str]:
        """Rows for the run's summary: which given goals were reached (and which not), which
        goal scenes were met on the goal signal, which advice applied."""
        rows: dict[str, str] = {}
        given = [g.statement.name for g in self.given if isinstance(g.statement, T.Goal)]
        if given:
            got = [f"{n} (trial {self.reached[n][0]}, step {self.reached[n][1]})"
                   for n in given if n in self.reached]
            rows["goals reached"] = ", ".join(got) if got else "none"
            missed = [n for n in given if n not in self.reached and n not in self.met]
            if missed:
                rows["goals not reached"] = ", ".join(missed)
        if self.met:
            rows["goal scenes met"] = ", ".join(
                f"{n} x{k}" if k > 1 else n for n, k in sorted(self.met.items()))
        advice = [g.statement for g in self.given if not isinstance(g.statement, T.Goal)]
        if advice:
            parts = []
            for st in advice:
                weight = getattr(st, "weight", None)
                who = f"{weight} {st.name}" if weight else st.name
                k = self.applied[st.name]
                parts.append(f"{who} (held in {k} scene{'s' if k != 1 else ''})" if k
                             else f"{who} (never held)")
            rows["advice applied"] = ", ".join(parts)
        return rows

    def unseen_warnings(self) -> list[str]:
        """``FILE:LINE:COL: warning:`` for each goal or advice naming an object no scene had (or,
        for a goal, an attribute no percept of that object had): it can never match."""
        out = []
        seen = self.seen
        objects = sorted(o for o in seen if "." not in o)
        for g in self.given:
            named = g.objects()
            gone = [o for o in named if "." not in o and o not in seen]
            attrs = [o for o in named if "." in o and o not in seen and o.partition(".")[0] in seen]
            if not gone and not attrs:
                continue
            said = []
            if gone:
                said.append(f"{', '.join(gone)}, which no scene of this run had (the scenes had "
                            f"{', '.join(objects) or 'nothing'})")
            for o in attrs:
                obj = o.partition(".")[0]
                had = sorted(f.partition(".")[2] for f in seen if f.startswith(obj + "."))
                said.append(f"{o}, which no {obj} of this run had ({obj} had "
                            f"{', '.join(had) or 'no attributes'})")
            kind = "goal" if isinstance(g.statement, T.Goal) else "advice"
            out.append(f"{g.path}:{g.line}:{g.column}: warning: {kind} '{g.statement.name}' names "
                       + "; and ".join(said)
                       + ("; it can never match" if kind == "goal" else "; it never applied"))
        return out


def trial_line(rec: Any) -> str:
    """One line as a trial ends: its actions against the oracle, and whether it reached the goal."""
    oracle = "-" if rec.oracle is None else str(rec.oracle)
    ratio = f", {rec.actions / rec.oracle:.1f}x" if rec.oracle else ""
    reached = "reached the goal" if rec.reached else "goal not reached"
    return f"trial {rec.trial}: {rec.actions} actions (oracle {oracle}{ratio}), {reached}"
