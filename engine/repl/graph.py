"""The lineage around a rule as a picture: DOT text (for Graphviz) or a PNG (matplotlib).

The neighbourhood of a rule is its ancestors, its descendants, its sibling,
and the other parents of its descendants (an abstract rule has two), so a
pair always shows both members. DOT is written here rather than through
pydot (not a dependency): it is a few lines of text. The PNG is drawn with
matplotlib in layers, one per generation, oldest on top, each rule a box with its
text, in the order graphviz's ``dot`` gives (when pydot or pygraphviz and graphviz are
installed) or else the barycentre heuristic's, so edges cross as little as they can.
"""

from __future__ import annotations

import io
from pathlib import Path

import networkx as nx

from sbl_lang.printer import show_clause

from ..model import Model
from . import lineage as LG

#: how each status is drawn: (DOT style, DOT colour, matplotlib face colour)
STYLE = {
    "active": ("solid", "black", "#cfe8cf"),
    "trace": ("dashed", "grey40", "#e6e6e6"),
    "abstract": ("dotted", "blue", "#d6e2f5"),
    "rejected": ("bold", "red", "#f5d0d0"),
    "advice": ("solid", "darkgreen", "#f2ecc9"),
    "purged": ("dashed", "grey70", "#ffffff"),
}


def neighbourhood(model: Model, name: str) -> nx.DiGraph:
    """The subgraph of the lineage around ``name`` (UnknownRule if the lineage lacks it)."""
    LG.info(model, name)  # raises UnknownRule
    g = model.lineage
    nodes = {name} | nx.ancestors(g, name) | nx.descendants(g, name)
    for d in list(nx.descendants(g, name)):
        nodes.update(g.predecessors(d))
    sib = LG.sibling(model, name)
    if sib is not None and sib in g:
        nodes.add(sib)
    sub = nx.DiGraph()  # in the order the rules were made, so layers read left to right
    sub.add_nodes_from((n, dict(g.nodes[n])) for n in g.nodes if n in nodes)
    sub.add_edges_from(sorted(((u, v, dict(d)) for u, v, d in g.edges(data=True)
                               if u in nodes and v in nodes), key=lambda e: e[2].get("n", 0)))
    return sub


def _label(model: Model, n: str, data: dict) -> str:
    rule = data.get("rule")
    status = data.get("status", "?")
    text = f"{n} ({status})"
    if rule is not None:
        text += (f"\n{show_clause(rule.condition)}\n-> {rule.action} -> "
                 f"{show_clause(rule.prediction)}")
    return text


def _edge_label(data: dict) -> str:
    text = f"{data.get('op', '?')} @{data.get('step', '?')}"
    if data.get("cause") is not None:
        text += f"\n{show_clause(data['cause'])}"
    return text


def _quote(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def to_dot(model: Model, name: str) -> str:
    """DOT text of the lineage around ``name``; the rule itself is drawn with a double border."""
    sub = neighbourhood(model, name)
    lines = ["digraph lineage {", "  rankdir=TB;",
             '  node [shape=box, fontname="Helvetica", fontsize=10];',
             '  edge [fontname="Helvetica", fontsize=9];']
    order = sorted(sub.nodes, key=lambda n: (sub.nodes[n].get("born", 0), n))
    for n in order:
        data = sub.nodes[n]
        style, colour, fill = STYLE.get(data.get("status", ""), ("solid", "black", "#ffffff"))
        extra = ", peripheries=2" if n == name else ""
        label = _quote(_label(model, n, data))
        lines.append(f"  {_quote(n)} [label={label}, style=\"{style},filled\", "
                     f"color={_quote(colour)}, fillcolor={_quote(fill)}{extra}];")
    for u, v, data in sorted(sub.edges(data=True), key=lambda e: e[2].get("n", 0)):
        dash = ", style=dashed" if data.get("op") == "abstracted" else ""
        lines.append(f"  {_quote(u)} -> {_quote(v)} [label={_quote(_edge_label(data))}{dash}];")
    lines.append("}")
    return "\n".join(lines) + "\n"


#: how each operation's edges are drawn in the PNG: (colour, line style)
EDGE_STYLE = {
    "split": ("#333333", "solid"),
    "refined": ("#1f5fbf", "solid"),
    "abstracted": ("#1f5fbf", "dashed"),
}

#: the PNG's box for one rule, in inches: width, height, and the gaps between boxes
BOX_W, BOX_H, GAP_X, GAP_Y = 2.7, 0.55, 0.3, 0.6
#: characters a line of a box holds at its font size (7 points)
BOX_CHARS = 44
#: the most boxes in one row of the PNG; a wider generation wraps onto more rows
ROW_MAX = 6


def layers(sub: nx.DiGraph) -> list[list[str]]:
    """The rules by depth (one generation a layer, the oldest first), each layer in an order
    that keeps edges from crossing where it can.

    The order within a layer is graphviz ``dot``'s (crossing minimisation) when pydot or
    pygraphviz and graphviz are installed; else the barycentre heuristic, a few sweeps down
    and up, each rule placed by the mean place of its parents (or children).
    """
    gens = [sorted(g, key=lambda n: (sub.nodes[n].get("born", 0), n))
            for g in nx.topological_generations(sub)]
    xs = _graphviz_x(sub)
    if xs is not None:
        return [sorted(g, key=lambda n: xs[n]) for g in gens]
    pos = {n: float(i) for g in gens for i, n in enumerate(g)}

    def barycentre(n: str, near) -> tuple[float, float]:
        ps = [pos[m] for m in near(n) if m in pos]
        return (sum(ps) / len(ps) if ps else pos[n], pos[n])

    for _ in range(4):
        for k in list(range(1, len(gens))) + list(range(len(gens) - 2, -1, -1)):
            near = sub.predecessors if k > 0 else sub.successors
            gens[k].sort(key=lambda n, near=near: barycentre(n, near))
            for i, n in enumerate(gens[k]):
                pos[n] = float(i)
    return gens


def _graphviz_x(sub: nx.DiGraph) -> dict[str, float] | None:
    """x of each rule in graphviz ``dot``'s layout, or None without graphviz."""
    plain = nx.DiGraph()
    plain.add_nodes_from(sub.nodes)
    plain.add_edges_from(sub.edges)
    for mod in ("nx_agraph", "nx_pydot"):
        try:
            layout = getattr(nx, mod).graphviz_layout
            return {n: float(x) for n, (x, _) in layout(plain, prog="dot").items()}
        except (ImportError, OSError, RuntimeError, ValueError, AssertionError):
            pass  # no pygraphviz / pydot, or no dot program: try the next, then the fallback
    return None


def _box_text(model: Model, n: str, data: dict) -> str:
    import textwrap

    rule = data.get("rule")
    head = f"{n}  ({data.get('status', '?')})"
    if rule is None:
        return head
    body = f"{show_clause(rule.condition)} -> {rule.action} -> {show_clause(rule.prediction)}"
    lines = textwrap.wrap(body, BOX_CHARS, break_on_hyphens=False)
    if len(lines) > 3:
        lines = lines[:3]
        lines[-1] = lines[-1][:BOX_CHARS - 3] + "..."
    return "\n".join([head] + lines)


def to_png(model: Model, name: str) -> bytes:
    """A PNG of the lineage around ``name``: one row per generation (oldest on top), each rule
    a box with its name, status and text, edges by operation, a legend, sized to fit."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import FancyArrowPatch, Patch

    sub = neighbourhood(model, name)
    rows: list[list[str]] = []
    wrapped: set[str] = set()  # rules on the second and later rows of a wide generation
    for gen in layers(sub):  # a generation wider than ROW_MAX goes on several rows
        for k in range(0, len(gen), ROW_MAX):
            rows.append(gen[k:k + ROW_MAX])
            if k:
                wrapped.update(gen[k:k + ROW_MAX])
    widest = max((len(r) for r in rows), default=1)
    legend_h = 0.9
    width = max(6.0, widest * (BOX_W + GAP_X) + GAP_X)
    height = len(rows) * (BOX_H + GAP_Y) + legend_h + 0.4
    fig = plt.figure(figsize=(width, height), dpi=100)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, width)
    ax.set_ylim(0, height)
    ax.set_axis_off()
    pos: dict[str, tuple[float, float]] = {}
    for k, row in enumerate(rows):
        y = height - 0.4 - (k + 0.5) * (BOX_H + GAP_Y) + GAP_Y / 2
        left = (width - len(row) * (BOX_W + GAP_X) + GAP_X) / 2
        for i, n in enumerate(row):
            pos[n] = (left + i * (BOX_W + GAP_X) + BOX_W / 2, y)
    boxes = {}
    for n, (x, y) in pos.items():
        data = sub.nodes[n]
        fill = STYLE.get(data.get("status", ""), ("", "", "#ffffff"))[2]
        boxes[n] = ax.text(x, y, _box_text(model, n, data), fontsize=7, family="monospace",
                           ha="center", va="center", zorder=3,
                           bbox={"boxstyle": "round,pad=0.35", "fc": fill,
                                 "ec": "black" if n == name else "#888888",
                                 "lw": 2.2 if n == name else 0.8})
    fig.canvas.draw()  # the boxes' real extents, so that edges end on their borders
    to_data = ax.transData.inverted()
    top, bottom = {}, {}
    for n, t in boxes.items():
        (_, y0), (_, y1) = to_data.transform(t.get_bbox_patch().get_window_extent())
        bottom[n], top[n] = min(y0, y1), max(y0, y1)
    for u, v, d in sub.edges(data=True):
        colour, style = EDGE_STYLE.get(d.get("op", ""), ("#777777", "dotted"))
        (x0, _), (x1, _) = pos[u], pos[v]
        y0, y1 = bottom[u], top[v]
        # an edge to a wrapped row passes the rows above it: drawn over them, lighter
        over = v in wrapped
        ax.add_patch(FancyArrowPatch((x0, y0), (x1, y1), arrowstyle="-|>", mutation_scale=9,
                                     color=colour, linestyle=style,
                                     linewidth=0.8 if over else 1.0, alpha=0.45 if over else 1.0,
                                     zorder=4 if over else 1, shrinkA=0, shrinkB=0))
        if d.get("op") != "abstracted" and not over:  # the cause, on its edge
            label = f"@{d.get('step', '?')}"
            if d.get("cause") is not None:
                label += " " + show_clause(d["cause"])
            ax.text(x0 + 0.5 * (x1 - x0), y0 + 0.5 * (y1 - y0), label, fontsize=5.5,
                    ha="center", va="center", color=colour, zorder=2,
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.85})
    statuses = sorted({sub.nodes[n].get("status", "") for n in sub.nodes})
    handles = [Patch(fc=STYLE.get(s, ("", "", "#ffffff"))[2], ec="#888888", label=s) for s in statuses]
    ops = sorted({d.get("op", "") for _, _, d in sub.edges(data=True)})
    handles += [Line2D([], [], color=EDGE_STYLE.get(o, ("#777777", "dotted"))[0],
                       linestyle=EDGE_STYLE.get(o, ("#777777", "dotted"))[1], label=o) for o in ops]
    ax.legend(handles=handles, loc="lower center", ncol=min(len(handles), 8), fontsize=7,
              frameon=False, title=f"lineage of {name}: statuses (boxes) and operations (edges)",
              title_fontsize=8, bbox_to_anchor=(0.5, 0.02))
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()


def write(model: Model, name: str, path: str | Path) -> str:
    """Write the lineage around ``name`` to ``path`` (.dot or .png); returns the format."""
    from sbl_lang.files import write_atomic, write_bytes_atomic

    suffix = Path(path).suffix.lower()
    if suffix == ".dot" or suffix == ".gv":
        write_atomic(path, to_dot(model, name))
        return "DOT"
    if suffix == ".png":
        write_bytes_atomic(path, to_png(model, name))
        return "PNG"
    raise ValueError(f"the file must end in .dot or .png, not '{suffix or Path(path).name}'")
