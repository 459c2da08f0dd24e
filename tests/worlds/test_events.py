"""W4-W6: the event vocabulary, and faults applied to an arena now or on schedule."""

from __future__ import annotations

from dataclasses import replace

import pytest

import sbl_lang
from worlds import events as E
from worlds.arena import ArenaWorld
from worlds.events import EventError, command
from worlds.spec import CameraSpec, PlatformSpec

from .helpers import angle_diff, quiet_spec, world


@pytest.mark.parametrize(
    "text,fault",
    [
        ("flip camera", E.FlipCamera()),
        ("swap left right", E.SwapActions("left", "right")),
        ("add action large_left", E.AddAction("large_left")),
        ("remove action backward", E.RemoveAction("backward")),
        ("add sensor c2 constant 5", E.AddSensor("c2", "constant", (5,))),
        ("add sensor r2 random 0 100", E.AddSensor("r2", "random", (0, 100))),
        (
            "add sensor ir2 ir max 8 noise 0",
            E.AddSensor("ir2", "ir", (), (("max", 8), ("noise", 0))),
        ),
        ("add sensor range", E.AddSensor("range")),
        ("remove sensor range", E.RemoveSensor("range")),
        ("drop sensor range for 20", E.DropSensor("range", 20)),
        ("move platform to (12, 36)", E.MovePlatform((12.0, 36.0))),
        ("move start to (12, 12, 90)", E.MoveStart((12.0, 12.0, 90.0))),
        ("move robot to (30, 20, 45)", E.MoveRobot((30.0, 20.0, 45.0))),
        ("move start to s4a", E.MoveStart("s4a")),
        ("move goal to s4c s5c", E.MoveGoal(("s4c", "s5c"))),
    ],
)
def test_every_phrase_of_the_vocabulary_reads_as_its_fault(text, fault):
    assert E.parse(command(text)) == fault
    ev = sbl_lang.loads(f"at trial 4: {text}.").statements[0]
    assert E.parse(ev) == fault and E.text_of(ev) == text


@pytest.mark.parametrize(
    "text,message",
    [
        ("flp camera", "unknown event 'flp'; did you mean 'flip'?"),
        ("flip platform", "expected 'camera' after 'flip', not 'platform'"),
        ("swap left", "expected a second action name"),
        ("swap left left", "swaps an action with itself"),
        ("add sensr c1 constant 5", "did you mean 'sensor'?"),
        ("add sensor c1 constnt 5", "did you mean 'constant'?"),
        ("add sensor r1 random 9 1", "the lowest value 9 is above the highest 1"),
        ("drop sensor range for 0", "at least 1"),
        ("drop sensor range 20", "expected 'for'"),
        ("move platform to (1, 2, 3)", "the platform's centre (X, Y)"),
        ("move platform (1, 2)", "expected 'to'"),
        ("flip camera now", "unexpected 'now'"),
    ],
)
def test_a_phrase_outside_the_vocabulary_says_what_was_expected(text, message):
    with pytest.raises(
        EventError, match=message.replace("(", r"\(").replace(")", r"\)").replace("?", r"\?")
    ):
        E.parse(command(text))


def test_swap_exchanges_what_two_actions_do_and_swapping_again_restores_them():
    w = world()
    w.set_pose((24, 24, 90))
    w.apply(command("swap left right"))
    w.act("left")
    assert angle_diff(w.pose[2], 90) == pytest.approx(-30, abs=1e-6)
    w.apply(command("swap left right"))
    w.act("left")
    assert angle_diff(w.pose[2], 90) == pytest.approx(0, abs=1e-6)
    w.apply(command("swap forward backward"))
    w.act("forward")
    assert w.pose[1] == pytest.approx(20.0, abs=1e-6)


def test_actions_are_added_and_removed_at_runtime():
    w = world()
    assert w.actions == ("forward", "backward", "left", "right")
    with pytest.raises(ValueError, match="'large_left' is not available now"):
        w.act("large_left")
    w.apply(command("add action large_left"))
    w.set_pose((24, 24, 0))
    w.act("large_left")
    assert w.pose[2] == pytest.approx(60, abs=1e-6)
    w.apply(command("remove action backward"))
    assert w.actions == ("forward", "left", "right", "large_left")
    with pytest.raises(ValueError, match="not available"):
        w.act("backward")
    with pytest.raises(EventError, match="already available"):
        w.apply(command("add action forward"))
    with pytest.raises(EventError, match="not available, so it cannot be removed"):
        w.apply(command("remove action backward"))
    with pytest.raises(EventError, match="unknown action 'jump'"):
        w.apply(command("add action jump"))
    with pytest.raises(ValueError, match="unknown action 'jmup'"):
        w.act("jmup")


def test_sensors_are_removed_brought_back_and_dropped_for_n_scenes():
    w = world(replace(quiet_spec(), camera=CameraSpec(noise=0.0, enabled=False)))
    w.apply(command("remove sensor range"))
    assert "range" not in w.act("left")
    w.apply(command("add sensor range"))
    assert "range" in w.act("left")
    w.apply(command("drop sensor range for 3"))
    seen = ["range" in w.act("left") for _ in range(5)]
    assert seen == [False, False, False, True, True]
    with pytest.raises(EventError, match="no sensor 'rnge'.*did you mean 'range'"):
        w.apply(command("remove sensor rnge"))


def test_the_camera_is_a_sensor_that_can_be_removed_and_dropped():
    w = world()
    assert "red" in w.act("left") or "white" in w.scene
    w.apply(command("remove sensor camera"))
    assert w.act("left").objects == ("range",)
    w.apply(command("add sensor camera"))
    assert len(w.act("left").objects) > 1
    w.apply(command("drop sensor camera for 1"))
    assert w.act("left").objects == ("range",)
    assert len(w.act("left").objects) > 1


def test_the_platform_start_and_robot_move():
    spec = replace(quiet_spec(), platform=PlatformSpec((34, 34), (6, 6)))
    w = world(spec)
    w.set_pose((34, 34, 0))
    assert w.goal
    w.apply(command("move platform to (12, 36)"))
    assert not w.goal and w.platform.centre == (12, 36) and w.platform.size == (6, 6)
    w.apply(command("move robot to (12, 30, 90)"))
    assert (
        w.pose[:2] == pytest.approx((12, 30)) and not w.goal
    )  # its disc ends at y=32.5, the platform at 33
    w.apply(command("move robot to (12, 31, 90)"))
    assert w.goal  # now it covers the platform's edge
    w.apply(command("move start to (40, 8, 180)"))
    w.next_trial()
    assert w.pose == pytest.approx((40, 8, 180))
    with pytest.raises(EventError, match="outside the box"):
        w.apply(command("move platform to (46, 10)"))
    with pytest.raises(EventError, match="not inside the box"):
        w.apply(command("move start to (1, 10, 0)"))
    with pytest.raises(EventError, match="scripted worlds"):
        w.apply(command("move goal to s1"))
    with pytest.raises(EventError, match="takes a pose"):
        w.apply(command("move robot to s1"))


def test_scheduled_events_happen_at_their_step_and_trial_and_are_reported():
    at = [
        sbl_lang.loads("at step 2: flip camera.").statements[0],
        sbl_lang.loads("at step 0: add action large_right.").statements[0],
        sbl_lang.loads("at trial 1: move start to (20, 20, 0).").statements[0],
        sbl_lang.loads("at trial 2: move start to (30, 30, 270).").statements[0],
    ]
    w = ArenaWorld(replace(quiet_spec(), events=tuple(at)))
    w.reset(seed=1)
    assert w.applied == (at[2], at[1])  # trial 1's events, then step 0's
    assert w.pose == pytest.approx((20, 20, 0)) and "large_right" in w.actions
    w.act("left")
    assert w.applied == () and not w.flipped
    w.act("left")
    assert w.applied == (at[0],) and w.flipped and w.step == 2
    w.next_trial()
    assert w.applied == (at[3],) and w.trial == 2 and w.pose == pytest.approx((30, 30, 270))
    w.reset(seed=1)  # a reset undoes every fault
    assert not w.flipped and w.step == 0 and w.trial == 1


def test_a_scheduled_event_that_cannot_happen_says_which_it_is():
    ev = sbl_lang.loads("at step 1: remove action backward.\n", "s.sbl").statements[0]
    w = ArenaWorld(replace(quiet_spec(), actions=("forward", "left"), events=(ev,)))
    w.reset(seed=0)
    with pytest.raises(
        EventError, match=r"s.sbl:1:1: 'at step 1: remove action backward' cannot happen"
    ):
        w.act("left")


def test_command_reads_an_event_in_the_language():
    ev = command("move platform to (12, 36).", clock="trial", at=4)
    assert (ev.clock, ev.at) == ("trial", 4)
    with pytest.raises(sbl_lang.SblError):
        command("move platform to (12, 36")


def test_an_event_built_in_code_with_a_number_beyond_floats_is_an_event_error():
    """issue 37 D3: parsed numbers fit a float; an event built in code may not, and says so."""
    from sbl_lang.terms import Event, Vector, Word

    def words(*ws):
        return tuple(Word(w) if isinstance(w, str) else w for w in ws)

    for ws in (
        words("move", "platform", "to", Vector((10**400, 1))),
        words("move", "robot", "to", Vector((1, 2, 10**400))),
        words("add", "sensor", "c", "constant", 10**400),
    ):
        with pytest.raises(EventError, match="finite|expected"):
            E.parse(Event("step", 1, ws))
