"""``sbl replay``: events printed, model saved atomically, located errors and exit 2."""

from __future__ import annotations

from pathlib import Path

import pytest

from engine import Learner
from engine.cli import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = str(ROOT / "examples" / "paper" / "walkthrough.sbl")


def test_replay_shows_the_paper_and_saves_the_model(tmp_path, capsys):
    out = tmp_path / "m.sbl"
    assert main(["replay", EXAMPLE, "--save", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert "step 1   created   F1: (white, %, 0) -> forward -> (white, <)" in lines
    assert "step 2   split     F1 -> F1.1.1, F1.1.2  cause (red, <, 2500)  Px (red, >)" in lines
    assert "step 3   abstract  F3.1.X: (red, %, 0) -> forward -> (white, ~)" in lines
    assert ("step 5   refined   F2.1.1, F2.1.2 -> F2.1.1.r2, F2.1.2.r2  cause (white, x<, 85)"
            in lines)
    assert any(line.startswith("step 9   rejected  L1.1.2  consecutive failure") for line in lines)
    assert lines[-1].startswith(f"saved {out}: step 11, 78 rules (58 active, 13 trace, 7 abstract)")
    m = Learner.load(out).model
    assert m.rule("F2.1.1.r1").status == "active" and m.lineage.has_edge("F2.1.1", "F2.1.1.r1")


def test_replay_without_save_writes_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["replay", EXAMPLE, "-q"]) == 0
    assert "not saved" in capsys.readouterr().out
    assert list(tmp_path.iterdir()) == []


def test_model_without_examples_is_loaded_and_saved_again(tmp_path, capsys):
    first, second = tmp_path / "a.sbl", tmp_path / "b.sbl"
    main(["replay", EXAMPLE, "--save", str(first), "-q"])
    only_scenes = tmp_path / "scenes.sbl"
    only_scenes.write_text("scene extra: red(size=1).\n")
    assert main(["replay", str(only_scenes), "--model", str(first), "--save", str(second)]) == 0
    assert second.read_text() == first.read_text()


def test_examples_may_use_the_models_scenes(tmp_path, capsys):
    model = tmp_path / "m.sbl"
    main(["replay", EXAMPLE, "--save", str(model), "-q"])
    ex = tmp_path / "more.sbl"
    ex.write_text("example again: s5b -> forward -> s5c.\n")
    assert main(["replay", str(ex), "--model", str(model)]) == 0
    out = capsys.readouterr().out.splitlines()
    # on 5b every refined pair's second rule fires (its cause is false there) and is right
    assert out[-2:] == ["example again: 1 step",
                        ("not saved (step 12, 78 rules: 58 active, 13 trace, 7 abstract); "
                        "give --save OUT to keep the model")]


def test_unknown_scene_is_located_and_nothing_is_written(tmp_path, capsys):
    bad = tmp_path / "bad.sbl"
    bad.write_text("scene a: red(size=1).\nexample e: a -> forward -> nowhere.\n")
    out = tmp_path / "m.sbl"
    assert main(["replay", str(bad), "--save", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"{bad}:2:28: error: unknown scene 'nowhere'")
    assert not out.exists()


def test_a_model_that_is_not_a_saved_model(tmp_path, capsys):
    out = tmp_path / "m.sbl"
    assert main(["replay", EXAMPLE, "--model", EXAMPLE, "--save", str(out)]) == 2
    assert f"{EXAMPLE}:1:1: error: expected a saved model: no 'model' header" in capsys.readouterr().err
    assert not out.exists()


def test_bad_tolerance_is_one_line_exit_2(capsys):
    for bad in ("size", "size=-1", "size=big", "=3", "size=inf", "size=1e999", "size=nan",
                "size=\u0663"):
        assert main(["replay", EXAMPLE, "--tolerance", bad]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("sbl replay: error: --tolerance")


def test_tolerance_flag_changes_what_is_learned(tmp_path, capsys):
    out = tmp_path / "m.sbl"
    assert main(["replay", EXAMPLE, "--tolerance", "y=10", "--save", str(out), "-q"]) == 0
    m = Learner.load(out).model
    assert m.tolerances["y"] == 10
    assert "F2" not in m or m.rule("F2").prediction != m.rule("F1").prediction
    # with y differences of 6 and 4 within tolerance, no y rule is created at step 1
    assert [r.name for r in m.rules(action="forward")][:2] == ["F1", "F2"]
    assert m.rule("F2").feature == "red.size"


def _refused(capsys, save: str) -> str:
    assert main(["replay", EXAMPLE, "-q", "--save", save]) == 2
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err and out == ""  # refused before the replay
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


def test_save_to_a_folder_or_a_missing_folder_is_refused_before_the_replay(tmp_path, capsys):
    """issue 37 D5: '--save /' and a missing folder ended in a traceback after the replay."""
    assert _refused(capsys, "/") == "sbl replay: error: --save /: is a folder, not a file"
    assert _refused(capsys, str(tmp_path)) == (
        f"sbl replay: error: --save {tmp_path}: is a folder, not a file")
    missing = tmp_path / "no" / "m.sbl"
    assert _refused(capsys, str(missing)) == (
        f"sbl replay: error: --save {missing}: the folder {missing.parent} does not exist")
    assert list(tmp_path.iterdir()) == []


def test_save_to_a_read_only_folder_is_refused(tmp_path, capsys, monkeypatch):
    import tempfile

    def read_only(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", read_only)  # a read-only folder (root writes anyway)
    out = tmp_path / "m.sbl"
    assert _refused(capsys, str(out)) == (
        f"sbl replay: error: --save {out}: cannot write there (Permission denied)")


def test_a_save_that_fails_at_the_end_is_one_message_and_leaves_nothing(
        tmp_path, capsys, monkeypatch):
    import os

    def fails(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", fails)
    assert main(["replay", EXAMPLE, "-q", "--save", str(tmp_path / "m.sbl")]) == 2
    err = capsys.readouterr().err
    assert err.strip() == (f"sbl replay: error: --save {tmp_path / 'm.sbl'}: cannot write there "
                           "(No space left on device)")
    assert list(tmp_path.iterdir()) == []  # no temporary file left


def test_an_empty_save_path_is_refused(capsys):
    with pytest.raises(SystemExit) as e:
        main(["replay", EXAMPLE, "--save", ""])
    assert e.value.code == 2
    assert "argument --save: expected a path, not an empty one" in capsys.readouterr().err
