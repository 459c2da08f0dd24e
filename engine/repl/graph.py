"""The lineage around a rule as a picture: DOT text (for Graphviz) or a PNG (matplotlib).

The neighbourhood of a rule is its ancestors, its descendants, its sibling,
and the other parents of its descendants (an abstract rule has two), so a
pair always shows both members. DOT is written here rather than through
pydot (not a dependency): it is a few lines of text. The PNG is drawn with
networkx and matplotlib in layers, one per generation, oldest on top.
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


def to_png(model: Model, name: str) -> bytes:
    """A PNG of the lineage around ``name``, one row per generation."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sub = neighbourhood(model, name)
    for layer, nodes in enumerate(nx.topological_generations(sub)):
        for n in nodes:
            sub.nodes[n]["layer"] = layer
    pos = nx.multipartite_layout(sub, subset_key="layer", align="horizontal")
    pos = {n: (x, -y) for n, (x, y) in pos.items()}  # the oldest generation on top
    layers = 1 + max((d["layer"] for _, d in sub.nodes(data=True)), default=0)
    widest = max((sum(1 for _, d in sub.nodes(data=True) if d["layer"] == k)
                  for k in range(layers)), default=1)
    fig, ax = plt.subplots(figsize=(max(6.0, 1.6 * widest), max(3.0, 1.5 * layers)), dpi=100)
    colours = [STYLE.get(sub.nodes[n].get("status", ""), ("", "", "#ffffff"))[2] for n in sub.nodes]
    nx.draw_networkx_edges(sub, pos, ax=ax, arrows=True, arrowsize=12, edge_color="#555555",
                           node_size=1800)
    nx.draw_networkx_nodes(sub, pos, ax=ax, node_color=colours, node_shape="s", node_size=1800,
                           edgecolors=["black" if n == name else "#888888" for n in sub.nodes],
                           linewidths=[2.5 if n == name else 0.8 for n in sub.nodes])
    labels = {n: f"{n}\n{sub.nodes[n].get('status', '')}" for n in sub.nodes}
    nx.draw_networkx_labels(sub, pos, labels=labels, ax=ax, font_size=7)
    edge_labels = {(u, v): f"{d.get('op', '')} @{d.get('step', '')}"
                   for u, v, d in sub.edges(data=True)}
    nx.draw_networkx_edge_labels(sub, pos, edge_labels=edge_labels, ax=ax, font_size=6)
    ax.set_title(f"lineage of {name}", fontsize=10)
    ax.set_axis_off()
    fig.tight_layout()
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
