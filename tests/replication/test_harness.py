"""The harness of sbl experiment: seeds, files whole or none, the table, bad input (exit 2)."""

from __future__ import annotations

import os

import pytest

from engine.cli import main
from engine.replication import EXPERIMENTS, ExperimentError, experiment
from engine.replication.harness import (
    Claim,
    SerialExecutor,
    check_out,
    csv_text,
    parse_seeds,
    run_experiment,
    table_text,
    write_all,
)


def test_seeds_are_numbers_and_ranges_in_the_order_given():
    assert parse_seeds("1-3,7, 5") == [1, 2, 3, 7, 5]
    assert parse_seeds("0") == [0]


@pytest.mark.parametrize("text, words", [
    ("3-1", "empty"), ("a", "not a seed"), ("1,,2", "not a seed"), ("-1", "not a seed"),
    ("1-3,2", "twice"), ("1.5", "not a seed"), ("", "not a seed"), ("0-100000", "too long"),
])
def test_a_bad_seed_range_is_one_message(text, words):
    with pytest.raises(ExperimentError, match=words):
        parse_seeds(text)


def test_every_experiment_of_the_registry_has_the_interface():
    for name in EXPERIMENTS:
        m = experiment(name)
        assert m.NAME == name and m.TITLE and m.PUBLISHED
        tasks = m.tasks([1, 2], True)
        assert tasks and all(t["seed"] in (1, 2) for t in tasks)
        assert all(callable(getattr(m, f)) for f in ("run_task", "summarise"))


def test_an_unknown_experiment_names_the_known_ones():
    with pytest.raises(ExperimentError, match="e1, e2"):
        experiment("e99")


def test_csv_has_every_column_and_lists_as_spaced_values():
    text = csv_text([{"seed": 1, "curve": [1, 2, 3]}, {"seed": 2, "ok": True, "x": float("nan")}])
    assert text.splitlines() == ["seed,curve,ok,x", "1,1 2 3,,", "2,,yes,"]


def test_the_table_lines_up_its_columns():
    text = table_text([Claim("a", "paper", "measured value", "holds"), Claim("longer", "p", "m")])
    lines = text.splitlines()
    assert lines[0].split() == ["quantity", "paper", "measured", "verdict"]
    assert lines[2].index("paper") == lines[3].index("p ") and lines[2].endswith("holds")


def test_files_are_written_whole_or_not_at_all(tmp_path, monkeypatch):
    out = tmp_path / "out"
    real = os.replace
    calls = []

    def fail_second(src, dst):
        calls.append(dst)
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        real(src, dst)

    monkeypatch.setattr(os, "replace", fail_second)
    with pytest.raises(ExperimentError, match="No space left"):
        write_all(out, {"a.csv": b"1", "a.json": b"2", "a.png": b"3"})
    # no temporary file is left behind
    assert [p.name for p in out.iterdir()] == ["a.csv"]
    monkeypatch.setattr(os, "replace", real)
    write_all(out, {"a.csv": b"1", "a.json": b"2", "a.png": b"3"})
    assert sorted(p.name for p in out.iterdir()) == ["a.csv", "a.json", "a.png"]


def test_an_output_folder_that_is_a_file_or_unwritable_is_refused(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(ExperimentError, match="not a folder"):
        check_out(f)
    with pytest.raises(ExperimentError, match="is not a folder"):
        check_out(f / "below")
    assert check_out(tmp_path / "new" / "deeper") == tmp_path / "new" / "deeper"
    assert not (tmp_path / "new").exists()  # made only when the files are written


def test_a_run_writes_csv_json_png(tmp_path):
    r = run_experiment(experiment("e2"), [1], quick=True, out=tmp_path, executor=SerialExecutor())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["e2.csv", "e2.json", "e2.png"]
    assert (tmp_path / "e2.png").read_bytes()[:4] == b"\x89PNG"
    assert len((tmp_path / "e2.csv").read_text().splitlines()) == len(r.rows) + 1


@pytest.mark.parametrize("argv, words", [
    (["experiment", "e9"], "no experiment named 'e9'"),
    (["experiment", "e1", "--seeds", "5-2"], "the range '5-2' is empty"),
    (["experiment", "e1", "--seeds", "x"], "'x' is not a seed"),
    (["experiment", "e1", "--workers", "0"], "--workers must be at least 1"),
    (["experiment", "e1", "--quick", "--scheduler", "tcp://127.0.0.1:9", "--timeout", "0.3"],
     "cannot reach the scheduler tcp://127.0.0.1:9"),
])
def test_bad_input_is_one_line_and_exit_2_and_nothing_written(argv, words, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(argv + ["--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert words in err and len(err.splitlines()) == 1 and "Traceback" not in err
    assert not out.exists()


def test_an_output_folder_that_is_a_file_is_exit_2(tmp_path, capsys):
    f = tmp_path / "taken"
    f.write_text("mine")
    assert main(["experiment", "e2", "--quick", "--serial", "--out", str(f)]) == 2
    err = capsys.readouterr().err.strip()
    assert "exists and is not a folder" in err and len(err.splitlines()) == 1
    assert f.read_text() == "mine"


def test_an_unwritable_output_folder_is_exit_2(tmp_path, capsys, monkeypatch):
    import tempfile

    def refuse(*a, **k):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)  # as a folder we may not write in does
    out = tmp_path / "x"
    assert main(["experiment", "e2", "--quick", "--serial", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "cannot write in" in err and "Permission denied" in err and len(err.splitlines()) == 1
    assert not out.exists()


def test_replot_makes_the_same_summary_from_the_csv(tmp_path, capsys):
    from engine.replication.harness import replot

    module = experiment("e5")
    first = run_experiment(module, [2], quick=True, out=tmp_path)
    again = replot(module, tmp_path, quick=True)
    assert again.summary.data == first.summary.data
    assert again.summary.claims == first.summary.claims
    assert main(["experiment", "e1", "--replot", "--out", str(tmp_path)]) == 2  # no e1.csv there
    err = capsys.readouterr().err.strip()
    assert "cannot read" in err and "e1.csv" in err and len(err.splitlines()) == 1
