"""benchmarks/aliasing.py, the measurement docs/agent.md quotes, runs and reports every row."""

import importlib.util
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "aliasing.py"


def test_the_aliasing_measurement_runs_on_the_default_arena(capsys):
    spec = importlib.util.spec_from_file_location("aliasing_script", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.main(["--poses", "40", "--seed", "3"])
    out = capsys.readouterr().out
    assert out.startswith("40 poses in water_maze")
    # one row per band of distance that holds a view, and the per-wall summary
    assert "the most similar other view" in out
    assert "views of 2 walls:" in out or "views of 1 wall:" in out
    bands = [line for line in out.splitlines() if line.rstrip().endswith(" deg")]
    assert sum(int(line.split()[1]) for line in bands) == 40
