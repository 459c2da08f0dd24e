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


@pytest.mark.parametrize(
    "argv,message",
    [
        # issue 37 D6, D7 and the smaller ones: checked at the edge, one line, exit 2
        (["--seed", "-1"], "argument --seed: a seed is a whole number of 0 or more, not '-1'"),
        (["--seed", "\u0663"], "argument --seed: a seed is a whole number of 0 or more"),
        (["--pose", "10,10,nan"],
         "--pose takes X,Y,HEADING (three finite numbers), not '10,10,nan'"),
        (["--pose", "10,inf,0"], "three finite numbers"),
        (["--pose", "1e999,10,0"], "three finite numbers"),
        (["--pose", "\u0661\u0660,10,0"], "three finite numbers"),
        (["--camera", ""], "argument --camera: expected a path, not an empty one"),
        (["--overhead", ""], "argument --overhead: expected a path, not an empty one"),
    ],
)
def test_bad_numbers_and_paths_are_refused_at_the_edge(capsys, argv, message):
    try:
        code = main(["world", *argv])
    except SystemExit as e:  # argparse's own error: usage line and message, exit 2
        code = e.code
    err = capsys.readouterr().err
    assert code == 2 and message in err and "Traceback" not in err, err
    errors = [ln for ln in err.splitlines() if "error:" in ln]  # after argparse's usage lines
    assert len(errors) == 1 and message in errors[0], err


def test_a_negative_pose_is_a_value_not_an_option(capsys):
    """issue 37: '--pose -100,-100,0' was read as an unknown option ('expected one argument')."""
    code, _, err = run(capsys, "--pose", "-100,-100,0")
    assert code == 2 and "--pose: the robot cannot be there: (-100, -100) is not inside" in err
    code, out, _ = run(capsys, "--pose", "10,10,-90")
    assert code == 0 and "heading=270" in out


@pytest.mark.parametrize("pose", [(10, 10, float("nan")), (float("inf"), 10, 0), (10, float("-inf"), 0)])
def test_the_arena_refuses_a_pose_that_is_not_finite(pose):
    """issue 37 D7: a NaN heading reached the physics ('cannot convert float NaN to integer')."""
    w = load_world(None)
    w.reset(seed=0)
    with pytest.raises(ValueError, match="three finite numbers"):
        w.set_pose(pose)


@pytest.mark.parametrize("name, magic", [("cam.jpg", b"\xff\xd8\xff"), ("cam.JPEG", b"\xff\xd8\xff"),
                                         ("cam.bmp", b"BM"), ("cam.png", b"\x89PNG")])
def test_a_picture_is_written_in_the_format_its_extension_names(capsys, tmp_path, name, magic):
    """issue 37: '--camera x.jpg' wrote PNG bytes."""
    code, _, err = run(capsys, "--camera", str(tmp_path / name), "--overhead", str(tmp_path / ("top" + name)))
    assert code == 0, err
    assert (tmp_path / name).read_bytes().startswith(magic)
    assert (tmp_path / ("top" + name)).read_bytes().startswith(magic)


@pytest.mark.parametrize("name", ["cam.gif", "cam", "cam.png.txt"])
def test_a_picture_of_another_extension_is_refused(capsys, tmp_path, name):
    with pytest.raises(SystemExit) as e:
        main(["world", "--camera", str(tmp_path / name)])
    err = capsys.readouterr().err
    assert e.value.code == 2 and "a picture is written in the format its extension names" in err
    assert not list(tmp_path.iterdir())
