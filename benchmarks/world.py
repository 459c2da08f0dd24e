"""How fast the worlds run, on one core: arena cycles and scripted transitions per second.

An arena cycle is what an agent pays per action: ``act`` (pymunk drives the
motors for 5 simulated seconds), the ray-cast render, and perception (mean
shift, HSV classes, blobs) plus the IR query. Targets (issue 4): at least 70
arena cycles/s at 160 x 120 and 50,000 scripted transitions/s. The process is
pinned to one CPU and OpenCV to one thread.

    python benchmarks/world.py [--cycles N] [--transitions N]
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import replace

import cv2
import numpy as np

from worlds import load_world, vision
from worlds.arena import ArenaWorld
from worlds.generate import generate

HERE = os.path.dirname(os.path.abspath(__file__))
WALKTHROUGH = os.path.join(HERE, "..", "examples", "worlds", "walkthrough.sbl")


def one_core() -> str:
    cv2.setNumThreads(1)
    if hasattr(os, "sched_setaffinity"):
        cpu = min(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {cpu})
        return f"pinned to CPU {cpu}, OpenCV threads 1"
    return "OpenCV threads 1 (no CPU pinning on this system)"


def best_rate(fn, n: int, repeat: int) -> float:
    """Calls per second: the best of ``repeat`` runs of ``n`` calls (wall clock)."""
    return _best(fn, n, repeat)[0]


def _best(fn, n: int, repeat: int) -> tuple[float, float]:
    """Calls per second of wall-clock time and of this process's CPU time, best runs."""
    wall = cpu = float("inf")
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        fn(n)
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return n / wall, n / max(cpu, 1e-9)


def arena(resolution: tuple[int, int], cycles: int, repeat: int) -> dict[str, float]:
    spec = load_world(None).spec
    spec = replace(spec, camera=replace(spec.camera, resolution=resolution))
    w = ArenaWorld(spec)
    w.reset(seed=0)
    actions = w.actions

    def cycle(n: int) -> None:
        """The same seeded random walk every run: the same views, the same work."""
        w.reset(seed=0)
        pick = np.random.default_rng(0)
        for _ in range(n):
            w.act(actions[pick.integers(len(actions))])

    cycle(10)  # warm up
    out = {}
    out["cycle"], out["cycle per CPU second"] = _best(cycle, cycles, repeat)
    # the parts, over the poses and images of the same walk (mean shift's cost depends
    # on what the camera sees: a few ms facing a wall, four times that at a busy corner)
    w.reset(seed=0)
    rng = np.random.default_rng(0)
    images, poses = [], []
    for _ in range(cycles):
        w.act(actions[rng.integers(len(actions))])
        images.append(w.render("camera").copy())
        poses.append(w.pose)
    k = len(images)

    def drive(n: int) -> None:
        for _ in range(n):
            w.physics.drive(actions[rng.integers(len(actions))], w._rng)

    out["physics"] = best_rate(drive, cycles, repeat)
    bank = w.camera.noise_bank(np.random.default_rng(1))

    def render(n: int) -> None:
        for i in range(n):
            x, y, h = poses[i % k]
            w.camera.render(x, y, h, bank.frame(w._rng) if bank else None)

    out["render"] = best_rate(render, cycles, repeat)

    def meanshift(n: int) -> None:
        for i in range(n):
            vision.segment(images[i % k], spec.vision)

    out["mean shift"] = best_rate(meanshift, cycles, repeat)
    segmented = [vision.segment(img, spec.vision) for img in images]

    def blobs(n: int) -> None:
        for i in range(n):
            vision.blobs(vision.classify(segmented[i % k]), spec.vision.min_blob)

    out["HSV + blobs"] = best_rate(blobs, cycles, repeat)
    return out


def scripted(world, transitions: int, repeat: int) -> float:
    world.reset(seed=0)
    actions = world.actions
    k = len(actions)

    def run(n: int) -> None:
        act = world.act
        for i in range(n):
            act(actions[i % k])

    run(1000)
    return best_rate(run, transitions, repeat)


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--cycles", type=int, default=300, help="arena cycles a run (default 300)")
    ap.add_argument("--transitions", type=int, default=100_000, help="scripted transitions a run")
    ap.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    args = ap.parse_args()
    print(f"one core: {one_core()}")
    if hasattr(os, "getloadavg"):
        print(
            f"load average before the run: {os.getloadavg()[0]:.2f} (other processes slow the figures)"
        )
    first = 0.0
    for res in ((160, 120), (320, 240)):
        r = arena(res, args.cycles, args.repeat)
        first = first or r["cycle"]
        parts = ", ".join(
            f"{k} {1000 / v:.2f} ms" for k, v in r.items() if not k.startswith("cycle")
        )
        print(
            f"arena {res[0]}x{res[1]}: {r['cycle']:.1f} cycles/s "
            f"({1000 / r['cycle']:.2f} ms a cycle of wall-clock time; "
            f"{r['cycle per CPU second']:.1f} per second of this process's CPU time); "
            f"parts (wall clock): {parts}"
        )
    if hasattr(os, "getloadavg"):
        print(f"load average after the arena runs: {os.getloadavg()[0]:.2f}")
    walk = scripted(load_world(WALKTHROUGH), args.transitions, args.repeat)
    print(f"scripted walkthrough (7 scenes, 4 actions): {walk:,.0f} transitions/s")
    big = generate(objects=10, actions=6, constant=3, random=3, noise=0.1, seed=0)
    gen = scripted(big, args.transitions, args.repeat)
    print(
        f"scripted generated (10 objects, 6 actions, 3 constant + 3 random sensors, noisy): {gen:,.0f} transitions/s"
    )
    ok_arena = first >= 70
    print(f"targets (wall clock): arena >= 70 cycles/s at 160x120: {'met' if ok_arena else 'NOT met'}; "
          f"scripted >= 50,000 transitions/s: {'met' if min(walk, gen) >= 50_000 else 'NOT met'}")  # fmt: skip


if __name__ == "__main__":
    main()
