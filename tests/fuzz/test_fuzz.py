"""No traceback for any input, every error located inside the text (issue 37, item 2).

Mutated example files, world files and saved models, and mutated REPL lines go to the
four readers a user's text reaches: ``sbl_lang.loads``, model loading
(engine/persist.py), world loading (worlds/script.py, worlds/scripted_script.py) and the
REPL's line handler (engine/repl/session.py). Only :class:`sbl_lang.SblError` may escape
the first three, its every diagnostic on a line and column of the text; the REPL says
each failure in one located line and goes on (``SBL_DEBUG`` set, so that an internal
error would escape instead of being reported).

The default run takes a short profile (a few seconds); ``-m slow`` the long one,
``SBL_FUZZ_EXAMPLES`` inputs per reader (default 25,000: 100,000 in all).
"""

from __future__ import annotations

import io
import os
import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sbl_lang
from sbl_lang import SblError

from .strategies import example_files, mutate, mutations, saved_models, world_files

LONG = int(os.environ.get("SBL_FUZZ_EXAMPLES", "25000"))
SHORT = {"max_examples": 40, "deadline": None}
SLOW = {"max_examples": LONG, "deadline": None, "suppress_health_check": [HealthCheck.too_slow]}

LANGUAGE = tuple(example_files("examples"))


def located(e: SblError, text: str, source: str) -> None:
    """Every diagnostic names the source and a line and column inside ``text``."""
    lines = text.split("\n")
    assert e.diagnostics
    for d in e.diagnostics:
        assert d.source == source, d.format()
        assert 1 <= d.line <= len(lines), (d.format(), len(lines))
        assert 1 <= d.column <= len(lines[d.line - 1]) + 1, (d.format(), lines[d.line - 1][:80])
        assert d.message and "\n" not in d.message
        assert "Traceback" not in d.message
    e.format_all()


def check_language(text: str) -> None:
    try:
        sbl_lang.loads(text, "fuzz.sbl")
    except SblError as e:
        located(e, text, "fuzz.sbl")


def check_model(text: str) -> None:
    from engine import Learner

    try:
        L = Learner.loads(text, "model.sbl")
    except SblError as e:
        located(e, text, "model.sbl")
        return
    L.dumps()  # a model that loads saves (tests/engine/test_properties.py: to the same text)


def world_from_text(text: str):
    """``load_world`` on a text rather than a file."""
    from worlds import script

    doc = sbl_lang.loads(text, "world.sbl")
    src = script.Source(text, "world.sbl")
    _, kind, _ = script.world_kind(doc, src)
    if kind == "arena":
        from worlds.arena_script import arena_spec

        return arena_spec(doc, src)
    from worlds.scripted import ScriptedWorld
    from worlds.scripted_script import scripted_spec

    return ScriptedWorld(scripted_spec(doc, src))


def check_world(text: str) -> None:
    try:
        world_from_text(text)
    except SblError as e:
        located(e, text, "world.sbl")


#: what a REPL user types: statements of the example files and commands (none that write
#: files, start long runs or leave the session)
COMMANDS = (
    ":rules", ":rules status=purged", ":rules status=all", ":show F1", ":show s3b",
    ":explain F1", ":explain F1.1.1", ":why", ":why F3", ":predict s3b forward",
    ":predict {red(size=3500)} forward", ":relevance", ":goals", ":help", ":help rules",
    ":step forward", ":step", ":step backward", ":fault flip camera", ":fault noise 0.5",
    ":scene", ":scene s3b", ":goal g: red(size=1).", ":plan", ":plan g1 from s3b",
    ":plan {red(size=3500)}", ":rules F1", ":show",
)  # fmt: skip
UNSAFE = re.compile(r":\s*(run|save|load|camera|graph|world|quit|q)\b", re.IGNORECASE)
STATEMENT_LINES = tuple(ln for t in LANGUAGE for ln in t.split("\n") if ln.strip())


@st.composite
def repl_inputs(draw: st.DrawFn) -> list[str]:
    lines = []
    for _ in range(draw(st.integers(min_value=1, max_value=5))):
        line = draw(st.sampled_from(COMMANDS + STATEMENT_LINES))
        if draw(st.booleans()):
            line = mutate(draw, line)
        lines += [ln for ln in line.split("\n") if not UNSAFE.search(ln)]
    return lines


_REPL_ERROR = re.compile(r"<repl>:(\d+):(\d+): error: ")


def check_repl(lines: list[str]) -> None:
    from engine.repl import Session
    from tests.repl.helpers import WALKTHROUGH_WORLD
    from worlds import load_world

    out, err = io.StringIO(), io.StringIO()
    session = Session(None, load_world(str(WALKTHROUGH_WORLD)), out=out, err=err, width=0)
    for line in lines:
        session.feed(line)
    session.finish()
    said = err.getvalue()
    assert "Traceback" not in said and "internal error" not in said, said
    for m in _REPL_ERROR.finditer(said):
        assert 1 <= int(m[1]) <= len(lines), said
        assert int(m[2]) >= 1
    if session.failures:
        assert _REPL_ERROR.search(said), said  # each failure said, located


@pytest.fixture(autouse=True)
def _debug(monkeypatch):
    monkeypatch.setenv("SBL_DEBUG", "1")  # an internal error of the REPL escapes the test


# ---- the short profile, in the default run


@settings(**SHORT)
@given(mutations(LANGUAGE))
def test_mutated_language_files(text: str) -> None:
    check_language(text)


@settings(max_examples=15, deadline=None)
@given(st.data())
def test_mutated_saved_models(data) -> None:
    check_model(data.draw(mutations(saved_models())))


@settings(**SHORT)
@given(st.data())
def test_mutated_world_files(data) -> None:
    check_world(data.draw(mutations(world_files())))


@settings(max_examples=15, deadline=None)
@given(repl_inputs())
def test_mutated_repl_lines(lines: list[str]) -> None:
    check_repl(lines)


def test_the_corpora_hold_every_kind_of_file() -> None:
    assert len(LANGUAGE) >= 10 and len(world_files()) >= 7
    corridor = saved_models()[1]
    for record in ("purged ", "lineage ", "pair ", "info ", "relevance "):
        assert f"\n{record}" in corridor, record  # the mutations reach every kind of record


def test_inputs_that_once_crashed() -> None:
    """Each ended in a Python exception before issue 37's fixes (D1, D3, D4)."""
    big = "1" + "0" * 400 + "."
    check_language("transition a -> f -> b " + big)
    check_world("world w: arena.\nrobot: noise " + big)
    model = saved_models()[0]
    assert re.search(r"fail_limit \d+", model)
    check_model(re.sub(r"fail_limit \d+", "fail_limit 0", model, count=1))
    check_model(model.replace("default_tolerance 0", "default_tolerance 1e999", 1))
    check_repl(["transition a -> f -> b " + big])


# ---- the long profile: -m slow (SBL_FUZZ_EXAMPLES per reader)


@pytest.mark.slow
@settings(**SLOW)
@given(mutations(LANGUAGE))
def test_long_mutated_language_files(text: str) -> None:
    check_language(text)


@pytest.mark.slow
@settings(**SLOW)
@given(st.data())
def test_long_mutated_saved_models(data) -> None:
    check_model(data.draw(mutations(saved_models())))


@pytest.mark.slow
@settings(**SLOW)
@given(st.data())
def test_long_mutated_world_files(data) -> None:
    check_world(data.draw(mutations(world_files())))


@pytest.mark.slow
@settings(**{**SLOW, "max_examples": max(1, LONG // 5)})
@given(repl_inputs())
def test_long_mutated_repl_lines(lines: list[str]) -> None:
    check_repl(lines)
