"""The metric map's record stays bounded over a life longer than its window (issue 37, item 3).

A solve's unknowns are at most the last ``SlamConfig.window`` poses, so the nodes before
them are only ever held where they were solved: ``Slam.compact`` drops them and renumbers
the rest (and what keeps node numbers: the view map, the floors seen, the goal scenes' poses).
The reference is the same life with nothing dropped: its solution, renumbered, must be the
compacted one's. Past the window a solve of few new poses solves only the last few of them,
with the whole window now and then: its problems stay small and its solution near the
whole window's.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

import engine.given.slam as S
from engine.agent import AgentConfig
from engine.experiments import run
from engine.given import given_agent
from engine.given.homing import HomingConfig
from engine.given.slam import Slam, SlamConfig, Solution
from worlds import load_world

from .test_slam import CORNERS, _drive, _error
from .test_slam_window import numeric_jacobian

WINDOW = 100
#: the record a solve leaves: the window, the node before it, and at most a quarter window
#: not dropped yet
MOST = WINDOW + 1 + WINDOW // 4


def _life(compact: bool, monkeypatch) -> tuple[Slam, list[int]]:
    """Twelve trials of 50 actions from two starts (the platform moves after the sixth),
    solved after each; the record's length after each solve."""
    if not compact:
        monkeypatch.setattr(Slam, "compact", lambda self: 0)
    rng = np.random.default_rng(6)
    slam = Slam(SlamConfig(window=WINDOW, span=0))
    told: list[int] = []
    slam.renumbered.append(lambda k, old: told.append(k))
    lengths = []
    for t in range(12):
        if t == 6:
            slam.moved()
        start, pose = ((0, (0.0, 0.0, 0.0)) if t % 2 == 0 else (1, (-10.0, 5.0, math.pi / 2)))
        _drive(rng, slam, pose, 50, start=start, goal=(8.0, 8.0) if t < 6 else (-8.0, -6.0))
        assert slam.solve()
        lengths.append(len(slam.guess))
    monkeypatch.undo()
    assert sum(told) == slam.dropped
    return slam, lengths


def test_the_record_stays_bounded_and_is_the_whole_record_renumbered(monkeypatch):
    ref, whole = _life(False, monkeypatch)
    slam, lengths = _life(True, monkeypatch)
    assert whole[-1] == 12 * 51  # the reference keeps every node
    assert max(lengths) <= MOST and lengths[-1] + slam.dropped == whole[-1]
    k = slam.dropped
    assert k > 4 * WINDOW
    # every record of the kept nodes is the reference's, renumbered
    assert slam.motions == [(nd - k, a, t, b) for nd, a, t, b in ref.motions if nd >= k]
    assert slam.seen == [(nd - k, key, b) for nd, key, b in ref.seen if nd >= k]
    assert slam.signals == [(nd - k, s) for nd, s in ref.signals if nd >= k]
    assert slam.trials == [(s, nd - k) for s, nd in ref.trials if nd >= k]
    assert slam.guess == ref.guess[k:]
    assert len(slam.motions) <= MOST and len(slam.seen) <= len(CORNERS) * MOST
    # and the solution is the reference's: the poses, the corners, both stays' goals, the starts
    assert np.allclose(slam.poses, ref.poses[k:], atol=1e-6)
    assert sorted(slam.corners) == sorted(ref.corners)
    assert all(math.dist(slam.corners[c], ref.corners[c]) < 1e-6 for c in ref.corners)
    assert sorted(slam.goals) == sorted(ref.goals) == [0, 1]  # stay 0's signals are all dropped
    assert all(math.dist(slam.goals[s], ref.goals[s]) < 1e-6 for s in ref.goals)
    assert not [nd for nd, s in slam.signals if s == 0]
    starts, want = slam.start_poses(), ref.start_poses()
    assert sorted(starts) == sorted(want) == [0, 1]
    assert all(np.allclose(starts[s], want[s], atol=1e-6) for s in want)


def test_the_jacobian_with_a_tie_to_a_dropped_start_is_the_derivative_of_the_residuals():
    rng = np.random.default_rng(2)
    slam = Slam(SlamConfig(window=20))
    _drive(rng, slam, (0.0, 0.0, 0.0), 30, goal=(0.0, 0.0))
    slam.anchors = {0: (0.5, -0.3, 0.1)}  # the start's first node was dropped
    slam.dropped = 40
    slam.trials = [(0, 0)]
    slam.begin(0, (0.1, 0.2, 0.05))  # a later trial from it: tied to the anchor
    slam.move(6.0, 0.0, False, (6.0, 0.0, 0.0))
    n = len(slam.guess)
    corners = sorted({k for _, k, _ in slam.seen})
    slam._near = [False] * n
    lo = 5
    f = slam._residuals(Solution(n, corners, [], lo))
    x = np.concatenate([np.array(slam.guess).ravel() + 0.3 * rng.normal(size=3 * n),
                        20 * rng.normal(size=2 * len(corners))])
    r, J = f(x, True)
    assert np.abs(J.toarray() - numeric_jacobian(f, x, lo)).max() < 1e-5
    # the tie pulls the trial's first pose (node 31) toward the anchor
    x2 = x.copy()
    x2[3 * 31: 3 * 31 + 3] = slam.anchors[0]
    assert np.sum(f(x2, False)[0] ** 2) < np.sum(r ** 2)


def test_past_the_window_a_solve_of_few_new_poses_is_small_and_near_the_whole_windows(monkeypatch):
    runs = {}
    for span in (0, 40):
        sizes: list[int] = []
        real = S.spsolve

        def spy(A, b, sizes=sizes, real=real):
            sizes.append(A.shape[0])
            return real(A, b)

        monkeypatch.setattr(S, "spsolve", spy)
        rng = np.random.default_rng(8)
        slam = Slam(SlamConfig(window=150, span=span))
        true = [_drive(rng, slam, (0.0, 0.0, 0.0), 200, goal=(8.0, 8.0))]
        slam.solve()
        per_solve = []
        for _ in range(30):  # trials of 10 actions, well past the window
            true.append(_drive(rng, slam, (0.0, 0.0, 0.0), 10, goal=(8.0, 8.0)))
            del sizes[:]
            slam.solve()
            per_solve.append(max(sizes))
        runs[span] = (slam, np.vstack(true)[slam.dropped:], per_solve)
        monkeypatch.undo()
    whole = 3 * 150 + 2 * len(CORNERS) + 2
    small = 3 * max(40, 4 * 11) + 2 * len(CORNERS) + 2
    assert all(s > small for s in runs[0][2])  # without it every solve is the whole window's
    wide = [s for s in runs[40][2] if s > small]
    assert max(runs[40][2]) <= whole
    assert 1 <= len(wide) <= 30 * 11 // 75 + 1  # the whole window every half window of poses
    errs = {span: _error(slam.poses[-150:], true[-150:]) for span, (slam, true, _) in runs.items()}
    assert errs[40] < 1.5 * errs[0] + 0.5, errs


def test_the_agents_node_numbers_follow_the_map_when_it_drops_nodes(monkeypatch):
    """An odometry agent whose map keeps every node for four trials (400 nodes), then drops
    those before its window of 40: the view map's rows, the floors seen and the goal scenes' poses renumbered
    as the map is; then the life goes on with the record bounded."""
    monkeypatch.setattr(Slam, "compact", lambda self: 0)
    world = load_world(None)
    world.reset(seed=2)
    agent = given_agent("odometry", world, config=AgentConfig(seed=2),
                        homing=HomingConfig(metric=SlamConfig(window=40)))
    agent.start(2)
    run(agent, world, trials=4)
    monkeypatch.undo()
    h, m = agent.homing, agent.homing.metric
    rows = {p: r.copy() for p, r in h.view_map.records.items()}
    floors = list(h._floors)
    met = {g: list(v) for g, v in agent.goal_poses.items()}
    solved = m.poses.copy()
    k = len(m.poses) - 41
    assert k > 100 and m.compact() == k
    nodes = np.concatenate([r[:, 5] for r in rows.values()])
    assert (nodes < k).any() and (nodes >= k).any()
    for p, r in rows.items():
        new = h.view_map.records[p]
        assert np.array_equal(new[:, :5], r[:, :5])  # the poses stay where the map moved them
        want = np.where(r[:, 5] >= k, r[:, 5] - k, np.where(r[:, 5] >= 0, -1, r[:, 5]))
        assert np.array_equal(new[:, 5], want)
    assert h._floors == [(nd - k, size) for nd, size in floors if nd >= k]
    assert any(nd < k for _, _, nd, _ in itertools.chain.from_iterable(met.values()))
    for g, v in met.items():
        want = [(x, y, nd - k, sure) if nd >= k else
                (x, y, nd, sure) if nd < 0 else
                (float(solved[nd, 0]), float(solved[nd, 1]), -1, True)  # map_moved: the map's pose
                for x, y, nd, sure in v]
        assert agent.goal_poses[g] == want
        # and where the goal scene was met is where it was before the map dropped the nodes
        before = [(float(solved[nd, 0]), float(solved[nd, 1])) if 0 <= nd < len(solved) else (x, y)
                  for x, y, nd, sure in v if 0 <= nd < len(solved) or sure]
        assert h.follows_map and h.where_met(agent.goal_poses[g]) == before
    run(agent, world, trials=3)  # the life goes on, the record bounded
    assert len(m.poses) <= 40 + 1 + 40 // 4
    last = np.concatenate([r[:, 5] for r in h.view_map.records.values()])
    assert last.max() < len(m.guess) and all(nd < len(m.guess) for _, _, nd, _ in
                                              itertools.chain.from_iterable(agent.goal_poses.values()))


def test_past_the_window_a_long_trials_chunks_solve_their_own_poses_not_the_window(monkeypatch):
    solved: list[int] = []  # the poses each solve of a trial's end takes as unknowns
    real = Slam._solve

    def spy(self, x, shape):
        solved.append(shape.n - shape.lo)
        return real(self, x, shape)

    monkeypatch.setattr(Slam, "_solve", spy)
    rng = np.random.default_rng(9)
    slam = Slam(SlamConfig(window=150, span=40))
    _drive(rng, slam, (0.0, 0.0, 0.0), 200, goal=(8.0, 8.0))
    slam.solve()
    del solved[:]
    _drive(rng, slam, (0.0, 0.0, 0.0), 100, goal=(8.0, 8.0))  # 101 new poses: five chunks
    slam.solve()
    chunks, last = solved[:-1], solved[-1]
    assert len(chunks) == 5 and max(chunks) <= 4 * 25  # span_new times a chunk's 25 poses
    assert last == 150  # after the wall test, the whole window (4 x 101 is more than it)


def test_past_the_window_a_descent_stops_sooner_and_lands_where_the_long_one_does(monkeypatch):
    """``past_gain``: where poses are held (past the window) a descent stops once a step gains
    less than that share of the cost; within the window it runs to 1e-6 as before."""
    descents: dict[float, list[int]] = {}
    final = {}
    for gain in (1e-6, 1e-2):
        steps: list[int] = []
        real = S.spsolve

        def counting(*a, _real=real, _steps=steps, **k):
            _steps.append(1)
            return _real(*a, **k)

        monkeypatch.setattr(S, "spsolve", counting)
        rng = np.random.default_rng(4)
        slam = Slam(SlamConfig(window=WINDOW, past_gain=gain))
        true = []
        for _ in range(8):
            true += [tuple(p) for p in np.asarray(_drive(rng, slam, (0.0, 0.0, 0.0), 40, goal=(8.0, 8.0)))]
            slam.solve()
        monkeypatch.setattr(S, "spsolve", real)
        descents[gain] = steps
        n = len(slam.poses)
        final[gain] = (slam.poses.copy(), np.array(true[-n:]))
    assert len(descents[1e-2]) < len(descents[1e-6])  # fewer linear solves past the window
    (a, truth), (b, _) = final[1e-6], final[1e-2]
    err_a = np.hypot(*(a[:, :2] - truth[:, :2]).T).mean()
    err_b = np.hypot(*(b[:, :2] - truth[:, :2]).T).mean()
    assert err_b < err_a + 0.5  # inches: as near the true poses


def test_past_the_window_no_descent_runs_more_linear_solves_than_past_solves(monkeypatch):
    """``past_solves``: past the window a descent stops after that many damped linear solves
    (rejected steps count), so a trial's end is bounded however long Levenberg-Marquardt
    would creep where the observations disagree; without the bound (0) the same life's
    descents run longer (the test can fail), and within the window nothing is bounded."""
    most: dict[int, int] = {}
    for cap in (0, 3):
        per: list[int] = []
        count = [0]
        real, descend = S.spsolve, Slam._descend

        def counting(*a, _real=real, _count=count, **k):
            _count[0] += 1
            return _real(*a, **k)

        def counted(self, f, x, loss, held=0, _descend=descend, _per=per, _count=count):
            _count[0] = 0
            out = _descend(self, f, x, loss, held)
            if held:
                _per.append(_count[0])
            return out

        monkeypatch.setattr(S, "spsolve", counting)
        monkeypatch.setattr(Slam, "_descend", counted)
        rng = np.random.default_rng(4)
        slam = Slam(SlamConfig(window=WINDOW, past_solves=cap))
        for _ in range(8):  # guesses bent 0.3 degrees an action: long descents
            _drive(rng, slam, (0.0, 0.0, 0.0), 40, goal=(8.0, 8.0), bend=0.3)
            slam.solve()
        monkeypatch.setattr(S, "spsolve", real)
        monkeypatch.setattr(Slam, "_descend", descend)
        assert per  # the life went past the window
        most[cap] = max(per)
    assert most[3] <= 3 < most[0]
