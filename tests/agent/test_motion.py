"""Motion learned from percepts alone (engine/agent/motion.py; issue 33, item 3).

A planar robot in a box, seen through a made-up sensor (a far landmark's bearing as
``x``, and the distances to two walls as ``value``s): the learner must find, from the
scenes alone, that ``left`` and ``right`` turn by 30 degrees (the view back after 12),
that ``forward`` and ``backward`` drive (``backward`` 4 inches against ``forward``'s 6:
two thirds of a unit), and must then home from a start it knows to where the goal was.
"""

from __future__ import annotations

import math
import random
from typing import ClassVar

import pytest

from engine.agent import Agent, AgentConfig
from engine.agent.motion import DRIVE, TURN, LearnedMotion, _split
from sbl_lang.terms import Percept, Scene
from worlds import load_world

SIZE = 48.0
MOVES = {"forward": (6.0, 0.0), "backward": (-4.0, 0.0), "left": (0.0, 30.0), "right": (0.0, -30.0)}


class Plane:
    """A disc robot in a 48 x 48 box: a drive stops at the walls."""

    def __init__(self, pose=(24.0, 24.0, 0.0)):
        self.pose = pose

    def act(self, action: str) -> Scene:
        x, y, h = self.pose
        d, t = MOVES[action]
        a = math.radians(h)
        nx = min(max(x + d * math.cos(a), 2.0), SIZE - 2.0)
        ny = min(max(y + d * math.sin(a), 2.0), SIZE - 2.0)
        self.pose = (nx, ny, (h + t) % 360.0)
        return self.scene()

    def scene(self) -> Scene:
        x, y, h = self.pose
        # a landmark far to the east seen at a bearing, and range readings to two walls
        bearing = (-h + 180.0) % 360.0 - 180.0
        return Scene(None, (
            Percept("mark", (("x", round(bearing, 1)),)),
            Percept("east", (("value", round(SIZE - x, 1)),)),
            Percept("north", (("value", round(SIZE - y, 1)),)),
        ))


def _change(a: Scene, b: Scene) -> dict:
    out = {}
    for p in a.percepts:
        q = b.get(p.name)
        if q is None:
            continue
        for (k, v), (_, w) in zip(p.attrs, q.attrs):
            out[(p.name, k)] = (float(w) - float(v)) / (360.0 if k == "x" else SIZE)
    return out


def _size(a: Scene, b: Scene, change: dict | None = None) -> float:
    return sum(abs(v) for v in (_change(a, b) if change is None else change).values())


def _motion(**kw) -> LearnedMotion:
    return LearnedMotion(_size, _change, _size, radius=0.01, **kw)


def _steer(m: LearnedMotion, world: Plane, scene: Scene, choose, limit: int,
           what: str) -> tuple[Scene, int]:
    """Act on ``choose(scene)`` until it returns None: the scene then and the steps taken
    (more than ``limit`` fails the test)."""
    for steps in range(limit):
        a = choose(scene)
        if a is None:
            return scene, steps
        after = world.act(a)
        m.observe(scene, a, after)
        scene = after
    raise AssertionError(f"{what} did not end")


def _babble(m: LearnedMotion, world: Plane, scene: Scene, limit: int = 200,
            actions: tuple[str, ...] = tuple(MOVES)) -> Scene:
    m.trial_begun(scene)
    return _steer(m, world, scene, lambda s: m.babble(actions, s), limit, "babbling")[0]


def test_babbling_learns_turns_drives_and_their_lengths():
    world = Plane()
    m = _motion()
    _babble(m, world, world.scene())
    assert m.kind["left"][0] == m.kind["right"][0] == TURN
    assert m.kind["forward"][0] == m.kind["backward"][0] == DRIVE
    assert m.kind["left"][1] == pytest.approx(12.0, abs=0.3)  # the view back after 12
    turn_l, _ = m.motion["left"]
    turn_r, _ = m.motion["right"]
    assert math.degrees(turn_l) == pytest.approx(30.0, abs=1.0)
    assert math.degrees(turn_r) == pytest.approx(-30.0, abs=1.0)
    assert m.motion["forward"] == (0.0, 1.0)  # the unit
    assert m.motion["backward"][1] == pytest.approx(-4.0 / 6.0, abs=0.08)


@pytest.mark.parametrize("seed", [5, 6, 7])
def test_a_drives_length_is_the_median_of_three_measures_in_the_noise(seed):
    """In the arena (the camera's noise, the wheels' slip) one measure of ``backward``
    against ``forward`` was off by a repetition: 0.81 and 0.79 of a forward in seeds 6 and
    7, where the world file sets 4 inches against 6 (2/3; the robot's slip makes it 0.69).
    Three measures, each facing the other way, the median kept: within 0.1 of it. (Seeds
    2 and 9 are still off, docs/notes/sbl-agent.md: two measures that disagree, or none.)"""
    agent = Agent(load_world(None), config=AgentConfig(seed=seed, motion=True))
    agent.run_trials(1)
    assert not agent.motion.babbling
    assert len(agent.motion._samples["backward"]) == 3
    assert agent.motion.motion["backward"][1] == pytest.approx(-4.0 / 6.0, abs=0.1)


def test_the_path_integrated_from_a_trial_start_follows_the_robot():
    world = Plane()
    m = _motion()
    scene = _babble(m, world, world.scene())
    x0, y0, h0 = world.pose
    m.trial_begun(scene)
    for a in ("forward", "left", "left", "left", "forward", "backward", "right", "forward"):
        after = world.act(a)
        m.observe(scene, a, after)
        scene = after
    x, y, h = m.pose
    # the robot's displacement in its start frame, in units of forward (6 inches)
    c, s = math.cos(math.radians(h0)), math.sin(math.radians(h0))
    dx, dy = (world.pose[0] - x0) / 6.0, (world.pose[1] - y0) / 6.0
    assert x == pytest.approx(c * dx + s * dy, abs=0.15)
    assert y == pytest.approx(-s * dx + c * dy, abs=0.15)
    assert math.degrees(h) == pytest.approx((world.pose[2] - h0 + 180) % 360 - 180, abs=3.0)


@pytest.mark.parametrize("search", [0, 48])
def test_homing_from_a_known_start_goes_to_where_the_goal_was(search):
    """Homing alone gets within a unit of where the goal was; without the signal there, it
    gives up (``search`` 0) or searches round it, and gives up within its budget."""
    world = Plane()
    m = _motion(arrive=0.5, search=search)
    scene = _babble(m, world, world.scene())
    start_pose = world.pose = (10.0, 10.0, 90.0)
    start = world.scene()
    m.trial_begun(start)
    scene = start
    # trial 1: a way to the goal; the goal signal at the last two poses
    for a in ("right", "right", "right", "forward", "forward", "left", "left", "left", "forward"):
        after = world.act(a)
        m.observe(scene, a, after)
        scene = after
    goal = world.pose[:2]
    m.on_goal()
    m.trial_ended(True, 9)
    # trial 2 from the same start: homing alone gets within a unit of the goal
    world.pose = start_pose
    scene = world.scene()
    m.trial_begun(scene)
    steps, arrived = 0, None
    while (a := m.home(lambda a: True, tuple(MOVES))) is not None:
        after = world.act(a)
        m.observe(scene, a, after)
        scene = after
        steps += 1
        if arrived is None and any(e["kind"] == "homing-search" for e in m.events):
            arrived = (steps - 1, world.pose)
        assert steps < 9 + 4 + search + 1
    if search == 0:
        arrived = (steps, world.pose)
    assert arrived is not None
    assert math.dist(arrived[1][:2], goal) < 6.0
    assert arrived[0] <= 9
    assert m.events[-1]["kind"] == "homing-gave-up"


def test_a_start_not_seen_before_has_no_way_home():
    world = Plane()
    m = _motion()
    _babble(m, world, world.scene())
    world.pose = (10.0, 10.0, 90.0)
    m.trial_begun(world.scene())
    known = m.frame
    m.on_goal()
    m.trial_ended(True, 1)
    world.pose = (40.0, 30.0, 200.0)
    m.trial_begun(world.scene())
    assert m.frame is not known and m.frame.goal is None
    assert m.home(lambda a: True, tuple(MOVES)) is None
    world.pose = (10.0, 10.0, 90.0)
    m.trial_begun(world.scene())
    assert m.frame is known


def test_a_goal_that_moved_is_forgotten():
    world = Plane()
    m = _motion()
    _babble(m, world, world.scene())
    world.pose = (10.0, 10.0, 90.0)
    m.trial_begun(world.scene())
    world.act("forward")
    m.on_goal()
    m.trial_ended(True, 1)
    frame = m.frame
    assert frame.goal is not None
    m.goal_moved()
    assert frame.goal is None


def test_a_blocked_drive_is_told_by_the_noise_floor():
    import numpy as np

    from engine.agent import motion

    counts = np.zeros(len(motion._BINS) + 1, dtype=np.int64)
    assert _split(counts) == 0.0  # nothing seen: never blocked
    for v in [0.01] * 10 + [0.5] * 90:
        counts[int(np.searchsorted(motion._BINS, v))] += 1
    cut = _split(counts)
    assert 0.01 < cut < 0.5


@pytest.mark.parametrize("world, steps, degrees", [
    (None, 160, 30.0), ("examples/worlds/grid_maze.sbl", 400, 90.0),
    ("examples/worlds/lab.sbl", 200, 20.0)])  # a world no setting was chosen on
def test_the_agent_learns_its_motion_through_its_body_alone(world, steps, degrees):
    """``motion=True`` reads nothing beyond the body (the proxy of test_body.py), learns the
    turns of each world (the arena's 30 degrees, the grid maze's quarter turns, the lab's
    robot's 20 degrees, as their world files set them) and is repeatable: the same seed,
    the same model text and event log."""
    from engine.persist import dumps
    from tests.agent.test_body import Strict

    runs = []
    for _ in range(2):
        log: list[dict] = []
        agent = Agent(Strict(load_world(world)), config=AgentConfig(seed=3, motion=True), log=log.append)
        agent.run_steps(steps)
        runs.append((dumps(agent.learner), list(log)))
        learned = {r["action"]: r for r in log if r["kind"] == "motion-learned" and r["action"]}
        assert {a for a, r in learned.items() if r["motion"] == "turn"} == {"left", "right"}
        turn = math.degrees(agent.motion.motion["left"][0])
        assert turn == pytest.approx(degrees, abs=3.0)
        assert agent.motion.motion["forward"] == (0.0, 1.0)
    assert runs[0] == runs[1]


def test_a_new_start_links_to_a_known_one_through_two_places_seen_from_both():
    """Trial 1 from one start reaches the goal through places; a trial from a new start
    that meets two of them (the same views: here, the same poses) knows where that goal is
    from its own start, and homes there."""
    world = Plane()
    m = _motion(arrive=0.5, search=0)
    scene = _babble(m, world, world.scene())
    ids: dict = {}

    def place(pose):
        x, y, h = pose
        return ids.setdefault((round(x), round(y), round(h) % 360), len(ids))

    def walk(actions, scene):
        for a in actions:
            after = world.act(a)
            m.observe(scene, a, after, place(world.pose))
            scene = after
        return scene

    world.pose = (10.0, 10.0, 0.0)
    scene = world.scene()
    m.trial_begun(scene)
    scene = walk(["forward"] * 4 + ["left"] * 3 + ["forward"] * 3, scene)
    goal = world.pose[:2]  # (34, 28)
    m.on_goal()
    m.trial_ended(True, 10)
    world.pose = (28.0, 10.0, 0.0)  # a new start, on the first path's line
    scene = world.scene()
    m.trial_begun(scene)
    assert m.frame.goal is None
    scene = walk(["forward", "left"], scene)  # (34, 10, 0) and (34, 10, 30): the first's
    assert any(e["kind"] == "motion-linked" for e in m.events)
    assert m.frame.goal == pytest.approx((1.0, 3.0), abs=0.1)  # (6, 18) inches from here
    steps = 0
    while (a := m.home(lambda a: True, tuple(MOVES))) is not None:
        scene = walk([a], scene)
        steps += 1
        assert steps < 20
    assert math.dist(world.pose[:2], goal) < 6.0


@pytest.mark.parametrize("field, value", [("babble", 2), ("babble", True), ("home_arrive", -1.0),
                                          ("home_slack", math.inf), ("home_arrive", math.nan),
                                          ("motion", 1), ("home_sweep", "yes")])
def test_motion_settings_are_checked(field, value):
    from engine.agent import AgentConfig

    with pytest.raises(ValueError, match=field):
        AgentConfig(**{field: value})


def test_the_motion_and_its_sweep_are_on_where_percepts_are_measured_and_off_where_exact():
    """The defaults (None): on in the arena, whose sensors declare their percepts measured,
    off in a scripted world (exact); either forced by a setting; never without the place
    graph (the learned motion keeps its poses and starts by place)."""
    from engine.agent.planner import PlanConfig

    arena, maze = load_world(None), load_world("examples/worlds/grid_maze.sbl")
    on = Agent(arena, config=AgentConfig()).motion
    assert on is not None and on.sweep_on
    assert Agent(maze, config=AgentConfig()).motion is None
    forced = Agent(maze, config=AgentConfig(motion=True)).motion
    assert forced is not None and not forced.sweep_on
    assert Agent(maze, config=AgentConfig(motion=True, home_sweep=True)).motion.sweep_on
    assert Agent(load_world(None), config=AgentConfig(motion=False)).motion is None
    no_sweep = Agent(load_world(None), config=AgentConfig(home_sweep=False)).motion
    assert no_sweep is not None and not no_sweep.sweep_on
    assert Agent(load_world(None), config=AgentConfig(plan=PlanConfig(use_places=False))).motion is None


def test_drives_babbled_into_a_wall_are_not_integrated_as_moves():
    """Babbling begins before the drives are known; once they are, the trial's path is
    integrated anew, and the babbled drives that met a wall count as blocked (before this
    was fixed the 16 forwards into the wall counted as 16 drives)."""
    world = Plane((40.0, 24.0, 0.0))  # a forward from here, then the east wall
    m = _motion()
    start = world.scene()
    x0, y0, _ = world.pose
    _babble(m, world, start)
    x, y, _ = m.pose
    dx, dy = (world.pose[0] - x0) / 6.0, (world.pose[1] - y0) / 6.0
    assert x == pytest.approx(dx, abs=0.3)
    assert y == pytest.approx(dy, abs=0.3)


class Hands(Plane):
    """The plane with a hand: ``pickup`` takes the token lying ahead once; after that it
    changes nothing (an action that acts once, not a drive)."""

    def __init__(self, pose=(24.0, 24.0, 0.0)):
        super().__init__(pose)
        self.held = False

    def act(self, action: str) -> Scene:
        if action == "pickup":
            self.held = True
            return self.scene()
        return super().act(action)

    def scene(self) -> Scene:
        s = super().scene()
        token = Percept("token", (("value", 1.0 if self.held else 0.0),))
        return Scene(None, (*s.percepts, token))


def _live(m: LearnedMotion, world: Plane, actions: tuple[str, ...], steps: int, seed: int = 0) -> None:
    import random

    rng = random.Random(seed)
    scene = world.scene()
    for _ in range(steps):
        a = rng.choice(actions)
        after = world.act(a)
        m.observe(scene, a, after)
        scene = after


class Idle(Hands):
    """The plane with a hand and a ``wait`` that changes nothing, ever."""

    def act(self, action: str) -> Scene:
        return self.scene() if action == "wait" else super().act(action)


def test_a_drive_babbled_into_a_wall_is_babbled_again_facing_another_way():
    """In a world without noise a drive against a wall changes nothing, as a still action
    does (MiniGrid's DoorKey: the agent's first ``forward``s face a wall in most seeds, and
    forward was learned still). A babble that changed nothing is babbled again a quarter
    turn on (the first turn known; ``forward`` is babbled before any turn, so it waits for
    one), up to three more ways: ``forward`` moves facing north, a drive; ``wait`` changes
    nothing facing any way, still."""
    world = Idle((46.0, 24.0, 0.0))  # facing the east wall
    actions = (*MOVES, "wait")
    m = _motion()
    _babble(m, world, world.scene(), limit=400, actions=actions)
    assert m.kind["forward"][0] == DRIVE
    assert m.kind["wait"][0] == "still"
    assert m.motion["forward"] == (0.0, 1.0)  # the unit, listed first
    assert m.motion["backward"][1] == pytest.approx(-4.0 / 6.0, abs=0.08)
    tried = [e["detail"] for e in m.events if e["kind"] == "motion-learned" and e["action"] == "wait"]
    assert tried == ["wait: a still"]
    assert m._still_tries == {"forward": 1, "wait": 3}


def test_what_babbling_concluded_is_checked_against_the_life():
    """Babbled facing a wall with no turn to face another way, ``forward`` changed nothing
    (still); ``pickup`` changed the view at its first step and never after (a drive, by
    babbling alone). Their later uses correct both: forward moves the view in most of
    them, pickup in none, so forward is a drive after all (the unit, being listed first)
    and pickup still."""
    world = Hands((46.0, 24.0, 0.0))  # facing the east wall
    actions = ("forward", "backward", "pickup")
    m = _motion()
    _babble(m, world, world.scene(), limit=300, actions=actions)
    assert m.kind["forward"][0] == "still"
    assert m.kind["pickup"][0] == DRIVE
    world.pose = (24.0, 24.0, 0.0)
    _live(m, world, (*MOVES, "pickup"), 400)
    assert m.kind["forward"][0] == DRIVE
    assert m.kind["pickup"][0] == "still"
    assert m.motion["forward"] == (0.0, 1.0)
    assert m.motion["backward"][1] < 0
    relearned = [e["detail"] for e in m.events if "after all" in (e["detail"] or "")]
    assert len(relearned) == 2, relearned


class Closet:
    """Two cells side by side, six headings (a turn is 60 degrees), three landmarks seen by
    bearing and apparent size, and a token ``pickup`` takes once: ``forward`` moves only
    from the west cell facing east or from the east cell facing west, a sixth of the
    states, so it is blocked in most uses (as in MiniGrid DoorKey's small rooms)."""

    MARKS: ClassVar[dict[str, tuple[float, float]]] = {"a": (5.0, 3.0), "b": (-4.0, 2.0), "c": (1.0, -5.0)}

    def __init__(self):
        self.x, self.h, self.held = 0, 0, False

    def act(self, action: str) -> Scene:
        if action in ("left", "right"):
            self.h = (self.h + (1 if action == "left" else -1)) % 6
        elif action == "forward" and (self.x, self.h) in ((0, 0), (1, 3)):
            self.x = 1 - self.x
        elif action == "pickup":
            self.held = True
        return self.scene()

    def scene(self) -> Scene:
        marks = []
        for name, (mx, my) in self.MARKS.items():
            dx, dy = mx - self.x, my
            bearing = (math.degrees(math.atan2(dy, dx)) - 60.0 * self.h + 180.0) % 360.0 - 180.0
            marks.append(Percept(name, (("x", round(bearing, 1)), ("value", round(100.0 / math.hypot(dx, dy), 2)))))
        return Scene(None, (*marks, Percept("token", (("value", 1.0 if self.held else 0.0),))))


def test_a_drive_that_moves_the_whole_view_stays_a_drive_however_seldom_it_is_free():
    """Babbled, ``forward`` moved once (a drive) and ``pickup`` changed the view once (a drive,
    by babbling alone). In the life after, both move the view in under a quarter of their
    uses; but a forward that moves changes every landmark in view, and a pickup only the
    token: forward stays a drive, pickup is still after all (before the share of the view
    was weighed, forward, free in a sixth of the states, was taken for still as well)."""
    world = Closet()
    actions = ("left", "right", "forward", "pickup")
    m = _motion()
    _babble(m, world, world.scene(), limit=300, actions=actions)
    assert m.kind["forward"][0] == m.kind["pickup"][0] == DRIVE
    _live(m, world, actions, 800, seed=3)
    n, moved = m._checks["forward"]
    assert n >= 20 and moved / n < 0.25  # seldom free: the share alone would call it still
    assert m.kind["forward"][0] == DRIVE
    assert m.kind["pickup"][0] == "still"
    relearned = [e["detail"] for e in m.events if "after all" in (e["detail"] or "")]
    assert len(relearned) == 1 and relearned[0].startswith("pickup"), relearned


class Corridor:
    """A robot in a corridor 48 inches long (its centre 2 inches from either end at most),
    facing east or west: ``forward`` 6 inches, ``backward`` 4, ``about`` half a turn; a
    drive stops at the end it meets. It sees how far the end ahead is by a range finder
    that reads 150 beyond 10 inches and more as the end comes nearer (in the arena's manner,
    though the agent is told none of it), and where it is from the east end, whichever way
    it faces (an attribute that says nothing of what lies ahead when it faces west)."""

    MOVES: ClassVar[dict[str, float]] = {"forward": 6.0, "backward": -4.0}

    def __init__(self, x: float = 24.0, east: bool = True):
        self.x, self.east = x, east

    def act(self, action: str) -> Scene:
        if action == "about":
            self.east = not self.east
        else:
            d = self.MOVES[action] * (1.0 if self.east else -1.0)
            self.x = min(max(self.x + d, 2.0), 46.0)
        return self.scene()

    def ahead(self) -> float:
        return 46.0 - self.x if self.east else self.x - 2.0

    def scene(self) -> Scene:
        d = self.ahead()
        return Scene(None, (
            Percept("mark", (("x", 0 if self.east else 180),)),
            Percept("east", (("value", round(48.0 - self.x, 1)),)),
            Percept("range", (("value", 150 + max(0, round(18.0 * (10.0 - d)))),)),
        ))


def _corridor_life(ahead: bool, steps: int = 2000) -> tuple[LearnedMotion, Corridor]:
    world = Corridor()
    m = _motion(ahead=ahead)
    _babble(m, world, world.scene(), actions=("forward", "backward", "about"))
    _live(m, world, ("forward", "backward", "about"), steps, seed=3)
    return m, world


def test_how_far_the_wall_ahead_is_learned_from_drives_that_met_it():
    """Drives judged blocked place the agent against the end ahead; the drives after them
    on the same heading, how far from it (in forwards). The attribute that a line through
    those fits best is the range finder's, not the position (which says how far the end
    ahead is only when facing east), and it reads the distance in forwards."""
    m, world = _corridor_life(ahead=True)
    assert m.ahead is not None and m.ahead.fit is not None
    assert m.ahead.fit[0] == ("range", "value")
    for x in (43.0, 44.0, 45.0, 46.0):
        world.x, world.east = x, True
        assert m.ahead.distance(world.scene()) == pytest.approx((46.0 - x) / 6.0, abs=0.1)
    world.x = 24.0  # 22 inches from the end: past what the examples reach
    assert m.ahead.distance(world.scene()) is None


@pytest.mark.parametrize("ahead", [True, False])
def test_a_drive_into_the_wall_is_integrated_as_far_as_the_wall_was(ahead):
    """A forward 3 inches before the end moves half a forward; the learned motion, told
    how far the end ahead was, integrates half a forward (without it, a whole one: the
    bulk of the arena's path error, docs/notes/sbl-agent.md)."""
    m, world = _corridor_life(ahead=ahead)
    world.x, world.east = 43.0, True
    before = world.scene()
    m.trial_begun(before)
    m.observe(before, "forward", world.act("forward"))
    assert m.pose[0] == pytest.approx(0.5 if ahead else 1.0, abs=0.1)


def test_what_lies_ahead_is_learned_again_when_the_units_change():
    """The distances ahead are counted in the unit drive; when the life shows a drive was
    still after all, the units are settled again and the distances are forgotten with the
    goals and places kept in the old ones."""
    m, _ = _corridor_life(ahead=True)
    assert m.ahead is not None and m.ahead.examples and m.ahead.fit is not None
    m._checks.clear()  # counted from here: ``forward`` moving the view in none of 20 uses
    for _ in range(20):
        if m._check("forward", DRIVE, False):
            break
    assert m.kind["forward"][0] == "still"
    assert m.ahead.examples == [] and m.ahead.fit is None


def _walk_to_goal(m: LearnedMotion, world: Plane) -> set[tuple[int, int]]:
    """Trial 1 on the toy plane: a random walk over the box from (10, 10), ending on the
    goal where the walk ends; the cells it passed through."""
    world.pose = (10.0, 10.0, 90.0)
    scene = world.scene()
    m.trial_begun(scene)
    rng = random.Random(4)  # a walk whose integrated end homing arrives at
    for _ in range(150):
        a = rng.choice(tuple(MOVES))
        after = world.act(a)
        m.observe(scene, a, after)
        scene = after
    m.on_goal()
    m.trial_ended(True, 150)
    return set(m.frame.cells)


def _home(m: LearnedMotion, world: Plane, found: bool = False) -> Scene:
    """A trial from the same start: home to where the goal was, arriving without the signal
    (``found``: the goal met there, and the trial ended so)."""
    world.pose = (10.0, 10.0, 90.0)
    scene = world.scene()
    m.trial_begun(scene)
    scene, steps = _steer(m, world, scene, lambda s: m.home(lambda a: True, tuple(MOVES)), 200, "homing")
    if found:
        m.on_goal()
        m.trial_ended(True, steps)
    return scene


def test_after_the_goal_moved_the_sweep_goes_over_the_ground_known_from_the_start():
    """``sweep``: once the goal is concluded moved after the agent arrived where it was
    held from this start (an estimate a trial bore out), the agent heads for the cells (a
    drive square of its integrated path) it has been in from this start and not since, the
    nearest first, until none is left: the ground it covers is all it knew from here (a
    random walk of trial 1), not only where it was last."""
    world = Plane()
    m = _motion(sweep=True)
    _babble(m, world, world.scene())
    known = _walk_to_goal(m, world)
    assert len(known) >= 10
    _home(m, world, found=True)
    assert m.frame.held is True
    assert m.sweep(lambda a: True, tuple(MOVES)) is None  # nothing moved: no sweep
    scene = _home(m, world)
    assert any(e["kind"] == "homing-gave-up" and "arrived" in e["detail"] for e in m.events)
    m.goal_moved()
    _steer(m, world, scene, lambda s: m.sweep(lambda a: True, tuple(MOVES)), 12 * len(known), "sweeping")
    f = m.frame
    assert known <= f.swept | f.unreached
    assert len(known & f.swept) >= 0.7 * len(known)
    m.on_goal()
    assert m.sweep(lambda a: True, tuple(MOVES)) is None


def test_no_sweep_unless_the_agent_was_where_the_goal_was_held():
    """A "moved" is sure enough to sweep for only when this trial arrived, without the
    signal, where the goal was held from this start and a trial had borne that estimate
    out (met the goal near it). Concluded from the goal scenes alone, before homing went
    anywhere, or after arriving at an estimate no trial bore out (the arena's E5, whose
    platform never moves, concludes it so, falsely), there is no sweep; nor does a square
    headed for in one trial carry over into the next."""
    def taught(confirmed: bool, sure: bool = True) -> LearnedMotion:
        world.pose = (24.0, 24.0, 0.0)
        m = _motion(sweep=True, sweep_sure=sure)
        _babble(m, world, world.scene())
        _walk_to_goal(m, world)
        if confirmed:
            _home(m, world, found=True)
        return m

    world = Plane()
    m = taught(True)
    world.pose = (10.0, 10.0, 90.0)
    m.trial_begun(world.scene())
    m.goal_moved()  # concluded at the start, before homing went anywhere
    assert m.sweep(lambda a: True, tuple(MOVES)) is None
    m = taught(False)
    _home(m, world)  # arrived, but the estimate was never borne out
    m.goal_moved()
    assert m.sweep(lambda a: True, tuple(MOVES)) is None
    m = taught(True)
    _home(m, world)
    m.goal_moved()
    assert m.sweep(lambda a: True, tuple(MOVES)) is not None and m._cell is not None
    m.trial_ended(False, 600)
    m.trial_begun(world.scene())
    assert m._cell is None
    m = taught(False, sure=False)  # ``sweep_sure`` off: any "moved" is swept for, even at the start
    world.pose = (10.0, 10.0, 90.0)
    m.trial_begun(world.scene())
    m.goal_moved()
    assert m.sweep(lambda a: True, tuple(MOVES)) is not None


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_agent_sweeps_only_while_it_thinks_the_goal_moved(seed):
    """The grid maze's goal moves at trial 4: with ``home_sweep`` the agent, once it has
    concluded "moved", takes sweep steps (``via`` "sweep"), and only then: never while it
    holds the goal where it was; without the setting, never. (Random exploration before the
    first goal, ``explore_frontier`` off: the lives these seeds were chosen in.)"""
    def life(sweep: bool) -> list[tuple[str, bool]]:
        world = load_world("examples/worlds/grid_maze_moved.sbl")
        agent = Agent(world, config=AgentConfig(seed=seed, motion=True, home_sweep=sweep,
                                                explore_frontier=False))
        rows: list[tuple[str, bool]] = []
        agent.run_trials(6, progress=lambda rec: rows.append((agent.via, agent.goals.moved)))
        return rows

    for sweep in (True, False):
        rows = life(sweep)
        swept = [i for i, (via, _) in enumerate(rows) if via == "sweep"]
        if not sweep:
            assert not swept
            continue
        assert swept
        assert all(i > 0 and rows[i - 1][1] for i in swept)  # "moved" held when it was chosen
