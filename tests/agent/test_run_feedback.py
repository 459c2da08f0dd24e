"""What ``sbl run`` says while and after it runs (issue 36, item 4, and its bad-input item)."""

from __future__ import annotations

from pathlib import Path

import pytest

from engine.agent.life import StepRecord, TrialRecord
from engine.cli import main
from engine.cli.feedback import Feedback, trial_line

ROOT = Path(__file__).resolve().parents[2]
WALK = str(ROOT / "examples" / "worlds" / "walkthrough.sbl")
WALK_GOAL = str(ROOT / "examples" / "goals" / "walkthrough.sbl")
MAZE = str(ROOT / "examples" / "worlds" / "grid_maze.sbl")


def _run(args, capsys):
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_a_line_per_trial_unless_quiet(capsys) -> None:
    code, out, _ = _run(["run", MAZE, "--trials", "2", "--seed", "2"], capsys)
    assert code == 0
    lines = [ln for ln in out.splitlines() if ln.startswith("trial ")]
    assert len(lines) == 2 and lines[0].startswith("trial 1: ") and " actions (oracle 7, " in lines[0]
    assert lines[0].endswith("reached the goal")
    code, out, _ = _run(["run", MAZE, "--trials", "1", "--seed", "2", "-q"], capsys)
    assert code == 0 and not [ln for ln in out.splitlines() if ln.startswith("trial ")]
    assert "  trials reached" in out  # the summary is still there


def test_trial_line_says_actions_oracle_and_reached() -> None:
    rec = TrialRecord(3, "c0_0n", "", 21, 7, False, 1, 21)
    assert trial_line(rec) == "trial 3: 21 actions (oracle 7, 3.0x), goal not reached"
    assert trial_line(TrialRecord(1, "", "", 5, None, True, 1, 5)) == \
        "trial 1: 5 actions (oracle -), reached the goal"


def test_goal_file_before_the_world_does_not_swallow_it(capsys) -> None:
    """One file per --goal: the world after it is the world, not a second goal file."""
    code, out, err = _run(["run", "--goal", WALK_GOAL, WALK, "--steps", "30", "-q"], capsys)
    assert code == 0, err
    assert out.startswith("walkthrough: ran 30 actions")
    # and the summary says the goal was reached (the walkthrough's wall is three forwards away)
    row = next(ln for ln in out.splitlines() if ln.lstrip().startswith("goals reached"))
    assert "at_the_wall (trial 1, step " in row


def test_repeated_flags_load_every_file(tmp_path: Path, capsys) -> None:
    a, b = tmp_path / "a.sbl", tmp_path / "b.sbl"
    a.write_text("advice never bump: (range, >, 200) -> forward -> (range, >).\n")
    b.write_text("advice rarely back: (white, %, 0) -> backward -> (white, ~).\n")
    code, out, err = _run(["run", WALK, "--advice", str(a), "--advice", str(b), "--steps", "20", "-q"],
                          capsys)
    assert code == 0, err
    row = next(ln for ln in out.splitlines() if ln.lstrip().startswith("advice applied"))
    assert "never bump (" in row and "rarely back (held in " in row


def test_a_goal_naming_an_object_no_scene_had_is_warned_with_file_and_line(tmp_path: Path,
                                                                        capsys) -> None:
    g = tmp_path / "g.sbl"
    g.write_text("% a lamp the maze has not got\n\ngoal lit: lamp(value=1), white(size=7500).\n")
    code, out, err = _run(["run", MAZE, "--goal", str(g), "--steps", "10", "-q"], capsys)
    assert code == 0
    assert f"{g}:3:1: warning: goal 'lit' names lamp, which no scene of this run had" in err
    assert "white" not in err.split("names ")[1].split(",")[0]  # white was seen: not named
    assert "goals not reached  lit" in out


def test_run_out_writes_the_actions_plot(tmp_path: Path, capsys) -> None:
    out = tmp_path / "o"
    code, stdout, _ = _run(["run", MAZE, "--trials", "1", "--seed", "2", "-q", "--out", str(out)], capsys)
    assert code == 0
    png = (out / "actions.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"wrote {out / 'actions.png'}" in stdout


def test_version(capsys) -> None:
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    assert capsys.readouterr().out.strip() == "sbl 0.1.0"


class _Bar:
    def __init__(self) -> None:
        self.updates, self.postfix, self.desc = 0, "", ""

    def update(self, n: int) -> None:
        self.updates += n

    def set_postfix_str(self, s: str, refresh: bool = True) -> None:
        self.postfix = s

    def set_description_str(self, s: str, refresh: bool = True) -> None:
        self.desc = s


def test_the_bar_moves_per_action_with_trial_and_goal_state(capsys) -> None:
    from engine.agent import Agent, AgentConfig
    from worlds import load_world

    agent = Agent(load_world(MAZE), config=AgentConfig(seed=2))
    fb = Feedback(agent=agent, trials=9)
    fb.bar = _Bar()
    agent.start()
    fb.watch()
    seen = []

    def step(rec: StepRecord) -> None:
        fb.on_step(rec)
        seen.append((fb.bar.updates, fb.bar.desc, fb.bar.postfix))

    agent.run_trials(2, step)
    assert [u for u, _, _ in seen] == list(range(1, len(seen) + 1))  # one tick per action
    assert seen[0][1] == "trial 1/9" and seen[-1][1] == "trial 2/9"
    states = {p.split(", ")[-1] for _, _, p in seen}
    assert "exploring" in states and "on the goal" in states
    # trial 2 goes the way trial 1 lived to the goal (engine/agent/history.py), or tracks a
    # goal scene where that way is not known
    assert "heading for the goal" in states or any(s.startswith("tracking g") for s in states)
    assert "heading for the goal" in states


def test_the_bar_says_when_the_learned_motion_babbles_and_homes(capsys) -> None:
    """With the learned motion (on by default where percepts are measured; asked for here in
    the grid maze, which runs fast) the bar says "babbling" for its first actions and
    "homing to the goal" where it homes on the path it integrated, not "exploring"."""
    from engine.agent import Agent, AgentConfig
    from worlds import load_world

    agent = Agent(load_world(MAZE), config=AgentConfig(seed=2, motion=True))
    fb = Feedback(agent=agent, trials=4)
    fb.bar = _Bar()
    agent.start()
    fb.watch()
    states: list[tuple[str, str | None]] = []

    def step(rec: StepRecord) -> None:
        fb.on_step(rec)
        states.append((fb.bar.postfix.split(", ")[-1], agent.via))

    agent.run_trials(4, step)
    assert {s for s, via in states if via == "babble"} == {"babbling"}
    homed = {s for s, via in states if via == "home"}  # the step that arrives is "on the goal"
    assert homed - {"on the goal"} == {"homing to the goal"}, states
