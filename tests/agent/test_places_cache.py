"""The place graph's kept values (issue 37, item 4) give the numbers recomputing them gives.

The place graph keeps a scene's distances to the places (appending the places founded
since), the relevance mask (while ``features_key`` says the same), the places' scaled
values and the reversed edges its Dijkstra walks. Here, on random scenes, relevance that
changes, spans that widen, objects that appear late and edges whose outcomes are
forgotten, each is checked bit for bit against a reference that recomputes everything
from the graph's raw state, as the graph did before it kept anything.
"""

from __future__ import annotations

import heapq
import math

import numpy as np

from engine.agent.places import ATTRS, GOAL, PlaceGraph
from sbl_lang.terms import Percept, Scene

OBJECTS = ("red", "green", "blue", "white", "range", "late")


def ref_distances(pg: PlaceGraph, scene: Scene) -> np.ndarray:
    """The distance of a scene to every place, from raw values, spans and ``features``."""
    m = len(pg.objects)
    present = np.zeros(m, dtype=bool)
    vals = np.full((m, len(ATTRS)), np.nan)
    for p in scene.percepts:
        i = pg.objects.index(p.name)
        present[i] = True
        for k, v in p.attrs:
            if k in ATTRS:
                vals[i, ATTRS.index(k)] = float(v)
    spans = np.array([[pg.span(o, a) for a in ATTRS] for o in pg.objects], dtype=float).reshape(m, len(ATTRS))

    def scale(v: np.ndarray) -> np.ndarray:
        out = v / spans
        j = ATTRS.index("size")
        out[..., j] = np.log(np.maximum(v[..., j], 0.0) + spans[:, j] / 384.0) / 2.0
        return out

    obj = np.array([pg.features(o, "exists") or any(pg.features(o, a) for a in ATTRS) for o in pg.objects],
                   dtype=bool)
    att = np.array([[pg.features(o, a) for a in ATTRS] for o in pg.objects], dtype=bool).reshape(m, len(ATTRS))
    P = pg._present.reshape(len(pg), m)
    V = scale(pg._vals.reshape(len(pg), m, len(ATTRS)))
    v = scale(vals)
    mismatch = (P != present[None, :]) & obj[None, :]
    d = pg.presence * mismatch.sum(axis=1)
    both = P & present[None, :] & obj[None, :]
    diff = np.abs(V - v[None, :, :])
    diff = np.where(both[:, :, None] & att[None, :, :] & ~np.isnan(diff), diff, 0.0)
    return d + diff.sum(axis=(1, 2))


def ref_likely(pg: PlaceGraph, targets: set[int]) -> dict[int, float]:
    """Dijkstra over reversed edges rebuilt from ``edges`` (the graph's way before it kept them)."""
    into: dict[int, list[tuple[int, float]]] = {}
    for (p, _a), out in pg.edges.items():
        total = sum(out.values())
        for q, n in out.items():
            into.setdefault(q, []).append((p, 1.0 + pg.unreliability * -math.log(n / total)))
    if GOAL in targets:
        for (p, _), share in pg.goal_edges.items():
            into.setdefault(GOAL, []).append((p, 1.0 + pg.unreliability * -math.log(share)))
    dist = {t: 0.0 for t in targets}
    if pg.optimism > 0:
        seen = {a for (_, a) in pg.edges}
        for p in range(len(pg)):
            if p not in dist and any((p, a) not in pg.edges for a in seen):
                dist[p] = 1.0 + pg.optimism
    heap = [(c, t) for t, c in sorted(dist.items())]
    heapq.heapify(heap)
    while heap:
        c, q = heapq.heappop(heap)
        if c > dist.get(q, math.inf):
            continue
        for p, w in into.get(q, ()):
            if c + w < dist.get(p, math.inf) - 1e-12:
                dist[p] = c + w
                heapq.heappush(heap, (c + w, p))
    return dist


class Relevance:
    """A ``features`` that changes at random, with the key a place graph keeps its mask by."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self.off: set[tuple[str, str]] = set()
        self.version = 0
        self.asked = 0

    def __call__(self, obj: str, attr: str) -> bool:
        self.asked += 1
        return (obj, attr) not in self.off

    def key(self) -> int:
        return self.version

    def flip(self) -> None:
        feature = (str(self.rng.choice(OBJECTS)), str(self.rng.choice(("exists",) + ATTRS)))
        self.off ^= {feature}
        self.version += 1


def random_scene(rng: np.random.Generator, step: int) -> Scene:
    names = [o for o in OBJECTS if rng.random() < 0.6 and (o != "late" or step > 60)] or ["red"]
    percepts = []
    for name in names:
        if name == "range":
            attrs = (("value", float(rng.integers(0, 255))),)
        else:
            # sizes and places on a coarse grid so scenes repeat and places are shared; y
            # has no declared span (see ``declared``): its span widens as larger values come
            attrs = (("size", float(rng.choice((0, 400, 1600, 6400)) + rng.integers(0, 3))),
                     ("x", float(rng.integers(0, 8) * 20)), ("y", float(rng.integers(0, 4) * (1 + step // 40))))
        percepts.append(Percept(name, attrs))
    return Scene(None, tuple(percepts))


def declared(obj: str, attr: str) -> float | None:
    return {"x": 160.0, "size": 19200.0}.get(attr)


def test_kept_distances_and_places_are_those_recomputed_bit_for_bit():
    for seed in range(4):
        rng = np.random.default_rng(seed)
        rel = Relevance(rng)
        pg = PlaceGraph(radius=0.3, features=rel, features_key=rel.key, declared=declared,
                        optimism=float(seed % 2) * 3.0)
        scenes: list[Scene] = [random_scene(rng, 0)]
        for step in range(160):
            if rng.random() < 0.08:
                rel.flip()
            # the same scene object asked again (as the agent does in a step), an equal
            # scene made anew, or a new one
            r = rng.random()
            scene = scenes[int(rng.integers(len(scenes)))] if r < 0.5 else random_scene(rng, step)
            scenes.append(scene)
            before = scenes[-2]
            pg.add(before, str(rng.choice(("left", "right", "forward"))), scene)
            for s in (scene, before, scenes[int(rng.integers(len(scenes)))]):
                want = ref_distances(pg, s)
                got = pg._scene_distances(s)
                assert got.tobytes() == want.tobytes(), (seed, step)
                assert pg.distances(*pg.vector(s)).tobytes() == want.tobytes()
                near = [int(i) for i in np.nonzero(want <= 0.5)[0][np.argsort(want[want <= 0.5], kind="stable")]]
                assert pg.near(s, 0.5) == near
                assert pg.place_of(s, create=False) == (int(want.argmin()) if want.min() <= pg.radius else None)


def test_reversed_edges_kept_through_forgotten_outcomes_match_a_rebuild():
    for seed in range(6):
        rng = np.random.default_rng(100 + seed)
        pg = PlaceGraph(radius=0.05, memory=3, optimism=float(seed % 3), unreliability=1.0 + 0.5 * (seed % 2))
        for i in range(12):  # twelve places, far apart
            pg.place_of(Scene(None, (Percept("red", (("x", 20.0 * (i % 6)), ("y", 60.0 * (i // 6)))),)))
        assert len(pg) == 12
        actions = ("a", "b", "c", "d")
        for step in range(400):
            p = int(rng.integers(len(pg)))
            # a few outcomes per edge, so they are forgotten and come back (memory 3)
            q = int((p + rng.choice((1, 2, 3, 7))) % len(pg))
            pg.link(p, str(rng.choice(actions[: 2 + seed % 3])), q)
            if step == 200:
                pg.unreliability = 2.0  # changed after edges exist: rebuilt, not patched
            if step % 7 == 0:
                targets = {int(t) for t in rng.choice(len(pg), size=int(rng.integers(1, 4)), replace=False)}
                if rng.random() < 0.3:
                    pg.goal_edges = {k: float(rng.choice((0.25, 0.5, 1.0)))
                                     for k in list(pg.edges)[: int(rng.integers(1, 4))]}
                    targets.add(GOAL)
                got, want = pg._likely(targets), ref_likely(pg, targets)
                assert list(got.items()) == list(want.items()), (seed, step)
                assert all(a.hex() == b.hex() for a, b in zip(got.values(), want.values()))


def test_the_mask_is_asked_again_only_when_its_key_changes():
    rng = np.random.default_rng(7)
    rel = Relevance(rng)
    pg = PlaceGraph(features=rel, features_key=rel.key, declared=declared)
    a, b = random_scene(rng, 0), random_scene(rng, 1)
    pg.add(a, "left", b)
    asked = rel.asked
    for _ in range(5):
        pg.place_of(a, create=False)
        pg.near(b, 1.0)
    assert rel.asked == asked  # the relevance did not change: not asked again
    rel.flip()
    assert ref_distances(pg, a).tobytes() == pg._scene_distances(a).tobytes()
    assert rel.asked > asked
    # without a key the graph cannot know when relevance changes: it asks every time
    plain = PlaceGraph(features=rel, declared=declared)
    plain.add(a, "left", b)
    asked = rel.asked
    plain.place_of(a, create=False)
    plain.place_of(a, create=False)
    assert rel.asked > asked


def test_dijkstra_stopped_where_asked_gives_final_costs_and_goes_on_as_one_run():
    for seed in range(6):
        rng = np.random.default_rng(200 + seed)
        pg = PlaceGraph(radius=0.05, optimism=float(seed % 3), unreliability=1.0 + 0.5 * (seed % 2))
        for i in range(30):
            pg.place_of(Scene(None, (Percept("red", (("x", 20.0 * (i % 6)), ("y", 24.0 * (i // 6)))),)))
        for _ in range(150):
            p = int(rng.integers(len(pg)))
            pg.link(p, str(rng.choice(("a", "b", "c"))), int((p + rng.choice((1, 2, 5, 11))) % len(pg)))
        targets = {int(t) for t in rng.choice(len(pg), size=2, replace=False)}
        want = ref_likely(pg, targets)
        state = pg._backward(targets)
        for _ in range(4):  # asked for a few places at a time, as best_action asks
            needed = {int(q) for q in rng.choice(len(pg), size=3, replace=False)}
            got = state.settle(needed)
            for q in needed:
                assert (q in got) == (q in want) and (q not in want or got[q].hex() == want[q].hex())
        assert list(state.settle(None).items()) == list(want.items())


def test_best_action_reads_only_final_costs():
    """best_action with the Dijkstra run only as far as it needs chooses as with it run through."""
    chosen = 0
    for seed in range(3):
        rng = np.random.default_rng(300 + seed)
        pg = PlaceGraph(radius=0.3, declared=declared, optimism=float(seed) * 3.0, slack=0.3)
        scenes = [random_scene(rng, 0)]
        for step in range(120):
            scene = scenes[int(rng.integers(len(scenes)))] if rng.random() < 0.5 else random_scene(rng, step)
            pg.add(scenes[-1], str(rng.choice(("left", "right", "forward"))), scene)
            scenes.append(scene)
            if step % 5:
                continue
            targets = {int(t) for t in rng.choice(len(pg), size=int(rng.integers(1, 4)), replace=False)}
            got = pg.best_action(scenes[-1], targets, ("left", "right", "forward"), reach=2.0)
            pg._steps.clear()
            pg.steps_to(targets)  # the same key, now run through: best_action reads the whole dict
            again = pg.best_action(scenes[-1], targets, ("left", "right", "forward"), reach=2.0)
            assert got == again
            chosen += got is not None
    assert chosen > 10  # the comparison is of steps, not only of Nones
