"""The in-process search's state table (search.StateTable): the successors it keeps change no
search -- the same plan, cost and expansions with the table empty, warm from other searches,
held by another search (a table of its own), or started afresh past ``Successors.KEPT``."""

from __future__ import annotations

import itertools

import pytest

from antifragile_pddl.planning import search
from antifragile_pddl.planning.sas import Operator, SasEffect
from antifragile_pddl.planning.search import Guard, Successors, uniform_cost

N = 5  # a row of N cells (variable 0), a key picked up in cell 2 (variable 1), a door opened with it (variable 2)


def operators() -> list[tuple[int, Operator]]:
    ops = []
    for a, b in itertools.chain(((a, a + 1) for a in range(N - 1)), ((a + 1, a) for a in range(N - 1))):
        ops.append(Operator(f"walk c{a} c{b}", (), (SasEffect((), 0, a, b),), 1))
        ops.append(Operator(f"run c{a} c{b}", ((2, 1),), (SasEffect((), 0, a, b),), 1))  # behind the door
    ops.append(Operator("take key", ((0, 2),), (SasEffect((), 1, 0, 1),), 1))
    ops.append(Operator("open door", ((1, 1),), (SasEffect((), 2, 0, 1),), 2))
    ops.append(Operator("drop key", (), (SasEffect(((2, 1),), 1, 1, 0),), 0))  # only once the door is open
    return list(enumerate(ops))


GUARD = Guard(frozenset({"walk"}), False, (((0, 3, True),),))  # no walking on from cell 3
QUERIES = [((0, 0, 0), ((0, N - 1, True),), ()), ((0, 0, 0), ((2, 1, True), (1, 0, True)), ()),
           ((N - 1, 0, 0), ((0, 0, True),), (GUARD,)), ((1, 1, 0), ((0, 4, True), (1, 1, False)), (GUARD,)),
           ((0, 0, 0), ((0, 9, True),), ())]  # the last unreachable: the whole space searched


def searches(succ: Successors, ops, queries=QUERIES) -> list[search.Found]:
    costs = {i: o.cost for i, o in ops}
    schema_of = {i: o.schema for i, o in ops}
    return [uniform_cost(init, goal, succ, costs, schema_of, guards, 10_000) for init, goal, guards in queries]


def test_a_warm_or_held_table_changes_no_search():
    ops = operators()
    alone = [searches(Successors(ops, 3), ops, [q])[0] for q in QUERIES]  # each on a table of its own
    warm = Successors(ops, 3)
    assert searches(warm, ops) == searches(warm, ops) == alone
    assert alone[0].operators is not None and alone[4].operators is None
    assert len(warm._kept.states) > 0
    with warm.table() as held:  # another search holds the kept table: this one gets its own
        assert held is warm._kept
        assert searches(warm, ops) == alone
        assert warm._kept is held


def test_a_table_past_its_size_starts_afresh(monkeypatch):
    ops = operators()
    succ = Successors(ops, 3)
    expected = searches(succ, ops)
    monkeypatch.setattr(Successors, "KEPT", 3)
    kept = succ._kept
    assert len(kept.states) > 3
    assert searches(succ, ops) == expected
    assert succ._kept is not kept


@pytest.mark.parametrize("state", [(0, 0, 0), (2, 0, 0), (2, 1, 1), (-1, 1, 1)])
def test_the_table_lists_the_decision_trees_successors_in_its_order(state):
    ops = operators()
    succ = Successors(ops, 3)
    table = search.StateTable(succ.root)
    found = table.successors(table.number(state))
    expected = []
    for i, effects in succ.of(state):
        t = list(state)
        for conds, var, post in effects:
            if not conds or all(state[v] == x for v, x in conds):
                t[var] = post
        expected += [i, table.number(tuple(t))]
    assert list(found) == expected


def test_a_goal_the_delete_relaxation_cannot_reach_stops_the_search_early(monkeypatch):
    ops = operators()
    succ = Successors(ops, 3)
    assert succ.reachable((0, 0, 0), ((2, 1, True), (1, 0, True)))  # take the key, open, drop it
    assert succ.reachable((0, 0, 0), ((0, 0, False),)) and succ.reachable((-1, 0, 0), ((0, 0, False),))
    assert not succ.reachable((0, 0, 0), ((0, 9, True),))
    assert not Successors([(i, o) for i, o in ops if o.schema != "take"], 3).reachable((0, 0, 0), ((2, 1, True),))
    full = searches(Successors(ops, 3), ops)
    monkeypatch.setattr(search, "RELAXED_AFTER", 1)
    early = searches(Successors(ops, 3), ops)
    assert early[:4] == full[:4]  # reachable in the relaxation: searched as before
    assert early[4] == search.Found(None, 0, 1) and full[4].operators is None and full[4].expanded > 1
