"""The reachable state graph S_Act of an action set, and the ground hazard transitions H over it.

``explore`` builds both from the start states, breadth first: the edges (s, a, t)
of the ground actions of the chosen schemas, and at every state s the hazard
transitions (s, t) of the chosen hazard schemas whose source holds in s.  States
reached only through a hazard are explored too, since the definitions ask
whether a plan exists from a hazard consequence.  A hazard restricted to
triggering actions is recorded at s only when one of its triggers is applicable
in s: elsewhere no plan's next action can trigger it, so it never counts.

The graph is kept as integer arrays (states numbered in the order found, edges
in compressed rows); ``digraph()`` and ``hazard_digraph()`` give it as networkx
DiGraphs.  Past ``limit`` states the exploration stops and the graph says it is
incomplete: nothing may then be concluded from it.
"""

from __future__ import annotations

from array import array
from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable, Iterable

from .ground import GroundTask
from .successors import action_generator, hazard_generator

Progress = Callable[[int, int], None]  # (states expanded, states found)


@dataclass(frozen=True)
class StateGraph:
    task: GroundTask
    actions: frozenset[str]  # the action schemas of the action set
    hazard_schemas: frozenset[str]
    states: list[int]  # the encoded state of every id
    ids: dict[int, int] = field(repr=False)
    edge_offsets: array = field(repr=False)  # edges of state i: edge_offsets[i]..edge_offsets[i+1]
    edge_action: array = field(repr=False)  # ground action index of each edge
    edge_target: array = field(repr=False)
    hazard_offsets: array = field(repr=False)
    hazard_index: array = field(repr=False)  # ground hazard index of each hazard transition
    hazard_target: array = field(repr=False)
    starts: tuple[int, ...]
    expanded: int  # states whose successors were generated
    complete: bool

    def __len__(self) -> int:
        return len(self.states)

    @property
    def n_edges(self) -> int:
        return len(self.edge_target)

    @property
    def n_hazards(self) -> int:
        return len(self.hazard_target)

    def edges(self, i: int) -> range:
        return range(self.edge_offsets[i], self.edge_offsets[i + 1])

    def hazards(self, i: int) -> range:
        return range(self.hazard_offsets[i], self.hazard_offsets[i + 1])

    @cached_property
    def edge_source(self) -> array:
        src = array("i", bytes(4 * len(self.edge_target)))
        off = self.edge_offsets
        for i in range(len(off) - 1):
            for k in range(off[i], off[i + 1]):
                src[k] = i
        return src

    @cached_property
    def reverse(self) -> tuple[array, array]:
        """Incoming edges in compressed rows: ``(offsets, forward edge indices)``."""
        n = len(self.states)
        count = array("i", bytes(4 * (n + 1)))
        for t in self.edge_target:
            count[t + 1] += 1
        for i in range(n):
            count[i + 1] += count[i]
        fill = array("i", count)
        into = array("i", bytes(4 * len(self.edge_target)))
        for k, t in enumerate(self.edge_target):
            into[fill[t]] = k
            fill[t] += 1
        return count, into

    @cached_property
    def edge_schema(self) -> list[str]:
        acts = self.task.actions
        return [acts[a].schema for a in self.edge_action]

    # ------------------------------------------------------------ networkx views

    def digraph(self):
        """S_Act as a networkx DiGraph: nodes are state ids (attribute ``state``: the fluent
        atoms), each edge carries ``actions``, the ground actions leading along it."""
        import networkx as nx

        g = nx.DiGraph()
        g.add_nodes_from((i, {"state": s}) for i, s in enumerate(self.states))
        acts = self.task.actions
        for i in range(self.expanded):
            for k in self.edges(i):
                t = self.edge_target[k]
                label = str(acts[self.edge_action[k]])
                if g.has_edge(i, t):
                    g[i][t]["actions"].append(label)
                else:
                    g.add_edge(i, t, actions=[label])
        return g

    def hazard_digraph(self):
        """H as a networkx DiGraph over the same ids; each edge carries ``hazards``, the ground
        hazards (name, triggers) with that source and consequence."""
        import networkx as nx

        g = nx.DiGraph()
        g.add_nodes_from(range(len(self.states)))
        hz = self.task.hazards
        for i in range(self.expanded):
            for k in self.hazards(i):
                h = hz[self.hazard_index[k]]
                t = self.hazard_target[k]
                entry = (str(h), None if h.triggers is None else tuple(sorted(h.triggers)))
                if g.has_edge(i, t):
                    g[i][t]["hazards"].append(entry)
                else:
                    g.add_edge(i, t, hazards=[entry])
        return g


class _Builder:
    """The arrays of a state graph while it is explored: states by id, edges and hazards in rows."""

    def __init__(self, starts: Iterable[int]):
        self.states: list[int] = []
        self.ids: dict[int, int] = {}
        self.start_ids = tuple(self.id(s) for s in starts)
        self.e_off, self.e_act, self.e_tgt = array("i", [0]), array("i"), array("i")
        self.h_off, self.h_idx, self.h_tgt = array("i", [0]), array("i"), array("i")

    def id(self, state: int) -> int:
        """The id of ``state``, numbering it when it is new."""
        j = self.ids.get(state)
        if j is None:
            j = self.ids[state] = len(self.states)
            self.states.append(state)
        return j

    def expand(self, s: int, true: list[int], succ, hazard_gen, act_schema: list[str],
               hazards: tuple, bound: dict[int, frozenset[int]]) -> None:
        """The row of action edges and the row of hazard transitions of state ``s``.

        ``bound``: for a ground hazard bound to its triggers' arguments, the ground
        actions it strikes on."""
        names = set()
        start = len(self.e_act)
        ids, states, e_act, e_tgt = self.ids, self.states, self.e_act, self.e_tgt
        for a, t in succ(s, true):
            j = ids.get(t)  # self.id(t), inlined: this is the hot loop
            if j is None:
                j = ids[t] = len(states)
                states.append(t)
            e_act.append(a)
            e_tgt.append(j)
            names.add(act_schema[a])
        self.e_off.append(len(e_tgt))
        found = hazard_gen(s, true)
        if found:
            seen = set()
            for h, t in found:
                hz = hazards[h]
                # a triggered hazard is recorded only where one of its triggers is applicable
                if not hz.counts_before_any(names) or (hz.schema, t) in seen:
                    continue
                if h in bound and hz.triggers is not None and bound[h].isdisjoint(e_act[start:]):
                    continue  # none of the groundings of its triggers it is bound to is applicable
                seen.add((hz.schema, t))
                self.h_idx.append(h)
                self.h_tgt.append(self.id(t))
        self.h_off.append(len(self.h_tgt))

    def pad(self, expanded: int) -> None:
        """States past the limit keep no edges: every id gets an (empty) row."""
        for _ in range(expanded, len(self.states)):
            self.e_off.append(len(self.e_tgt))
            self.h_off.append(len(self.h_tgt))


def explore(task: GroundTask, actions: frozenset[str], starts: Iterable[int],
            hazard_schemas: frozenset[str], limit: int | None = None,
            progress: Progress | None = None, every: int = 20_000) -> StateGraph:
    """The states reachable from ``starts`` by the actions and hazards, with their edges.

    Stops once more than ``limit`` states are known (the graph is then incomplete).
    ``progress`` is called every ``every`` expanded states.
    """
    succ = action_generator(task, actions)
    hazard_gen = hazard_generator(task, hazard_schemas)
    true_atoms = task.encoding.true_atoms
    act_schema = [a.schema for a in task.actions]
    b = _Builder(starts)
    bound = task.bound_actions
    i = 0
    while i < len(b.states):
        if limit is not None and len(b.states) > limit:
            break
        s = b.states[i]
        b.expand(s, true_atoms(s), succ, hazard_gen, act_schema, task.hazards, bound)
        i += 1
        if progress is not None and i % every == 0:
            progress(i, len(b.states))
    complete = i == len(b.states)
    b.pad(i)
    if progress is not None:
        progress(i, len(b.states))
    return StateGraph(task, frozenset(actions), frozenset(hazard_schemas), b.states, b.ids, b.e_off, b.e_act,
                      b.e_tgt, b.h_off, b.h_idx, b.h_tgt, b.start_ids, i, complete)
