"""``sbl run`` and ``sbl demo``: outputs, determinism, bad input, Ctrl-C."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import sbl_lang
from engine import Learner
from engine.cli import main

MAZE = "examples/worlds/grid_maze.sbl"


def _run(args, capsys):
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_run_writes_model_events_trials_and_prints_a_summary(tmp_path, capsys):
    out = tmp_path / "out"
    code, stdout, err = _run([ "run", MAZE, "--trials", "3", "--seed", "2", "--out", str(out), "-q"], capsys)
    assert code == 0, err
    for word in ("actions", "surprises", "active rules", "explored rules", "rejected rules",
                 "relevance flags", "goal scenes", "trials"):
        assert word in stdout
    model = Learner.load(out / "model.sbl")
    assert model.step > 0 and model.model.goals
    lines = (out / "events.jsonl").read_text().splitlines()
    records = [json.loads(x) for x in lines]
    assert all("step" in r and "trial" in r and "kind" in r for r in records)
    kinds = {r["kind"] for r in records}
    assert {"action", "created", "goal-added", "trial-start", "trial-end"} <= kinds
    rows = list(csv.DictReader((out / "trials.csv").open()))
    assert [r["trial"] for r in rows] == ["1", "2", "3"]
    assert set(rows[0]) == {"trial", "start", "platform", "actions", "oracle", "reached"}
    assert all(r["reached"] == "yes" for r in rows)
    assert rows[0]["platform"] == "c3_3e c3_3n c3_3s c3_3w"
    assert not list(out.glob(".*tmp"))


def test_the_same_seed_writes_the_same_model_and_event_log(tmp_path, capsys):
    texts = []
    for name in ("a", "b"):
        out = tmp_path / name
        assert _run(["run", MAZE, "--steps", "150", "--seed", "5", "--out", str(out), "-q"], capsys)[0] == 0
        texts.append(((out / "model.sbl").read_bytes(), (out / "events.jsonl").read_bytes()))
    assert texts[0] == texts[1]
    out = tmp_path / "c"
    _run(["run", MAZE, "--steps", "150", "--seed", "6", "--out", str(out), "-q"], capsys)
    assert (out / "events.jsonl").read_bytes() != texts[0][1]


def test_run_with_motion_learns_the_turns_and_homes_from_a_known_start(tmp_path, capsys):
    """``--motion``: the grid maze's quarter turns learned from its scenes, and a later trial
    from trial 1's start homed (SPEC 3.1: nothing read but the body; tests/agent/test_motion.py)."""
    out = tmp_path / "out"
    code, _, err = _run(["run", MAZE, "--trials", "3", "--seed", "1", "--motion", "--out", str(out),
                         "-q"], capsys)
    assert code == 0, err
    records = [json.loads(x) for x in (out / "events.jsonl").read_text().splitlines()]
    turns = {r["action"]: r["detail"] for r in records
             if r["kind"] == "motion-learned" and r["motion"] == "turn"}
    assert set(turns) == {"left", "right"}
    assert all("after 4.00" in d for d in turns.values())
    assert any(r["kind"] == "action" and r["via"] == "home" and r["trial"] > 1 for r in records)
    assert not any(r["kind"] == "action" and r["via"] == "babble" and r["trial"] > 1 for r in records)


@pytest.mark.parametrize("flag", ["--motion", "--no-motion"])
def test_motion_with_given_odometry_is_refused_before_the_run(tmp_path, capsys, flag):
    out = tmp_path / "out"
    code, _, err = _run(["run", flag, "--given", "odometry", "--out", str(out)], capsys)
    assert code == 2 and "--motion" in err and "Traceback" not in err
    assert not out.exists()


@pytest.mark.parametrize("flags, babbles", [([], True), (["--no-motion"], False)])
def test_the_arena_learns_its_motion_unless_told_not_to(tmp_path, capsys, flags, babbles):
    """In the arena (percepts measured) the learned motion is on by default: the first
    actions babble; ``--no-motion`` turns it off."""
    out = tmp_path / "out"
    code, _, err = _run(["run", "--steps", "6", "--seed", "1", *flags, "--out", str(out), "-q"], capsys)
    assert code == 0, err
    vias = [json.loads(x).get("via") for x in (out / "events.jsonl").read_text().splitlines()
            if json.loads(x)["kind"] == "action"]
    assert len(vias) == 6 and (set(vias) == {"babble"}) == babbles and ("babble" in vias) == babbles


def test_run_in_the_arena_writes_a_picture_per_trial(tmp_path, capsys):
    out = tmp_path / "arena"
    code, _stdout, err = _run(["run", "--steps", "25", "--seed", "1", "--out", str(out), "-q"], capsys)
    assert code == 0, err
    pngs = sorted(out.glob("trial_*.png"))
    assert pngs and pngs[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "args, words",
    [
        (["run", MAZE, "--steps", "5", "--trials", "2"], "not allowed with"),
        (["run", MAZE, "--steps", "0"], "at least 1"),
        (["run", "no/such/world.sbl"], "no such file"),
    ],
)
def test_bad_arguments_give_one_clear_line_and_exit_2(args, words, capsys):
    with pytest.raises(SystemExit) as e:
        main(args) if args[-1] != "no/such/world.sbl" else sys.exit(main(args))
    assert e.value.code == 2
    assert words in capsys.readouterr().err


def test_bad_advice_is_reported_located_before_the_run_and_nothing_is_written(tmp_path, capsys):
    out = tmp_path / "out"
    bad = tmp_path / "bad.sbl"
    bad.write_text("advice never x: (white, %, 0) -> fly -> (white, <).\n")
    code, _, err = _run(["run", MAZE, "--steps", "5", "--advice", str(bad), "--out", str(out)], capsys)
    assert code == 2
    assert f"{bad}:1:34: error: unknown action 'fly'" in err
    assert "Traceback" not in err
    assert not out.exists()
    broken = tmp_path / "broken.sbl"
    broken.write_text("advice never x: (white, %, 0) -> forward (white, <).\n")
    code, _, err = _run(["run", MAZE, "--advice", str(broken), "--out", str(out)], capsys)
    assert code == 2 and f"{broken}:1:" in err and not out.exists()


def test_an_output_folder_that_cannot_be_written_is_refused_before_the_run(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code, _, err = _run(["run", MAZE, "--steps", "5", "--out", str(blocker)], capsys)
    assert code == 2 and "not a folder" in err
    code, _, err = _run(["run", MAZE, "--steps", "5", "--save", str(tmp_path / "nodir" / "m.sbl")], capsys)
    assert code == 2 and "does not exist" in err


def test_sequences_run_first_and_alone(capsys):
    code, stdout, _ = _run(["run", "examples/worlds/walkthrough.sbl", "--sequence",
                            "examples/sequences/walkthrough.sbl", "-q"], capsys)
    assert code == 0
    assert "plan approach: completed" in stdout
    assert "experiment floor_edge: confirmed" in stdout
    assert "example stuck: completed" in stdout


def test_ctrl_c_saves_what_was_learned_so_far_and_says_where(tmp_path):
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    p = subprocess.Popen([sys.executable, "-m", "engine", "run", MAZE, "--steps", "1000000", "--out", str(out), "-q"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    # the output folder is made once the files are checked, just before the run starts;
    # wait for it rather than for a fixed time, so a slow machine does not interrupt the imports
    deadline = time.monotonic() + 120
    while not out.exists() and p.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    assert out.exists(), p.communicate()[1]
    time.sleep(2)  # into the run
    p.send_signal(signal.SIGINT)
    stdout, stderr = p.communicate(timeout=60)
    assert p.returncode == 130, stderr
    assert "Traceback" not in stderr
    assert "saved" in stderr and f"wrote {out / 'model.sbl'}" in stdout
    model = Learner.load(out / "model.sbl")
    assert model.step > 0
    assert (out / "events.jsonl").exists() and not list(out.glob(".*tmp"))


def test_demo_runs_the_water_maze_and_writes_its_pictures(tmp_path, capsys, monkeypatch):
    from engine.given import odometry

    def refused(*args, **kw):
        raise AssertionError("sbl demo must run the SBL agent, given nothing")

    monkeypatch.setattr(odometry.OdometryAgent, "__init__", refused)
    out = tmp_path / "demo"
    code, stdout, err = _run(["demo", "--trials", "1", "--seed", "2", "--out", str(out), "-q"], capsys)
    assert code == 0, err
    assert "trial  actions  oracle" in stdout
    for name in ("trial_01.png", "actions.png", "model.sbl", "events.jsonl", "trials.csv"):
        assert (out / name).exists(), name
    sbl_lang.load(out / "model.sbl")
    # the demo is the SBL agent, given nothing: its motion learned (babbled) from the scenes,
    # as by default in the arena, whose percepts are measured
    vias = {json.loads(x).get("via") for x in (out / "events.jsonl").read_text().splitlines()}
    assert "babble" in vias and vias & {"explore", "places", "rules"}


def test_goal_files_are_loaded_before_the_run_and_checked(tmp_path, capsys):
    code, _out, _ = _run(["run", "examples/worlds/walkthrough.sbl", "--goal", "examples/goals/walkthrough.sbl",
                         "--steps", "30", "--seed", "3", "--out", str(tmp_path / "o"), "-q"], capsys)
    assert code == 0
    events = [json.loads(l) for l in (tmp_path / "o" / "events.jsonl").read_text().splitlines()]
    assert any(e["kind"] == "goal-reached" and e["goal"] == "at_the_wall" for e in events)
    assert "goal at_the_wall:" in (tmp_path / "o" / "model.sbl").read_text()
    bad = tmp_path / "goals.sbl"
    bad.write_text("goal g: red(size=1).\nscene s: red(size=2).\n")
    code, _, err = _run(["run", MAZE, "--goal", str(bad), "--out", str(tmp_path / "o2")], capsys)
    assert code == 2 and f"{bad}:2:1: error: a goal file holds goal statements" in err
    assert not (tmp_path / "o2").exists()


def test_ctrl_c_stops_the_run_after_the_cycle_it_came_in(tmp_path):
    from engine.agent import Agent, AgentConfig
    from engine.experiments import run
    from worlds import load_world

    world = load_world(MAZE)
    agent = Agent(world, config=AgentConfig(seed=2))
    seen = []

    def progress(rec):
        seen.append(rec.step)
        if len(seen) == 5:
            os.kill(os.getpid(), signal.SIGINT)  # as a terminal's Ctrl-C would

    before = signal.getsignal(signal.SIGINT)
    result = run(agent, world, steps=10_000, out=tmp_path, progress=progress)
    assert result.interrupted
    assert agent.actions_taken == 5 == len(seen)  # no cycle after the one Ctrl-C came in
    assert signal.getsignal(signal.SIGINT) is before  # the handler is put back
    assert Learner.load(tmp_path / "model.sbl").step == 5


@pytest.mark.parametrize("setting, words", [
    ("nope=1", "no homing setting named 'nope' (the settings: anchor_start, arrive,"),
    ("sweep", "'sweep' is not NAME=VALUE"),
    ("sweep=x", "sweep must be a whole number of 0 or more, not 'x'"),
    ("sweep=-1", "sweep must be a whole number of 0 or more, not '-1'"),
    ("guess=nan", "guess must be a finite number of 0 or more, not 'nan'"),
    # issue 37: non-finite and out-of-range values, and digits other than ASCII, were taken
    ("arrive=inf", "arrive must be a finite number of 0 or more, not 'inf'"),
    ("arrive=1e999", "arrive must be a finite number, not 1e999"),
    ("arrive=0", "arrive must be more than 0, not 0"),
    ("rings=1e999,8", "rings must be finite numbers, not 1e999,8"),
    ("rings=0,8", "rings must be radii of more than 0 inches"),
    ("ring_points=0,0", "ring_points must be whole numbers of 1 or more"),
    ("guess=1.5", "guess is a share, from 0 to 1, not 1.5"),
    ("sweep=\u0663", "sweep must be a whole number of 0 or more, not '\u0663'"),
    ("enabled=maybe", "enabled must be true or false, not 'maybe'"),
    ("ring_points=4.5,8", "ring_points must be whole numbers of 0 or more"),
    ("rings=4,8,12", "rings (3) and ring_points (2) must have as many entries"),
])
def test_a_bad_homing_setting_is_refused_before_the_run(setting, words, tmp_path, capsys):
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as e:
        sys.exit(main(["run", "--steps", "5", "--given", "odometry", "--homing", setting, "--out", str(out),
                       "-q"]))
    assert e.value.code == 2
    assert words in capsys.readouterr().err
    assert not out.exists()


def test_homing_settings_reach_the_agent(tmp_path, capsys):
    """``--given odometry --homing enabled=false`` runs the agent a HomingConfig(enabled=False) runs
    (computed here), and no action of it is chosen by homing; ``--homing sweep=150 --homing
    tried_by_homing=true`` parses to the two options, typed."""
    from engine.agent import Witness
    from engine.cli.run import homing_setting
    from engine.given import OdometryAgent, OdometryConfig
    from engine.given.homing import HomingConfig
    from worlds import load_world

    w = load_world(None)
    own = OdometryAgent(w, config=OdometryConfig(seed=2, homing=HomingConfig(enabled=False)),
                        witness=Witness(w)).run_trials(2)
    out = tmp_path / "off"
    code, _, err = _run(["run", "--trials", "2", "--seed", "2", "--given", "odometry", "--homing",
                         "enabled=false", "--out", str(out), "-q"], capsys)
    assert code == 0, err
    rows = list(csv.DictReader((out / "trials.csv").open()))
    assert [int(r["actions"]) for r in rows] == [t.actions for t in own]
    vias = {json.loads(x).get("via") for x in (out / "events.jsonl").read_text().splitlines()}
    assert "home" not in vias and "explore" in vias
    assert [homing_setting(t) for t in ("sweep=150", "tried_by_homing=true", "rings=4,8", "arrive=2.5")] == [
        ("sweep", 150), ("tried_by_homing", True), ("rings", (4.0, 8.0)), ("arrive", 2.5)]


@pytest.mark.parametrize("name", ["model.sbl", "events.jsonl", "trials.csv", "trial_01.png"])
def test_an_output_file_that_is_a_folder_is_refused_before_the_run(name, tmp_path, capsys):
    """issue 37 D8: 'mkdir -p D/model.sbl; sbl run --out D' ran, then ended in a traceback, no
    trials.csv and the event log's temporary file left behind."""
    out = tmp_path / "D"
    (out / name).mkdir(parents=True)
    code, stdout, err = _run(["run", MAZE, "--steps", "5", "--out", str(out), "-q"], capsys)
    assert code == 2 and stdout == "" and "Traceback" not in err
    assert err.strip() == f"sbl run: error: {out / name}: is a folder, not a file", err
    assert sorted(p.name for p in out.iterdir()) == [name]  # nothing written, nothing left


def test_a_write_that_fails_after_the_run_is_one_message_and_the_rest_is_written(
        tmp_path, capsys, monkeypatch):
    """The folder changed during the run (or the disk filled): the other files are still
    written, no temporary file is left, and the failure is one message with exit 2."""
    import sbl_lang.files

    real = sbl_lang.files.write_atomic

    def failing(path, text):
        if str(path).endswith("model.sbl"):
            raise OSError(28, "No space left on device")
        real(path, text)

    monkeypatch.setattr("engine.experiments.write_atomic", failing)
    out = tmp_path / "D"
    code, _, err = _run(["run", MAZE, "--steps", "5", "--out", str(out), "-q"], capsys)
    assert code == 2 and "Traceback" not in err
    assert err.strip() == (f"sbl run: error: cannot write {out / 'model.sbl'} (No space left on "
                           "device); the run's other files are written"), err
    # the rest of the set: the event log, trials.csv and the actions-per-trial plot (issue 36)
    assert sorted(p.name for p in out.iterdir()) == ["actions.png", "events.jsonl", "manifest.json",
                                                     "trials.csv"]
    manifest = json.loads((out / "manifest.json").read_text())  # the set says it is not whole
    assert manifest["complete"] is False and sorted(manifest["files"]) == ["actions.png",
                                                                           "events.jsonl", "trials.csv"]


@pytest.mark.parametrize("flag", ["--out", "--save"])
def test_an_empty_output_path_is_refused(flag, capsys):
    """issue 37: '--out ""' and '--save ""' were silently ignored."""
    with pytest.raises(SystemExit) as e:
        main(["run", MAZE, "--steps", "5", flag, ""])
    assert e.value.code == 2
    assert f"argument {flag}: expected a path, not an empty one" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["run", "demo", "repl", "world"])
@pytest.mark.parametrize("seed", ["-1", "1.5", "\u0663"])
def test_a_seed_that_is_not_a_whole_number_of_0_or_more_is_refused(command, seed, capsys):
    """issue 37 D6: 'sbl world --seed -1' ended in numpy's traceback ('expected non-negative
    integer'); int() also read the Arabic-Indic digit three as 3."""
    with pytest.raises(SystemExit) as e:
        main([command, "--seed", seed])
    err = capsys.readouterr().err
    assert e.value.code == 2 and "Traceback" not in err
    assert err.splitlines()[-1] == (f"sbl {command}: error: argument --seed: a seed is a whole "
                                    f"number of 0 or more, not '{seed}'")



def test_a_run_is_the_same_in_processes_with_different_string_hashing(tmp_path):
    """Determinism: the same seed gives the same event log and model text in any process.
    Python hashes strings differently per process, so a loop over a set of feature names
    (forced relevance's forgiveness once did) ordered events differently from run to run."""
    root = Path(__file__).resolve().parents[2]
    outs = []
    for hash_seed in ("1", "2", "3"):
        out = tmp_path / f"run{hash_seed}"
        subprocess.run([sys.executable, "-m", "engine", "run", MAZE, "--seed", "3", "--out", str(out),
                        "-q"], check=True, env=dict(os.environ, PYTHONHASHSEED=hash_seed), cwd=root,
                       capture_output=True)
        outs.append(((out / "events.jsonl").read_text(), (out / "model.sbl").read_text()))
    assert outs[0] == outs[1] == outs[2]
