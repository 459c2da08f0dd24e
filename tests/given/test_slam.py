"""The metric map (engine/given/slam.py) and the corners it is built on (engine/given/corners.py).

The expectations come from geometry, not from the code's output: a corner of the built-in
arena is where two walls of known colours meet (examples/worlds/water_maze.sbl), and a robot
whose true motions and views are simulated here is placed by the solution nearer its true
poses than the bent guesses it was given."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from engine.given import corners as C
from engine.given.homing import Homing, HomingConfig, StartMemory
from engine.given.slam import Slam
from sbl_lang.terms import Percept, Scene
from worlds import load_world
from worlds.arena import ArenaWorld
from worlds.spec import Pose

#: the built-in arena's corners (48 inches square; red north, green east, blue south,
#: yellow west), as (colour on the left, colour on the right) seen from inside
CORNERS = {("red", "green"): (48.0, 48.0), ("green", "blue"): (48.0, 0.0),
           ("blue", "yellow"): (0.0, 0.0), ("yellow", "red"): (0.0, 48.0)}


def _wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def test_the_bearing_of_a_corner_in_the_arena_is_within_a_few_degrees():
    w = load_world(None)
    w.reset(1)
    lens = C.Lens(*w.lens)
    rng = np.random.default_rng(0)
    errors = []
    for _ in range(200):
        x, y, h = rng.uniform(5, 43), rng.uniform(5, 43), rng.uniform(0, 360)
        seen = C.observe(w.set_pose(Pose((x, y, h))), lens, {"white"})
        for key, b in seen.items():
            cx, cy = CORNERS[key]  # a key that is not a corner of the box fails here
            true = _wrap(math.atan2(cy - y, cx - x) - math.radians(h))
            errors.append(abs(math.degrees(_wrap(b - true))))
    assert len(errors) > 80
    assert np.median(errors) < 2.0
    assert max(errors) < 8.0


def test_a_view_of_one_wall_shows_no_corner_and_three_walls_show_two():
    lens = C.Lens(160, 138.6)
    one = Scene(None, (Percept("red", (("size", 9000), ("x", 80), ("y", 40))),
                       Percept("white", (("size", 6000), ("x", 80), ("y", 100)))))
    assert C.observe(one, lens, {"white"}) == {}
    three = Scene(None, (Percept("green", (("size", 900), ("x", 140), ("y", 40))),
                         Percept("red", (("size", 900), ("x", 10), ("y", 40))),
                         Percept("yellow", (("size", 900), ("x", 70), ("y", 40)))))
    seen = C.observe(three, lens, ())
    assert set(seen) == {("red", "yellow"), ("yellow", "green")}
    # the red blob (centroid at column 10) ends at column 20, left of the centre: a positive bearing
    assert seen[("red", "yellow")] == pytest.approx(-math.atan2(20.5 - 80, 138.6))
    assert seen[("yellow", "green")] == pytest.approx(-math.atan2(120.5 - 80, 138.6))


def test_the_floor_is_the_lowest_common_colour_once_enough_views_are_counted():
    f = C.Floor()
    wall = Percept("red", (("size", 900), ("x", 20), ("y", 40)))
    floor = Percept("white", (("size", 6000), ("x", 80), ("y", 100)))
    for _ in range(5):
        f.count(Scene(None, (wall, floor)))
    assert f.colour() == {"red", "white"}  # too few views to tell: every colour
    for _ in range(15):
        f.count(Scene(None, (wall, floor)))
    assert f.colour() == {"white"}


def test_fresh_guesses_see_the_corner_at_the_bearing_seen_inside_the_known_box():
    rng = np.random.default_rng(2)
    seen = {("red", "green"): math.radians(15)}
    guesses = C.draw(rng, seen, CORNERS, 200, 60.0, 0.0)
    assert guesses is not None
    x, y, h = guesses
    assert len(x) == 200
    assert ((x > 0) & (x < 48) & (y > 0) & (y < 48)).all()
    bearing = np.angle(np.exp(1j * (np.arctan2(48 - y, 48 - x) - h)))
    assert np.allclose(bearing, math.radians(15))
    assert C.draw(rng, {("blue", "red"): 0.0}, CORNERS, 10, 60.0, 0.0) is None


def test_a_guess_that_sees_the_corner_where_the_view_does_is_likelier():
    x, y, h = np.zeros(3), np.zeros(3), np.array([0.0, 0.3, math.pi])
    like = C.likelihood(x, y, h, {("red", "green"): 0.0}, {("red", "green"): (10.0, 0.0)}, math.radians(4))
    assert like is not None and like[0] > 10 * like[1] > 0 and like[0] > 10 * like[2] > 0
    assert C.likelihood(x, y, h, {("blue", "red"): 0.0}, {("red", "green"): (10.0, 0.0)}, 0.1) is None


def test_the_box_is_the_round_of_corners_that_encloses_most():
    walls = C.box(CORNERS)
    assert walls is not None and len(walls) == 4
    # each wall runs from a corner to the next one round the box, the square's four sides
    sides = {frozenset({(a, b), (c, d)}) for a, b, c, d in walls.tolist()}
    assert sides == {frozenset({(0.0, 0.0), (0.0, 48.0)}), frozenset({(0.0, 48.0), (48.0, 48.0)}),
                     frozenset({(48.0, 48.0), (48.0, 0.0)}), frozenset({(48.0, 0.0), (0.0, 0.0)})}
    # a sliver of cyan at the north wall's end gives two corners that are none: the round
    # through them encloses less, so the box stays the square
    sliver = {**CORNERS, ("red", "cyan"): (44.0, 48.0), ("cyan", "green"): (45.0, 48.0)}
    assert C.box(sliver) is not None and len(C.box(sliver)) == 4
    # a wall never seen at both ends: no closed round, no box
    three = {k: v for k, v in CORNERS.items() if k != ("green", "blue")}
    assert C.box(three) is None


def _floor_rows_at(lens, walls, x, y, h):
    return float(C.floor_predicted(np.array([x]), np.array([y]), np.array([h]), walls, lens)[0])


@pytest.mark.parametrize("mount", [0.0, 2.0])
def test_the_floor_a_pose_would_show_is_the_floor_the_arena_renders(mount):
    """The camera of the built-in arena (worlds/camera.py) renders a pixel as floor when its
    ray falls by the camera's height before it reaches the wall; predicted from the lens and
    the box alone, the floor's mean rows per column are those of the view, within a row (with
    the camera at the robot's centre, as built in, and mounted 2 inches ahead of it)."""
    base = load_world(None)
    spec = dataclasses.replace(base.spec, camera=dataclasses.replace(base.spec.camera, mount=mount))
    w = ArenaWorld(spec)
    w.reset(1)
    lens = C.Lens(*w.lens)
    assert lens.sees_floor
    walls = C.box(CORNERS)
    rng = np.random.default_rng(4)
    errors = []
    for _ in range(120):
        x, y, h = rng.uniform(5, 43), rng.uniform(5, 43), rng.uniform(0, 360)
        seen = C.floor_seen(w.set_pose(Pose((x, y, h))), "white") / lens.width
        errors.append(abs(_floor_rows_at(lens, walls, x, y, math.radians(h)) - seen))
    assert np.median(errors) < 0.3
    assert np.percentile(errors, 95) < 1.0


def test_the_pose_that_sees_as_much_floor_as_the_view_is_likelier():
    """Facing the east wall from 10 inches, the floor reaches further up the image than from 30."""
    lens = C.Lens(160, 138.6, 120, 9.8, 3.0)
    walls = C.box(CORNERS)
    near = _floor_rows_at(lens, walls, 38.0, 24.0, 0.0)
    far = _floor_rows_at(lens, walls, 18.0, 24.0, 0.0)
    assert near < far  # nearer the wall, less floor in view
    x, y, h = np.array([38.0, 18.0, 37.0]), np.full(3, 24.0), np.zeros(3)
    like = C.floor_likelihood(x, y, h, near * lens.width, walls, lens, 1.0)
    assert like[0] > 10 * like[1] > 0
    assert like[0] > like[2] > like[1]


def _homing_that_saw(w, poses, corners, floor_sigma=1.0):
    """Homing in the built-in arena's frame (the world's) with the given corners solved and
    the views at ``poses`` seen there (their floor recorded at the solved nodes), then a
    trial begun lost."""
    h = Homing(w.motions, lambda a, b: False, np.random.default_rng(6), HomingConfig(floor_sigma=floor_sigma))
    h.see_with(C.Lens(*w.lens))
    h.starts.append(StartMemory(w.scene, (0.0, 0.0, 0.0)))  # a start other than the one to come
    m = h.metric
    m.begin(0, (0.0, 0.0, 0.0))
    for i, pose in enumerate(poses):
        if i:
            m.move(0.0, 0.0, False, pose)
        h._corners(w.set_pose(Pose(pose)), 0.0)  # counts the floor, records what it showed
    m.corners = dict(corners)
    m.poses = np.array([(x, y, math.radians(d)) for x, y, d in poses])
    return h


def _arena_poses(rng, n):
    return [(rng.uniform(6, 42), rng.uniform(6, 42), rng.uniform(0, 360)) for _ in range(n)]


def test_the_box_is_used_only_where_it_explains_the_floor_seen_at_the_solved_poses():
    w = load_world(None)
    w.reset(1)
    poses = _arena_poses(np.random.default_rng(7), 60)
    h = _homing_that_saw(w, poses, CORNERS)
    assert h._walls() is not None and h.box_fit < 1.0
    # the north-east corner solved at the box's centre: walls where the views saw open floor
    # (in seed 5 three of the four corners were solved 70 inches and more off)
    wide = {**CORNERS, ("red", "green"): (24.0, 24.0)}
    h = _homing_that_saw(w, poses, wide)
    assert h._walls() is None and h.box_fit > h.config.floor_fit


def test_in_a_trial_begun_lost_the_floor_tells_how_far_the_wall_is():
    """A robot at (10, 38) facing east sees the red-green corner (48, 48) at one bearing; the
    bearing fixes the heading of a guess at any place, not the place. It then drives ahead
    twice and turns left. With the floor weighing the guesses too, the filter is within a
    few inches of the true pose; by the corners alone it is not yet."""
    w = load_world(None)
    w.reset(1)
    poses = _arena_poses(np.random.default_rng(8), 40)
    path = [("forward", (16.0, 38.0, 0.0)), ("forward", (22.0, 38.0, 0.0)), ("left", (22.0, 38.0, 30.0))]
    errors = {}
    for sigma in (0.0, 1.0):
        h = _homing_that_saw(w, poses, CORNERS, floor_sigma=sigma)
        h.begin_trial(w.set_pose(Pose((10.0, 38.0, 0.0))), None)  # a start never seen
        assert not h.began_known
        for action, pose in path:
            h.moved_by(action, False, False, None, scene=w.set_pose(Pose(pose)))
        x, y, _, _, _ = h.filter.estimate()
        errors[sigma] = math.dist((x, y), path[-1][1][:2])
    assert errors[1.0] < 3.0 < errors[0.0]


def test_a_view_without_a_known_corner_leaves_the_guesses_to_the_rest_unless_floor_alone():
    """The floor is one number for a pose's three: alone it would leave a few guesses on a
    curve of wrong poses, so it weighs them only with a known corner in view (after a flipped
    camera, say, every corner seen has its colours the other way round)."""
    w = load_world(None)
    w.reset(1)
    poses = _arena_poses(np.random.default_rng(9), 40)
    scene = w.set_pose(Pose((24.0, 10.0, 270.0)))  # facing the south wall: blue alone, no corner
    changed = {}
    for alone in (False, True):
        h = _homing_that_saw(w, poses, CORNERS)
        h.config.floor_alone = alone
        h.begin_trial(w.set_pose(Pose((10.0, 38.0, 0.0))), None)
        f = h.filter
        before = np.concatenate([f.x, f.y, f.h, f.w])
        h._corners(scene, 0.0)
        changed[alone] = not np.array_equal(before, np.concatenate([f.x, f.y, f.h, f.w]))
    assert changed == {False: False, True: True}


def _drive(rng, slam, true_start, n, start=0, bend=0.0, offset=(0.0, 0.0, 0.0), goal=None):
    """A robot in a 48-inch box (the frame: the box's centre is the origin) takes ``n`` random
    actions (drive 6 inches or turn 30 degrees; 5 % and 2 degrees of error; it turns instead of
    driving out of the inner 32 inches); it sees each corner within 45 degrees of its
    heading with 1 degree of error, and the signal within 4 inches of ``goal``. The slam is
    given the commands, the bearings, and for a guess the true pose bent: turned about the
    trial's start by ``bend`` degrees per action so far, then moved by ``offset``. Returns the
    true poses."""
    corners = {k: (cx - 24, cy - 24) for k, (cx, cy) in CORNERS.items()}
    x, y, h = true_start

    def guess(i, x, y, h):
        a = math.radians(bend * i) + offset[2]
        dx, dy = x - true_start[0], y - true_start[1]
        return (true_start[0] + offset[0] + math.cos(a) * dx - math.sin(a) * dy,
                true_start[1] + offset[1] + math.sin(a) * dx + math.cos(a) * dy, h + a)

    true = [(x, y, h)]
    slam.begin(start, guess(0, x, y, h))
    for i in range(1, n + 1):
        inside = abs(x + 6 * math.cos(h)) < 16 and abs(y + 6 * math.sin(h)) < 16
        drive = inside and rng.random() < 0.6
        ahead, turn = (6.0, 0.0) if drive else (0.0, float(rng.choice([30.0, -30.0])))
        h += math.radians(turn) + math.radians(2.0) * rng.standard_normal()
        d = ahead * (1 + 0.05 * rng.standard_normal())
        x, y = x + d * math.cos(h), y + d * math.sin(h)
        slam.move(ahead, turn, False, guess(i, x, y, h))
        seen = {}
        for key, (cx, cy) in corners.items():
            b = _wrap(math.atan2(cy - y, cx - x) - h)
            if abs(b) < math.radians(45):
                seen[key] = b + math.radians(1.0) * rng.standard_normal()
        slam.see(seen)
        if goal is not None and math.dist((x, y), goal) < 4:
            slam.signal(slam.node)
        true.append((x, y, h))
    return np.array(true)


def _error(a, b):
    return float(np.median(np.hypot(*(a[:, :2] - b[:, :2]).T)))


def test_the_solution_unbends_a_bent_frame_and_finds_the_corners():
    rng = np.random.default_rng(3)
    slam = Slam()
    true = _drive(rng, slam, (0.0, 0.0, 0.0), 150, bend=0.2)  # 30 degrees by the end
    assert slam.solve()
    guess = np.array(slam.guess)
    assert _error(guess, true) > 4.0  # the guesses are bent (the test means something)
    assert _error(slam.poses, true) < 0.5 * _error(guess, true)
    assert len(slam.corners) >= 3  # a corner seen from too few spots is left out
    for k, (cx, cy) in CORNERS.items():
        if k in slam.corners:
            assert math.dist(slam.corners[k], (cx - 24, cy - 24)) < 6.0  # an eighth of the side


def test_a_new_start_is_placed_by_the_corners_it_sees():
    rng = np.random.default_rng(4)
    slam = Slam()
    _drive(rng, slam, (0.0, 0.0, 0.0), 120)
    slam.solve()
    # a second start, 15 inches south and facing north; the filter had it 10 inches and 15 degrees off
    true = _drive(rng, slam, (0.0, -15.0, math.pi / 2), 40, start=1, offset=(6.0, 8.0, math.radians(15)))
    first = np.array(slam.guess[-41:])
    assert _error(first, true) > 5.0
    assert slam.solve()
    assert _error(slam.poses[-41:], true) < 2.0


def test_the_goal_is_where_the_signals_came_and_a_move_starts_another():
    rng = np.random.default_rng(5)
    slam = Slam()
    _drive(rng, slam, (0.0, 0.0, 0.0), 200, goal=(8.0, 8.0))
    slam.moved()
    _drive(rng, slam, (0.0, 0.0, 0.0), 200, goal=(0.0, -10.0))
    assert slam.solve()
    assert {s for _, s in slam.signals} == {0, 1}
    # each goal lies within the 4 inches of its true place where the signal comes
    assert math.dist(slam.goals[0], (8.0, 8.0)) < 4.0
    assert math.dist(slam.goals[1], (0.0, -10.0)) < 4.0


def _missed_trial(new_goal, **config):
    """Homing with a metric map that knows the goal at (8, 8) from a first trial; in a second
    trial homing missed it and the signal came near ``new_goal``."""
    rng = np.random.default_rng(10)
    h = Homing({}, lambda a, b: a == b, rng, HomingConfig(**config))
    h.metric = Slam()
    _drive(rng, h.metric, (0.0, 0.0, 0.0), 200, goal=(8.0, 8.0))
    assert h.metric.solve()
    h.goal, h.goal_variance = h.metric.goals[0], 4.0
    first = len(h.metric.signals)
    _drive(rng, h.metric, (0.0, 0.0, 0.0), 300, goal=new_goal)
    h._signal_nodes = [nd for nd, _ in h.metric.signals[first:]]
    del h.metric.signals[first:]
    assert len(h._signal_nodes) >= 3  # the signal came (the test means something)
    h.start, h.starts = StartMemory(Scene(frozenset()), (0.0, 0.0, 0.0)), []
    h.missed = True
    return h


def test_after_a_missed_homing_the_map_tells_that_the_platform_moved():
    h = _missed_trial((0.0, -10.0))
    h.end_trial(reached=True)
    assert h.metric.stay == 1  # a new stay of the platform
    # each stay within the 4 inches where the signal comes, and 2 more for the poses' error
    assert math.dist(h.goal, (0.0, -10.0)) < 6.0  # the new place
    assert math.dist(h.metric.goals[0], (8.0, 8.0)) < 6.0  # the old stay is kept apart


def test_after_a_missed_homing_the_map_keeps_a_platform_that_did_not_move():
    h = _missed_trial((8.0, 8.0))
    h.end_trial(reached=True)
    assert h.metric.stay == 0
    assert {s for _, s in h.metric.signals} == {0}  # the new signals joined the one stay
    assert math.dist(h.goal, (8.0, 8.0)) < 6.0


def test_without_map_moved_a_missed_trial_with_an_unsure_filter_leaves_the_goal():
    h = _missed_trial((0.0, -10.0), map_moved=False)
    h.end_trial(reached=True)  # the filter was never sure on the goal: nothing to go by
    assert h.metric.stay == 0 and {s for _, s in h.metric.signals} == {0}
    assert math.dist(h.goal, (8.0, 8.0)) < 6.0  # the old place stays the goal


def test_nothing_to_solve_before_a_motion():
    slam = Slam()
    assert not slam.solve()
    slam.begin(0, (0.0, 0.0, 0.0))
    assert not slam.solve()


def _arena_run(seed: int, trials: int):
    """An E5 run in the built-in arena, with the world's true pose at each of the metric map's
    nodes (read for measuring only, in the agent's frame)."""
    from benchmarks.common import in_frame
    from engine.given import OdometryAgent, OdometryConfig

    world = load_world(None)
    agent = OdometryAgent(world, config=OdometryConfig(seed=seed))
    h = agent.homing
    truth: list[tuple[float, float, float]] = []
    begin, moved = h.begin_trial, h.moved_by

    def begin_trial(*a, **k):
        out = begin(*a, **k)
        truth.append(world.pose)
        return out

    def moved_by(*a, **k):
        moved(*a, **k)
        truth.append(world.pose)

    h.begin_trial, h.moved_by = begin_trial, moved_by
    agent.run_trials(trials)
    origin = truth[0]
    return agent, np.array([in_frame(p, origin) for p in truth]), origin


def _errors(seed: int) -> tuple[float, float]:
    """Over E5's trials 1-4 (trial 4 from a start never visited), the median distance from the
    true pose of the filter's poses at the time and of the solution's."""
    agent, true, _ = _arena_run(seed, 4)
    m = agent.homing.metric
    assert m is not None and len(m.guess) == len(true) == len(m.poses)
    return _error(np.array(m.guess), true), _error(m.poses, true)


def test_in_the_arena_the_solution_is_nearer_the_true_poses_than_the_filter_was():
    filtered, solved = _errors(1)
    assert solved < filtered, (solved, filtered)


@pytest.mark.slow
def test_in_the_arena_the_solution_is_nearer_the_true_poses_in_most_runs():
    """Seeds 2-6: nearer in four of the five at least (not in every run: in seed 5 a corner
    solved far off leaves the solution 21 inches off against the filter's 16; docs/notes/agent-log.md,
    "A metric map")."""
    errors = {seed: _errors(seed) for seed in (2, 3, 4, 5, 6)}
    assert sum(solved < filtered for filtered, solved in errors.values()) >= 4, errors


def test_the_jacobian_is_the_derivative_of_the_residuals():
    """The solver's steps use an analytic Jacobian: it must match central differences."""
    from engine.given.slam import Solution

    rng = np.random.default_rng(1)
    slam = Slam()
    _drive(rng, slam, (0.0, 0.0, 0.0), 40, goal=(0.0, 0.0))
    slam.signals += [(10, 0), (20, 0)]
    slam.begin(0, (0.1, 0.2, 0.05))  # a second trial from the first start: a tie
    slam.move(6.0, 0.0, False, (6.0, 0.0, 0.0))
    n = len(slam.guess)
    corners = sorted({k for _, k, _ in slam.seen})
    slam._near = [i % 3 == 0 for i in range(n)]  # some drives loosened at a wall
    f = slam._residuals(Solution(n, corners, [0]))
    x = np.concatenate([np.array(slam.guess).ravel() + 0.3 * rng.normal(size=3 * n),
                        20 * rng.normal(size=2 * len(corners)), [3.0, 4.0]])
    r, J = f(x, True)
    numeric = np.empty((len(r), len(x)))
    for i in range(len(x)):
        e = np.zeros(len(x))
        e[i] = 1e-6
        numeric[:, i] = (f(x + e, False)[0] - f(x - e, False)[0]) / 2e-6
    assert np.abs(J.toarray() - numeric).max() < 1e-5
