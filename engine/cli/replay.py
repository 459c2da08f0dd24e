"""``sbl replay FILE... [--model MODEL] [--save OUT] [--tolerance ATTR=VALUE ...]``.

Feeds every ``example`` sequence with recorded scenes, in file order, step by
step, to a fresh learner (or to MODEL) and prints one line per event.
"""

from __future__ import annotations

import argparse
from collections import Counter
from typing import Any

from engine.cli import path_arg
from sbl_lang import load, read_source
from sbl_lang.errors import SblSyntaxError, diagnostic_at
from sbl_lang.terms import Goal, Record, Rule, Scene, SceneRef, Sequence


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "replay",
        help="replay recorded examples through a learner and save the learned model",
        description=(
            "Feed every 'example' sequence with recorded scenes (example NAME: s0 -> a1 -> s1 "
            "-> a2 -> s2 ...) in file order, one step at a time, to a fresh learner or to "
            "the saved MODEL, and print one line per event: rules created, surprised, split, "
            "refined, abstracted, rejected, relevance changes and purges. Scenes may be in any "
            "of the FILEs or in MODEL. Rules, advice and goals in the FILEs are added to the "
            "learner where they stand; 'tolerance' records set the tolerances. With --save the "
            "model is written (atomically) to OUT; without it nothing is written. With --model "
            "and no examples, the model is just loaded and saved again."
        ),
        epilog="example: sbl replay examples/paper/walkthrough.sbl --save m.sbl",
    )
    p.add_argument("files", nargs="+", metavar="FILE", help="files with scenes and examples")
    p.add_argument("--model", metavar="MODEL", help="a saved model to start from")
    p.add_argument("--save", type=path_arg, metavar="OUT", help="write the learned model to OUT")
    p.add_argument(
        "--tolerance", metavar="ATTR=VALUE", action="append", default=[],
        help="tolerance of an attribute for '=' and '<' (repeatable), e.g. --tolerance size=50",
    )
    p.add_argument("-q", "--quiet", action="store_true", help="print no event lines")
    p.set_defaults(func=run)


def _tolerances(items: list[str]) -> dict[str, float]:
    from engine.cli import UsageError, finite_number

    out: dict[str, float] = {}
    for item in items:
        attr, sep, value = item.partition("=")
        attr = attr.strip()
        if not sep or not attr or not attr.replace("_", "a").isalnum():
            raise UsageError(f"--tolerance takes ATTR=VALUE (e.g. size=50), not '{item}'")
        try:
            v = finite_number(value)
        except ValueError as e:
            raise UsageError(f"--tolerance {attr}: {e}") from None
        if not v >= 0:
            raise UsageError(f"--tolerance {attr}: the tolerance must be a number of at least 0")
        out[attr] = int(v) if v.is_integer() else v
    return out


def _located(message: str, path: str, term: Any) -> SblSyntaxError:
    sp = term.span
    return SblSyntaxError(diagnostic_at(message, read_source(path), path, sp.line, sp.column))


def run(args: argparse.Namespace) -> int:
    from engine import Learner, ModelError
    from engine.cli import UsageError
    from engine.experiments import OutputError, check_writable_file

    cli_tol = _tolerances(args.tolerance)
    if args.save is not None:  # a folder, a missing folder, a read-only one: said before the replay
        try:
            check_writable_file(args.save)
        except OutputError as e:
            raise UsageError(f"--save {e}") from None
    docs = [(path, load(path)) for path in args.files]
    learner = Learner.load(args.model) if args.model else Learner()

    scenes: dict[str, tuple[Scene, str | None]] = {n: (s, None) for n, s in learner.model.scenes.items()}
    for path, doc in docs:
        for sc in doc.of(Scene):
            held = scenes.get(sc.name)
            if held is not None and frozenset(held[0].percepts) != frozenset(sc.percepts):
                where = f"in {held[1]}" if held[1] else "in the model"
                raise _located(f"scene '{sc.name}' is already defined differently {where}", path, sc)
            scenes[sc.name] = (sc, path)

    def resolve(item: Any, path: str) -> Scene | None:
        if isinstance(item, SceneRef):
            if item.name not in scenes:
                raise _located(f"unknown scene '{item.name}': no file given and no model has it",
                               path, item)
            return scenes[item.name][0]
        if isinstance(item, Scene):
            return item
        return None

    plan: list[tuple[str, Any, Any]] = []
    tol = dict(learner.model.tol.values)
    notes: list[str] = []
    for path, doc in docs:
        for st in doc:
            if isinstance(st, Sequence) and st.kind == "example":
                chain = [resolve(st.start, path)] + [resolve(s.expect, path) for s in st.steps]
                if any(c is None for c in chain):
                    notes.append(f"{path}: example {st.name} has predictions, not recorded "
                                 "scenes: skipped (it needs a world)")
                    continue
                plan.append(("example", st, chain))
            elif isinstance(st, (Rule, Goal)) or (isinstance(st, Sequence) and st.kind == "advice"):
                plan.append(("add", st, path))
            elif isinstance(st, Record) and st.keyword == "tolerance":
                for f in st.fields:
                    if len(f.values) != 1 or not isinstance(f.values[0], (int, float)) or f.values[0] < 0:
                        raise _located(f"tolerance {f.key} needs one number of at least 0", path, f)
                    tol[f.key] = f.values[0]
    tol.update(cli_tol)
    if tol != learner.model.tol.values:
        learner.set_tolerances(tol)

    for note in notes:
        print(note)
    for what, st, extra in plan:
        if what == "add":
            try:
                events = learner.add(st)
            except ModelError as e:
                raise _located(str(e), extra, st) from None
        else:
            if not args.quiet:
                print(f"example {st.name}: {len(st.steps)} step{'s' if len(st.steps) != 1 else ''}")
            events = []
            for step, before, after in zip(st.steps, extra, extra[1:]):
                events += learner.observe(before, step.action, after)
        if not args.quiet:
            for e in events:
                print(f"step {e.step:<3} {e.describe()}")

    counts = Counter(r.status for r in learner.model)
    summary = ", ".join(f"{counts[s]} {s}" for s in ("active", "advice", "rejected", "trace",
                                                      "abstract") if counts[s])
    if args.save is not None:
        try:
            learner.save(args.save)
        except OSError as e:  # the folder changed since the check; nothing half written is left
            why = e.strerror or e
            raise UsageError(f"--save {args.save}: cannot write there ({why})") from None
        print(f"saved {args.save}: step {learner.step}, {len(learner.model)} rules "
              f"({summary or 'none'})")
    else:
        print(f"not saved (step {learner.step}, {len(learner.model)} rules: {summary or 'none'}); "
              "give --save OUT to keep the model")
    return 0
