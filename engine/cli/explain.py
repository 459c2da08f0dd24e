"""``sbl explain MODEL RULE...``: why a rule of a saved model exists, in words (``:explain``)."""

from __future__ import annotations

import argparse
import sys


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "explain",
        help="say in words why a rule of a saved model exists (its lineage)",
        description=(
            "Load the saved MODEL and, for each RULE, walk its lineage: when its first\n"
            "ancestor was created, from which scenes and which change; each split or\n"
            "refinement with the surprise that caused it (what was predicted, what was\n"
            "observed), the scenes compared and the cause; its sibling and abstract rule;\n"
            "whether and why it was rejected or purged; its descendants. The same text as\n"
            "':explain RULE' in 'sbl repl'. An unknown rule gives one line naming it and\n"
            "close names, and exit 2."
        ),
        epilog=(
            "example:\n  sbl replay examples/paper/walkthrough.sbl --save m.sbl\n"
            "  sbl explain m.sbl F1.1.1"
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("model", metavar="MODEL", help="a saved model (sbl replay --save, :save)")
    p.add_argument("rules", nargs="+", metavar="RULE", help="rule names, e.g. F1.1.1")
    p.add_argument("--width", type=int, default=100, metavar="N",
                   help="wrap paragraphs at N columns (0: do not wrap; default 100)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from engine import Learner
    from engine.repl.explain import explain
    from engine.repl.lineage import UnknownRule

    learner = Learner.load(args.model)
    texts = []
    for name in args.rules:
        try:
            texts.append(explain(learner.model, name, args.width))
        except UnknownRule as e:
            print(f"sbl explain: {e.message()} ({args.model} has no rule of that name)",
                  file=sys.stderr)
            return 2
    print("\n\n".join(texts))
    return 0
