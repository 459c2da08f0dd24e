"""``sbl experiment NAME``: one of the paper's experiments, published beside measured."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

QUICK_SEEDS = "1-3"
DEFAULT_SEEDS = "1-10"


def register(sub: argparse._SubParsersAction) -> None:
    from engine.replication import EXPERIMENTS

    p = sub.add_parser(
        "experiment",
        help="run one of the paper's experiments (e1-e6) and compare it with the paper",
        description=(
            "Run the paper's experiment NAME over seeds, on dask (a local cluster of one "
            "worker a core, or --scheduler ADDRESS) or --serial, and write NAME.csv (every "
            "run), NAME.json (the summary) and NAME.png (the figure in the paper's form) into "
            "--out; print the published-vs-measured table. docs/experiments.md says what "
            "each one measures."
        ),
    )
    p.add_argument("name", metavar="NAME",
                   help=f"the experiment: {', '.join(EXPERIMENTS)}, or 'all' (each in turn)")
    p.add_argument("--seeds", default=None,
                   help=f"seeds: numbers and ranges, comma-separated (default {DEFAULT_SEEDS}; "
                        f"{QUICK_SEEDS} with --quick)")
    p.add_argument("--out", default="sbl-experiments",
                   help="the folder of the files (default ./sbl-experiments)")
    p.add_argument("--quick", action="store_true",
                   help="a small world and short runs: the claim's direction in seconds")
    p.add_argument("--replot", action="store_true",
                   help="no run: make NAME.json, NAME.png and the table again from NAME.csv in --out")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on an existing dask cluster (tcp://HOST:PORT)")
    where.add_argument("--serial", action="store_true",
                       help="run every task in this process, one after the other (same rows)")
    p.add_argument("--timeout", type=float, default=5.0, metavar="SECONDS",
                   help="how long to try to reach the dask scheduler (default 5)")
    p.add_argument("--workers", type=int, default=None,
                   help="workers of the local dask cluster (default: one a core)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from engine.cli import UsageError
    from engine.replication import EXPERIMENTS, ExperimentError, experiment
    from engine.replication.harness import (
        DaskExecutor,
        SerialExecutor,
        check_out,
        parse_seeds,
        replot,
        run_experiment,
    )

    try:
        names = list(EXPERIMENTS) if args.name == "all" else [args.name]
        modules = [experiment(n) for n in names]
        shown = args.seeds or (QUICK_SEEDS if args.quick else DEFAULT_SEEDS)
        seeds = parse_seeds(shown)
        if args.workers is not None and args.workers < 1:
            raise ExperimentError(f"--workers must be at least 1, not {args.workers}")
        out = check_out(args.out)
        if args.replot:
            for module in modules:
                result = replot(module, out, args.quick)
                _report(module, result, ",".join(map(str, sorted({r["seed"] for r in result.rows}))),
                        args.quick, "the runs of " + str(out / f"{module.NAME}.csv"))
            return 0
        if args.serial:
            executor = SerialExecutor()
        else:
            if not args.timeout > 0:
                raise ExperimentError(f"--timeout must be above 0, not {args.timeout}")
            executor = DaskExecutor(args.scheduler, args.workers, timeout=args.timeout)
        with executor:
            for module in modules:
                result = run_experiment(module, seeds, quick=args.quick, out=out,
                                        executor=executor, progress=True)
                _report(module, result, shown, args.quick, executor.name)
    except ExperimentError as e:
        raise UsageError(str(e)) from None
    return 0


def _report(module, result, seeds: str, quick: bool, where: str) -> None:
    from engine.replication.harness import table_text

    print(f"{module.NAME}: {module.TITLE}")
    print(f"{len(result.rows)} runs, seeds {seeds}{' (quick)' if quick else ''}, on {where}")
    print(table_text(result.summary.claims))
    for note in result.summary.notes:
        print(f"note: {note}")
    print("files: " + ", ".join(str(Path(f)) for f in result.files))
    print()
    sys.stdout.flush()
