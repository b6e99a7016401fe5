"""StateGraph's searches (a level at a time, numpy) against the verdicts' own, one state at a time.

``backward``, ``forward`` and ``reach`` must give what ``verdicts._backward``, ``verdicts.forward``
and ``verdicts._ends`` give -- the same marks and the same first edges, which the witnesses'
plans are read from -- on the goal states, bad states and bad steps of real missions and on
random blocked sets.
"""

from __future__ import annotations

import random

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


def ends_by_reach(ms: verdicts._Mission, starts: list[int]) -> list[int]:
    """``verdicts._ends`` by ``StateGraph.reach``: steps into CoR, and the hazards that strike on them."""
    g, cor = ms.graph, ms.cor
    hz = g.task.hazards
    extra = {}
    for u, found in ms.at.items():
        taken = [g.task.actions[g.edge_action[k]] for k in g.edges(u) if cor[g.edge_target[k]]]
        ts = [t for h, t, fatal in found
              if not fatal and (hz[h].counts_at(None) or any(hz[h].strikes_on(a) for a in taken))]
        if ts:
            extra[u] = ts
    seen = g.reach([c for c in starts if cor[c]], bytearray(cor[t] for t in g.edge_target), extra)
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
                assert g.backward(ms.goal, blocked, steps) == verdicts._backward(g, ms.goal, blocked, steps)
            assert g.forward(ids) == verdicts.forward(g, ids)
            assert ends_by_reach(ms, ids) == verdicts._ends(ms, ids)
            checked += 1
    assert checked, "no complete graph to search"
