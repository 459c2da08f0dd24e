"""Path integration, the particle filter over the agent's map of views, and homing.

The expectations come from the geometry of the commanded motions (inches ahead,
degrees left), not from a run: a filter started at a pose and moved without
views follows the sum of the motions; a view seen at two poses (a look-alike) is
told apart by the view after a known motion; homing turns to face the goal and
drives to it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from engine.agent import Agent, AgentConfig
from engine.agent.homing import Homing, HomingConfig
from engine.agent.localise import LocaliseConfig, ParticleFilter, ViewMap
from sbl_lang.terms import Percept, Scene
from worlds import load_world

MOTIONS = {"forward": (6.0, 0.0), "backward": (-4.0, 0.0), "left": (0.0, 30.0), "right": (0.0, -30.0)}


def scene(size: int) -> Scene:
    return Scene(None, (Percept("red", (("size", size),)),))


def homing(seed: int = 1, **config) -> Homing:
    same = lambda a, b: a == b
    return Homing(MOTIONS, same, np.random.default_rng(seed), HomingConfig(**config))


def test_a_filter_moved_without_views_follows_the_commanded_motions():
    f = ParticleFilter(np.random.default_rng(3), LocaliseConfig(particles=400))
    f.at((0.0, 0.0, 0.0))
    for turn, ahead in [(0, 6), (90, 0), (0, 6), (0, 6)]:
        f.move(ahead, turn, blocked=False)
    x, y, h, spread, heading_spread = f.estimate()
    # 6 east, turn left 90, 12 north
    assert math.dist((x, y), (6.0, 12.0)) < 2.5
    assert abs(math.degrees(h) - 90.0) < 6.0
    assert spread > 0.5 and heading_spread > 1.0  # the noise spreads the guesses


def test_a_blocked_drive_does_not_move_the_guesses():
    f = ParticleFilter(np.random.default_rng(3), LocaliseConfig(particles=200))
    f.at((5.0, 5.0, 0.0))
    f.move(6.0, 0.0, blocked=True)
    x, y, _, _, _ = f.estimate()
    assert math.dist((x, y), (5.0, 5.0)) < 0.5


def test_the_view_after_a_motion_tells_two_look_alike_poses_apart():
    """Place 1 was seen at (0, 0) and at (0, 30), both facing east; place 2 only at (6, 0).

    Lost, the filter cannot tell where it is on seeing place 1; after a drive of 6
    inches and the sight of place 2, it is at (6, 0)."""
    m = ViewMap()
    for _ in range(5):
        m.add(1, 0.0, 0.0, 0.0, 1.0)
        m.add(1, 0.0, 30.0, 0.0, 1.0)
        m.add(2, 6.0, 0.0, 0.0, 1.0)
    f = ParticleFilter(np.random.default_rng(5), LocaliseConfig(particles=600, fresh=0.0))
    f.anywhere(m, 1)
    f.see(m, 1)
    _, _, _, spread0, _ = f.estimate()
    assert spread0 > 10  # two hypotheses 30 inches apart
    f.move(6.0, 0.0, blocked=False)
    f.see(m, 2)
    x, y, _, spread, _ = f.estimate()
    assert math.dist((x, y), (6.0, 0.0)) < 3.0 and spread < 5.0


def test_the_newest_views_do_not_weigh_the_guesses():
    """What the filter has just put into the map is its own echo: only older poses count."""
    m = ViewMap()
    m.add(1, 20.0, 0.0, 0.0, 1.0, step=10)
    f = ParticleFilter(np.random.default_rng(5), LocaliseConfig(particles=300, fresh=0.0))
    f.at((0.0, 0.0, 0.0))
    f.see(m, 1, before=10)  # the only record is not older than step 10
    x, _, _, _, _ = f.estimate()
    assert abs(x) < 1.0


def test_a_view_not_mapped_yet_stands_for_the_mapped_places_it_looks_most_like():
    """Places 0-2 are mapped, 3 is not; 4 is the place of the view. The nearest mapped places
    in scene distance within ``similar`` (0.25) stand in, nearest first, at most
    ``similar_places``; none when the view's own place is mapped or ``similar`` is 0."""
    h = homing(similar=0.25, similar_places=2)
    for p in (0, 1, 2):
        h.view_map.add(p, 0.0, 0.0, 0.0, 1.0)
    d = np.array([0.2, 0.1, 0.24, 0.01, 0.0])
    assert h.look_alikes(4, lambda: d) == [1, 0]  # 3 is nearer but not mapped; 2 is third
    assert h.look_alikes(None, lambda: d) == [1, 0]
    assert homing(similar=0.25, similar_places=5).look_alikes(4, lambda: d) == []  # nothing mapped
    assert h.look_alikes(1, lambda: d) == []  # its own place is mapped
    assert homing(similar=0.0).look_alikes(4, lambda: d) == []


def test_the_look_alikes_of_a_view_not_mapped_weigh_the_guesses():
    """Lost between (0, 0) and (30, 0), the robot sees a view whose place is not mapped; its
    look-alike was seen at (0, 0), so the guesses go there. Without look-alikes the view
    weighs nothing and both stay."""
    out = {}
    for alike in ((0,), ()):
        h = Homing({**MOTIONS, "wait": (0.0, 0.0)}, lambda a, b: a == b, np.random.default_rng(4),
                   HomingConfig(localise=LocaliseConfig(particles=600, fresh=0.0)))
        for _ in range(5):
            h.view_map.add(0, 0.0, 0.0, 0.0, 1.0)
            h.view_map.add(1, 30.0, 0.0, 0.0, 1.0)
        h.filter.anywhere(h.view_map, None)
        h.steps = 100  # the map's poses are old enough to weigh the guesses
        h.moved_by("wait", blocked=False, on_goal=False, place=2, look_alikes=alike)
        out[alike] = h.filter.estimate()
    x, y, _, spread, _ = out[(0,)]
    assert math.dist((x, y), (0.0, 0.0)) < 3.0 and spread < 6.0
    assert out[()][3] > 10.0  # two hypotheses 30 inches apart


def test_homing_turns_to_face_the_goal_then_drives_to_it():
    h = homing()
    h.begin_trial(scene(100), None)
    h.goal, h.goal_variance = (0.0, 18.0), 1.0  # straight to the left: 90 degrees, 18 inches
    h._update_estimate(None)
    actions = []
    for _ in range(8):
        a, missed = h.choose(lambda a: True)
        assert missed is None
        actions.append(a)
        h.moved_by(a, blocked=False, on_goal=False, place=None)
        if math.dist((h.x, h.y), h.goal) <= h.config.arrive:
            break
    assert actions[:3] == ["left", "left", "left"]
    assert set(actions[3:]) == {"forward"} and 2 <= len(actions) - 3 <= 4, actions


def test_homing_obeys_advice_and_says_when_it_cannot_go_on():
    h = homing()
    h.begin_trial(scene(100), None)
    h.goal, h.goal_variance = (0.0, 18.0), 1.0
    h._update_estimate(None)
    a, missed = h.choose(lambda a: a not in ("left", "right", "forward", "backward"))
    assert a is None and "advice" in missed
    assert h.choose(lambda a: True) == (None, None)  # missed: homing is over for this trial


def test_homing_at_the_remembered_place_without_the_signal_searches_around_it_then_gives_up():
    h = homing(rings=(7.0,), ring_points=(4,), budget=200)
    h.begin_trial(scene(100), None)
    h.goal, h.goal_variance = (0.0, 0.0), 1.0  # here already, and no signal
    h._update_estimate(None)
    seen = set()
    for _ in range(200):
        a, missed = h.choose(lambda a: True)
        if a is None:
            assert "around it" in missed
            break
        h.moved_by(a, blocked=False, on_goal=False, place=None)
        seen.add((round(h.x / 7), round(h.y / 7)))
    else:
        pytest.fail("homing never gave up")
    # it went round the ring: east, north, west and south of the remembered place
    assert {(1, 0), (0, 1), (-1, 0), (0, -1)} <= seen


def test_a_start_is_recognised_by_its_scene_and_the_first_start_is_the_frames_origin():
    h = homing()
    first = h.begin_trial(scene(100), None)
    assert first.pose == (0.0, 0.0, 0.0)
    other = h.begin_trial(scene(900), None)
    assert other is not first and other.pose is None
    assert h.begin_trial(scene(100), None) is first


def test_the_goal_is_remembered_where_the_signal_came_and_replaced_when_homing_missed_it():
    h = homing()
    h.begin_trial(scene(100), None)
    for a in ["forward", "forward"]:
        h.moved_by(a, blocked=False, on_goal=False, place=None)
    h.moved_by("forward", blocked=False, on_goal=True, place=None)
    g = h.end_trial(reached=True)
    assert g is not None and math.dist(g, (18.0, 0.0)) < 3.0
    # next trial: the goal is not there any more (homing missed it), the signal comes elsewhere
    h.begin_trial(scene(100), None)
    h.missed = True
    for a in ["left", "left", "left", "forward", "forward", "forward"]:
        h.moved_by(a, blocked=False, on_goal=a == "forward" and h.y > 10, place=None)
    g2 = h.end_trial(reached=True)
    assert g2 is not None and g2[1] > 10 and abs(g2[0]) < 4.0


def test_the_arena_offers_its_nominal_motions_and_a_swap_does_not_change_them():
    w = load_world(None)
    w.reset(seed=1)
    assert w.motions == MOTIONS
    w.apply(_event("swap left right"))
    assert w.motions == MOTIONS  # the efference copy: what the action names command
    assert w.effect("left") == "right"


def test_the_agent_homes_in_the_arena_and_not_in_a_scripted_world():
    arena = Agent(load_world(None), config=AgentConfig(seed=1))
    assert arena.homing is not None
    scripted = Agent(load_world("examples/worlds/grid_maze.sbl"), config=AgentConfig(seed=1))
    assert scripted.homing is None
    off = AgentConfig(seed=1)
    off.homing = HomingConfig(enabled=False)
    assert Agent(load_world(None), config=off).homing is None


def _event(text: str):
    from worlds.events import command

    return command(text)
