"""The world commands: :step, :run, :fault, :camera, :scene, :plan, :world (issue 6, item 2)."""

from __future__ import annotations

from pathlib import Path

import pytest

import sbl_lang
from engine.repl.world_commands import load_world

from .helpers import WALKTHROUGH_WORLD, run


@pytest.fixture()
def walkthrough_world():
    return load_world(str(WALKTHROUGH_WORLD))


def test_steps_in_the_walkthrough_world_learn_the_papers_rules(walkthrough_world) -> None:
    """Figs. 3 and 4 driven through :step: 3b -> 3c -> 4a -> 4b -> 4c creates and splits F1-F4."""
    t = run(":step forward\n:step forward\n:step forward\n:step forward", world=walkthrough_world)
    assert t.failures == 0, t.err
    assert t.out.startswith("step 1 (trial 1): forward (given); world now s3c\n")
    model = t.session.learner.model
    # §4 step 1: F1 (white,<), F2 (white,y>), F3 (red,>), F4 (red,y>)
    assert [model.rule(n).rule.prediction for n in ("F1", "F2", "F3", "F4")] == [
        sbl_lang.loads(f"rule x: (a, %, 0) -> a -> {p}.").rules[0].prediction
        for p in ("(white, <)", "(white, y>)", "(red, >)", "(red, y>)")]
    # §4 step 2 (here the third forward: s4a -> s4b): F1 split for (red,<,2500) and (red,y<,45)
    assert "  split     F1 -> F1.1.1, F1.1.2  cause (red, <, 2500)  Px (red, >)" in t.out
    assert "  split     F1 -> F1.2.1, F1.2.2  cause (red, y<, 45)  Px (red, y>)" in t.out
    # §4 step 3: F3 split for (white, %, 0)
    assert "  split     F3 -> F3.1.1, F3.1.2  cause (white, %, 0)  Px (white, ~)" in t.out
    assert "  scene     {red(size=3500, x=80, y=52), range(value=220)}" in t.out
    why = run(":why", session=t.session)
    assert "surprised 3 rules: F3, F4 and F6" in why.out


def test_step_without_an_action_explores_and_bad_actions_are_refused(walkthrough_world) -> None:
    t = run(":step\n:step jump\n:step forward", world=walkthrough_world)
    assert t.failures == 1
    assert t.err == ("<repl>:2:7: error: the world offers no action 'jump' (actions: forward, "
                     "backward, left, right)\n")
    assert "(explored)" in t.out.splitlines()[0]
    assert t.session.world.step == 2


def test_fault_move_robot_then_step_starts_from_there(walkthrough_world) -> None:
    t = run(":fault move robot to s6a2\n:step left\n:fault move robot to nowhere\n"
            ":fault fly away\n:fault", world=walkthrough_world)
    assert t.failures == 3
    lines = t.out.splitlines()
    assert lines[0] == "applied at step 0: move robot to s6a2"
    assert lines[1] == "  world now s6a2"
    # s6a2 shows the scene of s6a; left from it goes to s6e (the same view): nothing changes
    assert lines[3] == "step 1 (trial 1): left (given); world now s6e"
    errs = t.err.splitlines()
    assert errs[0] == "<repl>:3:22: error: unknown state 'nowhere'"
    assert errs[1].startswith("<repl>:4:8: error: unknown event 'fly'")
    assert errs[2].startswith("<repl>:5:7: error: missing the event")


def test_run_n_steps_and_scene(walkthrough_world) -> None:
    t = run(":run 6\n:scene\n:run 0\n:run many", world=walkthrough_world)
    assert t.failures == 2
    steps = [ln for ln in t.out.splitlines() if ln.startswith("step ")]
    assert [int(ln.split()[1]) for ln in steps] == [1, 2, 3, 4, 5, 6]
    assert any(ln.startswith("ran 6 steps: ") for ln in t.out.splitlines())
    scene_line = next(ln for ln in t.out.splitlines() if ln.startswith("scene now:"))
    assert sbl_lang.loads(scene_line).scenes["now"].percepts == t.session.agent.scene.percepts
    assert "at least 1" in t.err and "whole number" in t.err


def test_plan_from_the_world_scene(walkthrough_world) -> None:
    t = run(":step forward\n:step forward\n:step forward\n:step forward\n"
            "goal wall: red(size=3500, x=80, y=52).\n:fault move robot to s3b\n:plan wall",
            world=walkthrough_world)
    assert t.failures == 0, t.err
    plan = next(ln for ln in t.out.splitlines() if ln.startswith("Plan to"))
    assert plan.startswith("Plan to wall from the scene seen now: forward")


def test_camera_and_faults_in_the_arena(tmp_path: Path) -> None:
    png = tmp_path / "cam.png"
    top = tmp_path / "top.png"
    t = run(f":camera {png}\n:fault flip camera\n:step forward\n:camera {top} overhead\n"
            f":camera {tmp_path / 'x.jpg'}", world=load_world("arena"))
    assert t.failures == 1
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert top.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"wrote {png}: the camera view, 160 x 120" in t.out
    assert "applied at step 0: flip camera" in t.out
    assert "the file must end in .png" in t.err
    import cv2

    img = cv2.imread(str(png))
    assert img.shape == (120, 160, 3)


def test_scripted_world_has_no_camera(walkthrough_world, tmp_path: Path) -> None:
    t = run(f":camera {tmp_path / 'c.png'}", world=walkthrough_world)
    assert t.err.startswith("<repl>:1:1: error: the world 'walkthrough' has no camera picture")


def test_world_command_attaches_a_world() -> None:
    t = run(f":world {WALKTHROUGH_WORLD}\n:step forward\n:world /no/such/world.sbl")
    assert t.failures == 1
    assert t.out.startswith("world walkthrough: s3b; actions forward, backward, left, right")
    assert "F1" in t.session.learner.model
    assert t.err == "/no/such/world.sbl:1:1: error: no such file\n"


def test_a_plan_statement_runs_in_the_world(walkthrough_world) -> None:
    t = run("plan p: (white, %, 0) -> forward -> (white, <) -> forward -> (white, <).",
            world=walkthrough_world)
    assert t.failures == 0, t.err
    assert t.out.splitlines()[-1].startswith("plan p: ")
    assert t.session.world.step == 2


class _CtrlCAt:
    """A world that gets a Ctrl-C (SIGINT) while its third action is being taken."""

    def __init__(self, world, at: int) -> None:
        self._world, self._at = world, at

    def __getattr__(self, name):
        return getattr(self._world, name)

    def act(self, action):
        scene = self._world.act(action)
        if self._world.step == self._at:
            import os
            import signal

            os.kill(os.getpid(), signal.SIGINT)
        return scene


def test_ctrl_c_stops_a_run_between_cycles(walkthrough_world) -> None:
    t = run(":run 50\n:rules status=abstract", world=_CtrlCAt(walkthrough_world, 3))
    assert t.failures == 0, t.err
    steps = [ln for ln in t.out.splitlines() if ln.startswith("step ")]
    assert len(steps) == 3  # the cycle in which Ctrl-C came was finished, then the run stopped
    assert any(ln.startswith("interrupted after 3 steps") for ln in t.out.splitlines())
    assert t.session.learner.step == 3
    assert t.out.splitlines()[-1].endswith("abstract")  # the session went on: :rules ran


def test_goal_records_the_scene_seen_now_on_request(walkthrough_world) -> None:
    # SPEC M11: a goal can be given during learning, as a scene recorded on request
    t = run(":step forward\n:goal here\n:goals\n:goal 9lives\n:goal", world=walkthrough_world)
    assert t.failures == 2, t.err
    goals = t.session.learner.model.goals
    assert [g.name for g in goals] == ["here"]
    assert goals[0].percepts == t.session.agent.scene.percepts
    assert (goals[0].successes, goals[0].failures) == (0, 0)
    assert "goal here:" in t.out
    errs = t.err.splitlines()
    assert errs[0].startswith("<repl>:4:7: error: '9lives' is not a name")
    assert errs[1].startswith("<repl>:5:") and "missing argument" in errs[1]
