"""Scalar sensors: the IR range finder, constant sensors and random sensors (W3, W4).

Each gives the percept ``NAME(value=V)``. Readings are whole numbers for the
IR sensor and for constant and random sensors with whole-number settings;
otherwise they are rounded to three decimals, so scenes stay short and
repeatable. Every random draw comes from the generator the world passes in (as uniform
draws in [0, 1)).
"""

from __future__ import annotations

import numpy as np

from sbl_lang.terms import Number, Percept

from .spec import SensorSpec

KINDS = ("ir", "constant", "random")


def ir_value(distance: float | None, reflectance: float, spec: SensorSpec, noise: float) -> int:
    """An IR reading for a wall ``distance`` inches away (None: nothing within range).

    Like the paper's sensor: a constant ``base`` beyond ``max_range``, growing
    as the wall gets closer, more for walls that reflect more. ``noise`` is a
    standard normal draw, scaled by the sensor's noise.
    """
    value = spec.base
    if distance is not None and distance < spec.max_range:
        d = max(distance, 0.0)
        value += spec.gain * reflectance * (1.0 / (d + 1.0) - 1.0 / (spec.max_range + 1.0))
    return round(value + spec.noise * noise)


def _whole(v: float) -> bool:
    return float(v).is_integer()


def scalar_value(spec: SensorSpec, u: float = 0.0) -> Number:
    """The reading of a constant or random sensor; ``u`` is a uniform draw in [0, 1)."""
    if spec.kind == "constant":
        return int(spec.value) if _whole(spec.value) else round(float(spec.value), 3)
    if spec.kind == "random":
        if _whole(spec.low) and _whole(spec.high):
            lo, hi = int(spec.low), int(spec.high)
            return min(hi, lo + int(u * (hi - lo + 1)))
        return round(spec.low + u * (spec.high - spec.low), 3)
    raise ValueError(f"'{spec.kind}' is not a scalar sensor kind")


class Uniforms:
    """Uniform draws in [0, 1) from a generator, a block at a time (one numpy call per block).

    Scripted worlds draw a few numbers a step; fetching them one by one from
    numpy costs more than the rest of the step.
    """

    BLOCK = 4096

    def __init__(self, rng: np.random.Generator):
        self.rng = rng
        self.block: list[float] = []
        self.i = 0

    def __call__(self) -> float:
        if self.i >= len(self.block):
            self.block = self.rng.random(self.BLOCK).tolist()
            self.i = 0
        u = self.block[self.i]
        self.i += 1
        return u


def percept(name: str, value: Number) -> Percept:
    return Percept(name, (("value", value),))
