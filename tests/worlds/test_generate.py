"""W8: generated scripted worlds for scaling studies."""

from __future__ import annotations

import pytest

import sbl_lang
from worlds.generate import generate, generate_text, main


def objects_of(world) -> set[str]:
    return {p.name for ps in world.spec.scenes.values() for p in ps}


@pytest.mark.parametrize("n,m,kc,kr", [(1, 1, 0, 0), (3, 4, 1, 1), (8, 6, 3, 2), (20, 12, 5, 5)])
def test_a_generated_world_has_n_objects_m_actions_and_k_sensors(n, m, kc, kr):
    w = generate(objects=n, actions=m, constant=kc, random=kr, seed=1)
    assert objects_of(w) == {f"o{j}" for j in range(1, n + 1)}
    assert w.actions == tuple(f"a{k}" for k in range(1, m + 1))
    scene = w.reset(seed=0)
    sensors = [p.name for p in scene.percepts if not p.name.startswith("o")]
    assert sensors == [f"c{k}" for k in range(1, kc + 1)] + [f"r{k}" for k in range(1, kr + 1)]
    for _ in range(50):
        scene = w.act(w.actions[w.step % m])
        for k in range(1, kr + 1):
            assert 0 <= scene.get(f"r{k}").get("value") <= 100
    assert w.oracle() is not None


def test_generation_is_seeded():
    assert generate_text(seed=5) == generate_text(seed=5)
    assert generate_text(seed=5) != generate_text(seed=6)


def test_the_generated_text_is_canonical_language():
    text = generate_text(objects=4, actions=3, constant=2, random=1, noise=0.2, seed=2)
    assert sbl_lang.dumps(sbl_lang.loads(text)) == text


def test_each_action_moves_a_fixed_number_of_places_around_the_ring():
    w = generate(objects=2, actions=4, states=30, seed=0)
    w.reset(seed=0)
    offsets = {"a1": 1, "a2": -1, "a3": 2, "a4": -2}
    for action, off in offsets.items():
        for start in (0, 7, 29):
            w.set_state(f"s{start}")
            w.act(action)
            assert w.describe_state() == f"s{(start + off) % 30}"


def test_noise_sometimes_goes_one_place_further():
    w = generate(objects=2, actions=2, states=20, noise=0.25, seed=0)
    w.reset(seed=4)
    further = 0
    for _ in range(2000):
        w.set_state("s5")
        w.act("a1")
        assert w.describe_state() in ("s6", "s7")
        further += w.describe_state() == "s7"
    assert further / 2000 == pytest.approx(0.25, abs=0.03)


def test_an_object_looks_larger_nearer_its_centre():
    w = generate(objects=1, actions=2, states=40, seed=3)
    sizes = {s: dict(p.attrs)["size"] for s, ps in w.spec.scenes.items() for p in ps}
    biggest = max(sizes, key=sizes.get)
    i = int(biggest[1:])
    ring = [sizes.get(f"s{(i + d) % 40}") for d in range(6)]
    seen = [v for v in ring if v is not None]
    assert seen == sorted(seen, reverse=True) and len(seen) >= 2


def test_bad_sizes_are_refused():
    with pytest.raises(ValueError):
        generate_text(objects=0)
    with pytest.raises(ValueError):
        generate_text(actions=10, states=6)
    with pytest.raises(ValueError):
        generate_text(noise=1.0)


def test_the_command_line_prints_a_world(capsys):
    assert main(["--objects", "2", "--actions", "2", "--states", "6"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("world generated_0: scripted") and out == generate_text(2, 2, 1, 1, 6)
    assert main(["--objects", "0"]) == 2
    assert "error:" in capsys.readouterr().err
