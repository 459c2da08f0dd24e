"""The REPL's interpreter driven by transcripts, in-process (issue 6, items 1, 2 and 5)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import sbl_lang
from engine import Learner
from engine.persist import state
from engine.repl.registry import COMMANDS

from .helpers import WALKTHROUGH, run

F1 = "rule F1: (white, %, 0) -> forward -> (white, <)."


# ---------------------------------------------------------------------------
# statements


def test_plain_lines_are_statements_of_the_language() -> None:
    t = run(F1 + "\n"
            "advice never cliff: (cliff, %, 0) -> forward -> (destruction, %).\n"
            "scene s3b: red(size=1000, x=80, y=30), white(size=6000, x=80, y=90).\n"
            "goal g1: red(size=3000, x=80), white(size=1500) successes 3 failures 1.\n"
            "tolerance: size 50.")
    assert t.failures == 0, t.err
    model = t.session.learner.model
    assert model.rule("F1").status == "active"
    assert model.rule("cliff").status == "advice" and model.rule("cliff").weight == "never"
    assert "s3b" in model.scenes
    assert [(g.name, g.successes, g.failures) for g in model.goals] == [("g1", 3, 1)]
    assert model.tol["size"] == 50
    assert t.out.splitlines()[:4] == ["added     rule F1 (active)",
                                     "added     advice cliff (advice)",
                                     "added     scene s3b", "added     goal g1"]


def test_a_statement_continues_until_its_closing_dot() -> None:
    L = Learner()
    t = run("rule F1: (white, %, 0)\n   -> forward\n\n   -> (white, <)   # a comment\n.", L)
    assert t.failures == 0, t.err
    assert L.model.rule("F1").prediction == sbl_lang.loads(F1).rules[0].prediction
    assert t.out == "added     rule F1 (active)\n"


def test_the_prompt_says_a_statement_is_unfinished() -> None:
    t = run("")
    s = t.session
    assert s.prompt == "sbl> "
    s.feed("rule F1: (white, %, 0) -> forward")
    assert s.prompt == "...> " and s.pending
    s.feed("-> (white, <).")
    assert s.prompt == "sbl> " and not s.pending
    assert "F1" in s.learner.model


def test_is_complete_decides_what_enter_does() -> None:
    s = run("").session
    assert s.is_complete(":rules")
    assert s.is_complete("")
    assert s.is_complete("% only a comment")
    assert s.is_complete(F1)
    assert not s.is_complete("rule F1: (white, %, 0) -> forward")
    assert not s.is_complete("rule F1: (white, %, 0) -> forward -> (white, <)  # no dot yet")
    assert not s.is_complete("scene s: red(size=1)")
    # an error before the end cannot be mended by more text: it is complete (and reported)
    assert s.is_complete("rule F1: (white, %, 0) -> forward (white, <)")
    assert s.is_complete("hello world")
    # ending with its '.', a statement is complete even when it is wrong
    assert s.is_complete("rule F1: (white, %, 0) -> forward -> .")


def test_a_malformed_statement_is_located_and_nothing_is_lost() -> None:
    L = Learner()
    t = run(F1 + "\n"
            "rule F2: (white, %, 0) -> forward (white, y>).\n"
            "rule F3: (red, %, 0) -> forward -> (red, >).", L)
    assert t.failures == 1
    assert t.err.splitlines() == [
        "<repl>:2:35: error: expected '->' and a prediction after the action (found '(white, y>)')",
        "    rule F2: (white, %, 0) -> forward (white, y>).",
        "                                      ^",
    ]
    assert [r.name for r in L.model] == ["F1", "F3"]


def test_a_statement_left_unfinished_by_a_command_or_the_end_is_an_error() -> None:
    L = Learner()
    t = run("rule F1: (white, %, 0) -> forward -> (white, <)\n:rules\nrule F2: (red, %, 0)", L)
    assert t.failures == 2
    errs = [ln for ln in t.err.splitlines() if ": error:" in ln]
    assert errs[0] == "<repl>:1:48: error: missing '.' at the end of the rule"
    assert errs[1].startswith("<repl>:3:21: error: ")  # at the end of the text
    assert "no rules" in t.out  # the command still ran
    assert len(L.model) == 0


def test_a_batch_of_statements_is_all_or_nothing(walkthrough: Learner) -> None:
    before = walkthrough.dumps()
    t = run("scene q1: red(size=5).\nrule Z1: (red, %, 0) -> left -> (red, <). "
            "rule F1: (red, %, 0) -> left -> (red, >).", walkthrough)
    assert t.failures == 1
    assert t.err == "<repl>:2:43: error: a rule named F1 already exists\n"
    model = t.session.learner.model
    assert "Z1" not in model and "q1" in model.scenes  # the scene was a statement of its own
    assert "nothing was kept" in t.out
    run(":rules", session=t.session)
    t2 = run("scene q1: red(size=5).", Learner.loads(before))
    assert t2.session.learner.dumps() == t.session.learner.dumps()


def test_statements_a_model_cannot_hold_are_refused_where_they_stand() -> None:
    t = run("at step 3: flip camera.\ntransition a -> b -> c.\n"
            "plan p: (white, %, 0) -> forward -> (white, <).\nmodel: format 1.")
    assert t.failures == 4
    lines = t.err.splitlines()
    assert lines[0].startswith("<repl>:1:1: error: an event cannot go into a model")
    assert lines[1].startswith("<repl>:2:1: error: a transition cannot go into a model")
    assert lines[2].startswith("<repl>:3:1: error: a plan is executed in a world")
    assert lines[3].startswith("<repl>:4:1: error: this is a saved model's header")


def test_an_example_of_recorded_scenes_is_replayed() -> None:
    text = WALKTHROUGH.read_text().split("% Fig. 4")[0]  # tolerance, scenes 3b 3c, example fig3
    t = run(text)
    assert t.failures == 0, t.err
    assert "example fig3: 1 step" in t.out
    assert [r.name for r in t.session.learner.model] == ["F1", "F2", "F3", "F4"]
    t2 = run("example again: s3b -> forward -> s9.", session=t.session)
    line = t.session.line_no  # the session counts lines across transcripts
    assert t2.err == (f"<repl>:{line}:34: error: unknown scene 's9' (define it first: scene "
                      "NAME: ... .)\n")
    assert len(t2.session.learner.model) == 4  # nothing was replayed


def test_duplicate_rule_is_said_not_failed() -> None:
    t = run(F1 + "\nrule G1: (white, %, 0) -> forward -> (white, <).")
    assert t.failures == 0
    assert t.out.splitlines()[1] == "duplicate G1 not added: it equals F1"


# ---------------------------------------------------------------------------
# commands


def test_every_command_has_help() -> None:
    t = run(":help")
    for name, cmd in COMMANDS.items():
        assert cmd.usage in t.out
        one = run(f":help {name}")
        assert one.failures == 0
        assert one.out.startswith(f"usage: {cmd.usage}\n")
        assert len(one.out.splitlines()) >= 3  # usage, what it does, an example
    assert run(":help :rules").out.startswith("usage: :rules")
    bad = run(":help rulez")
    assert bad.err.startswith("<repl>:1:7: error: unknown command ':rulez'; did you mean :rules")


def test_unknown_command_suggests_and_session_goes_on() -> None:
    t = run(F1 + "\n:rulez\n  :rules")
    assert t.failures == 1
    assert t.err.startswith("<repl>:2:1: error: unknown command ':rulez'; did you mean :rules")
    assert t.err.endswith("(:help lists the commands)\n") and t.err.count("\n") == 1
    assert "F1    active" in t.out


def test_rules_table_and_filters(walkthrough: Learner) -> None:
    t = run(":rules action=forward status=abstract", walkthrough)
    lines = t.out.splitlines()
    assert lines[0].split() == ["name", "status", "fired", "failed", "rule"]
    names = [ln.split()[0] for ln in lines[1:-1]]
    assert names == ["F1.1.X", "F1.2.X", "F2.1.X", "F2.2.X", "F3.1.X", "F4.1.X", "F6.1.X"]
    assert lines[-1] == "7 rules: 7 abstract"
    t = run(":rules feature=white.x", walkthrough)
    assert [ln.split()[0] for ln in t.out.splitlines()[1:-1]] == ["R1"]
    t = run(":rules status=purged", walkthrough)
    purged = [ln.split()[0] for ln in t.out.splitlines()[1:-1]]
    assert purged == ["L1", "L1.1.1", "L1.1.2", "L1.1.X"]
    assert run(":rules status=rejected", walkthrough).out == "no rules with status=rejected\n"


@pytest.mark.parametrize("line, column, message", [
    (":rules action=forwad", 15, "unknown action 'forwad'; did you mean forward?"),
    (":rules feature=white.sz", 16, "unknown feature 'white.sz'; did you mean white.size"),
    (":rules status=actve", 15, "unknown status 'actve'; did you mean active"),
    (":rules colour=red", 8, "unknown filter 'colour'"),
    (":rules action=left action=right", 20, "'action=' is given twice"),
    (":show F1.1.9", 7, "unknown rule 'F1.1.9'; did you mean"),
    (":show", 6, "missing argument: usage :show RULE"),
    (":explain F1 F2", 13, "unexpected 'F2'"),
    (":predict s9 forward", 10, "unknown scene 's9'"),
    (":predict {red(size=)} forward", 20, "expected a number after '='"),
    (":predict {red(size=1) forward", 10, "this '{' is not closed by a '}'"),
    (":graph F1.1.1 --out lineage.svg", 21, "the file must end in .dot or .png"),
    (":step", 1, ":step needs a world"),
    (": rules", 2, "expected a command name right after ':'"),
])
def test_command_errors_are_one_located_line(walkthrough: Learner, line: str, column: int,
                                             message: str) -> None:
    t = run(line, walkthrough)
    assert t.failures == 1
    lines = t.err.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"<repl>:1:{column}: error: {message}"), lines[0]


def test_show_prints_valid_language_with_the_scenes(walkthrough: Learner) -> None:
    t = run(":show F1.1.1", walkthrough)
    assert t.failures == 0
    doc = sbl_lang.loads(t.out, "<show>")  # the whole output is text in the language
    assert [r.name for r in doc.rules] == ["F1.1.1"] and doc.rules[0].status == "trace"
    # base scenes 3b -> 3c (kept from F1, M5) and the last surprise 5b -> 5c (SPEC §4 step 4)
    assert list(doc.scenes) == ["s3b", "s3c", "s5b", "s5c"]
    assert doc.scenes["s3b"] == walkthrough.model.scenes["s3b"]
    assert "# feature white.size; stem (white, %, 0); sibling F1.1.2; abstract rule F1.1.X" in t.out
    assert "cause (red, <, 2500), Px (red, >)" in t.out
    purged = run(":show L1.1.2", walkthrough)
    assert "# status purged at step 10" in purged.out
    assert sbl_lang.loads(purged.out).rules[0].status == "rejected"


def test_why_tells_the_last_surprise() -> None:
    text = WALKTHROUGH.read_text().split("% Fig. 5")[0]  # Figs. 3 and 4: steps 1-3
    t = run(text + "\n:why")
    assert t.failures == 0, t.err
    why = t.flat().split("At step 3,", 1)[1]
    # §4 step 3: 4b -forward-> 4c surprises F3 and F4 (red did not grow); cause (white, %, 0)
    assert why.startswith(" forward in s4b -> s4c surprised 3 rules: F3, F4 and F6.")
    assert "F3 predicted (red, >) (red's size increases), but (red, =) was observed" in why
    assert "1 cause of tier 1" in why and "(white, %, 0)" in why
    assert "So F3 was split into F3.1.1 and F3.1.2." in why
    assert run(":why").out.startswith("No surprise yet")
    from engine.repl.why import why

    short = why(t.session.learner, width=0, limit=1)
    assert "surprised 3 rules: F3 and 2 more." in short
    assert short.splitlines()[-1] == "(2 more surprised rules: ':why all' tells about every one.)"
    assert len(short.splitlines()) == 3
    every = run(":why all", session=t.session)
    assert every.out.count(" predicted ") == 3


def test_predict_lists_the_rules_that_fire(walkthrough: Learner) -> None:
    # §4 step 4: in 5b (red 2000 < 2500) F2.1.1 fires; after refinement, its refined rules do
    t = run(":predict s5b forward", walkthrough)
    assert t.failures == 0, t.err
    fired = {ln.split()[0] for ln in t.out.splitlines()[1:] if ln.startswith("  ")}
    model = walkthrough.model
    expected = {r.name for r in walkthrough.predict(model.scenes["s5b"], "forward")}
    assert fired == expected and "F3.1.1" in fired
    assert "F5  " not in t.out or "F5" in expected
    inline = run(":predict {white(size=3000, x=85, y=100), red(size=2000, x=60, y=40), "
                 "range(value=150)} forward", walkthrough)
    assert inline.out.splitlines()[1:] == t.out.splitlines()[1:]
    none = run(":predict {blue(size=5)} left", walkthrough)
    assert none.out.startswith("In this scene, no rule predicts anything for left.")


def test_relevance_and_goals(walkthrough: Learner) -> None:
    t = run(":relevance action=left", walkthrough)
    lines = t.out.splitlines()
    assert lines[0].split() == ["feature", "action", "state", "step", "reason"]
    # the walkthrough: white.y flagged for left at step 9, forced relevant again at step 10
    row = [ln for ln in lines if ln.startswith("white.y")]
    assert row and row[0].split()[:4] == ["white.y", "left", "relevant", "10"]
    assert any(ln.split()[:3] == ["range.exists", "*", "constant"] for ln in lines)
    g = run(":goals\ngoal g1: red(size=3000) successes 3 failures 1.\n"
            "goal g2: red(size=100) successes 0 failures 2.\n:goals", walkthrough)
    out = g.out.splitlines()
    assert out[0].startswith("no goal scenes")
    goals = [ln for ln in out if ln.startswith("goal ")]
    # Laplace-smoothed success ratios: (3 + 1) / (3 + 1 + 2) and (0 + 1) / (0 + 2 + 2)
    assert goals[0] == ("goal g1: red(size=3000) successes 3 failures 1.   # success ratio 0.67, "
                        "best")
    assert goals[1].startswith("goal g2: red(size=100) successes 0 failures 2.   # success "
                               "ratio 0.25")


def test_plan_from_a_scene_without_a_world(walkthrough: Learner) -> None:
    t = run("goal near: red(size=3500, x=80, y=52).\n:plan near from s3b\n:plan\n"
            ":plan far from s3b\n:plan from s3b", walkthrough)
    out = t.out.splitlines()
    plans = [ln for ln in out if ln.startswith("Plan to")]
    assert out[1] == plans[0] and plans[0].startswith("Plan to near from s3b: forward")
    assert "goal distance" in plans[0]
    errs = t.err.splitlines()
    assert errs[0].startswith("<repl>:3:6: error: no world to plan from")
    assert errs[1].startswith("<repl>:4:7: error: unknown goal 'far'")
    assert plans[1].startswith("Plan to near from s3b")  # without GOAL: the best goal scene


def test_plan_names_the_rules_it_used(walkthrough: Learner) -> None:
    t = run("goal near: red(size=3500, x=80, y=52).\n:plan near from s3b\n"
            ":plan {red(size=3500, x=80, y=52)} from s3b", walkthrough)
    assert t.failures == 0, t.err
    out = t.out.splitlines()
    first = out.index(next(ln for ln in out if ln.startswith("Plan to near")))
    plan = out[first:out.index(next(ln for ln in out if ln.startswith("Plan to the goal {")))]
    imagined = [ln for ln in plan if ln.startswith("  imagined after ")]
    n = len(plan[0].split(": ", 1)[1].split(";")[0].split(", "))
    assert len(imagined) == n and imagined[0].startswith("  imagined after forward: ")
    links = next(ln for ln in plan if ln.startswith("  regression over: "))
    details = next(ln for ln in plan if ln.startswith("  details from: "))
    model = walkthrough.model
    # the abstract rules regression went through, by name: F3.1.X, white leaving the view
    named = [w.strip(",;") for w in links.split(": ", 1)[1].split()]
    abstract = [w for w in named if w in model and model.rule(w).status == "abstract"]
    assert "F3.1.X" in abstract and f"{', '.join(abstract)} (abstract)" in links
    # the active rules whose predictions made the imagined scenes, by name
    filled = details.split(": ", 1)[1].split(" (")[0].split(", ")
    assert filled and all(model.rule(w).status == "active" for w in filled)
    assert "F3.1.1" in filled  # (red, %, 0) & (white, %, 0) -> forward -> (red, >) | (white, %)
    # an inline goal scene plans too
    assert any(ln.startswith("Plan to the goal {red(size=3500, x=80, y=52)} from s3b: forward")
               for ln in out)


def test_graph_as_dot_and_png(walkthrough: Learner, tmp_path: Path) -> None:
    dot = tmp_path / "f.dot"
    png = tmp_path / "f.png"
    t = run(f":graph F1.1.1 --out {dot}\n:graph F1.1.1 --out {png}\n:graph F3.1.X", walkthrough)
    assert t.failures == 0, t.err
    text = dot.read_text()
    assert text.startswith("digraph lineage {") and text.rstrip().endswith("}")
    edges = set(re.findall(r'^  "([^"]+)" -> "([^"]+)"', text, re.MULTILINE))
    # F1 split into F1.1.1 and F1.1.2; the pair's abstract rule; the six refinements
    assert {("F1", "F1.1.1"), ("F1", "F1.1.2"), ("F1.1.1", "F1.1.X"), ("F1.1.2", "F1.1.X")} <= edges
    assert {("F1.1.1", f"F1.1.1.r{k}") for k in range(1, 7)} <= edges
    assert "F1.2.1" not in text  # another branch of F1 is not "around" F1.1.1
    assert '"F1.1.1" [label="F1.1.1 (trace)' in text and "peripheries=2" in text
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"wrote {png}: the lineage around F1.1.1 (10 rules) as PNG" in t.out
    assert '"F3.1.1" -> "F3.1.X"' in t.out  # without --out the DOT is printed


def test_save_is_atomic_and_load_gives_the_same_model(walkthrough: Learner, tmp_path: Path) -> None:
    path = tmp_path / "again.sbl"
    t = run(f"rule Q1: (white, %, 0) -> left -> (white, x>).\n:save {path}", walkthrough)
    assert t.failures == 0, t.err
    assert t.out.splitlines()[-1].startswith(f"saved {path}: step 11, 79 rules")
    assert [p.name for p in tmp_path.iterdir()] == ["again.sbl"]  # no temporary file left
    t2 = run(f":load {path}")
    assert t2.out.startswith(f"loaded {path}: a saved model, step 11, 79 rules")
    assert state(t2.session.learner) == state(t.session.learner)
    assert t2.session.learner.dumps() == t.session.learner.dumps()
    bad = run(f":save {tmp_path / 'no' / 'such' / 'dir.sbl'}")
    assert bad.failures == 1 and "cannot write" in bad.err


def test_load_a_file_of_statements(tmp_path: Path) -> None:
    t = run(f":load {WALKTHROUGH}\n:rules status=rejected")
    assert t.failures == 0, t.err
    assert "loaded" in t.out and "step 11" in t.out
    # the same model as 'sbl replay examples/paper/walkthrough.sbl'
    replayed = run(WALKTHROUGH.read_text()).session.learner
    assert t.session.learner.dumps() == replayed.dumps()
    broken = tmp_path / "broken.sbl"
    broken.write_text("rule A1: (a, %, 0) -> left -> (a, <).\nat step 3: flip camera.\n")
    t = run(f":load {broken}\n:rules")
    assert t.err == f"{broken}:2:1: error: an event cannot go into a model; the REPL takes " \
                    "rules, advice, scenes, goals, tolerances and examples (sequences, with a " \
                    "world)\n"
    assert "A1" not in t.session.learner.model  # all or nothing
    missing = run(f":load {tmp_path / 'nope.sbl'}")
    assert missing.err == f"{tmp_path / 'nope.sbl'}:1:1: error: no such file\n"


def test_quit_stops_reading() -> None:
    t = run(":quit\n" + F1)
    assert t.session.quit and len(t.session.learner.model) == 0
    assert run(":q").session.quit and run(":exit").session.quit
