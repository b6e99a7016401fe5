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

While few states wait to be expanded (the first levels) they are expanded one at a
time; once many do, a block of them at once with numpy (``packed.py``: states as
64-bit words, every operator a row of masks), which numbers the states and fills
the rows exactly as one at a time would (tests/analysis/test_packed.py).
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
        """The source state of every edge."""
        import numpy as np

        rows = np.diff(np.frombuffer(self.edge_offsets, dtype=np.int32))
        return _ints(np.repeat(np.arange(len(rows), dtype=np.int32), rows))

    @cached_property
    def reverse(self) -> tuple[array, array]:
        """Incoming edges in compressed rows: ``(offsets, forward edge indices)``, each row's
        edges in increasing order."""
        import numpy as np

        target = np.frombuffer(self.edge_target, dtype=np.int32)
        count = np.zeros(len(self.states) + 1, dtype=np.int64)
        count[1:] = np.cumsum(np.bincount(target, minlength=len(self.states)))
        return _ints(count), _ints(np.argsort(target, kind="stable"))

    @cached_property
    def edge_schema(self) -> list[str]:
        import numpy as np

        names = np.array([a.schema for a in self.task.actions] or [""], dtype=object)
        return names[np.frombuffer(self.edge_action, dtype=np.int32)].tolist()

    # ------------------------------------------------------------ searches
    #
    # Breadth first, a level at a time with numpy: a level's states in the order they were
    # queued, each one's edges in order, and a state reached twice kept where it is first
    # reached -- so the marks, the edges found and the order are those of a first-in
    # first-out search that visits one state at a time.

    def backward(self, goal: bytearray, blocked: bytearray | None = None,
                 blocked_steps: dict[int, set] | None = None) -> tuple[bytearray, list[int]]:
        """States with a walk to a goal state avoiding ``blocked`` states and the steps
        ``blocked_steps`` names at a state (action schemas, or ground actions as ints), and
        the first edge of a shortest such walk from each (-1 at goal states); the search
        starts from the goal states not blocked, in id order (``verdicts._backward``)."""
        import numpy as np

        n = len(self.states)
        stop = _mask(blocked, n)
        mark = np.frombuffer(bytes(goal), dtype=np.uint8).astype(bool) if n else np.zeros(0, dtype=bool)
        if stop is not None:
            mark &= ~stop
        offsets, into = (np.frombuffer(x, dtype=np.int32) for x in self.reverse)
        src = np.frombuffer(self.edge_source, dtype=np.int32)
        edge_ok = self._steps_allowed(blocked_steps)
        toward = _search(np.flatnonzero(mark), mark, offsets, into, src, stop, edge_ok)
        return bytearray(mark.astype(np.uint8).tobytes()), toward

    def forward(self, starts) -> tuple[bytearray, list[int]]:
        """States reachable from ``starts`` by actions, and the edge each was first reached by
        (-1 at the starts; ``verdicts.forward``)."""
        import numpy as np

        mark, first, offsets, target = self._forward_arrays(starts)
        parent = _search(first, mark, offsets, None, target, None, None)
        return bytearray(mark.astype(np.uint8).tobytes()), parent

    def _forward_arrays(self, starts):
        """For a search along the edges from ``starts``: the marks (the starts set), the
        starts in order (once each), the edges' offsets and targets."""
        import numpy as np

        mark = np.zeros(len(self.states), dtype=bool)
        first = np.array(list(dict.fromkeys(starts)), dtype=np.int64)
        mark[first] = True
        return (mark, first, np.frombuffer(self.edge_offsets, dtype=np.int32),
                np.frombuffer(self.edge_target, dtype=np.int32))

    def reach(self, starts, edges: bytearray | None = None,
              extra: dict[int, list[int]] | None = None) -> bytearray:
        """States reachable from ``starts`` by the edges flagged in ``edges`` (all when None)
        and by the ``extra`` transitions (state -> states)."""
        import numpy as np

        n = len(self.states)
        mark, first, offsets, target = self._forward_arrays(starts)
        ok = None if edges is None else np.frombuffer(bytes(edges), dtype=np.uint8).astype(bool)
        if extra:  # rows of the edges taken and the extra transitions together
            pairs = [(u, t) for u in sorted(extra) for t in extra[u]]
            taken = np.arange(len(target)) if ok is None else np.flatnonzero(ok)
            source = np.concatenate((np.frombuffer(self.edge_source, dtype=np.int32)[taken],
                                     np.array([u for u, _ in pairs], dtype=np.int64)))
            target = np.concatenate((target[taken], np.array([t for _, t in pairs], dtype=np.int64)))
            order = np.argsort(source, kind="stable")
            target = target[order]
            offsets = np.zeros(n + 1, dtype=np.int64)
            offsets[1:] = np.cumsum(np.bincount(source, minlength=n))
            ok = None
        _search(first, mark, offsets, None, target, None, ok)
        return bytearray(mark.astype(np.uint8).tobytes())

    def _steps_allowed(self, steps: dict[int, set] | None):
        """Per edge: not a step ``steps`` names at its source (``verdicts._blocks``)."""
        if not steps:
            return None
        import numpy as np

        ok = np.ones(len(self.edge_target), dtype=bool)
        schema, action = self.edge_schema, self.edge_action
        for u, named in steps.items():
            if named and u < len(self.edge_offsets) - 1:
                for k in range(self.edge_offsets[u], self.edge_offsets[u + 1]):
                    if schema[k] in named or action[k] in named:
                        ok[k] = False
        return ok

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


def _mask(flags: bytearray | None, n: int):
    """A bytearray of flags as a numpy bool array (None stays None)."""
    if flags is None:
        return None
    import numpy as np

    return np.frombuffer(bytes(flags), dtype=np.uint8)[:n].astype(bool)


def _search(frontier, mark, offsets, items, other, stop, edge_ok) -> list[int]:
    """Breadth first from ``frontier`` (marked, in queue order): a state's edges are
    ``items[offsets[u]:offsets[u + 1]]`` (the positions themselves when ``items`` is None),
    an edge ``k`` leads to ``other[k]``; states in ``stop`` and edges not in ``edge_ok``
    are not taken.  Marks what it reaches in ``mark``; the edge each state was first
    reached by (-1: not reached, or a start)."""
    import numpy as np

    by = np.full(len(mark), -1, dtype=np.int64)
    frontier = np.asarray(frontier, dtype=np.int64)
    offsets = np.asarray(offsets, dtype=np.int64)
    while len(frontier):
        count = offsets[frontier + 1] - offsets[frontier]
        total = int(count.sum())
        if not total:
            break
        ends = np.cumsum(count)
        r = np.arange(total, dtype=np.int64) + np.repeat(offsets[frontier] - (ends - count), count)
        k = r if items is None else items[r].astype(np.int64)
        u = other[k].astype(np.int64)
        ok = ~mark[u]
        if stop is not None:
            ok &= ~stop[u]
        if edge_ok is not None:
            ok &= edge_ok[k]
        u, k = u[ok], k[ok]
        _, first = np.unique(u, return_index=True)
        first.sort()  # in the order reached
        frontier = u[first]
        mark[frontier] = True
        by[frontier] = k[first]
    return by.tolist()


def _ints(a) -> array:
    """A numpy array of ints as an ``array('i')``."""
    out = array("i")
    out.frombytes(a.astype("i").tobytes())
    return out


class _Builder:
    """The arrays of a state graph while it is explored: states by id, edges and hazards in rows.

    States are expanded in id order, one at a time (``expand``) or a block of consecutive
    ids at once (``blocks().expand``); both number new states in the order they are found:
    by source, a source's action successors in the generator's order, then its hazard
    consequences."""

    def __init__(self, task: GroundTask, actions: frozenset[str], hazard_schemas: frozenset[str],
                 starts: Iterable[int]):
        self.task = task
        self.succ = action_generator(task, actions)
        self.hazard_gen = hazard_generator(task, hazard_schemas)
        self.act_schema = [a.schema for a in task.actions]
        self.bound = task.bound_actions
        self.states: list[int] = []
        self.ids: dict[int, int] = {}
        self.start_ids = tuple(self.id(s) for s in starts)
        self.e_off, self.e_act, self.e_tgt = array("i", [0]), array("i"), array("i")
        self.h_off, self.h_idx, self.h_tgt = array("i", [0]), array("i"), array("i")
        self._blocks = None

    def id(self, state: int) -> int:
        """The id of ``state``, numbering it when it is new."""
        j = self.ids.get(state)
        if j is None:
            j = self.ids[state] = len(self.states)
            self.states.append(state)
        return j

    def expand(self, s: int) -> None:
        """The row of action edges and the row of hazard transitions of state ``s``.

        A ground hazard bound to its triggers' arguments (``task.bound_actions``) is
        recorded only where one of the ground actions it strikes on is applicable."""
        names = set()
        start = len(self.e_act)
        ids, states, e_act, e_tgt, act_schema = self.ids, self.states, self.e_act, self.e_tgt, self.act_schema
        for a, t in self.succ(s):
            j = ids.get(t)  # self.id(t), inlined: this is the hot loop
            if j is None:
                j = ids[t] = len(states)
                states.append(t)
            e_act.append(a)
            e_tgt.append(j)
            names.add(act_schema[a])
        self.e_off.append(len(e_tgt))
        found = self.hazard_gen(s)
        if found:
            seen = set()
            hazards, bound = self.task.hazards, self.bound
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

    def blocks(self):
        """The block expander (``packed.BlockExpander``), made when first needed."""
        if self._blocks is None:
            from .packed import BlockExpander  # numpy, only for graphs that need it

            self._blocks = BlockExpander(self)
        return self._blocks

    def pad(self, expanded: int) -> None:
        """States past the limit keep no edges: every id gets an (empty) row."""
        for _ in range(expanded, len(self.states)):
            self.e_off.append(len(self.e_tgt))
            self.h_off.append(len(self.h_tgt))


BLOCK_FROM = 32  # fewer known states to expand than this: one at a time (a block costs more)


def explore(task: GroundTask, actions: frozenset[str], starts: Iterable[int],
            hazard_schemas: frozenset[str], limit: int | None = None,
            progress: Progress | None = None, every: int = 20_000, block_from: int = BLOCK_FROM) -> StateGraph:
    """The states reachable from ``starts`` by the actions and hazards, with their edges.

    Stops once more than ``limit`` states are known (the graph is then incomplete).
    ``progress`` is called every ``every`` expanded states.  Where at least
    ``block_from`` known states wait to be expanded they are expanded as a block
    (``packed.BlockExpander``), with the same result as one at a time.
    """
    b = _Builder(task, frozenset(actions), frozenset(hazard_schemas), starts)
    i = 0
    while i < len(b.states):
        if limit is not None and len(b.states) > limit:
            break
        if len(b.states) - i >= block_from:
            before = len(b.states)
            k, finder = b.blocks().expand(i, limit)
            if progress is not None:
                # the calls made state by state: at every multiple of ``every`` expanded,
                # the states known then (those found by the block's sources before it)
                for m in range((i // every + 1) * every, i + k + 1, every):
                    progress(m, before + int(finder.searchsorted(m - i)))
            i += k
            continue
        b.expand(b.states[i])
        i += 1
        if progress is not None and i % every == 0:
            progress(i, len(b.states))
    complete = i == len(b.states)
    b._blocks = None  # its copies of the states (it refers to b: a cycle the collector would free later)
    b.pad(i)
    if progress is not None:
        progress(i, len(b.states))
    return StateGraph(task, frozenset(actions), frozenset(hazard_schemas), b.states, b.ids, b.e_off, b.e_act,
                      b.e_tgt, b.h_off, b.h_idx, b.h_tgt, b.start_ids, i, complete)
