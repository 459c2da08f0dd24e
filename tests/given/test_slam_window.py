"""The metric map solves a bounded window of poses (issue 37, item 3, D10).

Before: each trial's end re-solved every pose of the life (a trial-ending step took 3.1 s
at trial 8, 19.3 s at trial 65). Now only the last ``SlamConfig.window`` poses are
unknowns; older ones are held where they were solved, the corners and goals near where
they were.
"""

from __future__ import annotations

import math

import numpy as np

import engine.given.slam as S
from engine.given.slam import Slam, SlamConfig, Solution

from .test_slam import CORNERS, _drive, _error


def _sizes(monkeypatch) -> list[int]:
    """The number of unknowns of every linear solve."""
    sizes: list[int] = []
    real = S.spsolve

    def spy(A, b):
        sizes.append(A.shape[0])
        return real(A, b)

    monkeypatch.setattr(S, "spsolve", spy)
    return sizes


def test_a_life_longer_than_the_window_solves_a_bounded_problem_and_stays_accurate(monkeypatch):
    sizes = _sizes(monkeypatch)
    rng = np.random.default_rng(3)
    slam = Slam(SlamConfig(window=150))
    true = [_drive(rng, slam, (0.0, 0.0, 0.0), 100, goal=(8.0, 8.0))]
    assert slam.solve()
    for _ in range(5):  # five more trials from the same start: 606 poses in all
        true.append(_drive(rng, slam, (0.0, 0.0, 0.0), 100, goal=(8.0, 8.0)))
        assert slam.solve()
    true = np.vstack(true)
    assert len(slam.poses) + slam.dropped == len(true) == 606  # the nodes before the window dropped
    most = 3 * 150 + 2 * len(CORNERS) + 2  # the window's poses, the corners, one goal
    assert max(sizes) <= most, (max(sizes), most)
    guess = np.array(slam.guess)
    assert _error(slam.poses[-150:], true[-150:]) < 0.5 * _error(guess[-150:], true[-150:]) + 1.0
    assert math.dist(slam.goals[0], (8.0, 8.0)) < 4.0
    for k, (cx, cy) in CORNERS.items():
        if k in slam.corners:
            assert math.dist(slam.corners[k], (cx - 24, cy - 24)) < 6.0


def test_a_life_within_the_window_is_solved_as_the_whole_life():
    """The window changes nothing for a run shorter than it (a 9-trial run, say)."""
    runs = []
    for window in (0, 10_000):
        rng = np.random.default_rng(4)
        slam = Slam(SlamConfig(window=window))
        _drive(rng, slam, (0.0, 0.0, 0.0), 120, goal=(8.0, 8.0))
        slam.solve()
        _drive(rng, slam, (0.0, -15.0, math.pi / 2), 40, start=1, offset=(6.0, 8.0, 0.2))
        slam.solve()
        runs.append((slam.poses, slam.corners, slam.goals))
    assert np.array_equal(runs[0][0], runs[1][0])
    assert runs[0][1] == runs[1][1] and runs[0][2] == runs[1][2]


def test_the_windowed_jacobian_is_the_derivative_of_the_residuals():
    rng = np.random.default_rng(1)
    slam = Slam()
    _drive(rng, slam, (0.0, 0.0, 0.0), 40, goal=(0.0, 0.0))
    slam.signals += [(10, 0), (30, 0)]
    slam.begin(0, (0.1, 0.2, 0.05))  # a second trial from the first start: a tie to a held pose
    slam.move(6.0, 0.0, False, (6.0, 0.0, 0.0))
    n = len(slam.guess)
    corners = sorted({k for _, k, _ in slam.seen})
    slam.corners = {k: (1.0, 2.0) for k in corners[:2]}  # held near where they were
    slam.goals = {0: (0.5, 0.5)}
    slam._near = [i % 3 == 0 for i in range(n)]
    lo = 25
    f = slam._residuals(Solution(n, corners, [0], lo))
    x = np.concatenate([np.array(slam.guess).ravel() + 0.3 * rng.normal(size=3 * n),
                        20 * rng.normal(size=2 * len(corners)), [3.0, 4.0]])
    _, J = f(x, True)
    assert J.shape[1] == len(x) - 3 * lo
    assert np.abs(J.toarray() - numeric_jacobian(f, x, lo)).max() < 1e-5


def numeric_jacobian(f, x: np.ndarray, lo: int) -> np.ndarray:
    """The residuals' Jacobian by central differences, in the unknowns after the ``lo`` held
    poses (the columns the map's own Jacobian has)."""
    r = f(x, False)[0]
    numeric = np.empty((len(r), len(x) - 3 * lo))
    for i in range(3 * lo, len(x)):
        e = np.zeros(len(x))
        e[i] = 1e-6
        numeric[:, i - 3 * lo] = (f(x + e, False)[0] - f(x - e, False)[0]) / 2e-6
    return numeric
