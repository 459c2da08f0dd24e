"""``sbl fmt`` keeps comments (sbl_lang.layout): every comment survives, in order, and the
result is a fixed point that parses to the same document."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from sbl_lang import dumps, loads
from sbl_lang.layout import comments, format_text

from .strategies import documents

COMMENTS = st.sampled_from(["% a note", "# why: (red, <, 2500)", "%", "#", "% 100% sure -> yes.",
                            '# "quoted"'])


@given(documents, st.lists(st.tuples(st.integers(0, 8), COMMENTS, st.booleans(), st.booleans()),
                           max_size=6))
def test_comments_between_and_after_statements_survive_in_order(doc, notes) -> None:
    lines = dumps(doc).split("\n")[:-1]
    placed = [[] for _ in range(len(lines) + 1)]
    for at, text, trailing, blank in notes:
        placed[min(at, len(lines))].append((text, trailing, blank))
    out: list[str] = []
    for i in range(len(lines) + 1):
        for text, trailing, blank in placed[i]:
            if trailing and i > 0 and text.startswith("#"):
                out[-1] += "   " + text  # after the statement before
            else:
                out.extend([""] * blank + [text])
        if i < len(lines):
            out.append(lines[i])
    text = "".join(ln + "\n" for ln in out)
    once = format_text(text)
    assert loads(once) == loads(text) == doc
    assert format_text(once) == once
    assert [c.text for c in comments(once)] == [c.text for c in comments(text)]
    # with no comments and no blank lines, the layout is the bare canonical form
    assert format_text(dumps(doc)) == dumps(doc)
