"""The explored state graph as a networkx graph and as GraphML (``afplan classify --graph``).

One node per state found (ids as in the analysis), with ``label`` (the state's true
fluent atoms, visibility predicates included, space-separated) and the flags
``start`` (a start of a mission), ``goal`` (satisfies some mission's goal) and
``hazard_source`` (some hazard transition is recorded there).  One edge per action
edge (``kind`` "action", ``label`` the ground action) and per hazard transition
(``kind`` "hazard", ``label`` the ground hazard, ``triggers`` its triggers or "").
Parallel edges stay apart (a MultiDiGraph), so every transition is one edge.
GraphML's ``label`` attributes are what Gephi shows; yEd maps them with
"Edit > Properties Mapper".
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .graph import StateGraph

if TYPE_CHECKING:
    import networkx as nx

    from .analyze import Analysis


def state_graph(graph: StateGraph, goals: list, starts: set[int]) -> "nx.MultiDiGraph":
    """``graph`` as a MultiDiGraph; ``goals`` are goal conditions, ``starts`` state ids."""
    import networkx as nx

    task = graph.task
    out = nx.MultiDiGraph(complete=graph.complete)
    for i, s in enumerate(graph.states):
        out.add_node(i, label=" ".join(task.show(s)), start=i in starts,
                     goal=any(g.holds(s) for g in goals), hazard_source=len(graph.hazards(i)) > 0)
    for i in range(len(graph)):
        for k in graph.edges(i):
            out.add_edge(i, graph.edge_target[k], kind="action", label=str(task.actions[graph.edge_action[k]]))
        for k in graph.hazards(i):
            h = task.hazards[graph.hazard_index[k]]
            out.add_edge(i, graph.hazard_target[k], kind="hazard", label=str(h),
                         triggers=" ".join(sorted(h.triggers)) if h.triggers is not None else "")
    return out


def analysis_graph(a: "Analysis") -> "nx.MultiDiGraph":
    """The visible-only state graph of an analysis (the one its ``states`` and ``edges`` count)."""
    task, graph = a.system.ground, a.visible.graph
    goals = [task.condition(ms.goal) for ms in a.system.missions]
    starts = {i for r in (a.visible.result.missions if a.visible.result else ()) for i in r.starts}
    return state_graph(graph, goals, starts | set(graph.starts))


def analysis_graphml(a: "Analysis") -> str:
    import networkx as nx

    return "\n".join(nx.generate_graphml(analysis_graph(a))) + "\n"
