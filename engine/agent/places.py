"""The places the agent has seen and the actions that lead between them.

The learned rules say *what* an action does to each feature; planning a route
to a goal scene also needs to know *where* an action leads, several actions
ahead, which a greedy descent on scene differences does poorly (a robot that
must turn away from a wall to reach it has to get farther before it gets
closer). So the agent also abstracts its experience into places: each scene
it perceives joins the first known place whose first scene looks like it (the
planner's scene distance below ``radius``), or founds a new place; each action
adds an edge from the place before to the place after. A plan is then a
shortest path in actions from the current place to a place of the goal scene
(goal regression over place transitions), replanned after every action.

Scenes become vectors once (log sizes, locations and values per object,
presence as a mask), so matching a scene against every place is one numpy
expression. What a step asks again is kept until what it depends on changes
(issue 37, a whole run near the world's floor): a scene's vector and its
distances to the places (the places founded since are appended, rows are
independent), the relevance mask (while ``features_key`` says the same), the
places' scaled values (a new place appends its row) and the reversed edges
Dijkstra walks (``link`` updates the one edge that changed). Each gives the
same numbers, bit for bit, as recomputing it (tests/agent/test_places_cache.py).
"""

from __future__ import annotations

import bisect
import heapq
import math
from collections import Counter, deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np

from sbl_lang.terms import Scene

from .body import REFERENCE_SPANS

ATTRS = ("size", "x", "y", "value")
#: the virtual place an edge of ``goal_edges`` leads to: the goal itself, wherever it looks like
GOAL = -1
#: the spans a place graph made without a body measures by: a 160 x 120 image
IMAGE_SPANS = {k: REFERENCE_SPANS[k] for k in ("x", "y", "size")}


def new_place(new_of: np.ndarray, p: int) -> int | None:
    """Place ``p``'s number after :meth:`PlaceGraph.forget` renumbered the places (``new_of``,
    old -> new, -1 forgotten): None if it was forgotten (or is no place of ``new_of``);
    GOAL stays GOAL."""
    if p == GOAL:
        return GOAL
    if not 0 <= p < len(new_of) or new_of[p] < 0:
        return None
    return int(new_of[p])


@dataclass
class PlaceGraph:
    """Places (clusters of similar scenes) and the action edges between them.

    ``radius`` is the scene distance within which a scene belongs to a place;
    ``features(obj, attr)`` says which features count (the relevant ones).
    """

    radius: float = 0.35
    presence: float = 1.0
    unreliability: float = 1.0
    #: the declared span of an attribute (None: not declared), ``declared(obj, attr)``; the
    #: agent passes its body's (engine/agent/body.py); a graph made alone measures as in a
    #: 160 x 120 image. An attribute with no declared span is scaled by the span seen so far
    #: (a value by ``value_span``)
    declared: Callable[[str, str], float | None] = lambda obj, attr: IMAGE_SPANS.get(attr)
    #: the span of a scalar ``value`` that no range declares
    value_span: float = REFERENCE_SPANS["value"]
    features: Callable[[str, str], bool] = lambda obj, attr: True
    objects: list[str] = field(default_factory=list)
    _present: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), dtype=bool))
    _vals: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, len(ATTRS))))
    edges: dict[tuple[int, str], Counter] = field(default_factory=dict)
    visits: list[int] = field(default_factory=list)
    #: how many of the latest outcomes of an action from a place are kept: a world
    #: that changes (two actions swapped) is believed after a few contradictions
    memory: int = 4
    #: how much farther than the nearest place a place may be and still vote
    slack: float = 0.08
    #: how the cost to the goal is computed: "expected" (value iteration over the
    #: observed outcomes, a stochastic shortest path) or "likely" (Dijkstra over
    #: each outcome at ``1 - log p``, optimistic about rare outcomes)
    values: str = "likely"
    #: in "expected" values, the actions still to go after reaching a place with no known way on
    stranded: float = 60.0
    #: optimism under uncertainty (0: off): an action never taken from a place is assumed
    #: to lead to a place this many actions from the goal
    optimism: float = 0.0
    #: for each edge, its latest outcomes: (the place it led to, whether it left the scene
    #: unchanged), the last ``memory`` of them
    _recent: dict = field(default_factory=dict)
    #: the edges that brought the goal signal, ``(place, action) -> share of their latest
    #: outcomes that did``; they lead to the virtual place GOAL when it is among the targets
    #: (the agent sets them where a goal place is a look-alike of places without the goal)
    goal_edges: dict = field(default_factory=dict)
    _version: int = 0
    _steps: dict = field(default_factory=dict)
    #: the spans of every object's attributes and the places' scaled values, kept until they change
    _spans: np.ndarray | None = None
    _scaled: np.ndarray | None = None
    #: the lowest and highest raw value seen of each attribute (for spans no range declares)
    _seen: dict = field(default_factory=dict)
    #: what ``features`` answers depends on, ``features_key()`` (None: unknown, the mask is
    #: asked again every time); the agent passes its relevance table's state
    features_key: Callable[[], object] | None = None
    # ---- kept until what they depend on changes (see the module's docstring)
    #: bumped whenever the spans (hence every scaled value) may have changed
    _scale_version: int = 0
    _index: dict = field(default_factory=dict)
    _indexed: int = -1
    #: (key, objects' mask, attributes' mask, version): the version is bumped when the mask changes
    _mask_cache: tuple | None = None
    #: id(scene) -> (scene, objects, present, vals), the latest few scenes
    _vectors: dict = field(default_factory=dict)
    #: id(scene) -> (scene, token, places measured, distances, scaled values)
    _dists: dict = field(default_factory=dict)
    #: the reversed edges: place -> [(edge's position in ``edges``, from place, step cost)],
    #: in the order of ``edges``; ``_epos`` the positions, ``_tried`` the actions known per place
    _into: dict = field(default_factory=dict)
    _epos: dict = field(default_factory=dict)
    _into_unreliability: float | None = None
    _tried: list = field(default_factory=list)
    _acts: set = field(default_factory=set)
    #: ``untried``'s answer: [actions, ``forgotten`` then, places then, the places]
    _untried: list | None = None
    # ---- a bounded memory (issue 37: a life of any length keeps time per step bounded)
    #: the most places kept (None: no bound). When a transition would pass it, the places
    #: visited longest ago are forgotten, ``forget_share`` of the capacity at once (the
    #: places ``protected()`` names aside), with every edge from or to them, and the places
    #: after them renumbered in their order; each of ``renumbered`` is then called with the
    #: array old place -> new place (-1: forgotten), for what others keep by place
    capacity: int | None = None
    forget_share: float = 0.25
    protected: Callable[[], Iterable[int]] = lambda: ()
    renumbered: list = field(default_factory=list)
    #: the transition count at each place's latest visit (founded, left or entered)
    _last: list = field(default_factory=list)
    _clock: int = 0
    #: how many places were forgotten so far
    forgotten: int = 0
    #: for each place, the places known when it was founded whose first scene lies within
    #: ``similar_radius`` of its own, with the distances (nearest first, at most 3): where the noise of a world
    #: founds a new place for a view a little off a known one, what was done from the known
    #: one stands in (engine/agent/history.py); 0: none kept
    similar_radius: float = 0.0
    similar: list = field(default_factory=list)

    def __len__(self) -> int:
        return self._present.shape[0]

    # ---- vectors
    def _grow(self, names: Iterable[str]) -> None:
        known = self._object_index()
        new = [n for n in names if n not in known]
        if not new:
            return
        self.objects.extend(new)
        k = len(new)
        n = len(self)
        old = len(self.objects) - k
        self._present = np.concatenate(
            [self._present.reshape(n, old), np.zeros((n, k), dtype=bool)], axis=1)
        self._vals = np.concatenate(
            [self._vals.reshape(n, old, len(ATTRS)), np.full((n, k, len(ATTRS)), np.nan)], axis=1)
        self._rescale()

    def _object_index(self) -> dict:
        """Object name -> its first column (``objects.index``)."""
        if self._indexed != len(self.objects):
            self._index = {}
            for i, o in enumerate(self.objects):
                self._index.setdefault(o, i)
            self._indexed = len(self.objects)
        return self._index

    def _rescale(self) -> None:
        self._spans = self._scaled = None
        self._scale_version += 1

    def vector(self, scene: Scene) -> tuple[np.ndarray, np.ndarray]:
        """A scene as vectors over the objects known (presence, raw values); read-only, and
        the same arrays while the scene and the objects are (a scene asked again has been
        measured: it adds no object and widens no span)."""
        hit = self._vectors.get(id(scene))
        if hit is not None and hit[0] is scene and hit[1] == len(self.objects):
            return hit[2], hit[3]
        self._grow(p.name for p in scene.percepts)
        m = len(self.objects)
        index = self._object_index()
        present = np.zeros(m, dtype=bool)
        vals = np.full((m, len(ATTRS)), np.nan)
        for p in scene.percepts:
            i = index[p.name]
            present[i] = True
            for k, v in p.attrs:
                if k in ATTRS:
                    j = ATTRS.index(k)
                    vals[i, j] = float(v)
                    self._see(k, float(v))
        present.setflags(write=False)
        vals.setflags(write=False)
        if len(self._vectors) >= 8:
            del self._vectors[next(iter(self._vectors))]
        self._vectors[id(scene)] = (scene, len(self.objects), present, vals)
        return present, vals

    # ---- scales
    def _see(self, attr: str, v: float) -> None:
        lo, hi = self._seen.get(attr, (v, v))
        if v < lo or v > hi:
            self._seen[attr] = (min(lo, v), max(hi, v))
            self._rescale()
        elif attr not in self._seen:
            self._seen[attr] = (v, v)

    def span(self, obj: str, attr: str) -> float:
        """The span an attribute is scaled by: the declared one, else (a value) ``value_span``,
        else the span seen so far (at least 1)."""
        d = self.declared(obj, attr)
        if d is not None and d > 0:
            return float(d)
        if attr == "value":
            return self.value_span
        lo, hi = self._seen.get(attr, (0.0, 0.0))
        return max(hi - lo, 1.0)

    def _span_array(self) -> np.ndarray:
        m = len(self.objects)
        if self._spans is None or self._spans.shape[0] != m:
            self._spans = np.array([[self.span(o, a) for a in ATTRS] for o in self.objects],
                                   dtype=float).reshape(m, len(ATTRS))
            self._scaled = None
        return self._spans

    def _scale_vals(self, vals: np.ndarray) -> np.ndarray:
        """Raw values (..., objects, attributes) in the measure of distances: a size as
        ``log(size + span/384) / 2`` (50 pixels in a 160 x 120 image), every other
        attribute over its span."""
        spans = self._span_array()
        m = vals.shape[-2]
        spans = spans[:m]
        out = vals / spans
        j = ATTRS.index("size")
        out[..., j] = np.log(np.maximum(vals[..., j], 0.0) + spans[:, j] / 384.0) / 2.0
        return out

    def _places_scaled(self) -> np.ndarray:
        self._span_array()
        if self._scaled is None or self._scaled.shape != self._vals.shape:
            self._scaled = self._scale_vals(self._vals.reshape(len(self), len(self.objects), len(ATTRS)))
        return self._scaled

    def _mask(self) -> tuple[np.ndarray, np.ndarray]:
        """Which objects and which of their attributes count (relevance may change): asked of
        ``features`` again only when ``features_key()`` or the objects changed."""
        return self._masked()[:2]

    def _masked(self) -> tuple[np.ndarray, np.ndarray, int]:
        """``_mask()`` and its version (bumped whenever the mask changes)."""
        key = None if self.features_key is None else (len(self.objects), self.features_key())
        cached = self._mask_cache
        if key is not None and cached is not None and cached[0] == key:
            return cached[1], cached[2], cached[3]
        obj = np.array([self.features(o, "exists") or any(self.features(o, a) for a in ATTRS)
                        for o in self.objects], dtype=bool)
        att = np.array([[self.features(o, a) for a in ATTRS] for o in self.objects],
                       dtype=bool).reshape(len(self.objects), len(ATTRS))
        if (cached is not None and cached[1].shape == obj.shape and cached[2].shape == att.shape
                and np.array_equal(cached[1], obj) and np.array_equal(cached[2], att)):
            obj, att, version = cached[1], cached[2], cached[3]  # distances kept still hold
        else:
            obj.setflags(write=False)
            att.setflags(write=False)
            version = 0 if cached is None else cached[3] + 1
        self._mask_cache = (key, obj, att, version)
        return obj, att, version

    def distances(self, present: np.ndarray, vals: np.ndarray) -> np.ndarray:
        """The scene distance from one vector to every place's first scene."""
        if len(self) == 0:
            return np.zeros(0)
        present, vals = self._padded(present, vals)
        return self._distance(self._present, self._places_scaled(), present, self._scale_vals(vals))

    def _scene_distances(self, scene: Scene) -> np.ndarray:
        """``distances(*vector(scene))``, read-only, kept for the latest few scenes: the places
        founded since are measured and appended (a row depends on its place alone) while
        the objects, the spans, the mask and ``presence`` are as they were."""
        present, vals = self.vector(scene)
        n = len(self)
        if n == 0:
            return np.zeros(0)
        P, V = self._present, self._places_scaled()
        obj, att, masked = self._masked()
        token = (len(self.objects), self._scale_version, masked, self.presence)
        hit = self._dists.get(id(scene))
        if hit is not None and hit[0] is scene and hit[1] == token and hit[2] <= n:
            done, d, scaled = hit[2], hit[3], hit[4]
            if done == n:
                return d
            d = np.concatenate([d, self._distance(P[done:], V[done:], present, scaled, (obj, att))])
        else:
            present, vals = self._padded(present, vals)
            scaled = self._scale_vals(vals)
            d = self._distance(P, V, present, scaled, (obj, att))
        d.setflags(write=False)
        if hit is None and len(self._dists) >= 8:
            del self._dists[next(iter(self._dists))]
        self._dists[id(scene)] = (scene, token, n, d, scaled)
        return d

    def between(self, a: Scene, b: Scene) -> float:
        """The scene distance between two scenes, in the measure places are made with."""
        pa, va = self.vector(a)
        pb, vb = self.vector(b)
        pa, va = self._padded(pa, va)
        pb, vb = self._padded(pb, vb)
        return float(self._distance(pa[None, :], self._scale_vals(va)[None, :, :], pb,
                                    self._scale_vals(vb))[0])

    def change(self, before: Scene, after: Scene) -> dict[tuple[str, str], float]:
        """What changed from one scene to the next: {(object, attribute): the difference in the
        measure of distances}, for every attribute of an object seen in both (relevance aside:
        what an action does, not what the goal needs)."""
        pa, va = self._padded(*self.vector(before))
        pb, vb = self._padded(*self.vector(after))
        diff = self._scale_vals(vb) - self._scale_vals(va)
        both = pa & pb
        out: dict[tuple[str, str], float] = {}
        for i in np.flatnonzero(both):
            for j, attr in enumerate(ATTRS):
                v = diff[i, j]
                if not math.isnan(v):
                    out[(self.objects[i], attr)] = float(v)
        return out

    def change_size(self, before: Scene, after: Scene,
                    change: dict[tuple[str, str], float] | None = None) -> float:
        """How much a scene changed, relevance aside: the sum of :meth:`change`'s sizes and
        ``presence`` for each object seen in one of the two only (``change``: that of the
        two scenes, when the caller has it already)."""
        pa, _ = self._padded(*self.vector(before))
        pb, _ = self._padded(*self.vector(after))
        if change is None:
            change = self.change(before, after)
        return (sum(abs(v) for v in change.values())
                + self.presence * float(np.count_nonzero(pa != pb)))

    def _padded(self, present: np.ndarray, vals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A scene vector made before objects were added, widened to every object known now."""
        m = len(self.objects)
        if present.shape[0] == m and vals.shape[0] == m:
            return present, vals
        present = np.pad(present, (0, m - present.shape[0]))
        vals = np.pad(vals, ((0, m - vals.shape[0]), (0, 0)), constant_values=np.nan)
        return present, vals

    def _distance(self, P: np.ndarray, V: np.ndarray, present: np.ndarray, vals: np.ndarray,
                  mask: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """The distance from one scene vector to each of the rows ``P``, ``V``."""
        obj, att = mask if mask is not None else self._mask()
        mismatch = (P != present[None, :]) & obj[None, :]
        d = self.presence * mismatch.sum(axis=1)
        both = P & present[None, :] & obj[None, :]
        diff = np.abs(V - vals[None, :, :])
        diff = np.where(both[:, :, None] & att[None, :, :] & ~np.isnan(diff), diff, 0.0)
        return d + diff.sum(axis=(1, 2))

    # ---- learning
    def place_of(self, scene: Scene, create: bool = True) -> int | None:
        d = self._scene_distances(scene)
        if d.size and d.min() <= self.radius:
            return int(d.argmin())
        if not create:
            return None
        if self.similar_radius > 0 and d.size:
            near = np.argsort(d, kind="stable")[:3]
            self.similar.append(tuple((int(i), float(d[i])) for i in near if d[i] <= self.similar_radius))
        else:
            self.similar.append(())
        present, vals = self.vector(scene)
        m = len(self.objects)
        n = len(self)
        self._present = np.vstack([self._present.reshape(n, m), present[None, :]])
        self._vals = np.concatenate([self._vals.reshape(n, m, len(ATTRS)), vals[None, :, :]], axis=0)
        if self._scaled is not None and self._spans is not None and self._scaled.shape == (n, m, len(ATTRS)):
            # the new place's row alone (values scale elementwise, the spans are as they were)
            self._scaled = np.concatenate([self._scaled, self._scale_vals(vals[None, :, :])], axis=0)
        else:
            self._scaled = None
        self.visits.append(0)
        self._last.append(self._clock)
        return len(self) - 1

    def add(self, before: Scene, action: str, after: Scene) -> tuple[int, int]:
        """Learn one transition: the places of both scenes and the edge between them (the
        places visited longest ago forgotten first if two new ones would pass ``capacity``)."""
        self._clock += 1
        if self.capacity is not None and len(self) + 2 > self.capacity:
            self.forget()
        p = self.place_of(before)
        q = self.place_of(after)
        assert p is not None and q is not None
        return self.link(p, action, q, idle=after == before)

    def forget(self) -> np.ndarray:
        """Forget the ``forget_share`` of ``capacity`` places visited longest ago (ties: the
        older place first), not those ``protected()`` names, with their edges; the rest keep
        their order. Returns the array old place -> new place (-1: forgotten), which each
        callback of ``renumbered`` is given too."""
        n = len(self)
        k = max(1, int((self.capacity or n) * self.forget_share))
        keep = set(self.protected())
        order = sorted((p for p in range(n) if p not in keep), key=lambda p: (self._last[p], p))
        gone = np.zeros(n, dtype=bool)
        gone[order[:k]] = True
        kept = np.flatnonzero(~gone)
        new_of = np.full(n, -1, dtype=np.int64)
        new_of[kept] = np.arange(len(kept))
        m = len(self.objects)
        self._present = self._present.reshape(n, m)[kept]
        self._vals = self._vals.reshape(n, m, len(ATTRS))[kept]
        if self._scaled is not None and self._scaled.shape[0] == n:
            self._scaled = self._scaled[kept]
        else:
            self._scaled = None
        self.visits = [self.visits[p] for p in kept]
        self.similar = [tuple((int(new_of[q]), d) for q, d in self.similar[p] if new_of[q] >= 0)
                        for p in kept]
        self._last = [self._last[p] for p in kept]

        edges, recent = {}, {}
        for p, a in self.edges:  # in their order; an edge is the count of its outcomes
            if gone[p]:
                continue
            outcomes = deque(((q2, i) for q, i in self._recent[(p, a)]
                              if (q2 := new_place(new_of, q)) is not None), maxlen=self.memory)
            if outcomes:
                key = (int(new_of[p]), a)
                recent[key] = outcomes
                edges[key] = Counter(q for q, _ in outcomes)
        self.edges, self._recent = edges, recent
        self.goal_edges = {(int(new_of[p]), a): v for (p, a), v in self.goal_edges.items() if not gone[p]}
        self._steps.clear()
        self._dists.clear()
        self._into_unreliability = None  # the reversed edges rebuilt from ``edges``
        self._version += 1
        self.forgotten += int(gone.sum())
        for callback in self.renumbered:
            callback(new_of)
        return new_of

    def link(self, p: int, action: str, q: int, idle: bool = False) -> tuple[int, int]:
        """Record that ``action`` led from place ``p`` to place ``q`` (the latest outcomes are kept);
        ``idle``: it left the scene exactly as it was."""
        seen = self._recent.setdefault((p, action), deque(maxlen=self.memory))
        seen.append((q, bool(idle)))
        old = self.edges.get((p, action))
        new = self.edges[(p, action)] = Counter(q2 for q2, _ in seen)
        self.visits[q] += 1
        self._last[p] = self._last[q] = self._clock
        if new != old:  # the costs read only the counts: the same counts, the same costs
            self._relink((p, action), old, new)
            self._version += 1
        if old is None and self._untried is not None:
            acts, _, _, places = self._untried
            if p in places and all((p, a) in self.edges for a in acts):
                places.discard(p)
        return p, q

    def untried(self, actions: Iterable[str]) -> set[int]:
        """The places some of ``actions`` was never taken from (the edge of the known
        world), kept as edges and places are added (the set itself: do not change it)."""
        acts = tuple(actions)
        c = self._untried
        edges = self.edges
        if c is None or c[0] != acts or c[1] != self.forgotten:
            places = {p for p in range(len(self)) if any((p, a) not in edges for a in acts)}
            self._untried = [acts, self.forgotten, len(self), places]
            return places
        _, _, n, places = c
        for p in range(n, len(self)):  # places made since
            if any((p, a) not in edges for a in acts):
                places.add(p)
        c[2] = len(self)
        return places

    def _relink(self, edge: tuple[int, str], old: Counter | None, new: Counter) -> None:
        """Keep the reversed edges (``_likely``'s) as ``edges`` now are, one edge having changed."""
        if self._into_unreliability != self.unreliability or len(self._epos) + (old is None) != len(self.edges):
            self._into_unreliability = None  # rebuilt from ``edges`` when next needed
            return
        p = edge[0]
        if old is None:
            self._epos[edge] = len(self._epos)
            self._acts.add(edge[1])
            while len(self._tried) <= p:
                self._tried.append(0)
            self._tried[p] += 1
        pos = self._epos[edge]
        total = sum(new.values())
        for q in old or ():
            if q not in new:
                into = self._into[q]
                del into[bisect.bisect_left(into, (pos,))]
        for q, n in new.items():
            entry = (pos, p, 1.0 + self.unreliability * -math.log(n / total))
            into = self._into.setdefault(q, [])
            i = bisect.bisect_left(into, (pos,))
            if old is not None and q in old:
                into[i] = entry
            else:
                into.insert(i, entry)

    def _reversed(self) -> dict:
        """The reversed edges, rebuilt from ``edges`` when they were not kept up to date."""
        if self._into_unreliability != self.unreliability or len(self._epos) != len(self.edges):
            self._into, self._epos, self._tried, self._acts = {}, {}, [], set()
            for pos, ((p, a), out) in enumerate(self.edges.items()):
                self._epos[(p, a)] = pos
                self._acts.add(a)
                while len(self._tried) <= p:
                    self._tried.append(0)
                self._tried[p] += 1
                total = sum(out.values())
                for q, n in out.items():
                    self._into.setdefault(q, []).append(
                        (pos, p, 1.0 + self.unreliability * -math.log(n / total)))
            self._into_unreliability = self.unreliability
        return self._into

    def idle(self, p: int, action: str) -> bool:
        """Whether every remembered outcome of ``action`` from place ``p`` left the scene unchanged."""
        seen = self._recent.get((p, action))
        return bool(seen) and all(i for _, i in seen)

    def near(self, scene: Scene, radius: float) -> list[int]:
        """The places whose first scene is within ``radius`` of a scene, nearest first."""
        d = self._scene_distances(scene)
        idx = np.nonzero(d <= radius)[0]
        return [int(i) for i in idx[np.argsort(d[idx], kind="stable")]]

    # ---- planning
    def route(
        self, start: int, goals: set[int], actions: Iterable[str], allowed: Callable[[int, str], bool] | None = None
    ) -> list[str] | None:
        """The cheapest action sequence from ``start`` to a goal place.

        Each step costs one action plus ``-log`` of how often that action led
        from that place to that next place, so routes keep to the transitions
        that have been reliable (noise and places that look alike make others).
        """
        if start in goals:
            return []
        actions = tuple(actions)
        best = {start: 0.0}
        prev: dict[int, tuple[int, str]] = {}
        heap: list[tuple[float, int, int]] = [(0.0, 0, start)]
        tick = 0
        while heap:
            cost, _, p = heapq.heappop(heap)
            if cost > best.get(p, math.inf):
                continue
            if p in goals:
                path = []
                q = p
                while q != start:
                    q, a2 = prev[q]
                    path.append(a2)
                return path[::-1]
            for a in actions:
                if allowed is not None and not allowed(p, a):
                    continue
                out = self.edges.get((p, a))
                if not out:
                    continue
                total = sum(out.values())
                for q, n in out.items():
                    c = cost + 1.0 + self.unreliability * -math.log(n / total)
                    if c < best.get(q, math.inf) - 1e-12:
                        best[q] = c
                        prev[q] = (p, a)
                        tick += 1
                        heapq.heappush(heap, (c, tick, q))
        return None


    # ---- regression from the goal
    def steps_to(self, targets: set[int]) -> dict[int, float]:
        """Backward from the goal places: the expected cost of reaching them from every place.

        ``values`` says how (see :meth:`_likely` and :meth:`_expected`); the answer
        is remembered until the graph changes.
        """
        return self._steps_of(targets).settle(None)

    def _steps_of(self, targets: set[int]) -> _Settled | _Backward:
        """The costs to the goal places as far as computed, kept until the graph changes."""
        edges = frozenset(self.goal_edges.items()) if GOAL in targets else frozenset()
        key = (frozenset(targets), self._version, edges)
        found = self._steps.get(key)
        if found is None:
            found = (_Settled(self._expected(targets)) if self.values == "expected"
                     else self._backward(targets))
            if len(self._steps) > 16:
                self._steps.clear()
            self._steps[key] = found
        return found

    def _likely(self, targets: set[int]) -> dict[int, float]:
        """Dijkstra over the reversed edges; a step costs one action plus ``-log`` of
        how often it led where it is taken to lead."""
        return self._backward(targets).settle(None)

    def _backward(self, targets: set[int]) -> _Backward:
        """``_likely``'s Dijkstra, begun: run as far as the places asked of it need."""
        into = self._reversed()
        goal_into = None
        if GOAL in targets:
            goal_into = list(into.get(GOAL, ()))
            for (p, _), share in self.goal_edges.items():
                goal_into.append((0, p, 1.0 + self.unreliability * -math.log(share)))
        dist = {t: 0.0 for t in targets}
        if self.optimism > 0:
            # the places (in order) with an action not yet taken from them that was taken somewhere
            n = len(self)
            tried = np.zeros(n, dtype=np.int64)
            known = min(n, len(self._tried))
            tried[:known] = self._tried[:known]
            untried = dict.fromkeys(np.flatnonzero(tried < len(self._acts)).tolist(), 1.0 + self.optimism)
            for t in dist:
                untried.pop(t, None)
            dist.update(untried)
        # no two entries are ever equal (a place is pushed again only at a lower cost), so
        # the heap pops in one order however it was laid out
        heap = list(zip(dist.values(), dist.keys()))
        heapq.heapify(heap)
        # a place's cost is final once it is taken off the heap when every step costs more
        # than nothing (at least 1 while ``unreliability`` >= 0)
        return _Backward(into, goal_into, dist, heap, final=self.unreliability >= 0)

    def _expected(self, targets: set[int], sweeps: int = 200) -> dict[int, float]:
        """Value iteration: V(p) = min over actions of 1 + sum_q P(q | p, a) V(q), V = 0 on a target.

        An outcome whose value is unknown (a place with no known way to the
        goal) counts ``stranded`` actions. Places with no path to a target are
        left out (infinite).
        """
        n = len(self)
        if n == 0 or not self.edges:
            return {t: 0.0 for t in targets}
        grp, dst, prob = [], [], []
        groups: list[int] = []
        for g, ((p, a), out) in enumerate(sorted(self.edges.items())):
            total = sum(out.values())
            groups.append(p)
            for q, c in out.items():
                grp.append(g)
                dst.append(q)
                prob.append(c / total)
        grp_a = np.array(grp)
        dst_a = np.array(dst)
        prob_a = np.array(prob)
        owner = np.array(groups)
        tmask = np.zeros(n, dtype=bool)
        tmask[[t for t in targets if t < n]] = True
        reach = tmask.copy()  # places with a known path to a target
        for _ in range(n):
            hit = np.zeros(len(groups), dtype=bool)
            np.logical_or.at(hit, grp_a, reach[dst_a])
            new = reach.copy()
            new[owner[hit]] = True
            if (new == reach).all():
                break
            reach = new
        V = np.where(tmask, 0.0, np.where(reach, float(self.stranded), np.inf))
        for _ in range(sweeps):
            outcome = np.where(np.isfinite(V[dst_a]), V[dst_a], self.stranded)
            q = np.zeros(len(groups))
            np.add.at(q, grp_a, prob_a * outcome)
            q += 1.0
            best = np.full(n, np.inf)
            np.minimum.at(best, owner, q)
            newV = np.where(tmask, 0.0, np.where(reach, best, np.inf))
            if np.allclose(newV[reach], V[reach], atol=1e-6):
                V = newV
                break
            V = newV
        return {int(i): float(V[i]) for i in np.nonzero(np.isfinite(V))[0]}

    def best_action(
        self, scene: Scene, targets: set[int], actions: Iterable[str], neighbours: int = 5,
        reach: float = 1.0, allowed: Callable[[str], bool] | None = None,
    ) -> tuple[str, float] | None:
        """Greedy step towards the goal places, generalised over the places that look like here.

        The nearest known places (up to ``neighbours`` of them, within ``reach``
        and no more than ``slack`` farther than the nearest) vote, by how much
        they look like the current scene, for the action whose known outcomes
        from them are closest to the goal. Returns the action and its
        expected cost to the goal, or None when no known place near here leads there.
        An action whose every known outcome from a place left the scene exactly as it
        was (a ``forward`` into a wall) gets no vote from it, so a place with nothing else
        known gives no step rather than the same idle action again and again (a step
        that stays in a place but changes the scene still counts).
        """
        if not targets or len(self) == 0:
            return None
        d = self._scene_distances(scene)
        order = np.argsort(d, kind="stable")[:neighbours]
        scores: dict[str, list[float]] = {}
        nearest = float(d[order[0]]) if len(order) else math.inf
        # the costs of the outcomes the nearest places' edges lead to are all it reads
        actions = tuple(actions)
        needed: set[int] = set()
        for i in order:
            i = int(i)
            if d[i] > reach or d[i] > nearest + self.slack or i in targets:
                break
            for a in actions:
                needed.update(self.edges.get((i, a), ()))
        dist = self._steps_of(targets).settle(needed)
        for i in order:
            i = int(i)
            if d[i] > reach or d[i] > nearest + self.slack:
                break
            w = math.exp(-d[i] / 0.1)
            if i in targets:
                return None  # here already, as far as the places tell
            for a in actions:
                if allowed is not None and not allowed(a):
                    continue
                out = self.edges.get((i, a))
                if not out:
                    if self.optimism > 0:
                        acc = scores.setdefault(a, [0.0, 0.0])
                        acc[0] += w * (1.0 + self.optimism)
                        acc[1] += w
                    continue
                if self.idle(i, a):
                    continue  # it only ever left the scene as it was: it cannot lead on
                total = sum(out.values())
                hit = self.goal_edges.get((i, a), 0.0) if GOAL in targets else 0.0
                if not hit and not any(q in dist for q in out):
                    continue
                missing = self.stranded if self.values == "expected" else math.inf
                exp = sum(n / total * dist.get(q, missing) for q, n in out.items())
                if hit:  # it brought the goal signal that often: the rest as its outcomes say
                    exp = (1.0 - hit) * (exp if math.isfinite(exp) else self.stranded)
                if math.isinf(exp):
                    continue
                acc = scores.setdefault(a, [0.0, 0.0])
                acc[0] += w * (1.0 + exp)
                acc[1] += w
        if not scores:
            return None
        best = min(scores, key=lambda a: (scores[a][0] / scores[a][1], tuple(actions).index(a)))
        return best, scores[best][0] / scores[best][1]




class _Settled:
    """Costs to the goal computed all at once (value iteration)."""

    def __init__(self, dist: dict[int, float]) -> None:
        self.dist = dist

    def settle(self, needed: set[int] | None) -> dict[int, float]:
        return self.dist


class _Backward:
    """Dijkstra from the goal places over the reversed edges, run only as far as asked.

    ``settle(needed)`` pops places until every place of ``needed`` has been taken off
    the heap (its cost final) or the heap is empty; ``settle(None)`` runs to the end.
    Stopping and going on later pops and relaxes in the very order one run does, so the
    costs (and the dict's order) are those of one run; a place not yet taken off may
    hold a cost not yet final, so only the places asked for are to be read.
    """

    def __init__(self, into: dict, goal_into: list | None, dist: dict[int, float],
                 heap: list[tuple[float, int]], final: bool) -> None:
        self.into, self.goal_into, self.dist, self.heap, self.final = into, goal_into, dist, heap, final
        self.settled: set[int] = set()

    def settle(self, needed: set[int] | None) -> dict[int, float]:
        heap, dist, settled = self.heap, self.dist, self.settled
        if not heap:
            return dist
        left = None if needed is None or not self.final else {q for q in needed if q not in settled}
        if left is not None and not left:
            return dist
        into, goal_into = self.into, self.goal_into
        pop, push, get = heapq.heappop, heapq.heappush, dist.get
        inf = math.inf
        # the least cost among ``left``: until the heap's top reaches it, none of them is
        # final, so ``left`` is filtered only then (the same stop as filtering every pop)
        bound = -inf if left is None else min((get(q, inf) for q in left), default=inf)
        while heap:
            if left is not None and heap[0][0] >= bound:
                # a cost at most the heap's top is final already (every step costs at least 1)
                top = heap[0][0]
                left = {q for q in left if get(q, inf) > top}
                if not left:
                    break
                bound = min(get(q, inf) for q in left)
            c, q = pop(heap)
            if c > get(q, inf):
                continue
            settled.add(q)
            for _, p, w in (goal_into if q == GOAL and goal_into is not None else into.get(q, ())):
                if c + w < get(p, inf) - 1e-12:
                    dist[p] = c + w
                    push(heap, (c + w, p))
                    if left is not None and c + w < bound and p in left:
                        bound = c + w
            if left is not None:
                left.discard(q)
                if not left:
                    break
        return dist
