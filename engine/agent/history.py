"""Places told apart by how they were entered: a memory of ways to the goal signal.

A place (engine/agent/places.py) is a cluster of scenes that look alike, and in
many worlds views that look alike come from different poses: MiniGrid's empty
rooms are symmetric, so 144 poses of Empty-8x8 give 86 distinct views, and a
way planned over places goes wrong wherever it passes a look-alike. What
separates most of them is where the agent came from. So this graph's nodes are
*entries*: (the place before, the action, the place after), and the place a trial
begins in is an entry of its own (nothing before it). The agent's own record of
one life on one seed of Empty-8x8 (a diagnostic that read the true pose):
34 % of its steps were at a place whose most frequent pose was not theirs; at
entries, 19 %.

The edges are what each action did from each entry (the latest ``memory``
outcomes), and the goal edges the (entry, action) pairs that brought the goal
signal, with the share of their latest outcomes that did. :meth:`best_action` is
the greedy step of a shortest path to the signal over what was lived, counted as
the Dijkstra counts (each outcome at ``1 - log p``), with ``optimism`` for actions
never taken from a place (the place graph's R-max). Nothing here reads more than
the scenes' places, the actions and the goal signal (SPEC §3.1).
"""

from __future__ import annotations

import heapq
import math
from collections import Counter, deque
from collections.abc import Callable, Iterable

import numpy as np

from .places import new_place

#: an entry: (the place before, the action, the place after); (None, None, p) a trial's start
Entry = tuple


class HistoryGraph:
    """Entries, the actions' outcomes between them and the edges that brought the signal.

    Where an action was never taken from an entry, what it did from the entry's place
    (from any entry of it) stands in (back-off), so the ways lived through a place join
    up however the place was entered: a variable-order model, the entry where it is
    known, the place where not; an action the entry's own record contradicts is not
    believed there. An edge that brought the signal and then did not is believed no
    more until it brings it again (the goal moved, or the entry was a look-alike).
    ``optimism`` (0: off), as the place graph's (R-max): an action never taken from an
    entry's place, nor from the entry, is assumed to lead this many actions from the goal.
    ``memory``: the latest outcomes kept per edge.
    """

    def __init__(self, memory: int = 4, optimism: float = 0.0, capacity: int | None = None,
                 forget_share: float = 0.25,
                 similar: Callable[[int], tuple[tuple[int, float], ...]] | None = None,
                 similar_radius: float = 0.0, untried_radius: float = 0.0) -> None:
        self.memory = memory
        self.optimism = optimism
        #: place -> the known places it was founded near, with their distances (nearest
        #: first; the place graph's ``similar``): where neither an entry nor its place has a
        #: record of an action, that of the first of them within ``similar_radius`` that has
        #: one stands in, and an action is untried (``optimism``) only where none of them
        #: within ``untried_radius`` took it either. None: no such back-off
        self.similar = similar
        self.similar_radius = similar_radius
        self.untried_radius = untried_radius
        self._backed: dict[int, set[int]] = {}  # place -> the places that back off to it
        self._linked: set[int] = set()  # the places whose ``similar`` is in ``_backed``
        #: the most entries kept (None: no bound). When a new entry would pass it, the
        #: ``forget_share`` of them met longest ago are forgotten with their edges (never
        #: one whose own record brought the signal), so that a life of any length costs the
        #: same per step (issue 37); what is lost is the way through entries not met lately
        self.capacity = capacity
        self.forget_share = forget_share
        self._last: list[int] = []  # the clock at each entry's latest visit
        self._clock = 0
        #: how many entries were forgotten so far
        self.forgotten = 0
        #: called with old node -> new node (the forgotten ones missing) after a forgetting
        self.renumbered: list[Callable[[dict[int, int]], None]] = []
        self._acts: set[str] = set()
        self._ids: dict[Entry, int] = {}
        self._entries: list[Entry] = []
        self._at: dict[int, list[int]] = {}  # place -> the entries into it
        #: (node, action) -> the latest nodes it led to
        self.edges: dict[tuple[int, str], deque] = {}
        #: (node, action) -> whether each of its latest outcomes brought the goal signal, for
        #: the edges that ever did
        self.signal: dict[tuple[int, str], deque] = {}
        #: the same, by the entry's place: (place, action) -> the latest nodes, the signal
        self.place_edges: dict[tuple[int, str], deque] = {}
        self.place_signal: dict[tuple[int, str], deque] = {}
        self._version = 0
        self._cost: list | None = None  # [version, dist, heap, settled, start]: the walk so far
        # ---- what the costs are computed from, kept as the records change (one edge at a time)
        #: target node -> {(node, action): the step's cost} over the outcomes believed now
        self._into: dict[int, dict[tuple[int, str], float]] = {}
        self._outs_of: dict[tuple[int, str], tuple[int, ...]] = {}
        #: (node, action) -> the cost of the signal it brings (1 - log share), where it does
        self._start_of: dict[tuple[int, str], float] = {}
        #: place -> the actions taken from it (from any entry)
        self._tried: dict[int, set[str]] = {}

    def __len__(self) -> int:
        return len(self._entries)

    def node(self, before: int | None, action: str | None, after: int | None) -> int | None:
        """The node of an entry (made when new); None when the place after is not known."""
        if after is None:
            return None
        key = (before, action if before is not None else None, after)
        self._clock += 1
        n = self._ids.get(key)
        if n is None and self.capacity is not None and len(self._entries) >= self.capacity:
            self._forget()
        if n is not None:
            self._last[n] = self._clock
        if n is None:
            n = self._ids[key] = len(self._entries)
            self._entries.append(key)
            self._last.append(self._clock)
            self._at.setdefault(after, []).append(n)
            self._link(after)
            known = self._tried_near(after)
            for a in sorted(known):  # its place's record stands in (or a similar place's)
                self._refresh(n, a)
            if known:
                self._version += 1
        return n

    def _near(self, place: int, radius: float) -> list[int]:
        """The places ``place`` was founded within ``radius`` of, nearest first (``similar``
        within ``similar_radius``: those whose record stands in for its own; within
        ``untried_radius``: those whose tried actions count as its own for ``optimism``)."""
        if self.similar is None:
            return []
        return [q for q, d in self.similar(place) if d <= radius]

    def _sim(self, place: int) -> list[int]:
        return self._near(place, self.similar_radius)

    def _link(self, place: int) -> None:
        """``_backed`` told of the places ``place`` backs off to (once)."""
        if place in self._linked:
            return
        self._linked.add(place)
        for q in self._sim(place):
            self._backed.setdefault(q, set()).add(place)

    def _tried_near(self, place: int, near: list[int] | None = None) -> set[str]:
        """The actions taken from ``place`` or from a place of ``near`` (default: those it
        backs off to)."""
        tried = self._tried.get(place, set())
        near = self._sim(place) if near is None else near
        if not near:
            return tried
        out = set(tried)
        for q in near:
            out |= self._tried.get(q, set())
        return out

    def entry(self, node: int) -> Entry:
        return self._entries[node]

    @staticmethod
    def _push(table: dict, key: tuple, value: object, memory: int) -> bool:
        """Append to a key's latest outcomes; True when what they say (their counts) changed."""
        seen = table.get(key)
        if seen is None:
            table[key] = deque([value], maxlen=memory)
            return True
        before = Counter(seen) if len(seen) == memory else None
        seen.append(value)
        return before is None or before != Counter(seen)

    def record(self, node: int, action: str, to: int | None, signal: bool) -> None:
        """``action`` from ``node`` led to ``to`` (None: a scene of no known place), with or
        without the goal signal."""
        m = self.memory
        place = self._entries[node][2]
        if action not in self._acts:
            self._acts.add(action)
            changed_acts = True
        else:
            changed_acts = False
        changed = False
        if to is not None:
            changed |= self._push(self.edges, (node, action), to, m)
            changed |= self._push(self.place_edges, (place, action), to, m)
        key = (node, action)
        pkey = (place, action)
        if not signal and (key in self.signal or pkey in self.place_signal):
            # a way that brought the signal and did not now: believed no more until it does again
            for table, k in ((self.signal, key), (self.place_signal, pkey)):
                if k in table and any(table[k]):
                    table[k] = deque([False], maxlen=m)
                    changed = True
        if signal or key in self.signal:
            changed |= self._push(self.signal, key, bool(signal), m)
        if signal or pkey in self.place_signal:
            changed |= self._push(self.place_signal, pkey, bool(signal), m)
        if to is not None or pkey in self.place_signal:
            self._tried.setdefault(place, set()).add(action)
        if changed:
            self._refresh(node, action)
            for other in self._at.get(place, ()):
                if other != node and not self._known(other, action):
                    self._refresh(other, action)
            for p in sorted(self._backed.get(place, ())):  # the places that back off to it
                if self._place_known(p, action):
                    continue
                for other in self._at.get(p, ()):
                    if not self._known(other, action):
                        self._refresh(other, action)
        if changed or changed_acts:
            self._version += 1

    def _refresh(self, node: int, action: str) -> None:
        """Bring ``_into`` and ``_start_of`` up to what ``action`` from ``node`` is believed
        to do now."""
        key = (node, action)
        for q in self._outs_of.pop(key, ()):
            into = self._into[q]
            del into[key]
            if not into:
                del self._into[q]
        outs, seen = self._outcomes(node, action)
        if outs:
            total = len(outs)
            counts = Counter(outs)
            for q, n in counts.items():
                self._into.setdefault(q, {})[key] = 1.0 - math.log(n / total)
            self._outs_of[key] = tuple(counts)
        share = sum(seen) / len(seen) if seen else 0.0
        if share > 0:
            self._start_of[key] = 1.0 - math.log(share)
        else:
            self._start_of.pop(key, None)

    def _rebuild(self) -> None:
        """``_into``, ``_start_of`` and ``_tried`` anew from the records."""
        self._into, self._outs_of, self._start_of = {}, {}, {}
        self._tried = {}
        for place, a in list(self.place_edges) + list(self.place_signal):
            self._tried.setdefault(place, set()).add(a)
        self._backed, self._linked = {}, set()
        for place in self._at:
            self._link(place)
        for n, (_, _, place) in enumerate(self._entries):
            for a in sorted(self._tried_near(place)):  # sorted: one order whatever the hashes
                self._refresh(n, a)
        for (n, a) in list(self.edges) + list(self.signal):
            if (n, a) not in self._outs_of and (n, a) not in self._start_of:
                self._refresh(n, a)
        self._version += 1

    @property
    def knows_signal(self) -> bool:
        """Whether some lived action brought the goal signal (and it was not forgotten)."""
        return any(any(d) for d in self.signal.values())

    def forget_signal(self) -> None:
        """The goal moved: what brought the signal holds for the old goal only."""
        if self.signal or self.place_signal:
            self.signal.clear()
            self.place_signal.clear()
            self._rebuild()

    def _known(self, node: int, action: str) -> bool:
        return (node, action) in self.edges or (node, action) in self.signal

    def _place_known(self, place: int, action: str) -> bool:
        return (place, action) in self.place_edges or (place, action) in self.place_signal

    def _outcomes(self, node: int, action: str) -> tuple[deque | None, deque | None]:
        """What ``action`` did from ``node``: its latest nodes and signal record, the entry's
        own where it has one, else its place's."""
        if self._known(node, action):
            return self.edges.get((node, action)), self.signal.get((node, action))
        place = self._entries[node][2]
        key = (place, action)
        if not self._place_known(place, action):
            for q in self._sim(place):  # a similar place's record stands in
                if self._place_known(q, action):
                    key = (q, action)
                    break
        return self.place_edges.get(key), self.place_signal.get(key)

    def _optimistic(self, node: int) -> bool:
        """``optimism``: the node's place has an action never taken from it (nor from a place
        it backs off to)."""
        return self.optimism > 0 and self._hopeful(self._entries[node][2])

    def _hopeful(self, place: int) -> bool:
        n = len(self._acts)
        if len(self._tried.get(place, ())) >= n:
            return False
        return (self.untried_radius <= 0
                or len(self._tried_near(place, self._near(place, self.untried_radius))) < n)

    def _walk(self, needed: Iterable[int] | None) -> tuple[dict[int, float], float]:
        """Dijkstra backward from the signal, as far as ``needed`` asks (None: everywhere);
        the walk so far is kept until an edge changes. The entries of places with an action
        never taken (``optimism``) start at ``1 + optimism`` without being listed, until the
        walk gets that far: returns the costs found and that start (inf when listed)."""
        state = self._cost
        if state is None or state[0] != self._version:
            dist: dict[int, float] = {}
            for (p, _), c in self._start_of.items():
                if c < dist.get(p, math.inf):
                    dist[p] = c
            heap = [(c, p) for p, c in dist.items()]
            heapq.heapify(heap)
            state = self._cost = [self._version, dist, heap, set(),
                                  1.0 + self.optimism if self.optimism > 0 else math.inf]
        _, dist, heap, done, implicit = state
        into = self._into
        # the hot loop (a walk may settle every entry): what cost(n) asks, inlined
        inf = math.inf
        get = dist.get
        entries = self._entries
        tried = self._tried
        nacts = len(self._acts)
        hopeful = self.optimism > 0
        backoff = self.similar is not None and self.untried_radius > 0  # else tried alone
        pop, push = heapq.heappop, heapq.heappush

        def cost(n: int) -> float:
            return self._cost_of(n, dist, implicit)

        wanted = None if needed is None else [n for n in needed if n not in done]
        bound = -inf  # below it, no cost asked for can be final yet
        while True:
            top = heap[0][0] if heap else inf
            if wanted is not None and min(top, implicit) >= bound:
                wanted = [n for n in wanted if cost(n) > min(top, implicit)]
                if not wanted:
                    break  # every cost asked for is at most what is left to walk: final
                bound = min(cost(n) for n in wanted)
            if implicit <= top:
                if implicit == inf:
                    break  # nothing left
                # the walk reaches the optimistic start: list those entries now
                for n in range(len(entries)):
                    if n not in done and self._optimistic(n) and implicit < get(n, inf):
                        dist[n] = implicit
                        push(heap, (implicit, n))
                implicit = state[4] = inf
                continue
            # settle entries until one of the checks above is due (the heap's top at the
            # bound or the optimistic start): the same walk as one entry a turn
            limit = min(implicit, bound) if wanted is not None else implicit
            while heap and heap[0][0] < limit:
                c, p = pop(heap)
                if p in done:
                    continue
                done.add(p)
                for (q, _), step in into.get(p, {}).items():
                    nc = c + step
                    dq = get(q, inf)
                    if implicit < dq and hopeful and (
                            self._hopeful(entries[q][2]) if backoff
                            else len(tried.get(entries[q][2], ())) < nacts):
                        dq = implicit
                    if nc < dq - 1e-12:
                        dist[q] = nc
                        push(heap, (nc, q))
        return dist, implicit

    def _cost_of(self, n: int, dist: dict[int, float], implicit: float) -> float:
        """A node's cost as the walk so far has it (``implicit``: the unlisted optimistic start)."""
        c = dist.get(n, math.inf)
        return implicit if implicit < c and self._optimistic(n) else c

    def costs(self) -> dict[int, float]:
        """Backward from the signal: each node's cost in actions to the goal signal, by Dijkstra
        over the outcomes lived (a step costs one action plus ``-log`` of how often it led
        there; an edge that brought the signal a share ``s`` of its latest tries costs
        ``1 - log s``; with ``optimism`` an entry of a place with an action never taken costs
        ``1 + optimism``). Kept until an edge changes."""
        return dict(self._walk(None)[0])

    def expects_signal(self, node: int | None, action: str) -> bool:
        """Whether ``action`` from ``node`` brought the goal signal among its latest outcomes."""
        if node is None:
            return False
        _, seen = self._outcomes(node, action)
        return bool(seen) and any(seen)

    def best_action(self, node: int | None, actions: Iterable[str],
                    allowed: Callable[[str], bool] | None = None) -> tuple[str, float] | None:
        """The action from ``node`` whose lived outcomes are nearest the goal signal, and its
        cost, counted as :meth:`costs` counts (so that the agent takes the action whose rare
        outcome made a way look short, and its record then corrects it; an expectation over
        the outcomes would choose another action and go round for ever); None when nothing
        known from here leads towards the signal, nor (``optimism``) an action untried."""
        if node is None:
            return None
        actions = tuple(actions)
        needed: set[int] = set()
        for a in actions:
            outs, _ = self._outcomes(node, a)
            if outs:
                needed.update(outs)
        dist, implicit = self._walk(needed)

        def cost(n: int) -> float:
            return self._cost_of(n, dist, implicit)

        best: tuple[float, int, str] | None = None
        for i, a in enumerate(actions):
            if allowed is not None and not allowed(a):
                continue
            outs, seen = self._outcomes(node, a)
            if not outs and not seen and self.optimism > 0:
                value = 1.0 + self.optimism
                if best is None or (value, i) < best[:2]:
                    best = (value, i, a)
                continue
            hit = sum(seen) / len(seen) if seen else 0.0
            if outs:  # as the costs are counted: the likeliest way on, at 1 - log p a step
                n = len(outs)
                exp = min(cost(q) - math.log(outs.count(q) / n) for q in set(outs))
            else:
                exp = math.inf
            value = 1.0 + exp
            if hit:  # it brought the signal that often: the rest as its outcomes say
                rest = (1.0 - hit) * exp if hit < 1.0 else 0.0
                value = min(1.0 - math.log(hit), 1.0 + rest)
            if math.isinf(value):
                continue
            if best is None or (value, i) < best[:2]:
                best = (value, i, a)
        return None if best is None else (best[2], best[0])

    def _forget(self) -> None:
        """Forget the ``forget_share`` of the entries met longest ago (those whose own record
        brought the signal aside), with every edge from or to them; the rest keep their order."""
        keep_signal = {p for (p, _), d in self.signal.items() if any(d)}
        n = len(self._entries)
        drop_n = max(1, int(n * self.forget_share))
        order = sorted((t, i) for i, t in enumerate(self._last) if i not in keep_signal)
        drop = {i for _, i in order[:drop_n]}
        keep: dict[int, int] = {}
        entries: list[Entry] = []
        last: list[int] = []
        for i, key in enumerate(self._entries):
            if i in drop:
                continue
            keep[i] = len(entries)
            entries.append(key)
            last.append(self._last[i])
        self._remap(keep, entries, last)
        self.forgotten += len(drop)
        for call in self.renumbered:
            call(keep)

    def _remap(self, keep: dict[int, int], entries: list[Entry], last: list[int]) -> None:
        """The nodes renumbered (``keep``: old -> new, the others gone): the tables follow."""
        self._entries = entries
        self._last = last
        self._ids = {key: i for i, key in enumerate(entries)}
        self._at = {}
        for i, (_, _, p) in enumerate(entries):
            self._at.setdefault(p, []).append(i)

        def nodes(table: dict) -> dict:
            out = {}
            for (p, a), outs in table.items():
                if p in keep:
                    d = deque((keep[q] for q in outs if q in keep), maxlen=self.memory)
                    if d:
                        out[(keep[p], a)] = d
            return out

        self.edges = nodes(self.edges)
        self.signal = {(keep[p], a): d for (p, a), d in self.signal.items() if p in keep}
        self.place_edges = {k: d for k, v in self.place_edges.items()
                            if (d := deque((keep[q] for q in v if q in keep), maxlen=self.memory))}
        self._rebuild()

    def renumber(self, new_of: np.ndarray) -> dict[int, int]:
        """The place graph forgot places: entries of forgotten places are dropped, the others
        follow their places' new numbers. Returns old node -> new node."""
        keep: dict[int, int] = {}
        entries: list[Entry] = []
        last: list[int] = []
        for n, (b, a, p) in enumerate(self._entries):
            q = new_place(new_of, p)
            if q is None:
                continue
            nb = None
            if b is not None:
                nb = new_place(new_of, b)
                if nb is None:
                    continue
            keep[n] = len(entries)
            entries.append((nb, a if nb is not None else None, q))
            last.append(self._last[n])

        def places(table: dict) -> dict:
            return {(q, a): d for (p, a), d in table.items() if (q := new_place(new_of, p)) is not None}

        self.place_edges = places(self.place_edges)
        self.place_signal = places(self.place_signal)
        self._remap(keep, entries, last)
        return keep
