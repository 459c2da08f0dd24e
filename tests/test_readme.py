"""README.md: its Python snippet runs from any folder and prints rules as text (issue 36)."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_python_snippet_runs_from_another_folder(tmp_path: Path) -> None:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    (code,) = re.findall(r"^```python\n(.*?)^```", text, re.MULTILINE | re.DOTALL)
    res = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, timeout=300, check=False)
    assert res.returncode == 0, res.stderr
    lines = res.stdout.splitlines()
    assert lines[0].startswith("<scene s3b: white(size=6000, x=80, y=90)")
    actions = ast.literal_eval(lines[1])  # a list of whole numbers
    assert len(actions) == 9 and all(isinstance(a, int) and a > 0 for a in actions)
    assert len(lines) == 5 and all(ln.startswith("rule ") and ln.endswith(".") for ln in lines[2:])
