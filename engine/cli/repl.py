"""``sbl repl [MODEL] [--world WORLD] [--seed S]``: inspect, explain and drive a learner."""

from __future__ import annotations

import argparse

from engine.cli import seed_arg


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "repl",
        help="an interactive shell on a model: statements, :rules, :explain, :why, :step ...",
        description=(
            "Open a read-eval-print loop on MODEL (a saved model, or a file of statements\n"
            "to add to a new one; without MODEL, an empty model). Plain lines are\n"
            "statements of the language (rule, advice, scene, goal, example), put into the\n"
            "model; a statement may span lines and ends with its '.'. Lines starting with\n"
            "':' are commands: :help lists them (:load, :save, :rules, :show, :explain,\n"
            ":why, :predict, :relevance, :goals, :plan, :graph, :quit, and with a world\n"
            ":step, :run, :fault, :camera, :scene). At a terminal, history is kept in\n"
            "$SBL_HISTORY (else $XDG_STATE_HOME/sbl/history, ~/.local/state/sbl/history by\n"
            "default) and Tab completes commands, rule names, actions, features and files.\n"
            "When standard input is not a terminal, commands are read line by line and\n"
            "results printed without prompts; the exit status is 1 if any line failed, 0\n"
            "otherwise (2 when MODEL or WORLD cannot be read)."
        ),
        epilog=(
            "examples:\n"
            "  sbl replay examples/paper/walkthrough.sbl --save m.sbl\n"
            "  sbl repl m.sbl                  then  :explain F1.1.1\n"
            "  sbl repl --world examples/worlds/walkthrough.sbl\n"
            "  sbl repl m.sbl < commands.txt   (a script: one command or statement a line)"
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("model", nargs="?", metavar="MODEL",
                   help="a saved model, or a file of statements to start from")
    p.add_argument("--world", metavar="WORLD",
                   help="live in WORLD (an arena script or a scripted world; 'arena' is the "
                        "built-in water maze): enables :step, :run, :fault, :camera")
    p.add_argument("--seed", type=seed_arg, default=0, metavar="S",
                   help="seed of the world and the agent (default 0)")
    p.add_argument("--width", type=int, metavar="N",
                   help="wrap explanations at N columns (0: do not wrap; default: the terminal's "
                        "width, 100 in scripts)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from engine.repl.terminal import main

    return main(args.model, args.world, args.seed, args.width)
