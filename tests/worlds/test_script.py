"""W7: arena scripts in the language, the built-in default, and located errors."""

from __future__ import annotations

from importlib import resources

import pytest

import sbl_lang
from sbl_lang.errors import SblError
from worlds import load_world
from worlds.arena import ArenaWorld
from worlds.scripted import ScriptedWorld
from worlds.spec import PlatformSpec

from .helpers import EXAMPLES


def test_the_default_world_is_the_water_maze_example_shipped_as_package_data():
    shipped = (
        resources.files("worlds").joinpath("data", "water_maze.sbl").read_text(encoding="utf-8")
    )
    assert shipped == (EXAMPLES / "water_maze.sbl").read_text(encoding="utf-8")
    w = load_world(None)
    assert isinstance(w, ArenaWorld) and w.name == "water_maze"
    assert w.spec == load_world(EXAMPLES / "water_maze.sbl").spec


def test_the_water_maze_is_the_papers_box_with_e5s_moving_start():
    spec = load_world(None).spec
    assert spec.size == (48, 48) and spec.floor == "white"
    assert [(w.side, w.colour) for w in spec.walls] == [
        ("north", "red"), ("east", "green"), ("south", "blue"), ("west", "yellow"),
    ]  # fmt: skip
    assert spec.robot.duration == 5 and spec.actions == ("forward", "backward", "left", "right")
    assert spec.platform == PlatformSpec((34, 34), (6, 6))
    assert [(e.clock, e.at) for e in spec.events] == [("trial", 1), ("trial", 4), ("trial", 7)]
    w = load_world(None)
    w.reset(seed=0)
    starts = [w.pose]
    for _ in range(8):
        w.next_trial()
        starts.append(w.pose)
    assert len({tuple(round(v, 6) for v in p) for p in starts}) == 3
    assert starts[0] == starts[2] != starts[3] == starts[5] != starts[6] == starts[8]


def test_the_moved_water_maze_keeps_its_start_and_moves_the_platform_at_trials_4_and_7():
    w = load_world(EXAMPLES / "water_maze_moved.sbl")
    w.reset(seed=0)
    seen = []
    for trial in range(1, 10):
        if trial > 1:
            w.next_trial()
        seen.append((w.pose, w.platform.centre))
    assert len({p for p, _ in seen}) == 1
    centres = [c for _, c in seen]
    assert centres[0] == centres[2] != centres[3] == centres[5] != centres[6] == centres[8]


@pytest.mark.parametrize(
    "name", ["water_maze.sbl", "water_maze_moved.sbl", "walkthrough.sbl", "corridor.sbl"]
)
def test_every_example_world_is_canonical_enough_to_reload(name):
    doc = sbl_lang.load(EXAMPLES / name)
    again = sbl_lang.loads(sbl_lang.dumps(doc))
    assert again == doc
    assert isinstance(load_world(EXAMPLES / name), (ArenaWorld, ScriptedWorld))


def test_a_full_script_sets_every_record(tmp_path):
    text = """world lab: arena, title "Lab".
arena: size (60, 40), floor white, wall_height 10, rate 60, substeps 1.
wall north: colour cyan, reflectance 0.5.
wall pillar: colour magenta, from (20, 10), to (24, 14), reflectance 0.6.
robot: start (5, 5, 45), radius 2, forward 5, backward 3, turn 20, large_turn 45, duration 4,
       noise 0, slip 0, traction 150.
platform: at (50, 30), size (4, 6).
camera: resolution (80, 60), fov 70, height 4, pitch 10, noise 0, mount 1.
vision: spatial_radius 8, colour_radius 15, levels 1, min_blob 0.01.
sensor range: ir, max 12, noise 0, base 100, gain 500.
sensor c1: constant 5.
sensor r1: random 0 10.
actions: forward, left, large_left.
at step 3: flip camera.
"""
    path = tmp_path / "lab.sbl"
    path.write_text(text, encoding="utf-8")
    w = load_world(path)
    s = w.spec
    assert (
        s.title == "Lab"
        and s.size == (60, 40)
        and s.wall_height == 10
        and (s.rate, s.substeps) == (60, 1)
    )
    assert s.walls[0].colour == "cyan" and s.walls[0].reflectance == 0.5
    assert s.walls[4].rect == (20, 10, 24, 14) and s.walls[4].colour == "magenta"
    assert (s.robot.start, s.robot.radius, s.robot.forward, s.robot.turn, s.robot.traction) == (
        (5, 5, 45), 2, 5, 20, 150,
    )  # fmt: skip
    assert (
        s.camera.resolution == (80, 60) and s.camera.pitch_deg == 10 and s.camera.floor_edge is None
    )
    assert s.vision.levels == 1 and s.vision.min_blob == 0.01
    assert [(x.name, x.kind) for x in s.sensors] == [
        ("range", "ir"),
        ("c1", "constant"),
        ("r1", "random"),
    ]
    assert s.sensors[0].max_range == 12 and s.sensors[0].base == 100
    assert w.actions == ("forward", "left", "large_left") and len(s.events) == 1
    scene = w.reset(seed=0)
    assert scene.objects[-3:] == ("range", "c1", "r1")
    w.act("large_left")
    assert w.pose[2] == pytest.approx(90, abs=1e-6)


def _error(tmp_path, text: str) -> str:
    path = tmp_path / "bad.sbl"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SblError) as e:
        load_world(path)
    return e.value.format_all()


HEADER = "world w: arena.\n"


# a position is located at its first number (the language's span of a vector)
@pytest.mark.parametrize(
    "body,line,col,message",
    [
        ("wall north: colour purple.\n", 2, 20, "unknown colour 'purple'"),
        ("wall north: colour rd.\n", 2, 20, "did you mean 'red'?"),
        ("platform: at (46, 10), size (6, 6).\n", 2, 15, "the platform is outside the box"),
        ("at step 3: swap left jump.\n", 2, 22, "unknown action 'jump'"),
        ("at trial 2: remove action hop.\n", 2, 27, "unknown action 'hop'"),
        (
            "robot: strat (10, 10, 0).\n",
            2,
            8,
            "unknown key 'strat' in a 'robot' record; did you mean 'start'?",
        ),
        ("robot: start (1, 10, 0).\n", 2, 15, "the robot cannot start there"),
        ("actions: forward, jump.\n", 2, 19, "unknown action 'jump'"),
        ("camera: fov 0.\n", 2, 9, "'fov' must be more than 0"),
        ("at step 1: flap camera.\n", 2, 12, "unknown event 'flap'; did you mean 'flip'?"),
        ("at step 1: move platform to (47, 47).\n", 2, 30, "the platform would be outside the box"),
        ("at step 1: drop sensor rang for 3.\n", 2, 24, "unknown sensor 'rang'"),
        ("wall east: colour red.\n", 2, 19, "red like wall 'north'"),
        ("wall hole: colour cyan.\n", 2, 1, "needs 'from (X, Y)' and 'to (X, Y)'"),
        ("sensor c1: constant.\n", 2, 12, "'constant' takes 1 numbers"),
        ("scene s1: red.\n", 2, 1, "not a scene"),
        ("robot: start (10, 10, 0).\nrobot: noise 0.\n", 3, 1, "a second 'robot' record"),
    ],
)
def test_a_wrong_script_gets_the_languages_error_format(tmp_path, body, line, col, message):
    out = _error(tmp_path, HEADER + body)
    first = out.splitlines()[0]
    assert first.startswith(f"{tmp_path / 'bad.sbl'}:{line}:{col}: error: "), out
    assert message in first, out
    shown, caret = out.splitlines()[1:3]
    assert shown.strip() == (HEADER + body).splitlines()[line - 1].strip()
    assert caret.index("^") - 4 == col - 1


def test_every_mistake_of_a_script_is_reported_at_once(tmp_path):
    body = "wall north: colour purple.\nplatform: at (60, 60).\nat step 3: swap left jump.\n"
    out = _error(tmp_path, HEADER + body)
    assert [line.split(": error: ")[0].split(":", 1)[1] for line in out.splitlines() if ": error: " in line] == [
        "2:20", "3:15", "4:22",
    ]  # fmt: skip


def test_a_world_file_needs_a_header_and_a_kind(tmp_path):
    assert "needs a header" in _error(tmp_path, "arena: size (48, 48).\n")
    assert "'world NAME: arena.' or 'world NAME: scripted.'" in _error(tmp_path, "world w: maze.\n")


def test_the_language_s_own_errors_come_through_located(tmp_path):
    out = _error(tmp_path, HEADER + "arena: size (48, 48)\n")
    assert out.startswith(f"{tmp_path / 'bad.sbl'}:2:")


HUGE = "1" + "0" * 400  # beyond a float


@pytest.mark.parametrize("command", [["world"], ["run", "--steps", "1"], ["repl", "--world"]])
def test_a_number_beyond_floats_in_a_world_file_is_located(tmp_path, capsys, monkeypatch, command):
    """issue 37 D3: 'robot: noise 1000...' raised OverflowError in sbl world, run and repl."""
    import io

    from engine.cli import main

    path = tmp_path / "w.sbl"
    path.write_text(f"{HEADER}robot: noise {HUGE}.\n", encoding="utf-8")
    monkeypatch.setattr("sys.stdin", io.StringIO(""))
    code = main([*command, str(path)])
    out, err = capsys.readouterr()
    assert code == 2 and "Traceback" not in out + err
    assert err.startswith(f"{path}:2:14: error: the number 1000"), err


def test_the_readers_take_only_numbers_a_float_holds():
    """A world document built in code (not parsed) may hold any int; the readers say so."""
    from sbl_lang.terms import Field, Vector
    from worlds.script import Bad, Source, number, numbers, vector

    src = Source("world w: arena.\n", "w.sbl")
    for read in (lambda f: number(f, src, high=1), lambda f: number(f, src), lambda f: numbers(f, 1, src)):
        with pytest.raises(Bad):
            read(Field("noise", (10**400,)))
    with pytest.raises(Bad):
        vector(Field("start", (Vector((10**400, 1)),)), 2, src, "(X, Y)")
    assert [d.message for d in src.errors] == ["'noise' must be a finite number"] * 3 + [
        "'start' takes (X, Y), finite numbers"
    ]
