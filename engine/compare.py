"""Comparisons with tolerances: operators on values, scene changes and scene differences.

Everything the engine learns comes from comparing numbers, so one module owns
what "equal", "smaller" and "changed" mean: ``=`` is equal within the
attribute's tolerance, ``<`` is smaller beyond it (SPEC §1). Scenes are
compared as ``{object: {attribute: value}}`` dictionaries, built once per scene.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass

from sbl_lang.terms import ATTRIBUTE_ORDER, Atom, Number, Scene

#: a scene as the engine matches it: ``{object: {attribute: value}}``
SceneDict = dict[str, dict[str, Number]]

#: the attributes whose values an operator may read when none is written
LOCATION_ATTRIBUTES = ("x", "y")
DEFAULT_TOLERANCES: dict[str, float] = {"size": 0, "x": 0, "y": 0, "value": 0}


class Tolerances:
    """Per-attribute noise tolerances; an attribute not listed gets the default."""

    __slots__ = ("default", "values")

    def __init__(self, values: Mapping[str, float] | None = None, default: float = 0) -> None:
        self.values: dict[str, float] = dict(DEFAULT_TOLERANCES if values is None else values)
        self.default = default
        for k, v in list(self.values.items()) + [("default", default)]:
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not _finite(v) or v < 0:
                raise ValueError(
                    f"the tolerance of {k} must be a finite number of at least 0, not {_clip(v)}"
                )

    def __getitem__(self, attr: str) -> float:
        return self.values.get(attr, self.default)

    def as_dict(self) -> dict[str, float]:
        return dict(self.values)

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, Tolerances)
            and self.values == other.values
            and self.default == other.default
        )


def _finite(v: float) -> bool:
    try:
        return math.isfinite(v)
    except OverflowError:  # an int beyond a float
        return False


def _clip(v: object) -> str:
    text = repr(v)
    return text if len(text) <= 24 else text[:21] + "..."


def attr_key(name: str) -> tuple[int, str]:
    """Canonical attribute order: size, x, y, value, then the rest alphabetically."""
    try:
        return (ATTRIBUTE_ORDER.index(name), "")
    except ValueError:
        return (len(ATTRIBUTE_ORDER), name)


def scene_dict(scene: Scene) -> SceneDict:
    return {p.name: dict(p.attrs) for p in scene.percepts}


def magnitude_attribute(attrs: Mapping[str, Number]) -> str | None:
    """What a magnitude operator without an attribute reads: size, else value."""
    if "size" in attrs:
        return "size"
    if "value" in attrs:
        return "value"
    return None


def change_op(before: Number, after: Number, tol: float) -> str:
    """``'>'``, ``'<'`` or ``'='``: how a value changed, beyond the tolerance or not."""
    if after > before + tol:
        return ">"
    if after < before - tol:
        return "<"
    return "="


def feature_name(obj: str, attr: str) -> str:
    return f"{obj}.{attr}"


def prediction_atom(obj: str, attr: str, op: str, explicit_value: bool = False) -> Atom:
    """The prediction atom saying that ``obj.attr`` changed by ``op`` (``>``, ``<``, ``=``)."""
    if attr in LOCATION_ATTRIBUTES:
        return Atom(obj, attr + op)
    if attr == "size" or (attr == "value" and not explicit_value):
        return Atom(obj, op)
    return Atom(obj, op, None, attr)


def condition_atom(obj: str, attr: str, op: str, value: Number, explicit_value: bool = False) -> Atom:
    """The condition atom ``(obj, op, value)`` about ``obj.attr`` in one scene."""
    if attr in LOCATION_ATTRIBUTES:
        return Atom(obj, attr + op, value)
    if attr == "size" or (attr == "value" and not explicit_value):
        return Atom(obj, op, value)
    return Atom(obj, op, value, attr)


def needs_explicit(obj: str, attr: str, *scenes: SceneDict) -> bool:
    """Does an atom about ``obj.attr`` have to name the attribute to be read right?

    Magnitude operators read ``size`` when the object has one, else ``value``;
    a value of an object that also has a size must be written ``obj.value``.
    """
    if attr != "value":
        return attr not in ("size", "x", "y")
    return any("size" in s.get(obj, ()) for s in scenes)


@dataclass(frozen=True)
class Change:
    """One change of one feature between two scenes.

    ``op`` is ``'>'`` or ``'<'`` for a value, ``'~'`` for an object that
    disappeared and ``'%'`` for one that appeared.
    """

    obj: str
    attr: str
    op: str

    @property
    def feature(self) -> str:
        return feature_name(self.obj, self.attr)


def ordered_objects(first: Mapping[str, object], second: Mapping[str, object]) -> list[str]:
    """Objects of ``first`` in its order, then those only in ``second`` (the engine's order)."""
    out = list(first)
    out.extend(o for o in second if o not in first)
    return out


def changes(before: SceneDict, after: SceneDict, tol: Tolerances) -> Iterator[Change]:
    """Every change beyond tolerance from ``before`` to ``after``, in the engine's order.

    Objects in the before scene's order (then new ones), attributes in canonical
    order; an attribute missing on either side is not compared.
    """
    for obj, attr, op in change_list(before, after, tol):
        yield Change(obj, attr, op)


#: attribute names in canonical order, by the names in the order a scene gives them
_CANONICAL: dict[tuple[str, ...], tuple[str, ...]] = {}


def canonical_attributes(attrs: Mapping[str, object]) -> tuple[str, ...]:
    """The keys of ``attrs`` sorted by :func:`attr_key` (remembered per key order)."""
    key = tuple(attrs)
    out = _CANONICAL.get(key)
    if out is None:
        if len(_CANONICAL) > 4096:
            _CANONICAL.clear()
        out = _CANONICAL[key] = tuple(sorted(key, key=attr_key))
    return out


def change_list(
    before: SceneDict, after: SceneDict, tol: Tolerances, differing: list[str] | None = None
) -> list[tuple[str, str, str]]:
    """:func:`changes` as ``(obj, attr, op)`` tuples, in the same order (one pass, no objects).

    With ``differing``, the objects of ``after`` whose attributes are not those
    they had in ``before`` (or that are new) are appended to it.
    """
    out: list[tuple[str, str, str]] = []
    append = out.append
    get = after.get
    tv, td = tol.values, tol.default
    order = _CANONICAL
    for obj, b in before.items():
        a = get(obj)
        if a is None:
            if b is None:
                append((obj, "exists", "%"))
            else:
                append((obj, "exists", "~"))
            continue
        if a == b:
            continue
        if differing is not None:
            differing.append(obj)
        if b is None:
            append((obj, "exists", "%"))
            continue
        key = tuple(b)
        attrs = order.get(key)
        if attrs is None:
            attrs = canonical_attributes(b)
        for attr in attrs:
            if attr not in a:
                continue
            t = tv.get(attr, td)
            xb, xa = b[attr], a[attr]
            if xa > xb + t:
                append((obj, attr, ">"))
            elif xa < xb - t:
                append((obj, attr, "<"))
    if not after.keys() <= before.keys():
        for obj in after:
            if obj not in before:
                append((obj, "exists", "%"))
                if differing is not None:
                    differing.append(obj)
    return out


def features_of(scene: SceneDict) -> Iterator[str]:
    """Every feature a scene shows: ``obj.exists`` and ``obj.attr`` for each attribute."""
    for obj, attrs in scene.items():
        yield f"{obj}.exists"
        for attr in attrs:
            yield f"{obj}.{attr}"
