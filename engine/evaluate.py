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

import builtins
from collections.abc import Callable
from types import CodeType, FunctionType

from sbl_lang.terms import And, Atom, Clause, Not

from .compare import SceneDict, Tolerances

Condition = Callable[[SceneDict], bool]
Prediction = Callable[[SceneDict, SceneDict], bool]


#: ``x OP value`` for a condition, with the tolerance folded into thresholds made once:
#: ``lim`` (or ``lo`` and ``hi``) from the value and the tolerance, as in ``_limits``
_VALUE_TESTS = {"<": "x < {p}lim", "<=": "x <= {p}lim", "=": "{p}lo <= x <= {p}hi",
                ">=": "x >= {p}lim", ">": "x > {p}lim"}
#: ``after OP before`` for a prediction (``<`` is a decrease beyond the tolerance ``t``)
_CHANGE_TESTS = {"<": "xa < xb - {t}", "<=": "xa <= xb + {t}", "=": "-{t} <= xa - xb <= {t}",
                 ">=": "xa >= xb - {t}", ">": "xa > xb + {t}"}


def _limits(base: str, value: float, tol: float) -> tuple[float, float, float]:
    """``(lim, lo, hi)`` of ``x OP value`` within ``tol`` (0: not used by the operator)."""
    if base == "<":
        return value - tol, 0, 0
    if base == "<=":
        return value + tol, 0, 0
    if base == "=":
        return 0, value - tol, value + tol
    if base == ">=":
        return value - tol, 0, 0
    if base == ">":
        return value + tol, 0, 0
    raise ValueError(f"not a comparison operator: {base!r}")


# The atoms' functions, with the test written in (one call per atom, not two). Each kind
# of atom and operator gets one factory, made from this source the first time it is used.
_ATOM_SOURCES = {
    "read": """
def make(obj, attr, lim, lo, hi):
    def read(s):
        p = s.get(obj)
        if p is None:
            return False
        x = p.get(attr)
        return x is not None and {test}
    return read
""",
    "read_magnitude": """
def make(obj, s_lim, s_lo, s_hi, v_lim, v_lo, v_hi):
    def read_magnitude(s):
        p = s.get(obj)
        if p is None:
            return False
        x = p.get("size")
        if x is not None:
            return {size_test}
        x = p.get("value")
        return x is not None and {value_test}
    return read_magnitude
""",
    "change": """
def make(obj, attr, t):
    def change(b, a):
        pb = b.get(obj)
        pa = a.get(obj)
        if pb is None or pa is None:
            return False
        xb = pb.get(attr)
        xa = pa.get(attr)
        return xb is not None and xa is not None and {test}
    return change
""",
    "change_magnitude": """
def make(obj, t_size, t_value):
    def change_magnitude(b, a):
        pb = b.get(obj)
        pa = a.get(obj)
        if pb is None or pa is None:
            return False
        if "size" in pb and "size" in pa:
            xb = pb["size"]
            xa = pa["size"]
            return {size_test}
        if "value" in pb and "value" in pa:
            xb = pb["value"]
            xa = pa["value"]
            return {value_test}
        return False
    return change_magnitude
""",
}
_FACTORIES: dict[tuple[str, str], Callable[..., Callable[..., bool]]] = {}


def _factory(kind: str, base: str) -> Callable[..., Callable[..., bool]]:
    """The factory of the functions of one kind of atom with one operator."""
    f = _FACTORIES.get((kind, base))
    if f is None:
        tests = _CHANGE_TESTS if kind.startswith("change") else _VALUE_TESTS
        if base not in tests:
            raise ValueError(f"not a comparison operator: {base!r}")
        test = tests[base]
        if kind == "read":
            src = _ATOM_SOURCES[kind].format(test="(" + test.format(p="") + ")")
        elif kind == "read_magnitude":
            src = _ATOM_SOURCES[kind].format(size_test=test.format(p="s_"),
                                             value_test="(" + test.format(p="v_") + ")")
        elif kind == "change":
            src = _ATOM_SOURCES[kind].format(test="(" + test.format(t="t") + ")")
        else:
            src = _ATOM_SOURCES[kind].format(size_test=test.format(t="t_size"),
                                             value_test=test.format(t="t_value"))
        ns: dict[str, object] = {}
        # the source is one of the fixed templates above with one of the fixed tests put in;
        # nothing from a file reaches it (a rule's numbers are arguments of ``make``)
        exec(compile(src, f"<sbl {kind} {base}>", "exec"), ns)  # noqa: S102
        f = _FACTORIES[(kind, base)] = ns["make"]  # type: ignore[assignment]
    return f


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
    base = atom.base_op
    if attr is not None:
        return _factory("read", base)(obj, attr, *_limits(base, atom.value, tol[attr]))
    return _factory("read_magnitude", base)(obj, *_limits(base, atom.value, tol["size"]),
                                            *_limits(base, atom.value, tol["value"]))


def compile_prediction(clause: Clause, tol: Tolerances, atoms: dict | None = None) -> Prediction:
    """A function telling whether a prediction clause held over a transition.

    With ``atoms`` (a registry kept by the model), equal atoms share one
    function. (A cycle evaluates each distinct prediction once; an atom's
    function is cheaper than remembering its answer.)
    """
    if isinstance(clause, Atom):
        if atoms is None:
            return _prediction_atom(clause, tol)
        fn = atoms.get(clause)
        if fn is None:
            fn = atoms[clause] = _prediction_atom(clause, tol)
        return fn
    if isinstance(clause, Not):
        inner = compile_prediction(clause.arg, tol, atoms)
        return lambda b, a: not inner(b, a)
    if len(clause.args) == 2:  # the usual shapes, P0 | !Px and !P0 & Px, with the ! folded in
        x, y = clause.args
        nx, ny = isinstance(x, Not), isinstance(y, Not)
        f = compile_prediction(x.arg if nx else x, tol, atoms)
        g = compile_prediction(y.arg if ny else y, tol, atoms)
        if isinstance(clause, And):
            if nx:
                if ny:
                    return lambda b, a: not f(b, a) and not g(b, a)
                return lambda b, a: not f(b, a) and g(b, a)
            if ny:
                return lambda b, a: f(b, a) and not g(b, a)
            return lambda b, a: f(b, a) and g(b, a)
        if nx:
            if ny:
                return lambda b, a: not f(b, a) or not g(b, a)
            return lambda b, a: not f(b, a) or g(b, a)
        if ny:
            return lambda b, a: f(b, a) or not g(b, a)
        return lambda b, a: f(b, a) or g(b, a)
    fs = tuple(compile_prediction(x, tol, atoms) for x in clause.args)
    if isinstance(clause, And):
        return lambda b, a: all(f(b, a) for f in fs)
    return lambda b, a: any(f(b, a) for f in fs)


def _prediction_atom(atom: Atom, tol: Tolerances) -> Prediction:
    obj = atom.obj
    if atom.op == "%":
        return lambda b, a: obj in a
    if atom.op == "~":
        return lambda b, a: obj not in a
    attr = _read_attr(atom)
    if attr is not None:
        return _factory("change", atom.base_op)(obj, attr, tol[attr])
    return _factory("change_magnitude", atom.base_op)(obj, tol["size"], tol["value"])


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


# ---------------------------------------------------------------------------
# matching blocks: rules with one stem compiled into one function

#: clauses nested deeper than this are called through their closure, not written out
_MAX_DEPTH = 40
#: compiled block code by its source: blocks of the same shape share one code object
_CODE: dict[str, CodeType] = {}


def _depth(clause: Clause) -> int:
    if isinstance(clause, Atom):
        return 1
    if isinstance(clause, Not):
        return 1 + _depth(clause.arg)
    return 1 + max(_depth(a) for a in clause.args)


def _atoms(clause: Clause, out: list[Atom]) -> list[Atom]:
    if isinstance(clause, Atom):
        out.append(clause)
    elif isinstance(clause, Not):
        _atoms(clause.arg, out)
    else:
        for a in clause.args:
            _atoms(a, out)
    return out


def compile_block(
    sections: list[tuple[Clause, list[tuple[Clause | None, bool, object]]]],
    atom_fn: Callable[[Atom], Condition],
    clause_fn: Callable[[Clause], Condition],
) -> Callable[[SceneDict, Callable[[object], None]], None]:
    """A function ``block(scene, append)`` appending, in order, the payloads whose condition holds.

    ``sections`` are ``(stem, entries)``; every entry ``(φ, negated, payload)``
    has the condition ``stem`` and, unless ``φ`` is ``None``, ``φ`` (``!φ`` when
    negated). A section tests its stem once; consecutive entries with an equal
    ``φ`` test it once (a complementary pair ``C0 & ψ`` / ``C0 & !ψ`` becomes
    ``first if ψ else second``); an atom written more than once in a section is
    evaluated once, when the stem holds, the others where they stand. Atoms
    are pure, so the answers are those of :func:`compile_condition`.
    ``atom_fn`` gives the function of an atom, ``clause_fn`` the compiled
    closure of a clause too deep to write out.

    The block is generated as Python source in which rules, functions and
    names are numbered in order of appearance, so blocks of the same shape
    (families of refined pairs are alike) share one compiled code object.
    """
    glb: dict[str, object] = {"__builtins__": builtins}
    names: dict[object, str] = {}

    def const(obj: object, prefix: str, key: object) -> str:
        n = names.get(key)
        if n is None:
            n = names[key] = f"{prefix}{len(names)}"
            glb[n] = obj
        return n

    shallow: dict[Clause, bool] = {}

    def writable(c: Clause) -> bool:
        ok = shallow.get(c)
        if ok is None:
            ok = shallow[c] = _depth(c) <= _MAX_DEPTH
        return ok

    held: dict[Atom, str] = {}

    def expr(c: Clause) -> str:
        if not writable(c):
            key = ("clause", c)
            n = names.get(key) or const(clause_fn(c), "c", key)
            return f"{n}(s)"
        if isinstance(c, Atom):
            if c.op in ("%", "~"):
                k = const(c.obj, "k", ("obj", c.obj))
                return f"({k} {'in' if c.op == '%' else 'not in'} s)"
            v = held.get(c)
            if v is not None:
                return v
            key = ("atom", c)
            return f"{names.get(key) or const(atom_fn(c), 'f', key)}(s)"
        if isinstance(c, Not):
            return f"(not {expr(c.arg)})"
        op = " and " if isinstance(c, And) else " or "
        return "(" + op.join(expr(a) for a in c.args) + ")"

    body: list[str] = []
    for stem, entries in sections:
        runs: list[tuple[Clause | None, list[tuple[bool, object]]]] = []
        for phi, neg, payload in entries:
            if phi is not None and runs and runs[-1][0] is not None and runs[-1][0] == phi:
                runs[-1][1].append((neg, payload))
            else:
                runs.append((phi, [(neg, payload)]))
        uses: dict[Atom, int] = {}
        for phi, _ in runs:
            if phi is not None and writable(phi):
                for a in _atoms(phi, []):
                    if a.op not in ("%", "~"):
                        uses[a] = uses.get(a, 0) + 1
        held.clear()
        body.append(f" if {expr(stem)}:")
        for a, n in uses.items():
            if n > 1:
                key = ("atom", a)
                f = names.get(key) or const(atom_fn(a), "f", key)
                v = held[a] = "v" + f[1:]
                body.append(f"  {v} = {f}(s)")
        for phi, members in runs:
            if phi is None:
                body.extend(f"  ap({const(p, 'r', id(p))})" for _, p in members)
                continue
            e = expr(phi)
            yes = [const(p, "r", id(p)) for neg, p in members if not neg]
            no = [const(p, "r", id(p)) for neg, p in members if neg]
            if len(yes) == 1 and len(no) == 1:
                body.append(f"  ap({yes[0]} if {e} else {no[0]})")
                continue
            if yes:
                body.append(f"  if {e}:")
                body.extend(f"   ap({r})" for r in yes)
                if no:
                    body.append("  else:")
                    body.extend(f"   ap({r})" for r in no)
            else:
                body.append(f"  if not {e}:")
                body.extend(f"   ap({r})" for r in no)
    src = "def block(s, ap):\n" + "\n".join(body) + "\n"
    code = _CODE.get(src)
    if code is None:
        if len(_CODE) >= 256:
            _CODE.clear()
        module = compile(src, "<sbl matching block>", "exec")
        code = _CODE[src] = next(c for c in module.co_consts if isinstance(c, CodeType))
    return FunctionType(code, glb)  # type: ignore[return-value]
