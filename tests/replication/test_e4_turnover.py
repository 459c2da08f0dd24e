"""benchmarks/e4_turnover.py (the split of E4's "max rules" docs/experiments.md quotes) counts
E4's own runs, and every rule ever active once: by what made it, and by what took it out."""

import importlib.util
import sys
from pathlib import Path

import pytest

from engine.replication import e4

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "e4_turnover.py"


@pytest.fixture(scope="module")
def script():
    spec = importlib.util.spec_from_file_location("e4_turnover_script", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("config", [1, 5])
def test_the_split_is_of_e4s_own_run_and_adds_up(script, config):
    r = script.turnover(2, config, quick=True)
    run = e4.run_task({"seed": 2, "config": config, "max_causes": "1", "quick": True})
    assert r["ever_active"] == run["max_rules"] > 0  # the same run as E4's row
    assert r["avg_active"] == pytest.approx(run["avg_rules"])
    assert r["created"] + r["split"] + r["refined"] == r["ever_active"]
    left = sum(r[k] for k in ("left_refined", "left_split", "left_irrelevant", "left_failure",
                              "left_other"))
    assert left + r["final_active"] == r["ever_active"]  # each rule leaves the model once at most
    assert r["created"] > 0 and r["left_refined"] + r["left_split"] > 0


def test_the_script_prints_a_row_a_seed_and_the_means(script, capsys):
    assert script.main(["--quick", "--seeds", "1-2"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split()[:2] == ["seed", "ever_active"]
    assert [ln.split()[0] for ln in lines[1:]] == ["1", "2", "mean"]
