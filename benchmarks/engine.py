"""Benchmark of the learning engine: cycles per second and memory (issue 3, SPEC §7).

A synthetic stream: 20 scalar features (o0..o19) and 6 actions; each action
raises 4 features by one and leaves the others. The models hold the rules a
learner of this world would hold: the 4 created rules of each action, and
complementary pairs (with their trace parent, abstract rule and lineage edges)
about the features an action leaves alone, whose conditions are one to three
atoms deep. Every rule is right on the stream, so a cycle predicts, checks
the predictions of the rules that fire, updates counts and relevance and
adapts nothing: a cycle "without a surprise". A cycle "with a surprise" lowers
one feature the action leaves alone, so the pairs about it fail, are analysed
and refined.

    python benchmarks/engine.py            # full run (about a minute)
    python benchmarks/engine.py --quick    # fewer cycles
"""

from __future__ import annotations

import argparse
import gc
import random
import sys
import time
import tracemalloc
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from engine import Learner, LearnerConfig
from engine.model import Pair, RuleState
from sbl_lang.terms import Atom, Not, Percept, Rule, Scene, conjoin, disjoin

FEATURES = [f"o{i}" for i in range(20)]
ACTIONS = ["forward", "backward", "left", "right", "large_left", "large_right"]
RAISED = {a: {FEATURES[(3 * j + t) % 20] for t in range(4)} for j, a in enumerate(ACTIONS)}


def scene(values: dict[str, int]) -> Scene:
    return Scene(None, tuple(Percept(o, (("value", v),)) for o, v in values.items()))


def transition(rng: random.Random, action: str, lower: str | None = None) -> tuple[Scene, Scene]:
    before = {o: rng.randint(10, 60) for o in FEATURES}
    after = {o: v + (1 if o in RAISED[action] else 0) for o, v in before.items()}
    if lower is not None:
        after[lower] -= 5
    return scene(before), scene(after)


def build(per_action: dict[str, int], seed: int = 1) -> Learner:
    """A learner whose model holds about ``per_action[a]`` active rules for each action.

    Shaped like a learned model: for a feature the action leaves alone, a
    created rule ``(o, %, 0) -> a -> (o, <)`` (now a trace) split on a cause and
    refined for the causes of later surprises, which many rules share; the
    pairs keep their predictions (``P0 | !Px`` and ``!P0 & Px``), as refinement
    does. The first atom of every ``φ`` is false on the stream, so the second
    rule of each pair fires, and it is right.
    """
    rng = random.Random(seed)
    L = Learner(LearnerConfig())
    m = L.model
    for a in ACTIONS:  # the created rules, learned from the stream itself
        before, after = transition(rng, a)
        L.observe(before, a, after)
    base = [m.store_scene(scene({o: rng.randint(10, 60) for o in FEATURES}), f"b{i}")
            for i in range(8)]
    for a in ACTIONS:
        still = [o for o in FEATURES if o not in RAISED[a]]
        # the causes of the surprises of this action: shared by many refined rules
        causes = [Atom(rng.choice(still), rng.choice(["<", ">", "x<", "y>"]), rng.randint(5, 90))
                  for _ in range(8)]
        goal = per_action.get(a, 0)
        family = 0
        while len(m.rules("active", a)) + 2 <= goal:
            family += 1
            o = still[family % len(still)]
            c0, p0 = Atom(o, "%", 0), Atom(o, "<")
            px = Atom(rng.choice([x for x in still if x != o]), "=")
            cx = Atom(rng.choice(still), "<", -family)  # never true: values are at least 5
            parent = m.next_name(a)
            m.insert(RuleState(Rule(parent, c0, a, p0, "trace"), stem=c0, phi=None, p0=p0,
                               feature=f"{o}.value", base=(base[0], base[1]), born=0,
                               origin="created"))
            p1, p2 = disjoin(p0, Not(px)), conjoin(Not(p0), px)
            ab = f"{parent}.1.X"
            m.insert(RuleState(Rule(ab, c0, a, px, "abstract"), stem=c0, phi=None, p0=px,
                               feature=f"{o}.value", base=(base[0], base[1]), born=0,
                               origin="abstracted"))
            surprise = {"scenes": (base[0], base[1], base[2], base[3]), "surprise": (p0, px)}
            prev = parent
            for k in range(len(causes) + 1):
                if len(m.rules("active", a)) + 2 > goal:
                    break
                phi = cx if k == 0 else conjoin(cx, causes[k - 1])
                n1 = f"{parent}.1.1" if k == 0 else f"{parent}.1.1.r{k}"
                n2 = f"{parent}.1.2" if k == 0 else f"{parent}.1.2.r{k}"
                r1 = RuleState(Rule(n1, conjoin(c0, phi), a, p1), stem=c0, phi=phi, p0=p0,
                               feature=f"{o}.value", base=(base[0], base[1]), born=0,
                               origin="split" if k == 0 else "refined")
                r2 = RuleState(Rule(n2, conjoin(c0, Not(phi)), a, p2), stem=c0, phi=Not(phi),
                               p0=p0, feature=f"{o}.value", base=(base[2], base[3]), born=0,
                               origin=r1.origin)
                r1.pair = r2.pair = Pair(n1, n2, c0, p0, cx, px, ab)
                for child in (r1, r2):
                    m.insert(child)
                    m.link(prev if k == 0 else f"{parent}.1.{child.name[len(parent) + 3]}",
                           child.name, op=r1.origin, step=0, cause=cx if k == 0 else causes[k - 1],
                           tier=3, k=max(k, 1), **surprise)
                if k == 0:
                    for child in (r1, r2):
                        m.link(child.name, ab, op="abstracted", step=0, scenes=surprise["scenes"])
    return L


def cycles_per_second(L: Learner, action: str, n: int, rng: random.Random,
                      lower: bool = False) -> tuple[float, float]:
    """Time ``n`` cycles (predict + observe) of one action; returns (cycles/s, events/cycle).

    With ``lower``, each cycle starts from the rules' base scene with two features
    moved and lowers one feature the action leaves alone: the pairs about that
    feature fail and are refined for the (one or two) causes.
    """
    still = [o for o in FEATURES if o not in RAISED[action]]
    if lower:
        base = L.model.scene_dict("b0")
        stream = []
        for _ in range(n):
            before = {o: base[o]["value"] for o in FEATURES}
            for o in rng.sample(still, 2):
                before[o] += 3
            after = {o: v + (1 if o in RAISED[action] else 0) for o, v in before.items()}
            after[rng.choice(still)] -= 5
            stream.append((scene(before), scene(after)))
    else:
        stream = [transition(rng, action) for _ in range(n)]
    events = 0
    gc.collect()
    t0 = time.perf_counter()
    for before, after in stream:
        L.predict(before, action)
        events += len(L.observe(before, action, after))
    dt = time.perf_counter() - t0
    return n / dt, events / n


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer cycles")
    args = ap.parse_args()
    n = 2000 if args.quick else 10000
    rng = random.Random(7)
    print(f"synthetic stream: {len(FEATURES)} features, {len(ACTIONS)} actions")
    results = {}
    for total in (500, 5000):
        L = build({a: total // len(ACTIONS) for a in ACTIONS})
        active = len(L.model.rules("active"))
        per = len(L.model.rules("active", "forward"))
        cps, ev = cycles_per_second(L, "forward", n, rng)
        assert ev == 0, "the no-surprise stream surprised a rule"
        results[total] = cps
        print(f"{active:5d} active rules ({per} for the chosen action), no surprise: "
              f"{cps:9,.0f} cycles/s  ({1e6 / cps:6.1f} us/cycle)")
        L2 = build({a: total // len(ACTIONS) for a in ACTIONS})
        cps_s, ev_s = cycles_per_second(L2, "forward", 10, rng, lower=True)
        print(f"{active:5d} active rules, with a surprise:  {cps_s:9,.1f} cycles/s  "
              f"({ev_s:.0f} events/cycle; the model grows to {len(L2.model.rules('active'))})")
    # cost follows the rules of the chosen action, not all rules
    few = {a: 500 // len(ACTIONS) for a in ACTIONS}
    lopsided = dict(few, backward=5000 - 5 * (500 // len(ACTIONS)))
    for label, spec in (("83 forward rules in a model of   500", few),
                        ("83 forward rules in a model of 5,000", lopsided)):
        L = build(spec)
        cps, _ = cycles_per_second(L, "forward", n, rng)
        print(f"{label} ({len(L.model.rules('active')):4d} active): {1e6 / cps:6.1f} us/cycle")
    # memory of the 5,000-rule model with its lineage and scenes
    gc.collect()
    tracemalloc.start()
    L = build({a: 5000 // len(ACTIONS) for a in ACTIONS})
    gc.collect()
    current, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    m = L.model
    print(f"memory of the 5,000-rule model: {current / 2**20:.1f} MB "
          f"({len(m)} rules of all statuses, {m.lineage.number_of_nodes()} lineage nodes, "
          f"{m.lineage.number_of_edges()} edges, {len(m.scenes)} scenes); peak {peak / 2**20:.1f} MB")
    ok = results[500] >= 10_000 and results[5000] >= 2_000 and current <= 50 * 2**20
    print("targets (>= 10,000 cycles/s at 500, >= 2,000 at 5,000, <= 50 MB):",
          "met" if ok else "NOT met")
    return 0


if __name__ == "__main__":
    sys.exit(main())
