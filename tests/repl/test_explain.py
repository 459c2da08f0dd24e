"""``:explain`` and ``sbl explain``: the lineage of a rule in words (issue 6, items 2 and 4).

The expected facts are those of the paper's worked example as SPEC §4 states
them (scenes 3b, 3c, 4a, 4b, 5b, 5c and their values), not text copied from
the program's output: the test checks that each fact is said, in the sentence
where it belongs.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

from engine import Learner
from engine.repl.explain import explain
from engine.repl.lineage import UnknownRule, ancestry

from .helpers import WALKTHROUGH, run

SBL = [sys.executable, "-m", "engine"]


def _items(text: str) -> dict[int, str]:
    """The numbered steps of 'How it came to be', each on one line."""
    flat = re.sub(r"\s+", " ", text)
    body = flat.split("How it came to be:", 1)[1].split("Its pair:", 1)[0]
    parts = re.split(r" ?(\d+)\. (?=[A-Z])", body)
    return {int(parts[i]): parts[i + 1] for i in range(1, len(parts) - 1, 2)}


def _section(text: str, title: str, end: str) -> str:
    flat = re.sub(r"\s+", " ", text)
    return flat.split(title, 1)[1].split(end, 1)[0]


def check_paper_walk(text: str) -> None:
    """What a reader must learn about F1.1.1 from SPEC §4 (steps 1, 2 and 4) and M5, M6."""
    items = _items(text)
    assert sorted(items) == [1, 2], "F1.1.1 comes from F1 by one split"
    created, split = items[1], items[2]
    # §4 step 1: 3b -forward-> 3c, the first forward, creates F1 (white,%,0) -> forward -> (white,<)
    assert created.startswith("F1 was created at step 1")
    assert "s3b -> s3c" in created
    assert "(white, <)" in created and "white's size decreased" in created
    assert "(white, %, 0)" in created and "no rule had predicted anything" in created.lower()
    # §4 step 2: 4a -forward-> 4b: F1 predicted (white,<) and white vanished (not a decrease)
    assert split.startswith("At step 2, F1 was surprised in s4a -> s4b")
    assert "predicted (white, <)" in split
    assert "(white, ~) was observed" in split and "white vanished" in split
    # the analysis compares F1's base scene 3b with the surprised scene 4a ...
    assert "base-condition-scene s3b" in split and "surprised-condition-scene s4a" in split
    # ... and returns exactly (red,<,2500) and (red,y<,45), tier 2
    assert "2 causes of tier 2" in split
    assert "(red, <, 2500) and (red, y<, 45)" in split
    # this rule is the one for (red, <, 2500): red was 1000 in 3b and 2500 in 4a
    assert ("For the cause (red, <, 2500), red's size was smaller in the base scene s3b (1000) "
            "than in the surprised one s4a (2500)") in split
    assert "split into the complementary pair F1.1.1 (with the cause) and F1.1.2" in split
    assert "Px = (red, >)" in split and "red's size increased" in split
    # M5: the first rule of the pair keeps the base scenes of the rule it came from
    assert "F1.1.1 keeps F1's base scenes s3b -> s3c" in split
    # the pair: sibling F1.1.2 and abstract rule F1.1.X = C0 -> forward -> Px (M6)
    pair = _section(text, "Its pair:", "Since then:")
    assert ("sibling F1.1.2 (trace): (white, %, 0) & !(red, <, 2500) -> forward -> "
            "!(white, <) & (red, >)") in pair
    assert "abstract rule F1.1.X (abstract): (white, %, 0) -> forward -> (red, >)" in pair
    # §4 step 4 (cycle 5 of the walkthrough, after its right turn): 5b -forward-> 5c surprises
    # F1.1.1 too; the analysis of 3b vs 5b returns six ordinary causes, one pair each
    since = _section(text, "Since then:", "Descendants")
    assert "At step 5, F1.1.1 was surprised in s5b -> s5c" in since
    assert "6 causes of tier 3" in since
    for cause in ("(red, y<, 40)", "(red, x>, 60)", "(red, <, 2000)", "(white, y<, 100)",
                  "(white, x<, 85)", "(white, >, 3000)"):
        assert cause in since
    assert "has not been rejected" in since
    desc = re.sub(r"\s+", " ", text).split("Descendants (", 1)[1]
    assert desc.startswith("7):")
    assert all(f"F1.1.1.r{k} (active)" in desc for k in range(1, 7))
    assert "F1.1.X (abstract)" in desc


def test_done_when_a_new_user_reads_why_the_papers_rule_exists(tmp_path: Path) -> None:
    """sbl replay walkthrough --save m.sbl; sbl repl m.sbl; :explain F1.1.1 (issue 6, done when)."""
    model = tmp_path / "m.sbl"
    rep = subprocess.run(SBL + ["replay", str(WALKTHROUGH), "--save", str(model)], check=False,
                         capture_output=True, text=True, timeout=60)
    assert rep.returncode == 0, rep.stderr
    res = subprocess.run(SBL + ["repl", str(model)], check=False, input=":explain F1.1.1\n", text=True,
                         capture_output=True, timeout=60)
    assert res.returncode == 0, res.stderr
    assert res.stderr == ""
    assert "sbl>" not in res.stdout  # a script: no prompt
    assert res.stdout.startswith("trace rule F1.1.1: (white, %, 0) & (red, <, 2500) -> forward "
                                 "-> (white, <) | !(red, >).")
    check_paper_walk(res.stdout)


def test_sbl_explain_prints_the_same_text(model_file: Path, walkthrough: Learner) -> None:
    res = subprocess.run(SBL + ["explain", str(model_file), "F1.1.1"], check=False, capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    assert res.stdout.rstrip("\n") == explain(walkthrough.model, "F1.1.1")
    check_paper_walk(res.stdout)


def test_sbl_explain_unknown_rule_is_one_line_with_close_names(model_file: Path) -> None:
    res = subprocess.run(SBL + ["explain", str(model_file), "F1.1.9"], check=False, capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 2
    assert res.stdout == ""
    lines = res.stderr.strip().split("\n")
    assert len(lines) == 1
    assert "unknown rule 'F1.1.9'" in lines[0]
    assert "F1.1.1" in lines[0] and "F1.1.2" in lines[0]  # close names are suggested
    assert "Traceback" not in res.stderr


def test_sbl_explain_on_a_file_that_is_not_a_model(tmp_path: Path) -> None:
    bad = tmp_path / "rules.sbl"
    bad.write_text("rule F1: (white, %, 0) -> forward -> (white, <).\n")
    res = subprocess.run(SBL + ["explain", str(bad), "F1"], check=False, capture_output=True, text=True,
                         timeout=60)
    assert res.returncode == 2
    assert res.stderr.startswith(f"{bad}:1:1: error:")
    assert "Traceback" not in res.stderr


def test_explain_in_the_repl_matches_the_function(walkthrough: Learner) -> None:
    t = run(":explain F1.1.1", walkthrough, width=100)
    assert t.failures == 0 and t.err == ""
    assert t.out.rstrip("\n") == explain(walkthrough.model, "F1.1.1", 100)


def test_sibling_is_told_from_its_own_side(walkthrough: Learner) -> None:
    """F1.1.2 takes the surprised scenes 4a -> 4b as its base (M5); at step 5 its sibling failed."""
    text = explain(walkthrough.model, "F1.1.2.r1", width=0)
    items = _items(text)
    assert len(items) == 3
    assert "F1.1.2 takes the surprised scenes s4a -> s4b as its base" in items[2]
    assert items[3].startswith("At step 5, F1.1.2's sibling F1.1.1 was surprised")
    assert "For the cause (white, >, 3000)" in items[3]
    assert "white's size was larger in the base scene s3b (6000) than in the surprised one s5b " \
           "(3000)" in items[3]
    assert "F1.1.2 became F1.1.2.r1" in items[3]
    assert "F1.1.2.r1 is active" in text


def test_presence_cause_and_tier_one(walkthrough: Learner) -> None:
    """§4 step 3: F3 is split for (white, %, 0), tier 1: white present in 3b, absent in 4b."""
    text = re.sub(r"\s+", " ", explain(walkthrough.model, "F3.1.2", width=0))
    assert "At step 3, F3 was surprised in s4b -> s4c" in text
    assert "1 cause of tier 1 (the presence of an object the rule does not mention)" in text
    assert "white was present in the base scene s3b and absent in the surprised one s4b" in text
    assert "F3.1.2 takes the surprised scenes s4b -> s4c as its base" in text


def test_abstract_rule_goes_through_its_pair(walkthrough: Learner) -> None:
    model = walkthrough.model
    assert ancestry(model, "F3.1.X") == ["F3", "F3.1.1", "F3.1.X"]
    text = re.sub(r"\s+", " ", explain(model, "F3.1.X", width=0))
    assert "with the pair F3.1.1 / F3.1.2, the abstract rule F3.1.X was made" in text
    assert "(red, %, 0) -> forward -> (white, ~)" in text
    assert "used only by the planner" in text


def test_rejected_and_purged_rule_says_why(walkthrough: Learner) -> None:
    """Fig. 6 of the walkthrough: L1.1.1 / L1.1.2 rejected at step 9, purged at step 10."""
    model = walkthrough.model
    assert "L1.1.1" not in model  # purged from the store, still in the lineage
    text = re.sub(r"\s+", " ", explain(model, "L1.1.1", width=0))
    assert "L1.1.1 was rejected at step 9 because of consecutive failure" in text
    assert "L1.1.1 failed, then L1.1.2 at step 9" in text
    assert "At step 10 it was purged (forced relevance of white.y)" in text
    assert "sibling L1.1.2 (purged)" in text
    assert "has not been rejected" not in text


def test_created_because_every_predicting_rule_was_general(walkthrough: Learner) -> None:
    text = re.sub(r"\s+", " ", explain(walkthrough.model, "F5", width=0))
    assert "F5 was created at step 2 from the scenes s4a -> s4b, in which white vanished" in text
    assert "still general" in text
    assert "Descendants: none." in text


def test_added_rule_and_unknown_rule() -> None:
    L = Learner()
    run("rule Q1: (white, %, 0) -> forward -> (white, <).", L)
    text = explain(L.model, "Q1", width=0)
    assert "Q1 was added from outside" in text and "no base scenes yet" in text
    try:
        explain(L.model, "q1")
    except UnknownRule as e:
        assert e.close == ["Q1"]
    else:  # pragma: no cover
        raise AssertionError("an unknown rule must raise UnknownRule")


def test_explain_unknown_rule_in_the_repl_points_at_the_name(walkthrough: Learner) -> None:
    t = run(":rules status=active action=left\n:explain  f1.1.1\n:rules action=left", walkthrough)
    assert t.failures == 1
    assert t.err == "<repl>:2:11: error: unknown rule 'f1.1.1'; did you mean F1.1.1?\n"
    assert t.out.count("name ") == 2  # the commands before and after both ran
