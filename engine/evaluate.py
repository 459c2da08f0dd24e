"""Evaluation of clauses: a condition on one scene, a prediction on a transition.

Clauses are compiled once into closures over scene dictionaries, because the
learner evaluates every rule of the chosen action on every cycle. The meaning
(SPEC §1, docs/engine.md): ``(red, <, 2500)`` is true when red is present and
its size is below 2500 beyond tolerance; a prediction ``(white, <)`` is true
when white is present before and after and its size decreased beyond
tolerance, so a disappearance is *not* a decrease; ``(white, ~)`` is true when
white is absent after; ``!`` is logical negation on the same scene or transition.
"""

from __future__ import annotations

from typing import Callable

from sbl_lang.terms import And, Atom, Clause, Not

from .compare import SceneDict, Tolerances

Condition = Callable[[SceneDict], bool]
Prediction = Callable[[SceneDict, SceneDict], bool]


def _value_test(base: str, value: float, tol: float) -> Callable[[float], bool]:
    """``x OP value`` with the tolerance folded into a threshold."""
    if base == "<":
        lim = value - tol
        return lambda x: x < lim
    if base == "<=":
        lim = value + tol
        return lambda x: x <= lim
    if base == "=":
        lo, hi = value - tol, value + tol
        return lambda x: lo <= x <= hi
    if base == ">=":
        lim = value - tol
        return lambda x: x >= lim
    if base == ">":
        lim = value + tol
        return lambda x: x > lim
    raise ValueError(f"not a comparison operator: {base!r}")


def _change_test(base: str, tol: float) -> Callable[[float, float], bool]:
    """``after OP before`` with the tolerance: ``<`` is a decrease beyond it."""
    if base == "<":
        return lambda b, a: a < b - tol
    if base == "<=":
        return lambda b, a: a <= b + tol
    if base == "=":
        return lambda b, a: -tol <= a - b <= tol
    if base == ">=":
        return lambda b, a: a >= b - tol
    if base == ">":
        return lambda b, a: a > b + tol
    raise ValueError(f"not a comparison operator: {base!r}")


def _read_attr(atom: Atom) -> str | None:
    """The attribute an atom reads; ``None``: size if the object has one, else value."""
    if atom.attr is not None:
        return atom.attr
    return atom.axis


def compile_condition(clause: Clause, tol: Tolerances, atoms: dict | None = None) -> Condition:
    """A function telling whether a condition clause holds in a scene.

    With ``atoms`` (a registry kept by the model), equal atoms share one
    function that remembers its answer for the last scene it saw, so an atom
    common to many rules is evaluated once per scene.
    """
    if isinstance(clause, Atom):
        if atoms is None:
            return _condition_atom(clause, tol)
        fn = atoms.get(clause)
        if fn is None:
            fn = atoms[clause] = _remember_last(_condition_atom(clause, tol))
        return fn
    if isinstance(clause, Not):
        inner = compile_condition(clause.arg, tol, atoms)
        return lambda s: not inner(s)
    fs = tuple(compile_condition(a, tol, atoms) for a in clause.args)
    return _combine(isinstance(clause, And), fs)


def _remember_last(fn: Condition) -> Condition:
    """``fn`` with a one-scene memory. The scene is held, so its id cannot be reused."""
    last: list = [None, False]

    def remembered(s: SceneDict) -> bool:
        if last[0] is s:
            return last[1]
        v = fn(s)
        last[0] = s
        last[1] = v
        return v

    return remembered


def _condition_atom(atom: Atom, tol: Tolerances) -> Condition:
    obj = atom.obj
    if atom.op == "%":
        return lambda s: obj in s
    if atom.op == "~":
        return lambda s: obj not in s
    if atom.value is None:
        raise ValueError(f"a condition atom needs a value: {atom}")
    attr = _read_attr(atom)
    if attr is not None:
        test = _value_test(atom.base_op, atom.value, tol[attr])

        def read(s: SceneDict) -> bool:
            p = s.get(obj)
            if p is None:
                return False
            x = p.get(attr)
            return x is not None and test(x)

        return read
    by_size = _value_test(atom.base_op, atom.value, tol["size"])
    by_value = _value_test(atom.base_op, atom.value, tol["value"])

    def read_magnitude(s: SceneDict) -> bool:
        p = s.get(obj)
        if p is None:
            return False
        x = p.get("size")
        if x is not None:
            return by_size(x)
        x = p.get("value")
        return x is not None and by_value(x)

    return read_magnitude


def compile_prediction(clause: Clause, tol: Tolerances, atoms: dict | None = None) -> Prediction:
    """A function telling whether a prediction clause held over a transition.

    ``atoms`` as for :func:`compile_condition`: equal atoms share one function
    remembering its answer for the last transition.
    """
    if isinstance(clause, Atom):
        if atoms is None:
            return _prediction_atom(clause, tol)
        fn = atoms.get(clause)
        if fn is None:
            fn = atoms[clause] = _remember_last_transition(_prediction_atom(clause, tol))
        return fn
    if isinstance(clause, Not):
        inner = compile_prediction(clause.arg, tol, atoms)
        return lambda b, a: not inner(b, a)
    fs = tuple(compile_prediction(x, tol, atoms) for x in clause.args)
    if isinstance(clause, And):
        if len(fs) == 2:
            f, g = fs
            return lambda b, a: f(b, a) and g(b, a)
        return lambda b, a: all(f(b, a) for f in fs)
    if len(fs) == 2:
        f, g = fs
        return lambda b, a: f(b, a) or g(b, a)
    return lambda b, a: any(f(b, a) for f in fs)


def _remember_last_transition(fn: Prediction) -> Prediction:
    last: list = [None, None, False]

    def remembered(b: SceneDict, a: SceneDict) -> bool:
        if last[0] is b and last[1] is a:
            return last[2]
        v = fn(b, a)
        last[0], last[1], last[2] = b, a, v
        return v

    return remembered


def _prediction_atom(atom: Atom, tol: Tolerances) -> Prediction:
    obj = atom.obj
    if atom.op == "%":
        return lambda b, a: obj in a
    if atom.op == "~":
        return lambda b, a: obj not in a
    attr = _read_attr(atom)
    if attr is not None:
        test = _change_test(atom.base_op, tol[attr])

        def change(b: SceneDict, a: SceneDict) -> bool:
            pb = b.get(obj)
            pa = a.get(obj)
            if pb is None or pa is None:
                return False
            xb = pb.get(attr)
            xa = pa.get(attr)
            return xb is not None and xa is not None and test(xb, xa)

        return change
    by_size = _change_test(atom.base_op, tol["size"])
    by_value = _change_test(atom.base_op, tol["value"])

    def change_magnitude(b: SceneDict, a: SceneDict) -> bool:
        pb = b.get(obj)
        pa = a.get(obj)
        if pb is None or pa is None:
            return False
        if "size" in pb and "size" in pa:
            return by_size(pb["size"], pa["size"])
        if "value" in pb and "value" in pa:
            return by_value(pb["value"], pa["value"])
        return False

    return change_magnitude


def _combine(conjunction: bool, fs: tuple[Condition, ...]) -> Condition:
    if conjunction:
        if len(fs) == 2:
            f, g = fs
            return lambda s: f(s) and g(s)
        if len(fs) == 3:
            f, g, h = fs
            return lambda s: f(s) and g(s) and h(s)

        def all_of(s: SceneDict) -> bool:
            for f in fs:
                if not f(s):
                    return False
            return True

        return all_of
    if len(fs) == 2:
        f, g = fs
        return lambda s: f(s) or g(s)

    def any_of(s: SceneDict) -> bool:
        for f in fs:
            if f(s):
                return True
        return False

    return any_of


def holds(clause: Clause, scene: SceneDict, tol: Tolerances) -> bool:
    """Does a condition clause hold in a scene? (Compiles each call; for one-off use.)"""
    return compile_condition(clause, tol)(scene)


def predicted(clause: Clause, before: SceneDict, after: SceneDict, tol: Tolerances) -> bool:
    """Did a prediction clause hold over the transition ``before -> after``?"""
    return compile_prediction(clause, tol)(before, after)
