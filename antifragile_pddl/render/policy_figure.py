"""A small policy graph as a PNG (``afplan classify --depth ... --graph FILE.png``).

States are drawn in layers by their distance from the initial states under the
policy, left to right; each is labelled with its id and the action the policy takes
there (goal states in green, initial states with a thick border).  The action's own
successor is a solid grey arrow, a hazard outcome a dashed red one.  The atoms of the
states are in the GraphML and the policy document, not on the picture: past a few
dozen states no label would be readable, and past ``MAX_STATES`` none is drawn.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..analysis.policy_document import policy_graph
from ..errors import InputError, Loc
from .canvas import pyplot

MAX_STATES = 150
GOAL_COLOUR, STATE_COLOUR, HAZARD_COLOUR = "#b7e4b0", "#dde6f5", "#d62728"


def draw_policy(doc: dict[str, Any], path: str | Path) -> None:
    """Draw the policy of ``doc`` (a policy document) into the PNG file ``path``."""
    g = policy_graph(doc)
    if len(g) > MAX_STATES:
        raise InputError(f"--graph: the policy graph has {len(g)} states, too many for a PNG "
                         f"(at most {MAX_STATES}); write it as .graphml", Loc(str(path)))
    plt = pyplot()
    pos = _layers(g, doc["initial"])
    width = max(4.0, 1.6 * (1 + max(x for x, _ in pos.values())))
    height = max(3.0, 1.0 * (1 + max(-y for _, y in pos.values())))
    fig, ax = plt.subplots(figsize=(min(width, 40), min(height, 40)))
    from matplotlib.patches import Arc

    for u, v, data in g.edges(data=True):
        hazard = data["kind"] == "hazard"
        colour, style = (HAZARD_COLOUR, "--") if hazard else ("#777777", "-")
        if u == v:  # the step can leave the state as it is
            x, y = pos[u]
            ax.add_patch(Arc((x, y + 0.2), 0.3, 0.25, theta1=-30, theta2=210, color=colour, linestyle=style))
            continue
        ax.annotate("", xy=pos[v], xytext=pos[u], arrowprops=dict(
            arrowstyle="-|>", color=colour, linestyle=style,
            connectionstyle="arc3,rad=0.4" if hazard else "arc3,rad=0.0", shrinkA=14, shrinkB=14))
    initial = set(doc["initial"])
    for u, data in g.nodes(data=True):
        x, y = pos[u]
        ax.text(x, y, f"{u}\n{data['action']}" if data["action"] else f"{u}\ngoal", ha="center", va="center",
                fontsize=7, bbox=dict(boxstyle="round", facecolor=GOAL_COLOUR if data["goal"] else STATE_COLOUR,
                                      linewidth=2.0 if u in initial else 0.6, edgecolor="#333333"))
    ax.set_title(f"{doc['kind']} policy of {doc['problem']} ({doc['domain']}): {doc['size']} states; "
                 "dashed red: hazard outcomes; arcs: the state stays as it is", fontsize=9)
    xs, ys = [x for x, _ in pos.values()], [y for _, y in pos.values()]
    ax.set_xlim(min(xs) - 0.7, max(xs) + 0.7)
    ax.set_ylim(min(ys) - 0.6, max(ys) + 0.6)
    ax.axis("off")
    fig.savefig(path, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)


def _layers(g, initial: list[int]) -> dict[int, tuple[float, float]]:
    """Positions: x the distance from the initial states, y the rank within that layer."""
    depth = {u: 0 for u in initial}
    frontier = list(initial)
    while frontier:
        nxt = []
        for u in frontier:
            for v in g.successors(u):
                if v not in depth:
                    depth[v] = depth[u] + 1
                    nxt.append(v)
        frontier = nxt
    rows: dict[int, int] = {}
    pos = {}
    for u in sorted(g.nodes, key=lambda n: (depth.get(n, 0), n)):
        d = depth.get(u, 0)
        pos[u] = (float(d), -float(rows.get(d, 0)))
        rows[d] = rows.get(d, 0) + 1
    return pos
