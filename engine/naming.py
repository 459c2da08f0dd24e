"""Rule names in the paper's scheme: the action's letters and a number (``F1``, ``LL3``).

The well-known actions keep the paper's letters; any other action gets the
initials of its ``_``-separated words, lengthened until no other action of the
model uses them (docs/engine.md). Prefixes hold letters only, so ``F12`` can
only mean forward's twelfth rule.
"""

from __future__ import annotations

#: the letters of the actions of the paper's robot (SPEC §5 W1)
WELL_KNOWN = {
    "forward": "F",
    "backward": "B",
    "left": "L",
    "right": "R",
    "large_left": "LL",
    "large_right": "LR",
}


def _letters(word: str) -> str:
    return "".join(c for c in word if c.isalpha())


def candidates(action: str):
    """Prefixes to try for an action, shortest first."""
    if action in WELL_KNOWN:
        yield WELL_KNOWN[action]
    words = [_letters(w) for w in action.split("_")]
    words = [w for w in words if w] or ["A"]
    longest = max(len(w) for w in words)
    for k in range(1, longest + 1):
        yield "".join(w[:k] for w in words).upper()
    base = "".join(words).upper()
    n = 0
    while True:  # letters only: A, B, ..., Z, AA, ...
        n += 1
        suffix, m = "", n
        while m:
            m, r = divmod(m - 1, 26)
            suffix = chr(65 + r) + suffix
        yield base + suffix


def choose_prefix(action: str, taken: dict[str, str]) -> str:
    """The first candidate not used by another action nor reserved for a well-known one."""
    used = {p for a, p in taken.items() if a != action}
    reserved = {p for a, p in WELL_KNOWN.items() if a != action}
    for c in candidates(action):
        if c not in used and c not in reserved:
            return c
    raise AssertionError("unreachable: candidates never end")
