"""The lineage picture (issue 36, item 5): layered by generation, each row in an order that
keeps edges from crossing, rule text on the boxes, a legend, a size that fits the rules."""

from __future__ import annotations

import io
from itertools import combinations

import networkx as nx

from engine import Learner
from engine.repl import graph


def _crossings(sub: nx.DiGraph, rows: list[list[str]]) -> int:
    place = {n: (k, i) for k, row in enumerate(rows) for i, n in enumerate(row)}
    edges = [(place[u], place[v]) for u, v in sub.edges if place[v][0] == place[u][0] + 1]
    return sum(1 for (a, b), (c, d) in combinations(edges, 2)
               if a[0] == c[0] and (a[1] - c[1]) * (b[1] - d[1]) < 0)


def test_layers_are_generations_in_an_order_with_fewer_crossings(walkthrough: Learner) -> None:
    sub = graph.neighbourhood(walkthrough.model, "F1")
    rows = graph.layers(sub)
    assert rows[0] == ["F1"]
    assert [set(r) for r in rows] == [set(g) for g in nx.topological_generations(sub)]
    made = [sorted(g, key=lambda n: (sub.nodes[n].get("born", 0), n))
            for g in nx.topological_generations(sub)]
    assert _crossings(sub, rows) < _crossings(sub, made)  # better than the order rules were made


def test_the_png_has_the_rules_text_and_a_legend_and_fits(walkthrough: Learner,
                                                          monkeypatch) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    texts: list[str] = []
    saved = Figure.savefig

    def keep(fig, *args, **kwargs):  # the figure's texts, as drawn
        for ax in fig.axes:
            texts.extend(t.get_text() for t in ax.texts)
            if ax.get_legend() is not None:
                texts.extend(t.get_text() for t in ax.get_legend().get_texts())
        return saved(fig, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", keep)
    png = graph.to_png(walkthrough.model, "F3.1.1")
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    box = next(t for t in texts if t.startswith("F3.1.1  (active)"))
    assert "(red, %, 0) & (white, %, 0) -> forward ->" in box
    assert {"active", "trace", "abstract", "split", "abstracted"} <= set(texts)
    from PIL import Image  # matplotlib's own dependency

    small = Image.open(io.BytesIO(png)).size
    big = Image.open(io.BytesIO(graph.to_png(walkthrough.model, "F1"))).size
    # 31 rules wrap onto rows of at most ROW_MAX boxes: wider and taller, never a strip
    assert big[0] > small[0] and big[1] > small[1]
    assert big[0] <= 100 * (graph.ROW_MAX * (graph.BOX_W + graph.GAP_X) + graph.GAP_X) + 1
    assert big[0] / big[1] < 3
