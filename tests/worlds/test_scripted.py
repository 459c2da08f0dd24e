"""W8: scripted worlds — the worked example as a world, noisy transitions, events, errors."""

from __future__ import annotations

import pytest

import sbl_lang
from sbl_lang.errors import SblError
from sbl_lang.terms import Percept, Scene
from worlds import load_world
from worlds.events import EventError, command

from .helpers import EXAMPLES

# SPEC §4's table: red (size, x, y), white (size, x, y), range
TABLE = {
    "3b": ((1000, 80, 30), (6000, 80, 90), 150),
    "3c": ((1400, 80, 34), (5000, 80, 96), 150),
    "4a": ((2500, 80, 45), (2000, 80, 110), 150),
    "4b": ((3500, 80, 52), None, 220),
    "4c": ((3500, 80, 52), None, 220),
    "5b": ((2000, 60, 40), (3000, 85, 100), 150),
    "5c": ((2600, 60, 46), None, 210),
}


def table_scene(name: str) -> Scene:
    red, white, rng = TABLE[name]
    ps = [Percept("red", (("size", red[0]), ("x", red[1]), ("y", red[2])))]
    if white:
        ps.append(Percept("white", (("size", white[0]), ("x", white[1]), ("y", white[2]))))
    ps.append(Percept("range", (("value", rng),)))
    return Scene(None, tuple(ps))


def walkthrough():
    w = load_world(EXAMPLES / "walkthrough.sbl")
    w.reset(seed=0)
    return w


def test_the_worked_example_can_be_driven_in_the_walkthrough_world():
    w = load_world(EXAMPLES / "walkthrough.sbl")
    assert w.reset(seed=0) == table_scene("3b")
    assert w.act("forward") == table_scene("3c")  # Fig. 3
    w.act("forward")
    assert w.scene == table_scene("4a")
    assert w.act("forward") == table_scene("4b")  # Fig. 4
    assert w.act("forward") == table_scene("4c")
    assert w.goal  # against the red wall
    w.act("backward")
    assert w.act("right") == table_scene("5b")  # Fig. 5, after a right turn
    assert w.act("forward") == table_scene("5c")
    assert not w.goal


def test_the_floor_comes_first_in_the_walkthrough_scenes():
    w = walkthrough()
    assert w.scene.objects == ("white", "red", "range")


@pytest.mark.parametrize(
    "start,end",
    [
        ("s6a", "s6b"),
        ("s6c", "s6d"),
        ("s6a2", "s6e"),
        ("s6c2", "s6f"),
        ("s6a3", "s6b"),
        ("s6a4", "s6b"),
    ],
)
def test_the_left_turns_of_fig_6_are_states_reached_by_moving_the_robot(start, end):
    w = walkthrough()
    w.apply(command(f"move robot to {start}"))
    w.act("left")
    assert w.describe_state() == end
    assert w.scene.percepts == w.spec.scenes[end]
    if start[-1].isdigit():  # a repetition shows the same scene as the first time
        assert w.spec.scenes[start] == w.spec.scenes[start[:3]]


def test_an_action_without_a_transition_leaves_the_world_where_it_is():
    w = walkthrough()
    before = w.scene
    assert w.act("left") == before and w.describe_state() == "s3b" and w.step == 1


def test_the_oracle_counts_nominal_actions_to_a_goal_state():
    w = walkthrough()
    assert w.oracle() == 4
    for _ in range(3):
        w.act("forward")
    assert w.oracle() == 1
    w.act("forward")
    assert w.oracle() == 0
    w.apply(command("move robot to s5c"))  # nothing leads out of s5c
    assert w.oracle() is None
    w.apply(command("move goal to s5c s3c"))
    assert w.oracle() == 0


def test_noisy_transitions_follow_their_probabilities(tmp_path):
    w = _world(
        tmp_path,
        "world t: scripted.\nscene far: red(size=1).\nscene mid: red(size=2).\n"
        "transition far -> forward -> mid 0.9, far.\n",
    )
    w.reset(seed=3)
    n, moved = 3000, 0
    for _ in range(n):
        w.apply(command("move robot to far"))
        w.act("forward")
        moved += w.describe_state() == "mid"
    assert moved / n == pytest.approx(0.9, abs=0.02)


def _world(tmp_path, text: str):
    path = tmp_path / "w.sbl"
    path.write_text(text, encoding="utf-8")
    return load_world(path)


def test_probability_left_over_stays_put_and_unlisted_outcomes_share_the_rest(tmp_path):
    w = _world(
        tmp_path,
        "world t: scripted.\nscene a: red.\nscene b: green.\nscene c: blue.\n"
        "transition a -> go -> b 0.5.\ntransition b -> go -> a 0.2, c, b.\n",
    )
    assert w.spec.transitions[("a", "go")] == (("b", 0.5), ("a", 0.5))
    assert w.spec.transitions[("b", "go")] == (("a", 0.2), ("c", 0.4), ("b", 0.4))
    w.reset(seed=1)
    counts = {"a": 0, "b": 0, "c": 0}
    for _ in range(4000):
        w.apply(command("move robot to b"))
        w.act("go")
        counts[w.describe_state()] += 1
    assert counts["a"] / 4000 == pytest.approx(0.2, abs=0.025)
    assert counts["c"] / 4000 == pytest.approx(0.4, abs=0.03)


def test_scheduled_faults_in_a_scripted_world():
    w = load_world(EXAMPLES / "corridor.sbl")
    w.reset(seed=0)
    assert w.actions == ("forward", "backward") and w.scene.objects == (
        "white",
        "red",
        "range",
        "c1",
        "r1",
    )
    for _ in range(19):
        w.act("backward")
    plain = w.scene
    w.act("backward")  # step 20: flip camera
    assert [str(e.words[0].name) for e in w.applied] == ["flip"]
    assert w.scene.get("red").get("x") == 159 - plain.get("red").get("x")
    assert w.scene.get("red").get("y") == 119 - plain.get("red").get("y")
    assert w.scene.get("range") == plain.get("range")
    for _ in range(20):
        w.act("backward")  # step 40: swap forward backward
    assert w.describe_state() == "far"
    w.act("backward")  # now drives forward
    assert w.describe_state() in ("mid", "far")
    while w.step < 60:
        w.act("forward")
    assert "range" not in w.scene  # step 60: drop sensor range for 5
    for _ in range(4):
        assert "range" not in w.act("forward")
    assert "range" in w.act("forward")
    assert w.scene.get("c1").get("value") == 5
    w.next_trial()
    assert w.describe_state() == "far" and not w.goal
    w.next_trial()  # trial 3: move goal to mid
    assert w.applied and w.oracle() == 1


def test_objects_and_the_camera_are_sensors_in_a_scripted_world():
    w = walkthrough()
    w.apply(command("remove sensor white"))
    assert w.scene.objects == ("white", "red", "range")  # applies to the next scene
    assert w.act("left").objects == ("red", "range")
    w.apply(command("add sensor white"))
    w.apply(command("remove sensor camera"))
    assert w.act("left").objects == ("range",)
    w.apply(command("add sensor camera"))
    w.apply(command("add sensor c1 constant 3"))
    assert w.act("left").objects == ("white", "red", "range", "c1")
    with pytest.raises(EventError, match="no physics for an IR sensor"):
        w.apply(command("add sensor ir1 ir"))
    with pytest.raises(EventError, match="no platform"):
        w.apply(command("move platform to (1, 2)"))
    with pytest.raises(EventError, match="unknown state 's9'"):
        w.apply(command("move robot to s9"))
    with pytest.raises(EventError, match="places are states"):
        w.apply(command("move start to (1, 2, 3)"))


def test_a_scripted_world_has_no_renders():
    w = walkthrough()
    assert w.render_modes == ()
    with pytest.raises(ValueError, match="no renders"):
        w.render("camera")


@pytest.mark.parametrize(
    "body,line,message",
    [
        ("scene a: red.\ntransition a -> f -> q.\n", 3, "unknown state 'q'"),
        (
            "scene a: red.\ntransition a -> f -> a.\ntransition a -> f -> a.\n",
            4,
            "a second transition",
        ),
        ("scene a: red.\nsensor range: ir.\n", 3, "no physics for an IR sensor"),
        ("scene a: red.\nstate b: goal.\n", 3, "state 'b' has no scene"),
        ("scene a: red.\nstate a: gaol.\n", 3, "did you mean 'goal'"),
        ("scene a: red.\ntransition a -> f -> a.\nat step 2: swap f g.\n", 4, "unknown action 'g'"),
        ("scene a: red.\nstart: state z.\n", 3, "unknown state 'z'"),
        ("scene a: red.\nrobot: start (1, 2, 3).\n", 3, "no 'robot' records"),
        ("scene a: red.\nrule F1: (red, %, 0) -> f -> (red, <).\n", 3, "not a rule"),
        ("scene a: red.\nsensor red: constant 1.\n", 3, "an object of the scenes"),
    ],
)
def test_a_wrong_scripted_world_gets_located_errors(tmp_path, body, line, message):
    path = tmp_path / "w.sbl"
    path.write_text("world t: scripted.\n" + body, encoding="utf-8")
    with pytest.raises(SblError) as e:
        load_world(path)
    first = e.value.format_all().splitlines()[0]
    assert first.startswith(f"{path}:{line}:") and message in first, first


def test_a_scripted_world_reads_back_from_its_canonical_text(tmp_path):
    w = load_world(EXAMPLES / "corridor.sbl")
    text = sbl_lang.dumps(sbl_lang.load(EXAMPLES / "corridor.sbl"))
    again = _world(tmp_path, text)
    assert again.spec == w.spec
