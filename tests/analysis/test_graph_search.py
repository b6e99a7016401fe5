"""StateGraph's searches (a level at a time, numpy), which the verdicts use, against the
state-by-state searches they replaced (kept here as the reference).

``backward``, ``forward`` and ``reach`` must give what ``reference_backward``,
``reference_forward`` and ``reference_ends`` give -- the same marks and the same first
edges, which the witnesses' plans are read from -- on the goal states, bad states and bad
steps of real missions and on random blocked sets.
"""

from __future__ import annotations

import random
from collections import deque

import pytest

from antifragile_pddl.analysis import verdicts
from antifragile_pddl.analysis.graph import explore
from test_packed import SYSTEMS, benchmark_system

SEARCHED = {name: SYSTEMS[name] for name in ("odd", "robot", "gripper", "blocks")}
SEARCHED.update({  # FOND outcomes as hazards bound to their action's arguments, small graphs
    "triangle-tireworld-fond": lambda: benchmark_system("fond/triangle-tireworld/p02.pddl"),
    "doors-fond": lambda: benchmark_system("fond/doors/p05.pddl"),
    "faults-fond": lambda: benchmark_system("fond/faults-ipc08/p05.pddl"),
})


def reference_backward(graph, goal, blocked=None, blocked_steps=None):
    """States with a walk to a goal avoiding ``blocked`` states and steps, breadth first one
    state at a time, and the first edge of a shortest such walk from each."""
    n = len(graph)
    mark = bytearray(n)
    toward = [-1] * n
    offsets, into = graph.reverse
    src, schema, action = graph.edge_source, graph.edge_schema, graph.edge_action
    queue = deque()
    for v in range(n):
        if goal[v] and not (blocked and blocked[v]):
            mark[v] = 1
            queue.append(v)
    while queue:
        v = queue.popleft()
        for r in range(offsets[v], offsets[v + 1]):
            k = into[r]
            u = src[k]
            if mark[u] or (blocked and blocked[u]):
                continue
            if blocked_steps and verdicts._blocks(blocked_steps.get(u, ()), schema[k], action[k]):
                continue
            mark[u] = 1
            toward[u] = k
            queue.append(u)
    return mark, toward


def reference_forward(graph, starts):
    mark = bytearray(len(graph))
    parent = [-1] * len(graph)
    queue = deque()
    for s in starts:
        if not mark[s]:
            mark[s] = 1
            queue.append(s)
    off, tgt = graph.edge_offsets, graph.edge_target
    while queue:
        u = queue.popleft()
        for k in range(off[u], off[u + 1]):
            v = tgt[k]
            if not mark[v]:
                mark[v] = 1
                parent[v] = k
                queue.append(v)
    return mark, parent


def reference_ends(ms, starts):
    g, cor = ms.graph, ms.cor
    hz = g.task.hazards
    seen = bytearray(len(g))
    queue = deque(c for c in starts if cor[c])
    for c in queue:
        seen[c] = 1
    while queue:
        u = queue.popleft()
        steps = [k for k in g.edges(u) if cor[g.edge_target[k]]]
        taken = [g.task.actions[g.edge_action[k]] for k in steps]
        nxt = [g.edge_target[k] for k in steps]
        for h, t, fatal in ms.at.get(u, ()):
            if not fatal and (hz[h].counts_at(None) or any(hz[h].strikes_on(a) for a in taken)):
                nxt.append(t)
        for v in nxt:
            if not seen[v]:
                seen[v] = 1
                queue.append(v)
    return [i for i in range(len(g)) if seen[i] and ms.goal[i]]


@pytest.mark.parametrize("name", sorted(SEARCHED))
def test_searches_are_the_verdicts_searches(name):
    system = SEARCHED[name]()
    task = system.ground
    rnd = random.Random(name)
    checked = 0
    for choice in (system.visible_only(), system.everything()):
        starts = [system.start_state(ms, choice) for ms in system.missions]
        g = explore(task, choice.actions, [s for s in starts if s is not None],
                    frozenset(h.name for h in system.hazards), limit=20_000)
        if not g.complete:
            continue
        for spec, s in zip(system.missions, starts):
            if s is None:
                continue
            ms = verdicts._Mission(g, task.condition(spec.goal), spec.hazards)
            ids = [g.ids[s]] + rnd.sample(range(len(g)), min(3, len(g)))
            random_blocked = bytearray(rnd.random() < 0.2 for _ in range(len(g)))
            random_steps = {u: {rnd.choice(sorted(g.actions))} for u in rnd.sample(range(len(g)), len(g) // 5)}
            for blocked, steps in ((None, None), (ms.bad, ms.bad_steps), (ms.hazardous, ms.hazard_steps),
                                   (random_blocked, None), (None, random_steps), (random_blocked, random_steps)):
                assert g.backward(ms.goal, blocked, steps) == reference_backward(g, ms.goal, blocked, steps)
                assert verdicts._backward(g, ms.goal, blocked, steps) == g.backward(ms.goal, blocked, steps)
            assert g.forward(ids) == reference_forward(g, ids) == verdicts.forward(g, ids)
            assert verdicts._ends(ms, ids) == reference_ends(ms, ids)  # verdicts._ends is StateGraph.reach's
            checked += 1
    assert checked, "no complete graph to search"
