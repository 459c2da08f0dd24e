"""Whole water-maze runs over many seeds: the figures docs/agent.md reports for E5 and E6.

Each run is what `sbl run WORLD --trials 9 --seed S` does: the SBL agent, given
nothing (SPEC 3.1), or with ``--given odometry`` (or a variant's ``"given":
"odometry"``) the extension given an efference copy and the camera's geometry,
with the homing settings of a variant; ``"places": false`` runs the rules planner
alone. The runs are tasks on dask.distributed, as ``sbl experiment`` runs them
(engine/replication/harness.py): a local cluster of ``--jobs`` worker processes, or
the cluster at ``--scheduler ADDRESS``; ``--jobs 1`` runs them in this process, the
same runs. Per variant it prints:

- the late trials (``--late``, default 5-9) over the oracle, per run: the sum of
  their actions over the sum of the oracle's, the measure of issue #5's E5 target
  (at most 2); their mean, median and the runs at 2 or below; how often trial 1
  reached the platform, and how often the late trials' mean stayed below trial 1;
- the mean and median actions of each trial, and the trials whose start moved;
- for each trial whose platform moved (E6: `examples/worlds/water_maze_moved.sbl`,
  trials 4 and 7), how often the new place was found in fewer actions than trial 1
  and how often the agent concluded "moved" (a `goal-moved` event) in that trial.

Against the first variant (or a run saved with ``--save`` and given to
``--against``) it pairs the runs by seed: the geometric mean of the ratios of the
late trials and its t statistic, the runs better and worse. A run is chaotic (one
different action in trial 1 changes every trial after it), so a difference means
something only over many seeds; docs/agent.md reports 30-90.

With ``--plot FILE.png`` it also draws, per variant, the late trials over the
oracle of every run sorted (the share of runs at or below each ratio, with the
target of 2 marked) and the median actions of each trial against the oracle's.

``--streams split`` runs the agent with its draws split in two generators spawned
from the seed, one for choosing actions and one for the particle filter
(``AgentConfig.streams``): variants that differ only in the filter then act alike
until their filters first steer differently (trial 1 is the same in both), which
takes out of the comparison the noise of a chaotic run that one shared generator
puts into every trial. A seed is a different run with each, so a saved run is
compared only with runs of its own streams.

    python benchmarks/water_maze.py [WORLD] [--seeds 1-30] [--jobs N] [--scheduler ADDRESS] [--trials 9]
        [--late 5-9] [--variants JSON] [--streams one|split] [--save FILE]
        [--against FILE] [--plot FILE]

for example ``--variants '{"default": {}, "tour": {"tour": true}}'``.
About 10 seconds a run of 9 trials on one core of a 2-core machine of 2026.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import statistics
import sys
from pathlib import Path
from typing import NoReturn

# the project comes before benchmarks/, whose engine.py would shadow the engine package
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tqdm import tqdm

from benchmarks.common import AGENT_KEYS, geometric_mean_t, load_world_or_exit, seed_list, variants
from engine.agent.life import STREAMS
from engine.replication.harness import DaskExecutor, ExperimentError, SerialExecutor
from engine.replication.water import run_one, run_variant
from sbl_lang.files import write_atomic, write_bytes_atomic

FORMAT = "sbl water_maze runs 1"


__all__ = ["main", "run_one"]  # run_one (engine/replication/water.py) makes each run


def late_ratio(run: dict, late: tuple[int, int]) -> float:
    """The late trials' actions over the oracle's (nan when the oracle is unknown there)."""
    lo, hi = late
    oracle = run["oracle"][lo - 1 : hi]
    if any(o is None for o in oracle) or not sum(oracle):
        return math.nan
    return sum(run["actions"][lo - 1 : hi]) / sum(oracle)


def span(late: tuple[int, int]) -> str:
    """``trials 5-9``, or ``trial 2`` for a range of one."""
    lo, hi = late
    return f"trial {lo}" if lo == hi else f"trials {lo}-{hi}"


def changed(values: list[str]) -> list[int]:
    """The trials (from 1) whose value differs from the trial before's (trial 1 counts as new)."""
    return [i + 1 for i, v in enumerate(values) if i == 0 or v != values[i - 1]]


def summary(name: str, runs: dict[int, dict], late: tuple[int, int], world: str) -> list[str]:
    """The lines for one variant's runs."""
    rs = [runs[s] for s in sorted(runs)]
    n = len(rs)
    lo, hi = late
    ratios = [late_ratio(r, late) for r in rs]
    finite = [x for x in ratios if not math.isnan(x)]
    lines = []
    if finite:
        at2 = sum(x <= 2 for x in finite)
        lines.append(f"{name}: {n} run{'s' * (n != 1)} of {world}; {span(late)} over the oracle: mean "
                     f"{statistics.mean(finite):.2f}, median {statistics.median(finite):.2f}, "
                     f"at 2 or below {at2} ({at2 / len(finite):.0%})")
    else:
        lines.append(f"{name}: {n} run{'s' * (n != 1)} of {world}; no oracle for {span(late)}")
    below = sum(statistics.mean(r["actions"][lo - 1 : hi]) < r["actions"][0] for r in rs)
    lines.append(f"  trial 1 reached the platform in {sum(r['reached'][0] for r in rs)} of {n}; "
                 f"{span(late)} below trial 1 (their mean) in {below}")
    trials = len(rs[0]["actions"])
    lines.append("  actions per trial, mean   " + " ".join(
        f"{statistics.mean(r['actions'][i] for r in rs):.0f}" for i in range(trials)))
    lines.append("  actions per trial, median " + " ".join(
        f"{statistics.median(r['actions'][i] for r in rs):g}" for i in range(trials)))
    starts = changed(rs[0]["start"])
    lines.append(f"  the start set at trials {', '.join(map(str, starts))} (a trial whose start differs "
                 "from the trial before's)")
    moves = [t for t in changed(rs[0]["platform"]) if t > 1]
    if moves:
        sooner = {t: sum(r["actions"][t - 1] < r["actions"][0] for r in rs) for t in moves}
        concluded = {t: sum(r["moved"][t - 1] > 0 for r in rs) for t in moves}
        both = sum(all(r["actions"][t - 1] < r["actions"][0] for t in moves) for r in rs)
        lines.append(
            f"  the platform moved at trials {', '.join(map(str, moves))}: the new place found in "
            f"fewer actions than trial 1 after {sum(sooner.values())} of {n * len(moves)} moves ("
            + ", ".join(f"trial {t}: {sooner[t]}" for t in moves)
            + f"), after every move in {both} of {n} runs; \"moved\" concluded in the trial of "
              f"the move {sum(concluded.values())} times")
    return lines


def paired(name: str, runs: dict[int, dict], base_name: str, base: dict[int, dict],
           late: tuple[int, int]) -> list[str]:
    """The comparison of one variant with the baseline, run by run (paired by seed)."""
    logs = []
    for seed in sorted(set(runs) & set(base)):
        a, b = late_ratio(runs[seed], late), late_ratio(base[seed], late)
        if a > 0 and b > 0:
            logs.append(math.log(a / b))
    if len(logs) < 2:
        return [f"  against {base_name}: fewer than 2 runs to pair"]
    geo, t = geometric_mean_t(logs)
    line = (f"  against {base_name}: geometric mean of the ratios {geo:.3f} (t {t:.2f} over "
            f"{len(logs)} seeds), better in {sum(x < 0 for x in logs)}, worse in "
            f"{sum(x > 0 for x in logs)}")
    return [line]


def plot(every: dict[str, dict[int, dict]], late: tuple[int, int], world: str) -> bytes:
    """The PNG of ``--plot``: the late trials over the oracle per run, sorted, and the median
    actions per trial, one line per variant."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2), dpi=100)
    trials = 0
    for name, rs in every.items():
        runs = list(rs.values())
        ratios = sorted(x for x in (late_ratio(r, late) for r in runs) if not math.isnan(x))
        if ratios:
            shares = [(i + 1) / len(ratios) for i in range(len(ratios))]
            left.step(ratios, shares, where="post",
                      label=f"{name} (median {statistics.median(ratios):.2f}, {len(ratios)} runs)")
        n = len(runs[0]["actions"])
        trials = max(trials, n)
        right.plot(range(1, n + 1), [statistics.median(r["actions"][i] for r in runs) for i in range(n)],
                   "o-", label=name)
    oracle = []
    for i in range(trials):
        known = [r["oracle"][i] for rs in every.values() for r in rs.values()
                 if i < len(r["oracle"]) and r["oracle"][i] is not None]
        oracle.append(statistics.median(known) if known else math.nan)
    right.plot(range(1, trials + 1), oracle, "s--", color="grey", label="oracle")
    left.axvline(2.0, color="grey", linestyle=":", label="the target: 2")
    left.set_xscale("log")
    left.xaxis.set_major_locator(FixedLocator([1, 1.5, 2, 3, 5, 10, 20, 50, 100]))
    left.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:g}"))
    left.xaxis.set_minor_formatter(NullFormatter())
    left.set_xlabel(f"{span(late)}: actions over the oracle's (log scale)")
    left.set_ylabel("share of runs at or below")
    left.set_title(f"{world}: each run's {span(late)}")
    right.set_yscale("log")
    right.set_xticks(range(1, trials + 1))
    right.set_xlabel("trial")
    right.set_ylabel("median actions (log scale)")
    right.set_title("actions per trial, median over the runs")
    for ax in (left, right):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()


def late_range(text: str) -> tuple[int, int]:
    """``--late``: a range of trials such as 5-9 (or one trial)."""
    lo, dash, hi = text.partition("-")
    try:
        first, last = int(lo), int(hi) if dash else int(lo)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--late must be a range of trials such as 5-9, not '{text}'")
    if first < 1 or last < first:
        raise argparse.ArgumentTypeError(f"--late '{text}': trials count from 1 and the range must not be empty")
    return first, last


def fail(message: str) -> NoReturn:
    """Bad input: the message on stderr, exit 2, nothing run or written."""
    print(f"water_maze: {message}", file=sys.stderr)
    sys.exit(2)


def load_saved(path: str, world: str, trials: int, streams: str) -> dict[str, dict[int, dict]]:
    """Runs saved by ``--save`` (JSON; nothing in it is executed), for the same world, trials and
    streams (a file from before ``--streams`` was offered ran with one)."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as e:
        fail(f"--against {path}: {e.strerror}")
    except json.JSONDecodeError as e:
        fail(f"--against {path}: not JSON ({e.msg} at line {e.lineno} column {e.colno})")
    except UnicodeDecodeError:
        fail(f"--against {path}: not a text file")
    if not isinstance(data, dict) or data.get("format") != FORMAT or not isinstance(data.get("runs"), dict):
        fail(f"--against {path}: not a file written by --save")
    if data.get("world") != world or data.get("trials") != trials:
        fail(f"--against {path}: runs of {data.get('world')} with {data.get('trials')} "
                 f"trials, not of {world} with {trials}")
    saved_streams = data.get("streams", "one")
    if saved_streams != streams:
        fail(f"--against {path}: runs with --streams {saved_streams}, not {streams}: "
             "a seed is a different run with each")
    try:
        return {name: {int(s): r for s, r in runs.items()} for name, runs in data["runs"].items()}
    except (AttributeError, ValueError):
        fail(f"--against {path}: its runs are not keyed by seed")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n"
               "  python benchmarks/water_maze.py --seeds 1-90 --save e5.json\n"
               "      E5 with the defaults (about a quarter of an hour on two cores)\n"
               "  python benchmarks/water_maze.py examples/worlds/water_maze_moved.sbl --seeds 1-24\n"
               "      E6: the moves found in fewer actions than trial 1\n"
               "  python benchmarks/water_maze.py --seeds 1-30 --against e5.json \\\n"
               "      --variants '{\"no sweep\": {\"sweep\": 0, \"tried_by_homing\": false}}'\n"
               "      homing settings against saved runs, paired by seed\n"
               "  python benchmarks/water_maze.py --seeds 1-10 --plot e5.png\n"
               "      the runs drawn as well: each run's late trials, the median of each trial\n"
               "Ctrl-C stops the runs; the summary (and --save) is of the runs finished.")
    ap.add_argument("world", nargs="?", default=None,
                    help="an arena script (default: the built-in water maze, E5; "
                         "examples/worlds/water_maze_moved.sbl is E6)")
    ap.add_argument("--seeds", type=seed_list, default=list(range(1, 11)),
                    help="seeds: numbers and ranges, comma-separated (default 1-10)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                    help=f"workers of the local dask cluster, one process each (default "
                         f"{os.cpu_count() or 1}, the cores); 1: the runs in this process")
    ap.add_argument("--scheduler", metavar="ADDRESS",
                    help="run on an existing dask cluster (tcp://HOST:PORT) instead")
    ap.add_argument("--trials", type=int, default=9, help="trials per run (default 9)")
    ap.add_argument("--late", type=late_range, default=(5, 9),
                    help="the trials compared with the oracle (default 5-9)")
    ap.add_argument("--variants", type=variants, default={"default": {}},
                    help='settings as JSON, {"name": {...}, ...}, the first the baseline (default: '
                         'the defaults alone): "places": false (the rules planner alone); "agent", '
                         '"plan", "learner": objects of AgentConfig, PlanConfig, LearnerConfig fields '
                         '(the last over the agent\'s learner); "given": "odometry" and its homing '
                         "fields for the extension")
    ap.add_argument("--given", choices=("odometry",),
                    help="beyond the paper: every variant without a \"given\" of its own runs the "
                         "agent given an efference copy and the camera's geometry (engine/given/); "
                         "default: the SBL agent, given nothing")
    ap.add_argument("--streams", choices=STREAMS, default="one",
                    help="the agent's random draws: one generator (the default, as sbl run), or split "
                         "into one for choosing actions and one for the particle filter, so that "
                         "variants of the filter act alike until their filters first differ and are "
                         "compared with less noise (a seed is a different run with each)")
    ap.add_argument("--save", metavar="FILE", help="write every run to FILE (JSON) for a later --against")
    ap.add_argument("--against", metavar="FILE", help="pair the runs with those saved in FILE by --save")
    ap.add_argument("--plot", metavar="FILE", help="draw the runs into FILE (PNG): each run's late trials "
                                                    "over the oracle, sorted, and the median actions per trial")
    args = ap.parse_args(argv)
    if args.jobs < 1 or args.trials < 1:
        ap.error("--jobs and --trials must be at least 1")
    if args.late[1] > args.trials:
        ap.error(f"--late {args.late[0]}-{args.late[1]} needs --trials {args.late[1]} or more")
    if len(set(args.seeds)) != len(args.seeds):
        ap.error("--seeds names a seed twice")
    world_name = load_world_or_exit(args.world).name  # a file that does not load stops here
    saved = load_saved(args.against, world_name, args.trials, args.streams) if args.against else {}
    for option, value in (("--save", args.save), ("--plot", args.plot)):
        target = Path(value) if value else None
        if target is not None and (target.is_dir()
                                   or not (target.parent if str(target.parent) else Path(".")).is_dir()):
            ap.error(f"{option} {value}: not a file in an existing folder")

    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        # started in the background by a script, which ignores Ctrl-C for its children: a
        # SIGINT sent on purpose still stops the runs and keeps the finished ones
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if args.given:
        args.variants = {name: {"given": args.given, **v} for name, v in args.variants.items()}
    for name, v in args.variants.items():
        if v.get("given") is None and any(k not in AGENT_KEYS for k in v):
            ap.error(f"variant '{name}': homing settings need \"given\": \"odometry\" (or --given odometry)")
    jobs = [{"name": name, "seed": seed, "world": args.world, "settings": args.variants[name],
             "trials": args.trials, "streams": args.streams}
            for name in args.variants for seed in args.seeds]
    runs: dict[str, dict[int, dict]] = {name: {} for name in args.variants}
    try:
        executor = (SerialExecutor() if args.jobs == 1 and not args.scheduler
                    else DaskExecutor(args.scheduler, min(args.jobs, len(jobs))))
    except ExperimentError as e:
        fail(str(e))
    bar = tqdm(total=len(jobs), unit="run", desc="water maze", file=sys.stderr)
    interrupted = False

    def one_done(i: int, row: dict) -> None:
        name, seed, r = row["name"], row["seed"], row["run"]
        runs[name][seed] = r
        bar.write(f"seed {seed} {name}: {' '.join(map(str, r['actions']))} ({span(args.late)} "
                  f"over the oracle {late_ratio(r, args.late):.2f})")
        sys.stdout.flush()  # each run as it ends, also into a pipe or a file
        bar.update()

    with executor:
        try:
            executor.map(run_variant, jobs, one_done)
        except KeyboardInterrupt:
            interrupted = True
    bar.close()
    done = sum(len(rs) for rs in runs.values())
    if interrupted:
        print(f"\ninterrupted after {done} of {len(jobs)} runs; the summary is of those", file=sys.stderr)
        runs = {name: rs for name, rs in runs.items() if rs}
        if not runs:
            sys.exit(130)

    if args.save:
        write_atomic(args.save, json.dumps({"format": FORMAT, "world": world_name, "trials": args.trials,
                                            "streams": args.streams, "variants": args.variants,
                                            "runs": runs}, indent=1) + "\n")
    print()
    every = {**{f"saved {k}": v for k, v in saved.items()}, **runs}
    base_name = next(iter(every))
    for name, rs in every.items():
        print("\n".join(summary(name, rs, args.late, world_name)))
        if name != base_name:
            print("\n".join(paired(name, rs, base_name, every[base_name], args.late)))
    if args.save:
        print(f"\nthe runs are in {args.save}")
    if args.plot:
        write_bytes_atomic(args.plot, plot(every, args.late, world_name))
        print(f"the plot is in {args.plot}")
    if interrupted:
        sys.exit(130)


if __name__ == "__main__":
    main()
