"""Statements typed at the REPL (or in a file given to ``:load``) put into the model.

Rules, advice, scenes, goals and ``tolerance`` records go in with
``Learner.add``. An ``example`` whose steps are recorded scenes is replayed
(the learner observes each step), as ``sbl replay`` does; with a world, any
other sequence (plan, exploration, experiment, example of predictions) is run
in it step by step (M13). Anything else (a world's records, a transition, a
saved model's records) is refused with its position.

A batch is all or nothing: when one statement of several fails, the model is
put back as it was before the batch (through its saved text, which reloads to
an equal state), so a mistake on the fifth line of a paste loses nothing.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from sbl_lang.terms import Goal, Record, Rule, Scene, SceneRef, Sequence

from ..model import ModelError
from .args import CommandError

if TYPE_CHECKING:  # pragma: no cover
    from .session import Session


class StatementError(CommandError):
    """A statement the model cannot take; ``line`` is its line in the session."""

    def __init__(self, message: str, line: int, column: int) -> None:
        super().__init__(message, column)
        self.line = line


def put(session: Session, statements: tuple[Any, ...], first_line: int = 1,
        source: str | None = None, quiet: bool = False) -> bool:
    """Put statements into the session's model, printing what happened; all or nothing.

    ``first_line`` is the line the text started on (statement spans count from
    it); ``source`` names a file the statements came from (errors then point
    into the file); ``quiet`` prints only errors (a file loaded whole). Returns
    False, after restoring the model and reporting the error, when a statement
    cannot be taken.
    """
    current: Any = None
    printed: list[str] = []
    snapshot: str | None = None
    try:
        plan = [_classify(session, st, first_line) for st in statements]
        risky = len(plan) > 1 or any(kind != "add" for kind, _ in plan)
        snapshot = session.learner.dumps() if risky else None
        for kind, current in plan:
            for text in _do(session, kind, current, first_line):
                if not quiet:
                    session.say(text)
                    printed.append(text)
    except StatementError as e:
        _restore(session, snapshot, printed)
        session.fail(e.message, e.column, e.line, source)
        return False
    except (ModelError, ValueError) as e:
        line, col = _span_of(current, first_line)
        _restore(session, snapshot, printed)
        session.fail(str(e), col, line, source)
        return False
    return True


def _restore(session: Session, snapshot: str | None, printed: list[str]) -> None:
    if snapshot is None:
        return
    from ..learner import Learner

    session.install(Learner.loads(snapshot))
    if printed:
        session.say("(nothing was kept: the model is as it was before these statements)")


def _classify(session: Session, st: Any, first_line: int) -> tuple[str, Any]:
    line, col = _span_of(st, first_line)
    if isinstance(st, (Rule, Goal, Scene)):
        if isinstance(st, Scene) and st.name is None:
            raise StatementError("an inline scene needs a name to be stored", line, col)
        return "add", st
    if isinstance(st, Record) and st.keyword == "tolerance":
        return "add", st
    if isinstance(st, Sequence):
        if st.kind == "advice":
            if not st.is_rule_shaped:
                raise StatementError(
                    f"advice '{st.name}' must be one step from a condition (condition -> action "
                    "-> prediction) to go into the model", line, col)
            return "add", st
        recorded = all(isinstance(x, (Scene, SceneRef)) for x in
                       [st.start] + [step.expect for step in st.steps])
        if st.kind == "example" and recorded:
            return "replay", st
        if session.world is not None:
            return "run", st
        raise StatementError(
            f"a {st.kind} is executed in a world: start the REPL with --world WORLD "
            "(or :world FILE) to run it", line, col)
    if isinstance(st, Record) and st.keyword == "model":
        raise StatementError("this is a saved model's header: load a saved model with :load FILE",
                             line, col)
    kind = type(st).__name__.lower()
    what = f"a '{st.keyword}' record" if isinstance(st, Record) else (
        f"{'an' if kind[0] in 'aeiou' else 'a'} {kind}")
    raise StatementError(
        f"{what} cannot go into a model; the REPL takes rules, advice, scenes, goals, "
        "tolerances and examples (sequences, with a world)", line, col)


def _do(session: Session, kind: str, st: Any, first_line: int) -> list[str]:
    L = session.learner
    if kind == "add":
        if isinstance(st, Record):
            L.add(st)
            tol = ", ".join(f"{k} {v}" for k, v in L.model.tol.values.items())
            return [f"tolerance: {tol}"]
        return [e.describe() for e in L.add(st)]
    if kind == "replay":
        chain = [_recorded(session, item, first_line) for item in
                 [st.start] + [s.expect for s in st.steps]]
        out = [f"example {st.name}: {len(st.steps)} step{'s' if len(st.steps) != 1 else ''}"]
        for step, before, after in zip(st.steps, chain, chain[1:]):
            events = L.observe(before, step.action, after)
            out.extend(f"step {e.step:<3} {e.describe()}" for e in events)
        return out
    # run a sequence in the world
    from ..agent.sequences import SequenceError, run_sequence

    actions = set(session.world.actions)
    for step in st.steps:
        if step.action not in actions:
            line, col = _span_of(step, first_line)
            raise StatementError(f"unknown action '{step.action}'; the world offers "
                                 + ", ".join(session.world.actions), line, col)
    try:
        res = run_sequence(st, session.agent, dict(L.model.scenes))
    except SequenceError as e:
        line, col = _span_of(st, first_line)
        raise StatementError(str(e), line, col) from None
    out = [f"step {e.step:<3} {e.describe()}" for e in res.events if hasattr(e, "describe")]
    out.append(res.describe())
    return out


def _recorded(session: Session, item: Any, first_line: int) -> Scene:
    if isinstance(item, Scene):
        return item
    line, col = _span_of(item, first_line)
    if isinstance(item, SceneRef):
        scenes = session.learner.model.scenes
        if item.name not in scenes:
            from .args import did_you_mean

            raise StatementError(f"unknown scene '{item.name}'{did_you_mean(item.name, scenes)}"
                                 " (define it first: scene NAME: ... .)", line, col)
        return scenes[item.name]
    raise StatementError("this example has a prediction, not a recorded scene: it needs a world "
                         "(--world WORLD) to be run", line, col)


def _span_of(term: Any, first_line: int) -> tuple[int, int]:
    sp = getattr(term, "span", None)
    if sp is None:
        return first_line, 1
    return sp.line + first_line - 1, sp.column


def tally(statements: tuple[Any, ...]) -> str:
    """``3 rules, 14 scenes, 9 examples``: what a file held, for the line saying it was loaded."""
    from collections import Counter

    from . import words as W

    kinds: Counter[str] = Counter()
    for st in statements:
        if isinstance(st, Rule):
            kinds["rule"] += 1
        elif isinstance(st, Sequence):
            kinds[st.kind] += 1
        elif isinstance(st, Record):
            kinds[f"{st.keyword} record"] += 1
        else:
            kinds[type(st).__name__.lower()] += 1
    return ", ".join(W.plural(n, k) for k, n in kinds.items()) or "no statements"
