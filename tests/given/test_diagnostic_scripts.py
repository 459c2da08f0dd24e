"""The diagnostics docs/notes/agent-log.md quotes (benchmarks/aliasing.py, perfect_places.py, map_error.py,
true_map.py, homing_snapshot.py, drives.py and arrivals.py) run and measure what they say."""

import importlib.util
import json
import math
import sys
from collections import Counter
from pathlib import Path

import cv2
import numpy as np
import pytest

from engine import Learner
from engine.given import OdometryAgent, OdometryConfig
from engine.given.homing import HomingConfig
from engine.agent.life import learner_config_for
from worlds import load_world

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


def _load(name):
    spec = importlib.util.spec_from_file_location(f"{name}_script", BENCHMARKS / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # a dataclass looks its module up there
    spec.loader.exec_module(mod)
    return mod


def test_the_aliasing_measurement_reports_every_view(capsys):
    _load("aliasing").main(["--poses", "40", "--seed", "3"])
    out = capsys.readouterr().out
    assert out.startswith("40 poses in water_maze")
    bands = [line for line in out.splitlines() if line.rstrip().endswith(" deg")]
    assert sum(int(line.split()[1]) for line in bands) == 40  # each view in one band of distance
    walls = [line for line in out.splitlines() if line.startswith("views of ")]
    assert sum(int(line.split(":")[1].split(",")[0]) for line in walls) == 40


def test_the_perfect_places_diagnostic_keys_places_by_the_true_pose():
    pp = _load("perfect_places")
    world = load_world(None)
    agent = OdometryAgent(world, Learner(learner_config_for(world)), OdometryConfig(seed=2, homing=HomingConfig(enabled=False)))
    places = pp.PosePlaces(world, 8.0, 30.0, features=agent.planner.features)
    agent.planner.places = places
    agent.start()
    steps = []
    for _ in range(12):
        before = places.key()
        rec = agent.cycle(explore_only=True)
        steps.append((before, rec.action, places.key()))
    # every edge goes from the cell of the pose before the action to the cell after it
    for before, action, after in steps:
        assert places.index[after] in places.edges[(places.index[before], action)]
    assert len(places) == len({k for b, _, a in steps for k in (b, a)})
    assert places.place_of(agent.scene) == places.index[places.key()]


def test_the_map_error_measurement_compares_the_map_with_the_true_pose_in_the_agents_frame(capsys):
    """The filter starts at the first start, the frame's origin: over the first 30 actions its
    map poses come from the commanded motions, which the motors follow to within inches (a
    frame turned or shifted the wrong way would put them a wall's length off)."""
    _load("map_error").main(["--trials", "1", "--seed", "2", "--limit", "30"])
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("water_maze, seed 2: actions per trial ")
    poses, places = int(out[1].split()[0]), int(out[1].split(" of ")[1].split()[0])
    assert 0 < places <= poses <= 31  # one pose per action and the start, at most
    first = next(line for line in out if line.strip().startswith("0-99"))
    assert int(first.split()[1]) == poses
    assert float(first.split()[2]) < 4.0
    fit = next(line for line in out if line.startswith("the map turned by"))
    assert abs(float(fit.split()[4])) < 10  # 30 actions from the origin: hardly turned


def test_the_map_fit_recovers_a_turn_and_a_shift():
    """Points turned by 20 degrees and shifted by (3, -4) are fitted back exactly; the fit of
    noisy points leaves no more error than no fit (the identity is one of the fits it weighs)."""
    me = _load("map_error")
    rng = np.random.default_rng(0)
    points = rng.uniform(-20, 20, size=(50, 2))
    truth = points @ me.rotation(math.radians(20)).T + np.array([3.0, -4.0])
    turn, shift = me.rigid_fit(points, truth)
    assert math.degrees(turn) == pytest.approx(20.0)
    assert shift == pytest.approx([3.0, -4.0])
    noisy = truth + rng.normal(0, 2, size=truth.shape)
    turn, shift = me.rigid_fit(points, noisy)
    fitted = points @ me.rotation(turn).T + shift
    assert ((fitted - noisy) ** 2).sum() <= ((points - noisy) ** 2).sum()


def test_the_drive_measurement_follows_every_drive_along_the_robots_heading():
    """Seed 2's first trial (41 actions): one row per forward or backward action, and a drive
    whose view changed much went about its commanded length, forward ahead and backward behind
    (the robot spec: forward 6, backward 4; a heading or sign mistake would put them far off)."""
    rows = _load("drives").measure(None, 2, 1)
    world = load_world(None)
    events = []
    agent = OdometryAgent(world, Learner(learner_config_for(world)), OdometryConfig(seed=2), log=events.append)
    agent.start()
    agent.run_trial(None)  # the same run: the same seed
    drives = Counter(e["action"] for e in events if e["kind"] == "action" and e["action"] in ("forward", "backward"))
    assert Counter(r[0] for r in rows) == drives and len(rows) > 10
    for action, ahead in (("forward", 6.0), ("backward", -4.0)):
        free = sorted(r[3] for r in rows if r[0] == action and r[2] >= 0.12)
        assert free, action
        assert abs(free[len(free) // 2] - ahead) < 1.0


def test_the_drive_table_counts_each_drive_in_one_band():
    rows = [("forward", 6.0, 0.01, 0.2), ("forward", 6.0, 0.04, 0.5), ("forward", 6.0, 0.5, 3.0),
            ("forward", 6.0, 0.5, 5.9), ("backward", -4.0, 0.2, -4.1)]
    lines = _load("drives").table(rows)
    assert lines[0] == "backward (commands 4 in): 1 drives, 0 cut short"
    assert lines[3] == "forward (commands 6 in): 4 drives, 3 cut short"
    bands = {line.split()[0]: line.split()[1:] for line in lines[5:]}
    assert bands == {"0-0.03": ["1", "1", "1", "0.20"], "0.03-0.05": ["1", "1", "1", "0.50"],
                     "0.4": ["and", "over", "2", "0", "1", "4.45"]}


def test_the_arrivals_are_where_homing_went_round_its_rings_off_the_platform():
    """Seed 2's first 3 trials (41, 29 and 8 actions): an arrival is recorded only in a trial that
    homed, at most once a trial, and off the platform (the signal was not on there: the robot's
    disc, 2.5 inches, did not reach the 6-inch square, so its centre was over 5.5 inches away)."""
    arrivals, homed, goals = _load("arrivals").measure(None, 2, 3)
    assert 1 <= len(arrivals) <= homed <= 2  # trials 2 and 3 home; trial 1 explores
    assert len({a.trial for a in arrivals}) == len(arrivals)
    for a in arrivals:
        assert a.trial in (2, 3) and a.distance > 5.5
        assert a.found != a.missed  # each of the three trials reached the platform
    # trial 1 begins without a goal; trials 2 and 3 with the one learned where the signal came, when
    # the robot covered the platform. Over these short trials the motors follow the commanded
    # motions to within inches, so a frame turned or shifted the wrong way (the platform's centre
    # put in it wrongly) would show as an error of half a wall's length or more
    assert sorted(goals) == [2, 3] and all(0.0 <= e < 24.0 for e in goals.values())
    assert all(a.pose_error is None if a.by_vector else 0.0 <= a.pose_error < 24.0 for a in arrivals)


def test_the_arrivals_by_trial_are_medians_over_the_runs():
    arr = _load("arrivals")
    rows = [arr.Arrival(1, 2, 8.0, 0.0, False, found=True, pose_error=1.0),
            arr.Arrival(2, 2, 0.0, 12.0, False, found=True, pose_error=3.0),
            arr.Arrival(1, 3, 6.0, 0.0, True, found=True)]
    lines = arr.by_trial(rows, [{2: 20.0, 3: 19.0}, {2: 10.0}])
    assert lines[1] == "    trial 2: 2 arrivals, 10.0; goal 15.0 (2 runs); pose 2.0 (2)"
    assert lines[2] == "    trial 3: 1 arrivals, 6.0; goal 19.0 (1 runs); pose -"
    assert len(lines) == 3


def test_the_arrival_report_names_the_platforms_side_from_the_robots_heading():
    arr = _load("arrivals")
    rows = [arr.Arrival(1, 2, 8.0, 0.0, False, found=True), arr.Arrival(1, 3, 0.0, 6.0, False, found=True),
            arr.Arrival(1, 5, -7.0, -7.0, True, missed=True), arr.Arrival(2, 2, 0.0, -12.0, False)]
    assert [a.direction for a in rows] == ["ahead", "left", "behind-right", "right"]
    lines = arr.report(rows, 6)
    assert lines[0] == "6 trials homed; 4 arrived without the signal"
    assert lines[1].startswith("  all: 4 arrivals, the platform's centre 8.9 in away")  # median of 6, 8, 9.90, 12
    assert lines[1].endswith("found in the rings 2, missed 1")
    assert lines[2].startswith("  by the map: 3 arrivals")
    assert lines[3].startswith("  by a start's vector: 1 arrivals, the platform's centre 9.9 in away")
    assert lines[4] == ("  direction from the heading: ahead 1, ahead-left 0, left 1, behind-left 0, "
                        "behind 0, behind-right 1, right 1, ahead-right 0")
    assert lines[5] == "  mean offset: 0.2 in ahead, -3.2 in to the left"


def _map_errors_after_30_actions(true_map: bool) -> list[float]:
    """Each mapped pose against the world's pose at the step that recorded it (seed 2), logged
    as map_error does; the map labelled by true_map's TrueViewMap, or the agent's own."""
    tm, me = _load("true_map"), _load("map_error")
    world = load_world(None)
    world.reset(seed=2)
    origin = world.pose
    truth = {}
    homing = []

    def log(event):
        if event["kind"] == "action" and homing:
            truth[homing[0].steps + 1] = me.in_frame(world.pose, origin)

    agent = OdometryAgent(world, Learner(learner_config_for(world)), OdometryConfig(seed=2), log=log)
    homing.append(agent.homing)
    if true_map:
        agent.homing.view_map = tm.TrueViewMap(lambda: tm.in_frame(world.pose, origin),
                                               agent.homing.view_map.keep)
    agent.start()
    for _ in range(30):
        agent.cycle(explore_only=True)
    errors = []
    for rows in agent.homing.view_map.records.values():
        for x, y, h, _, step, _ in rows:
            if int(step) in truth:
                t = truth[int(step)]
                errors.append(max(abs(x - t[0]), abs(y - t[1]), abs(math.remainder(h - t[2], math.tau))))
    return errors


def test_the_true_map_diagnostic_puts_the_true_pose_of_each_step_in_the_map():
    """benchmarks/true_map.py replaces each pose the agent maps by the world's pose at that step,
    in the agent's frame (benchmarks/common.py's, whose orientation the map_error test checks):
    checked at the steps the poses were recorded at. The agent's own map, over the same actions,
    is off by inches, so the check can tell a map that is not the truth."""
    true, own = _map_errors_after_30_actions(True), _map_errors_after_30_actions(False)
    assert len(true) >= 20 and len(own) >= 20
    assert max(true) < 1e-9
    assert max(own) > 0.5


def test_the_true_map_diagnostic_runs_both_maps_and_reports_the_e5_figure(capsys):
    tm = _load("true_map")
    r = tm.run(None, 2, 1, True)
    assert r["oracle"] == [7]  # from the script's first start (10, 10, 90) to the platform at (34, 34)
    assert r["actions"][0] >= 1 and len(r["error"]) == 1
    assert math.isnan(tm.late(r))  # one trial: no trials 5-9 to report
    tm.main(["--trials", "1", "--seeds", "2"])
    out = capsys.readouterr().out
    assert "seed 2, the agent's map: fewer than 5 trials, so no E5 figure" in out
    assert "seed 2, the true map:" in out


@pytest.mark.parametrize("script", ["true_map", "map_error", "aliasing", "homing_snapshot", "drives", "arrivals"])
def test_the_diagnostics_refuse_a_world_file_that_does_not_load_with_its_place(script, tmp_path, capsys):
    bad = tmp_path / "bad.sbl"
    bad.write_text("world w: arena.\narena: size (48 48).\n")
    for path in (bad, tmp_path / "missing.sbl"):
        with pytest.raises(SystemExit) as e:
            _load(script).main([str(path)])
        assert e.value.code == 2
        err = capsys.readouterr().err
        assert err.startswith(f"{path}:") and "error" in err


def test_the_homing_snapshot_replays_the_run_the_agent_would_have_had(capsys):
    """benchmarks/homing_snapshot.py: replica 0 of the default settings, replayed from the state
    after trial 1, is the agent's own trial 2 (the fork shares nothing, so replica 0 of the
    second variant starts from the same state too); every action of a replayed trial is counted
    in exactly one phase."""
    hs = _load("homing_snapshot")
    plain = OdometryAgent(load_world(None), config=OdometryConfig(seed=2))
    own = [r.actions for r in plain.run_trials(2)]
    agent = hs.learned(None, 2, 1)
    first = hs.forked(agent, {}, 2, 0, 1)
    again = hs.forked(agent, {}, 2, 0, 1)
    assert first["actions"] == again["actions"] == own[1:]
    assert sum(first["phases"][0].values()) == first["actions"][0]
    other = hs.forked(agent, {}, 2, 1, 1)  # reseeded: the same state, other noise
    assert sum(other["phases"][0].values()) == other["actions"][0]
    hs.main(["--seeds", "2", "--replicas", "2", "--learn", "1", "--trials", "1",
             "--variants", '{"default": {}, "no rings": {"rings": [], "ring_points": []}}'])
    out = capsys.readouterr().out
    assert f"seed 2 default replica 0: {own[1]} (oracle 7)" in out
    assert "no rings: 2 runs" in out and "against default: geometric mean of the ratios" not in out


@pytest.mark.parametrize("text, says", [
    ("{bad", "is not JSON"),
    ('{"x": {"nope": 1}}', "variant 'x': no homing setting named 'nope'"),
    ('{"x": {"rings": 4}}', "variant 'x': rings (1) and ring_points (2) must have as many entries"),
    ('{"x": {"sweep": "lots"}}', "variant 'x': sweep must be a whole number of 0 or more, not 'lots'"),
    ('{"x": {"rings": [4, -8], "ring_points": [4, 8]}}', "rings must be numbers of 0 or more"),
    ("[]", "an object of named settings"),
])
def test_the_homing_snapshot_refuses_settings_it_cannot_use(text, says, capsys):
    with pytest.raises(SystemExit) as e:
        _load("homing_snapshot").main(["--variants", text])
    assert e.value.code == 2
    assert says in capsys.readouterr().err


def test_the_water_maze_runs_are_the_runs_sbl_run_makes(tmp_path, capsys):
    """Each run, in its own process, is the agent's run for its seed (seeds 2 and 4, trial 1,
    computed here in this process); a second invocation against the saved runs pairs them
    seed by seed and, the runs being the same, finds a ratio of exactly 1."""
    from engine.agent import Agent, AgentConfig, Witness

    def one(s):
        w = load_world(None)
        return Agent(w, config=AgentConfig(seed=s), witness=Witness(w)).run_trials(1)[0]

    own = {s: one(s) for s in (2, 4)}  # the SBL agent, given nothing: the script's default
    wm = _load("water_maze")
    saved = tmp_path / "runs.json"
    wm.main(["--seeds", "2,4", "--trials", "1", "--late", "1", "--jobs", "2", "--save", str(saved)])
    out = capsys.readouterr().out
    for s, r in own.items():
        assert f"seed {s} default: {r.actions} (trial 1 over the oracle {r.actions / r.oracle:.2f})" in out
    mean = (own[2].actions / own[2].oracle + own[4].actions / own[4].oracle) / 2
    assert f"default: 2 runs of water_maze; trial 1 over the oracle: mean {mean:.2f}" in out
    assert json.loads(saved.read_text())["runs"]["default"]["2"]["actions"] == [own[2].actions]
    assert json.loads(saved.read_text())["streams"] == "one"  # as sbl run draws
    picture = tmp_path / "runs.png"
    wm.main(["--seeds", "2,4", "--trials", "1", "--late", "1", "--jobs", "1", "--against", str(saved),
             "--plot", str(picture)])
    out = capsys.readouterr().out
    assert "against saved default: geometric mean of the ratios 1.000 (t 0.00 over 2 seeds)" in out
    assert f"the plot is in {picture}" in out
    image = cv2.imread(str(picture))
    assert image is not None and image.shape == (420, 1100, 3)  # the two panels, 11 x 4.2 inches
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no temporary left


def test_the_water_maze_summary_counts_what_issue_5_asks():
    """E5's measure is the late trials' actions over the oracle's (trials 5-9: 52 against the
    oracle's 26 is 2.0, at the target); E6's is, for each trial whose platform moved, whether it
    took fewer actions than trial 1."""
    wm = _load("water_maze")
    oracle = [7, 7, 7, 7, 7, 7, 4, 4, 4]

    def run(actions, platforms, moved=(0,) * 9):
        return {"actions": list(actions), "oracle": oracle, "reached": [True] * 9,
                "start": ["(10, 10, 90)"] * 9, "platform": list(platforms), "moved": list(moved),
                "missed": [0] * 9}

    fixed = ["(34, 34)"] * 9
    e5 = {1: run([100, 9, 9, 9, 14, 14, 8, 8, 8], fixed), 2: run([100, 9, 9, 9, 15, 14, 8, 8, 8], fixed)}
    assert wm.late_ratio(e5[1], (5, 9)) == 2.0
    lines = wm.summary("x", e5, (5, 9), "w")
    assert lines[0] == "x: 2 runs of w; trials 5-9 over the oracle: mean 2.02, median 2.02, at 2 or below 1 (50%)"
    moved = ["a"] * 3 + ["b"] * 3 + ["c"] * 3
    e6 = {1: run([50, 9, 9, 40, 9, 9, 60, 9, 9], moved, (0, 0, 0, 1, 0, 0, 1, 0, 0)),
          2: run([50, 9, 9, 49, 9, 9, 30, 9, 9], moved)}
    last = wm.summary("x", e6, (5, 9), "w")[-1]
    assert last.startswith("  the platform moved at trials 4, 7: the new place found in fewer actions "
                           "than trial 1 after 3 of 4 moves (trial 4: 2, trial 7: 1), after every move in 1 of 2")
    assert last.endswith('"moved" concluded in the trial of the move 2 times')


@pytest.mark.parametrize("args, says", [
    (["--late", "5-12"], "--late 5-12 needs --trials 12 or more"),
    (["--seeds", "3-1"], "the range '3-1' is empty"),
    (["--seeds", "2,2"], "names a seed twice"),
    (["--against", "{tmp}/bad.json"], "not JSON (Expecting value at line 1 column 1)"),
    (["--against", "{tmp}/other.json"], "runs of grid_maze with 9 trials, not of water_maze with 9"),
    (["--against", "{tmp}/none.json"], "No such file or directory"),
    (["--against", "{tmp}/split.json"], "runs with --streams split, not one: a seed is a different run"),
    (["--streams", "two"], "invalid choice: 'two'"),
    (["--plot", "{tmp}/no/such/folder/e5.png"], "--plot {tmp}/no/such/folder/e5.png: not a file in an existing folder"),
])
def test_the_water_maze_refuses_what_it_cannot_use_before_running(args, says, tmp_path, capsys):
    (tmp_path / "bad.json").write_text("nope\n")
    (tmp_path / "other.json").write_text(json.dumps(
        {"format": "sbl water_maze runs 1", "world": "grid_maze", "trials": 9, "runs": {}}))
    (tmp_path / "split.json").write_text(json.dumps(
        {"format": "sbl water_maze runs 1", "world": "water_maze", "trials": 9, "streams": "split",
         "runs": {}}))
    with pytest.raises(SystemExit) as e:
        _load("water_maze").main([a.replace("{tmp}", str(tmp_path)) for a in args])
    assert e.value.code == 2
    assert says.replace("{tmp}", str(tmp_path)) in capsys.readouterr().err


def test_ctrl_c_stops_the_water_maze_runs_and_keeps_the_finished_ones(tmp_path):
    """Ctrl-C after the first run: exit 130, no traceback, the summary and the saved file hold
    the run that finished and nothing else. (Four trials a run, a few seconds each, so that on
    a loaded machine the next run does not end before the Ctrl-C arrives.)"""
    import signal
    import subprocess
    import time

    saved = tmp_path / "runs.json"
    proc = subprocess.Popen(
        [sys.executable, "-u", str(BENCHMARKS / "water_maze.py"), "--seeds", "2,4,6", "--trials", "4",
         "--late", "1", "--jobs", "1", "--save", str(saved)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first = proc.stdout.readline()
    assert first.startswith("seed 2 default: ")
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert "interrupted after 1 of 3 runs" in err
    assert "default: 1 run of water_maze" in out
    assert list(json.loads(saved.read_text())["runs"]["default"]) == ["2"]


def test_the_ring_search_finds_a_platform_at_the_remembered_goal_at_once_and_one_beyond_reach_never():
    """benchmarks/ring_search.py: the robot begins on the remembered goal, so a platform centred
    there is covered before any action, and one 40 inches off is beyond the rings (8 inches and
    the robot's reach), so homing goes round them and misses."""
    rs = _load("ring_search")
    assert rs.search(HomingConfig(), (0.0, 0.0), 0.3, seed=1) == 0
    assert rs.search(HomingConfig(tour=True), (40.0, 0.0), 0.3, seed=1) is None
    # 6 inches ahead: the first drive covers it (the robot's disc reaches 2.5 inches past its
    # centre, the platform's edge is 3 inches before its centre)
    assert rs.search(HomingConfig(tour=True), (6.0, 0.0), 0.0, seed=1) == 1


def test_the_ring_search_report_has_every_variant_and_band(capsys):
    rs = _load("ring_search")
    assert rs.main(["--searches", "40", "--variants", '{"default": {}, "tour": {"tour": true}}']) == 0
    out = capsys.readouterr().out
    assert out.count("all") == 2 and "default:" in out and "tour:" in out
    assert "found" in out and "(a miss counted as the budget, 60)" in out
    with pytest.raises(SystemExit) as e:
        rs.main(["--searches", "0"])
    assert e.value.code == 2
    assert "--searches must be 1 or more" in capsys.readouterr().err
