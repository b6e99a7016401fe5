"""The outcome graph of a mission: the nondeterministic state graph deep resilience and
the policies are computed on (``deep.py``, ``policy_search.py``).

The graph (``explore_outcomes``) holds the states reachable
from a mission's starts.  For each state s that is not a goal state and each ground
action a of the action set applicable in s (Act_v following the visibility of s, as
everywhere in the analysis), the *outcome set* of the step (s, a) follows the
environment (``environment/__init__.py``) and the hazard-trigger convention:

- a's own successor a(s), always first;
- the consequence h(s) of every ground hazard h that strikes when a is executed in s
  (``GroundHazard.strikes_on``): a triggered hazard replaces the action's effect and
  applies to the state before it;
- the consequence h(t) of every unrestricted ground hazard h whose source holds in
  t = a(s): a hazard without triggers strikes after any step, in the state the step
  led to, so it counts at every state of a path, the goal state included (the step
  that reaches the goal can be thrown off it).

One hazard per step, as in the environment: a hazard's consequence is not struck again
before the next step.  The start counts as the one-step analysis counts it: the
*initial states* of a mission are its starts and the consequences of the unrestricted
hazards whose source holds there (each of those is one hazard already).  Goal states
end the mission and are not expanded.
"""

from __future__ import annotations

from array import array
from dataclasses import dataclass, field
from functools import cached_property
from typing import Iterable

from .encoding import Condition
from .ground import GroundTask
from .graph import Progress
from .relevance import Relevance
from .successor_index import IndexedSuccessors


@dataclass(frozen=True)
class OutcomeGraph:
    """The nondeterministic state graph of one mission: steps (s, a) with their outcome sets.

    States are numbered in the order found; the steps of state i are
    ``steps(i)``, the outcomes of step k ``outcomes(k)``, the first of which is the
    action's own successor (``outcome_hazard`` -1; a hazard outcome names its ground
    hazard).  Goal states and states past the state limit have no steps.
    """

    task: GroundTask
    states: list[int]  # the encoded state of every id
    ids: dict[int, int] = field(repr=False)
    goal: bytearray = field(repr=False)
    step_offsets: array = field(repr=False)
    step_action: array = field(repr=False)  # ground action index of each step
    outcome_offsets: array = field(repr=False)
    outcome_target: array = field(repr=False)
    outcome_hazard: array = field(repr=False)  # ground hazard index of each outcome, -1: the action's own
    starts: tuple[int, ...]
    arrivals: tuple[tuple[int, ...], ...]  # per start: the consequences of the unrestricted hazards there
    expanded: int  # states whose steps were generated (goal states count as expanded)
    complete: bool
    relevance: Relevance | None = field(default=None, repr=False)  # states merged by their relevant parts
    origins: tuple[int, ...] = ()  # the encoded start states given (before merging)

    @property
    def merged(self) -> bool:
        """Some states stand for others (their relevant parts, ``relevance.py``)."""
        return self.relevance is not None and self.relevance.merged

    def __len__(self) -> int:
        return len(self.states)

    @property
    def n_steps(self) -> int:
        return len(self.step_action)

    @property
    def n_outcomes(self) -> int:
        return len(self.outcome_target)

    def steps(self, i: int) -> range:
        return range(self.step_offsets[i], self.step_offsets[i + 1])

    def outcomes(self, k: int) -> range:
        return range(self.outcome_offsets[k], self.outcome_offsets[k + 1])

    @property
    def initial(self) -> tuple[int, ...]:
        """The initial states: the starts and the consequences of the hazards at them."""
        return tuple(dict.fromkeys((*self.starts, *(t for ts in self.arrivals for t in ts))))

    @cached_property
    def step_source(self) -> array:
        src = array("i", bytes(4 * self.n_steps))
        off = self.step_offsets
        for i in range(len(self.states)):
            for k in range(off[i], off[i + 1]):
                src[k] = i
        return src

    @cached_property
    def frontier(self) -> bytearray:
        """The states found but not expanded, the goal states aside."""
        out = bytearray(len(self.states))
        for i in range(self.expanded, len(self.states)):
            out[i] = not self.goal[i]
        return out

    @cached_property
    def reverse_all(self) -> tuple[array, array]:
        """For each state, the steps having it among their outcomes (compressed rows)."""
        return self._reverse(own_only=False)

    @cached_property
    def reverse_own(self) -> tuple[array, array]:
        """For each state, the steps whose own successor it is (compressed rows)."""
        return self._reverse(own_only=True)

    def _reverse(self, own_only: bool) -> tuple[array, array]:
        """Steps by outcome state, in compressed rows (a counting sort: no comparisons)."""
        off, tgt, n = self.outcome_offsets, self.outcome_target, len(self.states)
        entries = array("i", (off[k] for k in range(self.n_steps))) if own_only else range(len(tgt))
        count = array("i", bytes(4 * (n + 1)))
        for j in entries:
            count[tgt[j] + 1] += 1
        for i in range(n):
            count[i + 1] += count[i]
        fill = array("i", count)
        into = array("i", bytes(4 * count[n]))
        step = self.outcome_step
        for j in entries:
            t = tgt[j]
            into[fill[t]] = step[j]
            fill[t] += 1
        return count, into

    @cached_property
    def outcome_step(self) -> array:
        """The step of each outcome."""
        out = array("i", bytes(4 * len(self.outcome_target)))
        off = self.outcome_offsets
        for k in range(self.n_steps):
            for j in range(off[k], off[k + 1]):
                out[j] = k
        return out


class OutcomeBuilder:
    """The arrays of an outcome graph while it is explored."""

    def __init__(self, task: GroundTask, actions: frozenset[str], hazards: frozenset[str], goal: Condition,
                 merge: bool = False):
        self.task, self.goal_condition = task, goal
        self.relevance = Relevance(task, actions, hazards, goal) if merge else None
        # no projection where no state can lose a bit (every bit read from every field value)
        self.project = self.relevance.project if self.relevance is not None and not self.relevance.trivial else None
        self.succ = IndexedSuccessors(task, ((i, a.pre, a.effect) for i, a in enumerate(task.actions)
                                             if a.schema in actions))
        chosen = [(i, h) for i, h in enumerate(task.hazards) if h.schema in hazards]
        self.triggered = IndexedSuccessors(task, ((i, h.source, h.effect) for i, h in chosen
                                                  if not h.counts_at(None)))
        after = [(i, h.source, h.effect) for i, h in chosen if h.counts_at(None)]
        self.unrestricted = IndexedSuccessors(task, after) if after else None
        self._triggered_ids = [i for i, h in chosen if not h.counts_at(None)]
        self._after: dict[int, list[tuple[int, int]]] = {}
        self._strikes: dict[tuple[int, int], bool] = {}
        self._striking: dict[int, frozenset[int]] = {}
        self._by_schema: dict[str, frozenset[int]] | None = None  # schema -> triggered hazards not bound there
        self._by_grounding: dict[tuple[str, tuple[str, ...]], frozenset[int]] = {}
        self.states: list[int] = []
        self.ids: dict[int, int] = {}
        self.goal = bytearray()
        self.s_off, self.s_act = array("i", [0]), array("i")
        self.o_off, self.o_tgt, self.o_hz = array("i", [0]), array("i"), array("i")

    def id(self, state: int) -> int:
        if self.project is not None:
            state = self.project(state)
        j = self.ids.get(state)
        if j is None:
            j = self.ids[state] = len(self.states)
            self.states.append(state)
            self.goal.append(self.goal_condition.holds(state))
        return j

    def after(self, state: int) -> list[tuple[int, int]]:
        """(hazard, consequence) of the unrestricted hazards whose source holds in ``state``."""
        if self.unrestricted is None:
            return []
        found = self._after.get(state)
        if found is None:
            found = self._after[state] = self.unrestricted(state)
        return found

    def strikes(self, h: int, a: int) -> bool:
        """``GroundHazard.strikes_on``, asked once per (ground hazard, ground action)."""
        known = self._strikes.get((h, a))
        if known is None:
            known = self._strikes[(h, a)] = self.task.hazards[h].strikes_on(self.task.actions[a])
        return known

    def striking(self, a: int) -> frozenset[int]:
        """The triggered ground hazards that strike on ground action ``a`` (``strikes``):
        those that count at its schema and are not bound to some of its groundings, and
        those bound to this one -- indexed once, not asked hazard by hazard."""
        known = self._striking.get(a)
        if known is None:
            action = self.task.actions[a]
            if self._by_schema is None:
                self._index_striking()
            unbound = self._by_schema.get(action.schema)
            if unbound is None:
                hazards = self.task.hazards
                unbound = self._by_schema[action.schema] = frozenset(
                    h for h in self._triggered_ids if hazards[h].counts_at(action.schema)
                    and (hazards[h].bound is None or action.schema not in hazards[h].bound_schemas))
            known = self._striking[a] = unbound | self._by_grounding.get((action.schema, action.args), frozenset())
        return known

    def _index_striking(self) -> None:
        self._by_schema = {}
        by_grounding: dict[tuple[str, tuple[str, ...]], set[int]] = {}
        for h in self._triggered_ids:
            hz = self.task.hazards[h]
            for schema, args in hz.bound or ():
                if hz.counts_at(schema):
                    by_grounding.setdefault((schema, args), set()).add(h)
        self._by_grounding = {k: frozenset(v) for k, v in by_grounding.items()}

    def steps(self, s: int) -> list[tuple[int, dict[int, int]]]:
        """The steps of encoded state ``s``: (ground action, {outcome state: ground hazard,
        -1 for the action's own successor, which comes first})."""
        out = []
        here = self.triggered(s)
        project = self.project
        if project is not None:  # outcomes by their relevant parts (two may become one)
            here = [(h, project(u)) for h, u in here]
        for a, t in self.succ(s):
            if project is not None:
                t = project(t)
            outs = {t: -1}
            if here:
                strike = self._striking.get(a) or self.striking(a)
                for h, u in here:
                    if u not in outs and h in strike:
                        outs[u] = h
            for h, u in self.after(t):
                outs.setdefault(project(u) if project is not None else u, h)
            out.append((a, outs))
        return out

    def expand(self, i: int, only: int | None = None) -> None:
        """The steps of state ``i`` with their outcome sets (none at a goal state); with
        ``only``, the step of that ground action alone."""
        if not self.goal[i]:
            for a, outs in self.steps(self.states[i]):
                if only is not None and a != only:
                    continue
                self.s_act.append(a)
                for u, h in outs.items():
                    self.o_tgt.append(self.id(u))
                    self.o_hz.append(h)
                self.o_off.append(len(self.o_tgt))
        self.s_off.append(len(self.s_act))

    def graph(self, starts: tuple[int, ...], arrivals: tuple[tuple[int, ...], ...], expanded: int, complete: bool,
              origins: tuple[int, ...]) -> OutcomeGraph:
        return OutcomeGraph(self.task, self.states, self.ids, self.goal, self.s_off, self.s_act, self.o_off,
                            self.o_tgt, self.o_hz, starts, arrivals, expanded, complete, self.relevance, origins)


def explore_outcomes(task: GroundTask, actions: frozenset[str], starts: Iterable[int], hazards: frozenset[str],
                     goal: Condition, limit: int | None = None, progress: Progress | None = None,
                     every: int = 20_000, merge: bool = False) -> OutcomeGraph:
    """The nondeterministic state graph from ``starts`` (encoded states) for one goal.

    ``actions`` and ``hazards`` are schema names (the action set, the hazards that count).
    Stops once more than ``limit`` states are known (the graph is then incomplete).  With
    ``merge`` a state is its relevant part (``relevance.py``): the graph is the exact
    quotient, and its states need not be the ones reached (``OutcomeGraph.merged``).
    """
    b = OutcomeBuilder(task, actions, hazards, goal, merge)
    starts = tuple(starts)
    start_ids = tuple(dict.fromkeys(b.id(s) for s in starts))
    arrivals = tuple(tuple(dict.fromkeys(b.id(t) for _, t in b.after(b.states[c]))) for c in start_ids)
    i = 0
    while i < len(b.states):
        if limit is not None and len(b.states) > limit:
            break
        b.expand(i)
        i += 1
        if progress is not None and i % every == 0:
            progress(i, len(b.states))
    complete = i == len(b.states)
    for _ in range(i, len(b.states)):
        b.s_off.append(len(b.s_act))
    if progress is not None:
        progress(i, len(b.states))
    return b.graph(start_ids, arrivals, i, complete, starts)


def initial_of(task: GroundTask, actions: frozenset[str], hazards: frozenset[str], goal: Condition,
               starts: Iterable[int]) -> list[int]:
    """A mission's initial states: its starts (encoded) and the consequences of the
    unrestricted hazards whose source holds there (the states themselves, in the order found)."""
    b = OutcomeBuilder(task, actions, hazards, goal)
    starts = tuple(starts)
    return list(dict.fromkeys((*starts, *(t for s in starts for _, t in b.after(s)))))
