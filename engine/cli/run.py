"""``sbl run``: the SBL life cycle in a world, with a progress bar, a summary and output files."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from engine.cli import path_arg, seed_arg
from engine.cli.feedback import Feedback, Given

DEFAULT_TRIALS = 9
DEFAULT_STEPS = 500


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "run",
        help="run the SBL agent in a world (default: the built-in water maze)",
        description=(
            "Run the SBL life cycle -- choose an action (planned towards a goal scene, else "
            "exploratory), predict, act, observe, detect surprises, analyse, adapt -- in WORLD "
            "(an arena script or a scripted world; without WORLD, the built-in water maze). "
            "Trials follow the world's 'at trial N' events: a trial ends when the robot reaches "
            "the hidden goal, then it takes 10 random actions to gather goal scenes. The agent is "
            "given nothing of its world but the action names, the scenes, the goal signal and the "
            "trial boundaries (SPEC 3.1); --given odometry runs the extension that is also handed "
            "each action's nominal motion and the camera's geometry, reported apart. The run "
            "ends with a summary; with --out DIR, DIR receives model.sbl, events.jsonl (one JSON "
            "object per event, with step and trial), trials.csv, actions.png (actions per trial "
            "against the oracle) and an overhead picture of each trial. Ctrl-C stops the run and saves what was learned so far."
        ),
        epilog=(
            "examples:\n  sbl run --trials 9 --seed 1 --out runs/e5\n"
            "  sbl run examples/worlds/water_maze_moved.sbl --trials 9 --out runs/e6\n"
            "  sbl run --trials 9 --given odometry   (beyond the paper: given an efference copy\n"
            "      and the camera's geometry)\n"
            "  sbl run --trials 9 --given odometry --homing slam=false   (without the metric map)\n"
            "  sbl run examples/worlds/walkthrough.sbl --steps 200 --save model.sbl\n"
            "  sbl run examples/worlds/walkthrough.sbl --goal examples/goals/walkthrough.sbl --steps 100"
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("world", nargs="?", metavar="WORLD", help="arena script or scripted world (.sbl)")
    length = p.add_mutually_exclusive_group()
    length.add_argument("--steps", type=_positive, metavar="N", help="run N actions")
    length.add_argument("--trials", type=_positive, metavar="N",
                        help=f"run N trials (default: {DEFAULT_TRIALS} when the world has a goal, "
                             f"else --steps {DEFAULT_STEPS})")
    p.add_argument("--seed", type=seed_arg, default=0, metavar="S",
                   help="seed of the run (default 0)")
    # one file per flag, repeated for more, so that a file never swallows WORLD
    p.add_argument("--advice", action="append", default=[], metavar="FILE",
                   help="an advice file to load (repeat the flag for more)")
    p.add_argument("--goal", action="append", default=[], metavar="FILE",
                   help="a file of goals to plan towards (goal statements), given before learning; "
                        "a goal matches a scene that has the objects it lists, with the attributes "
                        "it lists close (repeat the flag for more)")
    p.add_argument("--sequence", action="append", default=[], metavar="FILE",
                   help="a file of plans, explorations, experiments and examples to execute first "
                        "(repeat the flag for more)")
    p.add_argument("--model", metavar="MODEL", help="a saved model to start from")
    p.add_argument("--save", type=path_arg, metavar="OUT", help="save the learned model to OUT")
    p.add_argument("--out", type=path_arg, metavar="DIR",
                   help="folder for model, event log, trials.csv, pictures")
    p.add_argument("--given", choices=("odometry",), metavar="WHAT",
                   help="beyond the paper, opt-in: 'odometry' hands the agent each action's nominal "
                        "motion and the camera's geometry (engine/given/); default: given nothing")
    p.add_argument("--homing", type=homing_setting, action="append", default=[], metavar="NAME=VALUE",
                   help="with --given odometry, a homing setting (HomingConfig in "
                        "engine/given/homing.py), e.g. sweep=0, tour=true or rings=4,8; repeat for "
                        "more (docs/given.md has what each does)")
    p.add_argument("--motion", action=argparse.BooleanOptionalAction, default=None,
                   help="learn what each action does (turn or drive, by how much, from babbling "
                        "at the start of life), integrate the path from each trial's start and "
                        "home from a start seen before to where the goal was (engine/agent/"
                        "motion.py; learned from the scenes alone, so within SPEC 3.1). Default: "
                        "on where the world's percepts are measured (the arena), off where they "
                        "are exact (scripted worlds); docs/motion.md has its figures")
    p.add_argument("-q", "--quiet", action="store_true",
                   help="no progress bar and no line per trial (the summary is still printed)")
    p.set_defaults(func=run)


def _positive(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a whole number") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, not {n}")
    return n


def homing_setting(text: str) -> tuple[str, Any]:
    """``--homing NAME=VALUE``: a field of HomingConfig and its value, read by the field's type
    (engine.given.homing.setting_from_text), never evaluated."""
    from engine.given.homing import setting_from_text

    name, eq, value = text.partition("=")
    if not eq or not name.strip():
        raise argparse.ArgumentTypeError(f"'{text}' is not NAME=VALUE (e.g. sweep=150)")
    try:
        return name.strip(), setting_from_text(name.strip(), value)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def make_learner(world: Any, model: str | None) -> Any:
    """The saved model, else the learner ``sbl repl --world`` starts with too (new_learner)."""
    from engine import Learner
    from engine.repl.session import new_learner

    if model:
        return Learner.load(model)
    return new_learner(world)


def load_advice(paths: list[str], world: Any, learner: Any, given: list | None = None) -> int:
    """Add every advice statement of the files to the learner; check its actions exist.
    ``given`` receives each statement with its file (for the warnings after the run)."""
    from sbl_lang import load, read_source
    from sbl_lang.errors import SblSyntaxError, diagnostic_at
    from sbl_lang.terms import Rule, Sequence

    n = 0
    actions = set(world.actions)
    for path in paths:
        doc = load(path)
        text = read_source(path)
        for st in doc.statements:
            if isinstance(st, Sequence) and st.kind == "advice":
                for step in st.steps:
                    if step.action not in actions:
                        sp = step.span
                        raise SblSyntaxError(diagnostic_at(
                            f"unknown action '{step.action}' in advice '{st.name}'; the world offers "
                            + ", ".join(sorted(actions)),
                            text, path, sp.line if sp else 1, sp.column if sp else 1))
                if not st.is_rule_shaped:
                    sp = st.span
                    raise SblSyntaxError(diagnostic_at(
                        f"advice '{st.name}' must be one rule (condition -> action -> prediction) to "
                        "go into the model", text, path, sp.line if sp else 1, sp.column if sp else 1))
                learner.add(st)
                n += 1
                if given is not None:
                    given.append(Given(str(path), st))
            elif isinstance(st, Rule):
                learner.add(st)
                n += 1
                if given is not None:
                    given.append(Given(str(path), st))
            else:
                sp = getattr(st, "span", None)
                raise SblSyntaxError(diagnostic_at(
                    "an advice file holds advice (advice WEIGHT NAME: condition -> action -> "
                    "prediction.) and rules, not this statement", text, path,
                    sp.line if sp else 1, sp.column if sp else 1))
    return n


def load_goals(paths: list[str], learner: Any, given: list | None = None) -> int:
    """Add every goal statement of the files to the learner's goal scenes.
    ``given`` receives each statement with its file (for the warnings after the run)."""
    from sbl_lang import load, read_source
    from sbl_lang.errors import SblSyntaxError, diagnostic_at
    from sbl_lang.terms import Goal

    n = 0
    for path in paths:
        doc = load(path)
        text = read_source(path)
        for st in doc.statements:
            if not isinstance(st, Goal):
                sp = getattr(st, "span", None)
                raise SblSyntaxError(diagnostic_at(
                    "a goal file holds goal statements (goal NAME: scene percepts.), not this "
                    "statement", text, path, sp.line if sp else 1, sp.column if sp else 1))
            learner.add(st)
            n += 1
            if given is not None:
                given.append(Given(str(path), st))
    return n


def load_sequences(paths: list[str], world: Any) -> list[tuple[Any, dict]]:
    from sbl_lang import load, read_source
    from sbl_lang.errors import SblSyntaxError, diagnostic_at
    from sbl_lang.terms import Scene, SceneRef, Sequence

    out = []
    actions = set(world.actions)
    spec = getattr(world, "spec", None)
    known = {n: Scene(n, ps) for n, ps in getattr(spec, "scenes", {}).items()}
    for path in paths:
        doc = load(path)
        text = read_source(path)
        scenes = {**known, **doc.scenes}
        for st in doc.of(Sequence):
            if st.kind == "advice":
                continue
            for step in st.steps:
                if step.action not in actions:
                    sp = step.span
                    raise SblSyntaxError(diagnostic_at(
                        f"unknown action '{step.action}' in {st.kind} '{st.name}'; the world offers "
                        + ", ".join(sorted(actions)), text, path, sp.line if sp else 1, sp.column if sp else 1))
            for ref in [st.start] + [step.expect for step in st.steps]:
                if isinstance(ref, SceneRef) and ref.name not in scenes:
                    sp = ref.span
                    raise SblSyntaxError(diagnostic_at(
                        f"unknown scene '{ref.name}' in {st.kind} '{st.name}' (not in this file nor in "
                        "the world)", text, path, sp.line if sp else 1, sp.column if sp else 1))
            out.append((st, scenes))
    return out


def print_summary(summary: dict, out=None) -> None:
    out = out if out is not None else sys.stdout
    width = max(len(k) for k in summary)
    for k, v in summary.items():
        print(f"  {k:<{width}}  {v}", file=out)


def run(args: argparse.Namespace) -> int:
    from engine.agent import AgentConfig, Witness
    from engine.agent.sequences import SequenceError, run_sequence
    from engine.cli import UsageError
    from engine.experiments import EventLog, OutputError, check_writable_file, prepare_output
    from engine.experiments import run as run_agent
    from engine.given import given_agent
    from engine.given.homing import HomingConfig, check_settings
    from worlds import load_world

    # everything is checked before the run starts: nothing is written on bad input
    homing = dict(args.homing)
    if homing and args.given != "odometry":
        raise UsageError("--homing: homing settings need --given odometry (the SBL agent is given "
                         "no motions to home on)")
    if args.motion is not None and args.given is not None:
        raise UsageError("--motion/--no-motion: the SBL agent's learned motion; --given odometry "
                         "homes on the motions it is handed instead and learns none (use one or "
                         "the other)")
    try:
        check_settings(homing)
    except ValueError as e:
        raise UsageError(f"--homing: {e}") from None
    world = load_world(args.world)
    learner = make_learner(world, args.model)
    given: list[Given] = []
    load_advice(args.advice, world, learner, given)
    load_goals(args.goal, learner, given)
    sequences = load_sequences(args.sequence, world)
    try:
        out = prepare_output(args.out) if args.out is not None else None
        save = check_writable_file(args.save) if args.save is not None else None
    except OutputError as e:
        raise UsageError(str(e)) from None
    has_goal = world.reset(seed=args.seed) is not None and world.oracle() is not None
    trials, steps = args.trials, args.steps
    if trials is None and steps is None and sequences:
        steps = 0  # only the sequences
    elif trials is None and steps is None:
        if has_goal:
            trials = DEFAULT_TRIALS
        else:
            steps = DEFAULT_STEPS
    log = EventLog(out / "events.jsonl" if out is not None else None)
    feedback = Feedback(log=log, trials=trials, steps=steps, quiet=args.quiet, given=given,
                        signal=has_goal)
    motion = {} if args.motion is None else {"motion": args.motion}  # None: the world decides
    agent = given_agent(args.given, world, learner, AgentConfig(seed=args.seed, **motion),
                        log=feedback.record,
                        witness=Witness(world),
                        homing=HomingConfig(**homing) if args.given == "odometry" else None)
    feedback.agent = agent
    agent.start(args.seed)
    feedback.watch()
    for seq, scenes in sequences:
        try:
            res = run_sequence(seq, agent, scenes)
        except SequenceError as e:
            log.discard()
            raise UsageError(str(e)) from None
        print(res.describe())
        feedback.watch()
    feedback.open(disable=steps == 0)
    from engine.cli.demo import actions_plot

    def plot(res):  # actions per trial against the oracle, in the run's set of files
        if not (res.trials and has_goal):
            return None
        return lambda p: actions_plot(res.trials, p, title=f"{world.name}: actions per trial")

    try:
        result = run_agent(agent, world, steps=steps, trials=trials, out=out, save=save, log=log,
                           progress=feedback.on_step, on_trial=feedback.on_trial,
                           outputs={"actions.png": plot})
    except OutputError as e:  # a file that could not be written after all; the rest are
        raise UsageError(str(e)) from None
    finally:
        feedback.close()
    print(f"{world.name}: {'interrupted after' if result.interrupted else 'ran'} "
          f"{result.summary['actions']} actions in {len(result.trials)} trial(s)")
    print_summary({**result.summary, **feedback.summary()})
    if result.trials and has_goal:
        print(trial_table(result.trials))
    for p in result.files:
        print(f"wrote {p}")
    for w in feedback.unseen_warnings():
        print(w, file=sys.stderr)
    if result.interrupted:
        if not result.files:
            p = Path("sbl-interrupted.sbl")
            from sbl_lang.files import write_atomic

            try:
                write_atomic(p, learner.dumps())
            except OSError as e:
                raise UsageError(f"interrupted, and cannot write {p} ({e.strerror or e})") from None
            print(f"wrote {p}")
        print("interrupted: what was learned so far is saved", file=sys.stderr)
        return 130
    return 0


def trial_table(trials) -> str:
    lines = [f"  {'trial':>5}  {'actions':>7}  {'oracle':>6}  {'ratio':>5}  reached  start"]
    for t in trials:
        ratio = f"{t.actions / t.oracle:.1f}" if t.oracle else "-"
        oracle = "-" if t.oracle is None else str(t.oracle)
        lines.append(f"  {t.trial:>5}  {t.actions:>7}  {oracle:>6}  "
                     f"{ratio:>5}  {'yes' if t.reached else 'no ':<7}  {t.start}")
    return "\n".join(lines)
