"""Search a translated task in process: uniform-cost (A* with the blind heuristic).

The tasks an agent replans on are small (hundreds to a few thousand states):
in process, no new process, no file, the search takes milliseconds.  The
search is optimal, so a plan costs exactly what an optimal planner's costs.
A hazard source to avoid is a set of partial states (``Guard``): no enabled
operator whose schema the guard names is taken in a state it matches, and,
when ``at_goal``, no goal state may match it.  A hazard bound to its trigger's
arguments (a learned one, or a FOND action's other outcome) is a ``StepGuard``: ground
operators, each with the partial states in which taking it may strike.  ``budget`` caps the states
expanded: past it, the caller uses Fast Downward's search on the same task.

A game's searches walk the same states again and again (each replan, each resilience check,
each fewest-hidden plan, the next episode on the same translation), so ``Successors`` numbers
the states it is asked about and keeps each one's successors (``StateTable``): a search
generates a state's successors once, and one that comes back reads them.  What is kept is the
operators' own successors, in the order the decision tree yields them: a search finds the
same plan, expands the same states, with the table full or empty.  A search that has
expanded ``RELAXED_AFTER`` states asks once whether the goal is reachable at all in the
delete relaxation (``Relaxation``); where it is not, there is no plan, and the search says so
then instead of searching on until the space or the budget is exhausted (a cup dropped
where no visible action picks it up: the whole kitchen).
"""

from __future__ import annotations

import contextlib
import heapq
import threading
import time
from dataclasses import dataclass
from operator import itemgetter

from .sas import Fact, Operator

Literal = tuple[int, int, bool]  # (variable, value, holds): var = value, or var != value


class Guard:
    """A hazard to avoid: the partial states where it strikes, indexed by the variable they
    name most often, and the schemas it strikes on (and whether in a goal state)."""

    def __init__(self, schemas: frozenset[str], at_goal: bool, partial_states: tuple[tuple[Literal, ...], ...]):
        self.schemas, self.at_goal, self.partial_states = schemas, at_goal, partial_states
        positive = [p for p in partial_states if all(holds for _, _, holds in p)]
        self.tree = _node([(tuple(sorted((v, x) for v, x, _ in p)), 0, True) for p in positive])
        self.rest = [p for p in partial_states if not all(holds for _, _, holds in p)]

    def matches(self, state: tuple[int, ...]) -> bool:
        return any(reached(self.tree, state)) or any(
            all((state[v] == x) is holds for v, x, holds in p) for p in self.rest)


@dataclass(frozen=True)
class Found:
    operators: tuple[int, ...] | None  # None: no plan (the whole space searched)
    cost: int
    expanded: int
    exhausted_budget: bool = False


class Successors:
    """The applicable operators of a state: a decision tree over the preconditions'
    variables (Fast Downward's successor generator), so no inapplicable operator is tried;
    and the table of the states searched so far with their successors (``table``)."""

    KEPT = 100_000  # states numbered in a table before a search starts it afresh (~35 MB)

    def __init__(self, operators: list[tuple[int, Operator]], n_vars: int):
        items = []
        for i, o in operators:
            pre = tuple(sorted(dict(o.precondition).items()))
            items.append((pre, 0, (i, tuple((e.conditions, e.var, e.post) for e in o.effects))))
        self.root = _node(items)
        self._kept = StateTable(self.root)
        self._lock = threading.Lock()  # one search at a time reads and fills the table
        self._items, self._relaxed = items, None  # the relaxation, built when first asked

    def of(self, state: tuple[int, ...]):
        for here in reached(self.root, state):
            yield from here

    def reachable(self, init: tuple[int, ...], goal: tuple[Literal, ...]) -> bool:
        """Can ``goal`` hold in the delete relaxation from ``init`` (``Relaxation``)?  False
        proves that no operator sequence reaches it."""
        if self._relaxed is None:
            self._relaxed = Relaxation(self._items)
        return self._relaxed.reachable(init, goal)

    @contextlib.contextmanager
    def table(self):
        """The kept table for one search; a table of its own for a search that starts while
        another holds it (the Manager's concurrent task plans too)."""
        if not self._lock.acquire(blocking=False):
            yield StateTable(self.root)
            return
        try:
            if len(self._kept.states) > self.KEPT:
                self._kept = StateTable(self.root)
            yield self._kept
        finally:
            self._lock.release()


class Relaxation:
    """Reachability in the delete relaxation: from the facts of a state, every operator whose
    precondition facts are reached adds its effects' facts (a conditional one as if its
    condition held: more, never fewer), until nothing new is added.  A goal literal var = x
    holds if that fact is reached; var != x if the variable has no value at the start, or
    another of its values is reached.  A goal that does not hold there has no plan."""

    def __init__(self, items: list):
        self.needs: list[int] = []  # per operator: its precondition facts
        self.adds: list[tuple[tuple[int, int], ...]] = []
        self.wanted: dict[tuple[int, int], list[int]] = {}  # fact -> the operators it is a precondition of
        for pre, _, (_, effects) in items:
            k = len(self.needs)
            self.needs.append(len(pre))
            self.adds.append(tuple((var, post) for _, var, post in effects))
            for fact in pre:
                self.wanted.setdefault(fact, []).append(k)
        self.free = [k for k, n in enumerate(self.needs) if n == 0]

    def reachable(self, init: tuple[int, ...], goal: tuple[Literal, ...]) -> bool:
        reached = {(v, x) for v, x in enumerate(init) if x >= 0}
        missing = list(self.needs)
        queue = list(reached)
        for k in self.free:
            queue.extend(f for f in self.adds[k] if f not in reached)
            reached.update(self.adds[k])
        wanted, adds = self.wanted, self.adds
        while queue:
            for k in wanted.get(queue.pop(), ()):
                missing[k] -= 1
                if not missing[k]:
                    for f in adds[k]:
                        if f not in reached:
                            reached.add(f)
                            queue.append(f)
        values: dict[int, set[int]] = {}
        for v, x in reached:
            values.setdefault(v, set()).add(x)
        return all((v, x) in reached if holds else init[v] < 0 or bool(values.get(v, set()) - {x})
                   for v, x, holds in goal)


class StateTable:
    """States numbered as a search meets them, and each expanded state's successors: a flat
    tuple (operator, successor's number, ...) in the order the decision tree yields them."""

    def __init__(self, root: tuple):
        self.root = root
        self.ids: dict[tuple[int, ...], int] = {}
        self.states: list[tuple[int, ...]] = []
        self.out: list[tuple[int, ...] | None] = []  # None: not generated yet

    def number(self, state: tuple[int, ...]) -> int:
        u = self.ids.get(state)
        if u is None:
            u = self.ids[state] = len(self.states)
            self.states.append(state)
            self.out.append(None)
        return u

    def successors(self, u: int) -> tuple[int, ...]:
        """(operator, successor's number, ...) of state ``u``, generated the first time asked."""
        out = self.out[u]
        if out is not None:
            return out
        s = self.states[u]
        ids, states, outs, found = self.ids, self.states, self.out, []
        stack = [self.root]
        while stack:  # ``reached``, inline: its entries in the same order
            var, children, skip, here = stack.pop()
            if var >= 0:
                child = children.get(s[var])
                if child is not None:
                    stack.append(child)
                if skip is not None:
                    stack.append(skip)
            for i, effects in here:
                t = list(s)
                for conds, v, post in effects:
                    if not conds or all(s[w] == x for w, x in conds):
                        t[v] = post
                t = tuple(t)
                n = ids.get(t)
                if n is None:
                    n = ids[t] = len(states)
                    states.append(t)
                    outs.append(None)
                found += (i, n)
        out = outs[u] = tuple(found)
        return out


def reached(root: tuple, state: tuple[int, ...]):
    """The non-empty entry lists of the decision-tree nodes ``state`` reaches (``_node``)."""
    stack = [root]
    while stack:
        var, children, skip, here = stack.pop()
        if here:
            yield here
        if var < 0:
            continue
        child = children.get(state[var])
        if child is not None:
            stack.append(child)
        if skip is not None:
            stack.append(skip)


def _node(items: list) -> tuple:
    """(variable, child per value, child for operators that do not care, operators here)."""
    here, rest = [], []
    for item in items:  # one pass (a large grid's first build took 2 s)
        if item[1] == len(item[0]):
            here.append(item[2])
        else:
            rest.append(item)
    if not rest:
        return (-1, None, None, here)
    var = min(pre[pos][0] for pre, pos, _ in rest)
    by_value: dict[int, list] = {}
    skip = []
    for item in rest:
        pre, pos, e = item
        v, x = pre[pos]
        if v == var:
            same = by_value.get(x)
            if same is None:
                same = by_value[x] = []
            same.append((pre, pos + 1, e))
        else:
            skip.append(item)
    return (var, {x: _node(lst) for x, lst in by_value.items()}, _node(skip) if skip else None, here)


class StepGuard:
    """A hazard bound to its trigger's arguments: which operators it forbids in a state.
    Each entry is a partial state and the operators (ground triggers) not to be taken
    where it holds; the entries' positive literals make a decision tree (``_node``, as the
    successor generator's), so a state meets only the entries it may match."""

    def __init__(self, entries: tuple[tuple[tuple[Literal, ...], frozenset[int]], ...]):
        merged: dict[tuple, set[int]] = {}
        for partial, ops in entries:
            merged.setdefault(tuple(sorted(set(partial))), set()).update(ops)
        self.entries = tuple((p, frozenset(ops)) for p, ops in merged.items())
        self.tree = _node([(tuple(sorted({(v, x) for v, x, holds in p if holds})), 0,
                            (tuple((v, x) for v, x, holds in p if not holds), ops)) for p, ops in self.entries])

    def blocked(self, state: tuple[int, ...]) -> set[int]:
        out: set[int] = set()
        for here in reached(self.tree, state):
            for negative, ops in here:
                if all(state[v] != x for v, x in negative):
                    out |= ops
        return out


RELAXED_AFTER = 1_000  # states expanded before a search asks whether the delete relaxation reaches the goal


def uniform_cost(init: tuple[int, ...], goal: tuple[Literal, ...], successors: Successors, costs: dict[int, int],
                 schema_of: dict[int, str], guards: tuple[Guard, ...], budget: int,
                 deadline: float | None = None, step_guards: tuple[StepGuard, ...] = ()) -> Found:
    """The cheapest operator sequence from ``init`` to a state where ``goal`` holds."""
    is_goal = _goal_test(goal, guards)
    with successors.table() as table:
        states, after = table.states, table.successors
        start = table.number(init)
        best = {start: 0}
        parent: dict[int, tuple[int, int] | None] = {start: None}
        frontier = [(0, 0, start)]
        tie, expanded = 0, 0
        pop, push = heapq.heappop, heapq.heappush
        while frontier:
            g, _, u = pop(frontier)
            if g > best[u]:
                continue
            s = states[u]
            if is_goal(s):
                return Found(_path(parent, u), g, expanded)
            expanded += 1
            if expanded > budget or (deadline is not None and expanded % 256 == 0 and time.monotonic() > deadline):
                return Found(None, 0, expanded, exhausted_budget=True)
            if expanded == RELAXED_AFTER and not successors.reachable(init, goal):
                return Found(None, 0, expanded)  # no plan: it would only have searched on to say so
            blocked = set().union(*(x.schemas for x in guards if x.matches(s))) if guards else ()
            banned = set().union(*(x.blocked(s) for x in step_guards)) if step_guards else ()
            pairs = iter(after(u))
            for i, t in zip(pairs, pairs):
                if blocked and schema_of[i] in blocked or i in banned:
                    continue
                cost = g + costs[i]
                if cost < best.get(t, cost + 1):
                    best[t] = cost
                    parent[t] = (u, i)
                    tie += 1
                    push(frontier, (cost, tie, t))
        return Found(None, 0, expanded)


def _goal_test(goal: tuple[Literal, ...], guards: tuple[Guard, ...]):
    """Does a state satisfy ``goal`` and match no guard that holds at the goal?"""
    held = [(v, x) for v, x, holds in goal if holds]
    other = tuple((v, x) for v, x, holds in goal if not holds)
    at_goal = tuple(g for g in guards if g.at_goal)
    if held:
        get, want = itemgetter(*(v for v, _ in held)), tuple(x for _, x in held)
        if len(held) == 1:
            want = want[0]
    else:
        get, want = (lambda s: ()), ()
    if not other and not at_goal:
        return lambda s: get(s) == want
    return lambda s: get(s) == want and all(s[v] != x for v, x in other) and not any(g.matches(s) for g in at_goal)


def _path(parent: dict, s: int) -> tuple[int, ...]:
    out = []
    while parent[s] is not None:
        s, i = parent[s]
        out.append(i)
    return tuple(reversed(out))
