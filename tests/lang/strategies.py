"""Hypothesis strategies for every term of the sbl language.

Everything generated is valid language, so that ``loads(dumps(t))`` must give
``t`` back: condition atoms carry values (0 for presence, the value the parser
normalises to), prediction atoms carry none, names are identifiers (keywords
included: the contextual lexer reserves them only where a keyword may stand),
a scene names each object once, numbers are finite, and a document names each
rule, sequence, scene and goal once.
"""

from __future__ import annotations

import string
from collections.abc import Callable

from hypothesis import strategies as st

from sbl_lang import terms as T

# ---- names -----------------------------------------------------------------

#: words that are keywords somewhere, and x/y (the location prefixes): a name may be any of them
TRICKY_NAMES = (
    "x", "y", "rule", "scene", "advice", "plan", "exploration", "experiment", "example",
    "goal", "at", "transition", "active", "rejected", "trace", "abstract", "never",
    "rarely", "sometimes", "successes", "failures", "step", "trial", "model", "_",
    "x1", "y_", "size", "value", "exists", "forward", "red", "white", "range",
)  # fmt: skip

_FIRST = string.ascii_letters + "_"
_REST = string.ascii_letters + string.digits + "_"

plain_names = st.builds(
    lambda a, b: a + b,
    st.sampled_from(_FIRST),
    st.text(_REST, max_size=8),
)

#: a simple name: objects, attributes, actions, scenes, states, keys
names = st.one_of(plain_names, st.sampled_from(TRICKY_NAMES))

#: a dotted name: rules (F1.1.2, F3.1.X, F2.1.1.r4), records, fields, words
dotted_names = st.builds(
    lambda head, parts: ".".join([head, *parts]),
    names,
    st.lists(st.text(_REST, min_size=1, max_size=3), max_size=4),
)

# ---- numbers -----------------------------------------------------------------

integers = st.integers(min_value=-(10**20), max_value=10**20)
floats = st.floats(allow_nan=False, allow_infinity=False)
numbers = st.one_of(
    integers, floats, st.sampled_from([0, -0.0, 1e-300, 1e300, 0.1, 2500, 1e15, 1e16])
)
whole = st.integers(min_value=0, max_value=10**6)

# ---- atoms and clauses -------------------------------------------------------

operators = st.sampled_from(T.OPERATORS)


def _feature(op: str) -> st.SearchStrategy[tuple[str, str | None]]:
    """An object and, for magnitude operators only, maybe an explicit attribute."""
    if op in T.MAGNITUDE_OPS:
        return st.tuples(names, st.one_of(st.none(), names))
    return st.tuples(names, st.none())


@st.composite
def condition_atoms(draw: st.DrawFn) -> T.Atom:
    """``(red, <, 2500)``, ``(red.size, >=, 3)``, ``(white, %, 0)``: always with a value."""
    op = draw(operators)
    obj, attr = draw(_feature(op))
    value = 0 if op in T.PRESENCE_OPS else draw(numbers)
    return T.Atom(obj, op, value, attr)


@st.composite
def prediction_atoms(draw: st.DrawFn) -> T.Atom:
    """``(white, <)``, ``(white, y>)``, ``(white, ~)``, ``(red.size, =)``: never a value."""
    op = draw(operators)
    obj, attr = draw(_feature(op))
    return T.Atom(obj, op, None, attr)


@st.composite
def any_atoms(draw: st.DrawFn) -> T.Atom:
    """Atoms as a record may hold them: with or without a value, any value for presence."""
    op = draw(operators)
    obj, attr = draw(_feature(op))
    value = draw(st.one_of(st.none(), numbers))
    return T.Atom(obj, op, value, attr)


def clauses(atoms: st.SearchStrategy[T.Atom], max_leaves: int = 8) -> st.SearchStrategy[T.Clause]:
    """Atoms combined with Not, And, Or, nested to any shape."""

    def extend(inner: st.SearchStrategy[T.Clause]) -> st.SearchStrategy[T.Clause]:
        return st.one_of(
            st.builds(T.Not, inner),
            st.builds(T.And, st.lists(inner, min_size=2, max_size=4).map(tuple)),
            st.builds(T.Or, st.lists(inner, min_size=2, max_size=4).map(tuple)),
        )

    return st.recursive(atoms, extend, max_leaves=max_leaves)


conditions = clauses(condition_atoms())
predictions = clauses(prediction_atoms())
record_clauses = clauses(any_atoms(), max_leaves=6)

# ---- percepts and scenes -----------------------------------------------------------


@st.composite
def percepts(draw: st.DrawFn, name: st.SearchStrategy[str] = names) -> T.Percept:
    keys = draw(st.lists(names, unique=True, max_size=5))
    return T.Percept(draw(name), tuple((k, draw(numbers)) for k in keys))


@st.composite
def percept_lists(draw: st.DrawFn, min_size: int = 0, max_size: int = 5) -> tuple[T.Percept, ...]:
    """Percepts of one scene: each object once."""
    objs = draw(st.lists(names, unique=True, min_size=min_size, max_size=max_size))
    return tuple(draw(percepts(st.just(o))) for o in objs)


def scenes(name: st.SearchStrategy[str] = names) -> st.SearchStrategy[T.Scene]:
    """Named scenes, empty ones included (``scene s: .``)."""
    return st.builds(T.Scene, name, percept_lists())


inline_scenes = st.builds(T.Scene, st.none(), percept_lists())
scene_refs = st.builds(T.SceneRef, names)

# ---- statements ----------------------------------------------------------------------


def rules(name: st.SearchStrategy[str] = dotted_names) -> st.SearchStrategy[T.Rule]:
    return st.builds(T.Rule, name, conditions, names, predictions, st.sampled_from(T.STATUSES))


def steps() -> st.SearchStrategy[T.Step]:
    return st.builds(T.Step, names, st.one_of(predictions, scene_refs, inline_scenes))


starts = st.one_of(conditions, scene_refs, inline_scenes)


def sequences(name: st.SearchStrategy[str] = names) -> st.SearchStrategy[T.Sequence]:
    """plan, exploration, experiment and example; starts and expectations of every sort."""
    kinds = st.sampled_from([k for k in T.SEQUENCE_KINDS if k != "advice"])
    return st.builds(
        T.Sequence, kinds, name, starts, st.lists(steps(), min_size=1, max_size=4).map(tuple)
    )


def rule_shaped_advice(
    name: st.SearchStrategy[str] = dotted_names,
) -> st.SearchStrategy[T.Sequence]:
    """``advice never cliff: (cliff, %, 0) -> forward -> (destruction, %).``"""
    return st.builds(
        lambda n, c, a, p, w: T.Sequence("advice", n, c, (T.Step(a, p),), w),
        name,
        conditions,
        names,
        predictions,
        st.sampled_from(T.WEIGHTS),
    )


def multi_step_advice(name: st.SearchStrategy[str] = dotted_names) -> st.SearchStrategy[T.Sequence]:
    return st.builds(
        lambda n, s, ss, w: T.Sequence("advice", n, s, tuple(ss), w),
        name,
        starts,
        st.lists(steps(), min_size=2, max_size=4),
        st.sampled_from(T.WEIGHTS),
    )


def advice(name: st.SearchStrategy[str] = dotted_names) -> st.SearchStrategy[T.Sequence]:
    return st.one_of(rule_shaped_advice(name), multi_step_advice(name))


def goals(name: st.SearchStrategy[str] = names) -> st.SearchStrategy[T.Goal]:
    return st.builds(
        T.Goal,
        name,
        percept_lists(min_size=1),
        st.one_of(st.just(0), whole),
        st.one_of(st.just(0), whole),
    )


texts = st.builds(
    T.Text,
    st.one_of(
        st.text(),
        st.text(alphabet='"\\\n\t\r ab.%#'),
        st.sampled_from(['"', "\\", '\\"', "a\nb", "Water maze", "", "100%", "# not a comment"]),
    ),
)
vectors = st.builds(T.Vector, st.lists(numbers, min_size=1, max_size=4).map(tuple))
words = st.builds(T.Word, dotted_names)

#: what a record field or an event may hold
values: st.SearchStrategy[T.Value] = st.one_of(
    integers, floats, words, texts, vectors, record_clauses
)


def events() -> st.SearchStrategy[T.Event]:
    return st.builds(
        T.Event,
        st.sampled_from(T.EVENT_CLOCKS),
        whole,
        st.lists(values, min_size=1, max_size=5).map(tuple),
    )


@st.composite
def _outcomes(draw: st.DrawFn) -> tuple[tuple[str, float | None], ...]:
    """Targets with probabilities in [0, 1] adding up to at most 1 (or left to share the rest)."""
    n = draw(st.integers(min_value=1, max_value=4))
    out = []
    for _ in range(n):
        p = draw(st.one_of(st.none(), st.floats(min_value=0.0, max_value=1.0 / n)))
        out.append((draw(names), p))
    return tuple(out)


def transitions() -> st.SearchStrategy[T.Transition]:
    return st.builds(T.Transition, names, names, _outcomes())


def fields() -> st.SearchStrategy[T.Field]:
    return st.builds(T.Field, dotted_names, st.lists(values, max_size=4).map(tuple))


def records(keywords: tuple[str, ...] | None = None) -> st.SearchStrategy[T.Record]:
    """Records with any keyword the language knows (read at test time: others add keywords)."""
    kws = st.sampled_from(sorted(keywords or T.RECORD_KEYWORDS))
    return st.builds(
        T.Record,
        kws,
        st.one_of(st.none(), dotted_names),
        st.lists(fields(), min_size=1, max_size=4).map(tuple),
    )


# ---- documents ---------------------------------------------------------------------

#: every kind of statement, by name, for per-kind tests
STATEMENTS: dict[str, Callable[[], st.SearchStrategy]] = {
    "scene": scenes,
    "rule": rules,
    "sequence": sequences,
    "advice": advice,
    "goal": goals,
    "event": events,
    "transition": transitions,
    "record": records,
}


def _claim(s: T.Statement) -> object:
    """The name a statement claims in its document (statements that claim none are unique)."""
    if isinstance(s, T.Rule):
        return ("rule", s.name)
    if isinstance(s, T.Sequence):
        return ("rule" if s.kind == "advice" and s.is_rule_shaped else "sequence", s.name)
    if isinstance(s, T.Scene):
        return ("scene", s.name)
    if isinstance(s, T.Goal):
        return ("goal", s.name)
    return object()


statements = st.one_of(*(make() for make in STATEMENTS.values()))

documents = st.builds(
    lambda ss: T.Document(tuple(ss)),
    st.lists(statements, max_size=8, unique_by=_claim),
)
