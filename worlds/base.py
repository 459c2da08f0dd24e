"""The interface every world offers, as a :class:`typing.Protocol`.

Worlds follow Gymnasium's habits — a seeded ``reset``, declared
``render_modes`` — so that a Gymnasium bridge is a thin wrapper, but they
speak the language: a world takes action names and returns scenes
(:class:`sbl_lang.Scene`, unnamed). A world knows nothing of the learner.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from sbl_lang.terms import Event, Scene


@runtime_checkable
class World(Protocol):
    """A source of scenes driven by actions.

    ``reset`` starts step 0 of trial 1 and applies the 'at trial 1' and
    'at step 0' events; ``act`` takes one action (step + 1) and applies the
    events due at the new step; ``next_trial`` starts the next trial (trial + 1,
    its events, the robot back at the start). ``applied`` holds the events the
    last of these three applied. ``goal`` is the goal signal, never a percept.
    ``oracle`` is the fewest nominal actions to the goal (None: unreachable or
    no goal). ``sensor_metadata`` (optional) is declared sensor metadata, the only thing
    beyond actions, scenes, the goal signal and the clock that an SBL agent may
    read (SPEC §3.1; engine/agent/body.py), used only to scale tolerances and
    distances: ``image``, the (width, height) that locations refer to (x spans the
    width, y the height, a size the area); ``ranges``, the (low, high) of percept
    attributes, per attribute (``"x"``) or per object (``"range.value"``), which
    override the image's; and ``measured``, whether percepts are noisy
    measurements. An attribute no range declares is scaled by what the agent has
    seen. An action the world does not offer now raises ValueError; a bad
    event raises :class:`worlds.events.EventError` (a ValueError). A seed is None or a
    whole number of 0 or more; any other raises ValueError (:func:`check_seed`).

    Before ``reset`` only ``name``, ``render_modes``, ``actions`` and
    ``sensor_metadata`` answer; ``act``, ``next_trial`` and ``render`` raise
    RuntimeError. A trial ends when the harness says so (a goal reached, a budget
    spent): a world never ends one by itself. A world bridged from Gymnasium
    (worlds/gym) holds still after its episode terminated on the goal (the goal
    signal stays on, actions do nothing) until ``next_trial``.

    Optional members (:data:`OPTIONAL`) are read only by whom that table names, never
    by the default SBL agent; none changes what the agent does by being present.
    """

    name: str
    render_modes: tuple[str, ...]

    @property
    def actions(self) -> tuple[str, ...]: ...

    def reset(self, seed: int | None = None) -> Scene: ...

    def act(self, action: str) -> Scene: ...

    def next_trial(self) -> Scene: ...

    @property
    def goal(self) -> bool: ...

    @property
    def step(self) -> int: ...

    @property
    def trial(self) -> int: ...

    @property
    def applied(self) -> tuple[Event, ...]: ...

    def apply(self, event: Event) -> None: ...

    @property
    def sensor_metadata(self) -> dict[str, object]: ...

    def oracle(self) -> int | None: ...

    def render(self, mode: str) -> np.ndarray: ...

    def describe_state(self) -> str: ...


#: the optional members a world may offer, and who reads them (never the default SBL agent)
OPTIONAL: dict[str, str] = {
    "sensor_metadata": "the agent's body: image, ranges, measured (scales only, SPEC §3.1)",
    "goal_states": "the harness's witness (scripted worlds): where the goal is, for the records",
    "platform": "the harness's witness (the arena): where the platform is, for the records",
    "true_state": "the baselines' labelled privileged variant (engine/baselines, state='true')",
    "state": "the baselines' privileged variant in a scripted world; sbl world --pose",
    "motions": "the given-odometry extension only (engine/given, opt-in, reported apart)",
    "lens": "the given-odometry extension only (engine/given, opt-in, reported apart)",
    "close": "the harness, when it is done with a world bridged from Gymnasium",
}


def check_seed(seed: object) -> None:
    """A seed of ``reset`` is None or a whole number of 0 or more (numpy's generator takes no
    other); anything else is a ValueError that names it."""
    if seed is None:
        return
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"a seed is a whole number of 0 or more, not {seed!r}")


class Clocked:
    """The World accessors every world keeps the same way: its actions now, its step, its
    trial and the events last applied (from ``_actions``, ``_step``, ``_trial``, ``_applied``)."""

    _actions: list[str]
    _step: int
    _trial: int
    _applied: tuple[Event, ...]

    @property
    def actions(self) -> tuple[str, ...]:
        return tuple(self._actions)

    @property
    def step(self) -> int:
        return self._step

    @property
    def trial(self) -> int:
        return self._trial

    @property
    def applied(self) -> tuple[Event, ...]:
        return self._applied
