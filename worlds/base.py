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
    read (SPEC §3.1; engine/agent/body.py): ``image``, the (width, height) that
    locations refer to, and ``measured``, whether percepts are noisy
    measurements. An action the world does not offer now raises ValueError; a bad
    event raises :class:`worlds.events.EventError` (a ValueError). A seed is None or a
    whole number of 0 or more; any other raises ValueError (:func:`check_seed`).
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
