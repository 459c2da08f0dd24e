"""Every world keeps the World protocol, and is deterministic (a check_env and a roll-out each)."""

from __future__ import annotations

import numpy as np
import pytest

import sbl_lang
from sbl_lang.terms import Event, Scene
from worlds import World, load_world
from worlds.generate import generate

from .helpers import EXAMPLES

WORLDS = {
    "water_maze": lambda: load_world(None),
    "water_maze_moved": lambda: load_world(EXAMPLES / "water_maze_moved.sbl"),
    "walkthrough": lambda: load_world(EXAMPLES / "walkthrough.sbl"),
    "corridor": lambda: load_world(EXAMPLES / "corridor.sbl"),
    "generated": lambda: generate(objects=4, actions=5, constant=1, random=2, noise=0.2, seed=7),
}
NOISY = ("water_maze", "water_maze_moved", "corridor", "generated")


@pytest.mark.parametrize("name", list(WORLDS))
def test_check_world(name):
    w = WORLDS[name]()
    assert isinstance(w, World)
    assert isinstance(w.name, str) and isinstance(w.render_modes, tuple)
    assert w.metadata["render_modes"] == list(w.render_modes)  # as Gymnasium declares them
    with pytest.raises(RuntimeError):
        w.act(w.actions[0])
    scene = w.reset(seed=0)
    assert isinstance(scene, Scene) and scene.name is None
    assert (w.step, w.trial) == (0, 1)
    assert isinstance(w.applied, tuple) and all(isinstance(e, Event) for e in w.applied)
    for k, a in enumerate(w.actions, 1):
        s = w.act(a)
        assert isinstance(s, Scene) and w.step == k
        assert sbl_lang.loads(sbl_lang.dumps(s.renamed("x"))).scenes["x"] == s.renamed("x")
    with pytest.raises(ValueError, match="unknown action"):
        w.act("no_such_action")
    assert isinstance(w.goal, bool)
    o = w.oracle()
    assert o is None or (isinstance(o, int) and o >= 0)
    state = w.describe_state()
    assert isinstance(state, str) and state and "\n" not in state
    for mode in w.render_modes:
        img = w.render(mode)
        assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    with pytest.raises(ValueError):
        w.render("no_such_mode")
    step = w.step
    w.next_trial()
    assert w.trial == 2 and w.step == step


def rollout(w, seed: int, n: int) -> tuple[str, list[bytes]]:
    """The scenes (as text) and the camera pictures of n seeded random actions."""
    lines = [sbl_lang.dumps(w.reset(seed=seed).renamed("t0"))]
    pictures = []
    pick = np.random.default_rng(seed + 1000)
    for i in range(1, n + 1):
        lines.append(
            sbl_lang.dumps(w.act(w.actions[pick.integers(len(w.actions))]).renamed(f"t{i}"))
        )
        if i % 5 == 0 and w.trial < 3:
            lines.append(sbl_lang.dumps(w.next_trial().renamed(f"n{i}")))
        if "camera" in w.render_modes:
            pictures.append(w.render("camera").tobytes())
    return "\n".join(lines), pictures


@pytest.mark.parametrize("name", list(WORLDS))
def test_the_same_seed_and_actions_give_identical_scenes_bit_for_bit(name):
    n = 25 if name.startswith("water") else 300
    a = rollout(WORLDS[name](), 3, n)
    b = rollout(WORLDS[name](), 3, n)
    assert a == b
    w = WORLDS[name]()
    rollout(w, 9, 10)
    assert rollout(w, 3, n) == a  # a reset with a seed forgets everything before it
    if name in NOISY:
        assert rollout(WORLDS[name](), 4, n)[0] != a[0]


def test_a_reset_without_a_seed_continues_the_generator():
    w = load_world(None)
    w.reset(seed=1)
    first = w.render("camera").copy()
    w.reset()
    again = w.render("camera").copy()
    fresh = load_world(None)
    fresh.reset(seed=1)
    assert np.array_equal(fresh.render("camera"), first)
    assert not np.array_equal(again, first)  # new pixel noise: the generator went on


def test_a_reset_forgets_the_physics_of_earlier_runs_too():
    """A pymunk space remembers earlier contacts; a reset starts a fresh one.

    Pressed into the south wall before the reset, or not: the same seed and the
    same actions after it give the same poses.
    """
    from worlds.arena import ArenaWorld

    from .helpers import quiet_spec

    fresh = ArenaWorld(quiet_spec())
    fresh.reset(seed=3)
    fresh.set_pose((20.0, 2.5, 200.0))
    fresh.act("forward")
    used = ArenaWorld(quiet_spec())
    used.reset(seed=1)
    used.set_pose((24.0, 2.5, 200.0))
    used.act("forward")
    used.reset(seed=3)
    used.set_pose((20.0, 2.5, 200.0))
    used.act("forward")
    assert used.pose == fresh.pose


@pytest.mark.parametrize("name", list(WORLDS))
@pytest.mark.parametrize("seed", [-1, 1.5, True, "3"])
def test_a_seed_is_a_whole_number_of_0_or_more(name, seed):
    """issue 37 D6: a negative seed ended in numpy's traceback; the world names the value."""
    w = WORLDS[name]()
    with pytest.raises(ValueError, match=f"not {seed!r}"):
        w.reset(seed=seed)
    assert isinstance(w.reset(seed=np.int64(5)), Scene)
