"""``sbl demo``: the paper's fixed-platform water maze (E5) on the built-in arena, in under a minute."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from engine.cli import path_arg, seed_arg


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "demo",
        help="watch SBL learn the water maze from nothing (the main job; under a minute)",
        description=(
            "Run the paper's fixed-platform water maze (experiment E5, §5.3) in the built-in "
            "arena: 9 trials, the start moved at trials 1, 4 and 7, 10 random actions after "
            "each success. The robot knows nothing at first: trial 1 finds the hidden platform "
            "by exploration while SBL learns its rules; later trials track the goal scenes it "
            "recorded. At the end: a table of actions per trial against the oracle's fewest "
            "actions, and in the output folder an overhead picture of every trial "
            "(trial_01.png ...), a plot of actions per trial (actions.png), the learned model, "
            "the event log and trials.csv."
        ),
        epilog="example: sbl demo --seed 2 --out my-demo",
    )
    p.add_argument("--out", type=path_arg, default="sbl-demo", metavar="DIR",
                   help="output folder (default: sbl-demo)")
    p.add_argument("--seed", type=seed_arg, default=1, metavar="S",
                   help="seed of the run (default 1)")
    p.add_argument("--trials", type=int, default=9, metavar="N", help="number of trials (default 9)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def actions_plot(trials, path: Path, title: str = "Water maze, fixed platform (E5)") -> None:
    """Actions per trial against the oracle, as a PNG; a trial that did not reach the goal is
    drawn as an open circle (its actions are the budget, not a time to the goal)."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sbl_lang.files import write_bytes_atomic

    fig, ax = plt.subplots(figsize=(6, 3.6), dpi=100)
    xs = [t.trial for t in trials]
    ax.plot(xs, [t.actions for t in trials], "o-", label="SBL agent")
    missed = [t for t in trials if not t.reached]
    if missed:
        ax.plot([t.trial for t in missed], [t.actions for t in missed], "o", color="white",
                markeredgecolor="C0", label="goal not reached")
    ax.plot(xs, [t.oracle if t.oracle is not None else float("nan") for t in trials], "s--",
            label="oracle (fewest nominal actions)")
    ax.set_xlabel("trial")
    ax.set_ylabel("actions to the platform")
    ax.set_yscale("log")
    ax.set_xticks(xs)
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax.set_title(title)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    write_bytes_atomic(path, buf.getvalue())


def run(args: argparse.Namespace) -> int:
    from engine.agent import Agent, AgentConfig, Witness
    from engine.cli import UsageError
    from engine.cli.feedback import Feedback
    from engine.cli.run import make_learner, print_summary, trial_table
    from engine.experiments import EventLog, OutputError, prepare_output
    from engine.experiments import run as run_agent
    from worlds import load_world

    if args.trials < 1:
        raise UsageError(f"--trials must be at least 1, not {args.trials}")
    try:
        out = prepare_output(args.out)
    except OutputError as e:
        raise UsageError(str(e)) from None
    world = load_world(None)
    learner = make_learner(world, None)
    log = EventLog(out / "events.jsonl")
    feedback = Feedback(log=log, trials=args.trials, quiet=args.quiet)
    agent = Agent(world, learner, AgentConfig(seed=args.seed), log=feedback.record,
                  witness=Witness(world))
    feedback.agent = agent
    print(f"SBL in the water maze ({world.name}): {args.trials} trials, seed {args.seed}; "
          f"the robot starts knowing nothing.", flush=True)
    feedback.open()
    try:
        result = run_agent(agent, world, trials=args.trials, out=out, log=log,
                           progress=feedback.on_step, on_trial=feedback.on_trial,
                           outputs={"actions.png": lambda res: (
                               (lambda p: actions_plot(res.trials, p)) if res.trials else None)})
    except OutputError as e:  # a file that could not be written after all; the rest are
        raise UsageError(str(e)) from None
    finally:
        feedback.close()
    print(trial_table(result.trials))
    print_summary({**result.summary, **feedback.summary()})
    print(f"pictures and files in {out}/: trial_01.png ... (overhead paths), actions.png, model.sbl, "
          f"events.jsonl, trials.csv")
    if result.interrupted:
        print("interrupted: what was learned so far is saved in " + str(out / "model.sbl"), file=sys.stderr)
        return 130
    return 0
