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

from engine.given import OdometryAgent, OdometryConfig
from engine.given.homing import Homing, HomingConfig
from engine.given.localise import LocaliseConfig, ParticleFilter, ViewMap
from sbl_lang.terms import Percept, Scene
from worlds import load_world

MOTIONS = {"forward": (6.0, 0.0), "backward": (-4.0, 0.0), "left": (0.0, 30.0), "right": (0.0, -30.0)}


def scene(size: int) -> Scene:
    return Scene(None, (Percept("red", (("size", size),)),))


def homing(seed: int = 1, **config) -> Homing:
    same = lambda a, b: a == b
    return Homing(MOTIONS, same, np.random.default_rng(seed), HomingConfig(**config))


def home_until_it_gives_up(h: Homing, after_each=lambda: None, limit: int = 200) -> None:
    """Let homing steer, no signal anywhere, until it says it searched round the goal in vain."""
    for _ in range(limit):
        a, missed = h.choose(lambda a: True)
        if a is None:
            assert missed is not None and "around it" in missed
            return
        h.moved_by(a, blocked=False, on_goal=False, place=None)
        after_each()
    pytest.fail("homing never gave up")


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
    home_until_it_gives_up(h, lambda: seen.add((round(h.x / 7), round(h.y / 7))))
    # it went round the ring: east, north, west and south of the remembered place
    assert {(1, 0), (0, 1), (-1, 0), (0, -1)} <= seen


def test_a_goal_searched_in_vain_is_replaced_by_a_signal_beyond_the_rings_however_unsure():
    """The remembered goal at (0, 0) is unsure (variance 100: a long trial's); homing goes
    there and round its ring without the signal; the signal then comes 14 inches away, after
    80 more actions (unsure too). Agreeing within 3 standard deviations, the two would be
    fused (to about (10, 0)); searched in vain, the new one replaces the old (the goal
    moved, as in E6)."""
    h = homing(rings=(4.0,), ring_points=(4,), budget=200)
    h.begin_trial(scene(100), None)
    h.goal, h.goal_variance = (0.0, 0.0), 100.0
    h._update_estimate(None)
    home_until_it_gives_up(h)
    for i in range(80):
        h.moved_by("left" if i % 2 else "right", blocked=False, on_goal=False, place=None)
    h.filter.at((14.0, 0.0, 0.0))
    h.moved_by("left", blocked=False, on_goal=True, place=None)
    assert h.end_trial(reached=True) is not None and math.dist(h.goal, (14.0, 0.0)) < 1.5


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


def test_a_signal_after_a_long_trial_counts_for_less_than_one_after_a_short_one():
    """With ``drift`` a signal's variance grows by that many square inches per action of
    its trial (the filter is often surer than its drift warrants). The filter is sure at
    both signals (put there, as a view would put it); the first comes after 40 actions at
    (12, 0), the second after 3 at (10.4, 6): the goal ends near the second, and without
    the drift halfway between them."""
    out = {}
    for drift in (0.5, 0.0):
        h = homing(drift=drift)
        h.begin_trial(scene(100), None)
        for i in range(38):
            h.moved_by("left" if i % 2 else "right", blocked=False, on_goal=False, place=None)
        h.filter.at((12.0, 0.0, 0.0))
        h.moved_by("left", blocked=False, on_goal=False, place=None)
        h.filter.at((12.0, 0.0, 0.0))
        h.moved_by("right", blocked=False, on_goal=True, place=None)
        h.end_trial(reached=True)
        assert (h.goal_variance >= 0.5 * 40) == (drift > 0)
        h.begin_trial(scene(100), None)
        h.moved_by("left", blocked=False, on_goal=False, place=None)
        h.moved_by("forward", blocked=False, on_goal=False, place=None)
        h.filter.at((10.4, 6.0, math.radians(30)))
        h.moved_by("right", blocked=False, on_goal=True, place=None)
        h.end_trial(reached=True)
        out[drift] = h.goal
    assert math.dist(out[0.5], (10.4, 6.0)) < 1.5
    assert math.dist(out[0.0], (10.4, 6.0)) > 2.0


def test_a_known_start_is_turned_so_that_the_motion_from_it_leads_to_the_goal():
    """A second start believed at (10, 0) heading 30 degrees; the goal is at (10, 20). The
    robot turns left 90 degrees and drives 18 inches and the signal comes. The motion
    commanded from the start points 90 degrees left of its heading, so the start faces 0
    degrees, not 30: with ``anchor_start`` its heading moves most of the way there (the start's
    variance, 16 square inches, is larger than the signal's); without, it stays well off (the
    filter's heading is the start's plus the turns, pulled a little by the goal's position)."""
    headings = {}
    for anchor in (True, False):
        h = homing(anchor_start=anchor)
        h.begin_trial(scene(100), None)
        h.goal, h.goal_variance = (10.0, 20.0), 1.0
        second = h.begin_trial(scene(900), None)
        second.pose, second.variance = (10.0, 0.0, math.radians(30)), 16.0
        h.begin_trial(scene(900), None)
        for a in ["left", "left", "left", "forward", "forward"]:
            h.moved_by(a, blocked=False, on_goal=False, place=None)
        h.moved_by("forward", blocked=False, on_goal=True, place=None)
        assert second.pose is not None
        headings[anchor] = math.degrees(second.pose[2])
        if anchor:  # and it lies on the line from the goal back along the motion
            assert math.dist(second.pose[:2], (10.0, 2.0)) < 4.0
    assert abs(headings[True]) < 10.0
    assert headings[False] > 18.0


def test_a_new_start_is_learned_only_from_a_signal_that_came_soon_enough():
    """A new start, the filter sure all along (put at (0, 20), (6, 20), (12, 20) facing east
    before each of 3 drives, as views would): the signal at (18, 20) gives the start the
    pose 18 inches back along the drives, (0, 20); the same after more than ``start_within``
    actions leaves it unknown, so the next trial from it begins lost."""
    poses = {}
    for turns in (0, 70):
        h = homing(start_within=60)
        h.begin_trial(scene(100), None)
        new = h.begin_trial(scene(900), None)
        for i in range(turns):
            h.moved_by("left" if i % 2 else "right", blocked=False, on_goal=False, place=None)
        for k in range(3):
            h.filter.at((6.0 * k, 20.0, 0.0))
            h.moved_by("forward", blocked=False, on_goal=k == 2, place=None)
        h.end_trial(reached=True)
        poses[turns] = new.pose
    assert poses[0] is not None and math.dist(poses[0][:2], (0.0, 20.0)) < 2.0
    assert poses[70] is None


def test_a_trial_begun_lost_maps_its_views_only_once_the_signal_came():
    """A trial at a known start maps a sure view at once; at a new start the filter is lost,
    and however sure it gets (put at a pose before each drive, as views would), its views
    enter the map only after the trial's first signal, unless ``map_lost`` says otherwise."""
    def mapped(**config) -> tuple[set[int], set[int]]:
        h = homing(**config)
        h.begin_trial(scene(100), None)  # the first start: known, the frame's origin
        h.moved_by("forward", blocked=False, on_goal=False, place=1)
        known = set(h.view_map.records)
        h.begin_trial(scene(900), None)  # a new start: lost
        for k, (place, signal) in enumerate([(2, False), (3, False), (4, True), (5, False)]):
            h.filter.at((6.0 * k, 20.0, 0.0))
            h.moved_by("forward", blocked=False, on_goal=signal, place=place)
        return known, set(h.view_map.records) - known

    known, lost = mapped()
    assert known == {1}
    assert lost == {5}  # places 2-4 came before the signal was on record
    assert mapped(map_lost=True)[1] == {2, 3, 4, 5}


def test_the_arena_offers_its_nominal_motions_and_a_swap_does_not_change_them():
    w = load_world(None)
    w.reset(seed=1)
    assert w.motions == MOTIONS
    w.apply(_event("swap left right"))
    assert w.motions == MOTIONS  # the efference copy: what the action names command
    assert w.effect("left") == "right"


def test_the_agent_homes_in_the_arena_and_not_in_a_scripted_world():
    arena = OdometryAgent(load_world(None), config=OdometryConfig(seed=1))
    assert arena.homing is not None
    scripted = OdometryAgent(load_world("examples/worlds/grid_maze.sbl"), config=OdometryConfig(seed=1))
    assert scripted.homing is None
    off = OdometryConfig(seed=1)
    off.homing = HomingConfig(enabled=False)
    assert OdometryAgent(load_world(None), config=off).homing is None


def _event(text: str):
    from worlds.events import command

    return command(text)


def _agent_at_a_goal_searched_in_vain(began_known: bool = True) -> OdometryAgent:
    """An arena agent whose homing went round the remembered goal (0, 0) without the signal,
    with two goal scenes: g1 met there, g2 met 30 inches away."""
    from sbl_lang.terms import Goal

    config = OdometryConfig(seed=1)
    config.homing = HomingConfig(tried_by_homing=True, sweep=150)
    agent = OdometryAgent(load_world(None), config=config)
    agent.start()
    scene = agent.scene
    agent.goals.goals[:] = [Goal("g1", scene.percepts, 3, 0), Goal("g2", scene.percepts, 1, 0)]
    agent.goal_poses = {"g1": [(1.0, -1.0, -1, True)], "g2": [(30.0, 30.0, -1, True)]}
    h = agent.homing
    h.goal, h.goal_variance = (0.0, 0.0), 4.0
    h._searched_in_vain, h._began_known, h.missed = True, began_known, True
    return agent


def test_goal_scenes_met_where_homing_searched_in_vain_count_as_tried():
    agent = _agent_at_a_goal_searched_in_vain()
    agent._tried_by_homing()
    assert agent.goals.tried == {"g1"} and not agent.goals.moved
    # once the scene met far away is tried as well, every scene is: the goal moved, and the
    # agent sweeps the box for it
    agent.goal_poses["g2"] = [(5.0, 5.0, -1, True)]
    agent._tried_by_homing()
    assert agent.goals.moved
    action, planned, _ = agent.choose()
    assert planned and agent.via == "sweep" and action == "forward"


def test_where_a_goal_scene_was_met_follows_the_metric_map_once_solved():
    """The filter had g2 met 30 inches away (or was not sure where it was); the metric map
    solved that node next to the remembered goal: homing's search there tried g2 as well."""
    agent = _agent_at_a_goal_searched_in_vain()
    h = agent.homing
    assert h.follows_map  # the built-in arena offers the camera's lens
    h.metric.poses = np.array([[30.0, 30.0, 0.0], [2.0, 1.0, 0.0]])
    agent.goal_poses["g2"] = [(30.0, 30.0, 1, True)]
    agent.goal_poses["g1"] = [(9.0, 9.0, 7, False)]  # not solved yet, the filter unsure: unknown
    assert h.where_met(agent.goal_poses["g2"]) == [(2.0, 1.0)]
    assert h.where_met(agent.goal_poses["g1"]) == []
    agent._tried_by_homing()
    assert agent.goals.tried == {"g2"} and not agent.goals.moved
    h.config.map_moved = False  # without it the filter's poses, as before
    assert h.where_met(agent.goal_poses["g2"]) == [(30.0, 30.0)]


def test_a_trial_begun_lost_does_not_count_goal_scenes_tried_by_homing():
    """From a start whose pose was not known the filter began lost, so being at the remembered
    goal is not to be trusted: the scenes must be tried by reaching them."""
    agent = _agent_at_a_goal_searched_in_vain(began_known=False)
    agent._tried_by_homing()
    assert not agent.goals.tried and not agent.goals.moved


def test_the_tour_goes_out_along_the_heading_then_round_the_outer_ring_to_the_left():
    h = homing(tour=True)
    c, s = math.cos(math.pi / 4), math.sin(math.pi / 4)
    points = h._tour((0.0, 0.0), math.radians(10.0))  # facing nearly east
    expected = [(4, 0), (8, 0), (8 * c, 8 * s), (0, 8), (-8 * c, 8 * s), (-8, 0), (-8 * c, -8 * s), (0, -8),
                (8 * c, -8 * s), (0, -4), (-4, 0), (0, 4)]
    assert len(points) == len(expected)
    for p, q in zip(points, expected):
        assert math.dist(p, q) < 1e-9, (points, expected)


def test_the_tour_searches_the_rings_in_fewer_actions_than_the_nearest_point_first():
    def search(**config) -> list[str]:
        h = homing(seed=3, **config)
        h.begin_trial(scene(100), None)
        h.goal, h.goal_variance = (0.0, 0.0), 1.0  # here already, facing east, and no signal
        h._update_estimate(None)
        actions: list[str] = []
        for _ in range(200):
            a, missed = h.choose(lambda a: True)
            if a is None:
                assert missed is not None and "around it" in missed
                return actions
            actions.append(a)
            h.moved_by(a, blocked=False, on_goal=False, place=None)
        pytest.fail("homing never gave up")

    tour, nearest = search(tour=True), search()
    # out along the heading (one 6-inch drive passes the inner and the outer ring's points
    # ahead), then round the outer ring to the left
    assert tour[0] == "forward" and tour[1] == "left", tour
    assert "right" not in tour[: tour.index("forward", 1)], tour
    # the nearest point left often lies behind the robot; the round does not turn back
    assert len(tour) < len(nearest), (len(tour), len(nearest))


def test_the_settings_for_a_platform_that_moves_are_the_defaults_and_reach_the_goal_list():
    """docs/notes/agent-log.md, "The settings for a platform that moves made the default": the sweep,
    the scenes tried by homing and forgetting the scenes of an old place are on by default,
    and ``forget_moved`` is handed to the agent's goal list (off there, it is off in the list)."""
    config = HomingConfig()
    assert (config.sweep, config.tried_by_homing, config.forget_moved) == (150, True, True)
    assert OdometryAgent(load_world(None), config=OdometryConfig(seed=1)).goals.forget_moved
    off = OdometryConfig(seed=1, homing=HomingConfig(forget_moved=False))
    assert not OdometryAgent(load_world(None), config=off).goals.forget_moved


def _first_trial(streams: str, particles: int = 600) -> tuple[list[str], int]:
    """Seed 2's first trial in the arena, its first 40 actions at most (the whole trial takes 41
    with the defaults): the actions, and the filter's guesses at its end."""
    config = OdometryConfig(seed=2, streams=streams, trial_budget=40,
                         homing=HomingConfig(localise=LocaliseConfig(particles=particles)))
    actions: list[str] = []
    agent = OdometryAgent(load_world(None), config=config,
                  log=lambda e: actions.append(e["action"]) if e["kind"] == "action" else None)
    agent.run_trials(1)
    return actions, len(agent.homing.filter.x)


def test_split_streams_let_two_filters_act_alike_until_one_steers():
    """OdometryConfig.streams: with the draws split, the actions come from a generator the filter
    does not draw from, so a filter of half the guesses leaves trial 1 (nothing homes before the
    goal is first found) exactly as it was; with one generator it changes it (docs/notes/agent-log.md:
    chaos alone then shows as a paired t of 1.4 on trial 1 over 120 seeds)."""
    split, n = _first_trial("split")
    assert n == 600 and len(split) == 40
    half, n = _first_trial("split", particles=300)
    assert n == 300 and half == split
    one = _first_trial("one")[0]
    assert _first_trial("one", particles=300)[0] != one


def test_streams_must_be_one_or_split():
    with pytest.raises(ValueError, match="streams must be one of one, split, not 'two'"):
        OdometryConfig(streams="two")


def test_settings_made_in_code_are_checked_for_range_too():
    """issue 37: check_settings took ring_points (0, 0) or an infinite arrive made in code."""
    from engine.given.homing import check_settings

    for bad, words in [({"ring_points": (0, 0)}, "ring_points must be whole numbers of 1 or more"),
                       ({"arrive": float("inf")}, "arrive must be a finite number"),
                       ({"rings": (float("nan"), 8.0)}, "rings must be finite numbers"),
                       ({"corner_fresh": 2.0}, "corner_fresh is a share")]:
        with pytest.raises(ValueError, match=words):
            check_settings(bad)
    check_settings({"rings": (4.0,), "ring_points": (6,), "arrive": 2.0, "guess": 1.0})
