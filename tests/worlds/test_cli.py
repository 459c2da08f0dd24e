"""``sbl world``: scenes for people, pictures that match them, one clear message for bad input."""

from __future__ import annotations

import subprocess
import sys

import cv2
import numpy as np
import pytest

import sbl_lang
from engine.cli import main
from worlds import load_world

from .helpers import EXAMPLES, ROOT


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(["world", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_the_default_world_with_actions_shows_scenes_and_writes_matching_pictures(capsys, tmp_path):
    cam, top = tmp_path / "cam.png", tmp_path / "top.png"
    code, out, err = run(
        capsys, "--do", "forward,forward,left", "--camera", str(cam), "--overhead", str(top)
    )
    assert code == 0 and err == ""
    doc = sbl_lang.loads(out)  # the output is a document of the language
    scenes = doc.scenes
    assert list(scenes) == ["t0", "t1", "t2", "t3"]
    assert all("range" in s for s in scenes.values())
    assert "# forward: x=" in out and "# left: x=" in out and "move start to (10, 10, 90)" in out

    w = load_world(None)  # the same seed and actions give the same scenes and pictures
    assert w.reset(seed=0).renamed("t0") == scenes["t0"]
    for i, a in enumerate(["forward", "forward", "left"], 1):
        assert w.act(a).renamed(f"t{i}") == scenes[f"t{i}"]
    picture = cv2.cvtColor(cv2.imread(str(cam)), cv2.COLOR_BGR2RGB)
    assert np.array_equal(picture, w.render("camera"))
    overhead = cv2.cvtColor(cv2.imread(str(top)), cv2.COLOR_BGR2RGB)
    assert np.array_equal(overhead, w.render("overhead"))
    assert not list(tmp_path.glob(".*.tmp"))  # written atomically, nothing left behind


def test_the_pose_flag_puts_the_robot_in_the_stated_frame(capsys):
    code, out, _ = run(capsys, "--pose", "24,40,90")  # 8 inches below the north wall, facing it
    assert code == 0 and "x=24.0 y=40.0 heading=90" in out
    t0 = sbl_lang.loads(out).scenes["t0"]
    assert "red" in t0 and t0.get("red").get("size") > 10000
    code, out, _ = run(capsys, "--pose", "40,24,0")  # facing east: the green wall
    assert "green" in sbl_lang.loads(out).scenes["t0"]


def test_the_help_states_the_pose_frame(capsys):
    with pytest.raises(SystemExit):
        main(["world", "--help"])
    out = capsys.readouterr().out
    assert "south-west corner" in out and "counter-clockwise from east" in out


def test_a_scripted_world_prints_its_scenes_and_takes_a_state_as_pose(capsys):
    code, out, _ = run(capsys, str(EXAMPLES / "walkthrough.sbl"), "--do", "forward")
    assert code == 0
    assert (
        sbl_lang.loads(out).scenes["t1"].percepts
        == sbl_lang.loads(
            "scene t1: white(size=5000, x=80, y=96), red(size=1400, x=80, y=34), range(value=150)."
        )
        .scenes["t1"]
        .percepts
    )
    code, out, _ = run(
        capsys, str(EXAMPLES / "walkthrough.sbl"), "--pose", "s4b", "--do", "forward"
    )
    assert code == 0 and "# forward: s4c, on the goal" in out


@pytest.mark.parametrize(
    "argv,message",
    [
        (["--do", "forward,jump"], "unknown action 'jump'"),
        (["--pose", "1,2"], "--pose takes X,Y,HEADING"),
        (["--pose", "a,b,c"], "--pose takes X,Y,HEADING"),
        (["--pose", "1,24,0"], "--pose: the robot cannot be there"),
        (["no/such/world.sbl"], "no such file"),
        ([str(EXAMPLES / "walkthrough.sbl"), "--camera", "x.png"], "scripted world"),
        ([str(EXAMPLES / "walkthrough.sbl"), "--pose", "s9"], "unknown state 's9'"),
        (["--camera", "/no/such/dir/cam.png"], "cannot write /no/such/dir/cam.png"),
        (["--do", ","], "--do takes action names"),
    ],
)
def test_bad_input_is_one_clear_message_and_exit_2(capsys, argv, message):
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert message in err and "Traceback" not in err
    assert (
        len(err.strip().splitlines()) <= 3
    )  # one message (a located one shows its line and caret)


def test_a_wrong_world_file_is_located(capsys, tmp_path):
    bad = tmp_path / "bad.sbl"
    bad.write_text("world w: arena.\nwall north: colour purple.\n", encoding="utf-8")
    code, _, err = run(capsys, str(bad))
    assert code == 2 and err.startswith(f"{bad}:2:20: error: unknown colour 'purple'")


def test_the_command_runs_as_a_program_without_a_traceback(tmp_path):
    env_cmd = [sys.executable, "-m", "engine", "world", "--do", "forward,jump"]
    proc = subprocess.run(
        env_cmd, cwd=ROOT, capture_output=True, text=True, timeout=120, check=False
    )
    assert proc.returncode == 2 and "unknown action 'jump'" in proc.stderr
    assert "Traceback" not in proc.stderr
