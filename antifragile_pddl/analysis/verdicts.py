"""Plan and system classification, exactly per the paper's definitions, with witnesses.

Which hazards count where (SPEC section 1).  For a plan P = a_1 .. a_n for (c, g)
with path s_0 = c, s_1, .., s_n: an unrestricted hazard (s_i, t) counts at every
position i, the goal state s_n included; a hazard restricted to triggers T counts
at position i only when i < n and a_{i+1} is one of T (a plan that waits at s_i
or ends there does not trigger it).  A state visited twice counts with every
next action it is left by.

Plans (definitions).  P is *fragile* when some counting hazard (s, t) has no plan
for (t, g); *robust* when no hazard counts on it; *resilient* when every counting
hazard (s, t) has a plan for (t, g).  So for one plan, resilient is exactly "not
fragile", and robust implies resilient.

From plans to the graph.  Let CoR be the states from which some plan reaches a
goal state (a backward search over the action edges).  A counting hazard is
*fatal* when its consequence is not in CoR.  A *bad state* has a fatal
unrestricted hazard; a *bad step* (s, a) leaves s by an action a that triggers a
fatal hazard at s; *hazard states* and *hazard steps* are the same for any
hazard.  A plan is fragile iff its path visits a bad state or takes a bad step,
and robust iff it visits no hazard state and takes no hazard step.

Systems.  Plans are walks: they may revisit states, and there are infinitely
many, but every question reduces to reachability in S_Act:

- *all plans for (c, g) are fragile* iff no walk from c to a goal state avoids the
  bad states and bad steps: a non-fragile plan is exactly such a walk, and a walk
  exists iff a path does.  One backward search from the goal states that are not
  bad, over the edges that are not bad steps and do not touch bad states, gives
  every start with a non-fragile plan.
- *a robust plan exists* likewise, with hazard states and hazard steps removed.
- *every plan for (c, g) is resilient* iff no plan visits a bad state or takes a
  bad step.  A state s lies on some plan iff it is reachable from c and in CoR; a
  step (s, a, s') lies on some plan iff s is reachable from c and s' is in CoR (go
  to s, take a, go on to g).  So it is decided on the states *and edges* that lie
  on some plan, never by enumerating plans.  The edges matter: a triggered hazard
  at s makes only the plans that leave s by a trigger non-resilient.

A mission with no plan at all has all of its (zero) plans fragile and no robust
plan; we count it as *not* resilient, although "every plan is resilient" would
hold vacuously: without this existential reading the paper's corollary
(resilient implies not fragile) fails on unsolvable missions.  A system is
fragile when some start of some mission has only fragile plans, robust when every
start of every mission has a robust plan, resilient when every plan from every
start of every mission is resilient.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Callable, Sequence

from .encoding import Condition
from .ground import GroundAction, GroundTask
from .graph import StateGraph


class Verdict(enum.Enum):
    FRAGILE = "fragile"
    ROBUST = "robust"
    RESILIENT = "resilient"


class WitnessKind(enum.Enum):
    NO_PLAN = "no-plan"  # a start from which no plan reaches the goal
    ALL_PLANS_FRAGILE = "all-plans-fragile"  # shown: a shortest plan and its fatal hazard
    NO_ROBUST_PLAN = "no-robust-plan"  # shown: a shortest plan and a hazard on it
    NON_RESILIENT_PLAN = "non-resilient-plan"  # a plan with a fatal hazard on its path
    ROBUST_PLAN = "robust-plan"  # a robust plan from a start
    HAZARD = "hazard"  # a hazard that counts on a classified plan


@dataclass(frozen=True)
class Properties:
    """The three verdicts; None where a verdict could not be decided (state limit)."""

    fragile: bool | None
    robust: bool | None
    resilient: bool | None

    def as_dict(self) -> dict[str, bool | None]:
        return {"fragile": self.fragile, "robust": self.robust, "resilient": self.resilient}


@dataclass(frozen=True)
class Witness:
    """Evidence for a verdict: a plan (ground action indices) from a start, and a hazard on it.

    ``position`` is the index in the plan's path of the hazard source ``state``;
    ``action`` the plan's next action there (None at the end of the plan);
    ``recoverable`` whether a plan exists from the ``consequence`` to the goal.
    States are encoded states (see ``ground.GroundTask``).
    """

    kind: WitnessKind
    mission: str
    start: int | None
    plan: tuple[int, ...] = ()
    position: int | None = None
    state: int | None = None
    hazard: int | None = None
    action: int | None = None
    consequence: int | None = None
    recoverable: bool | None = None


@dataclass(frozen=True)
class MissionResult:
    name: str
    starts: tuple[int, ...]  # state ids
    ends: tuple[int, ...]  # state ids of the goal states where the mission can end
    properties: Properties
    witnesses: tuple[Witness, ...]
    without_plan: int  # starts from which the goal is unreachable


@dataclass(frozen=True)
class SystemResult:
    properties: Properties
    missions: tuple[MissionResult, ...]

    @property
    def witnesses(self) -> tuple[Witness, ...]:
        return tuple(w for ms in self.missions for w in ms.witnesses)


@dataclass(frozen=True)
class PlanClassification:
    properties: Properties
    path: tuple[int, ...]  # encoded states
    hazards: tuple[Witness, ...]  # every hazard counting on the path


# ---------------------------------------------------------------- searches


def _backward(graph: StateGraph, goal: bytearray, blocked: bytearray | None = None,
              blocked_steps: dict[int, set[str]] | None = None) -> tuple[bytearray, list[int]]:
    """States with a walk to a goal state avoiding ``blocked`` states and steps, and the
    first edge of a shortest such walk from each (-1 at goal states): ``StateGraph.backward``
    (a level at a time; tests/analysis/test_graph_search.py keeps the state-by-state search
    it replaced and compares the two)."""
    return graph.backward(goal, blocked, blocked_steps)


def _blocks(steps, schema: str, action: int) -> bool:
    """Is a step (its schema, its ground action) among ``steps`` (names and ground actions)?"""
    return schema in steps or action in steps


def forward(graph: StateGraph, starts: Sequence[int]) -> tuple[bytearray, list[int]]:
    """States reachable from ``starts`` by actions, and the edge each was first reached by
    (``StateGraph.forward``)."""
    return graph.forward(starts)


def goal_states(graph: StateGraph, goal: Condition) -> bytearray:
    out = bytearray(len(graph))
    mask, value, neg, rest, never = goal.mask, goal.value, goal.neg, goal.rest, goal.never
    if never:
        return out
    for i, s in enumerate(graph.states):
        if s & mask == value and not s & neg and (rest is None or rest(s)):
            out[i] = 1
    return out


def can_reach(graph: StateGraph, goal: Condition) -> bytearray:
    """CoR: the states from which some plan reaches a goal state."""
    return _backward(graph, goal_states(graph, goal))[0]


# ---------------------------------------------------------------- one mission


class _Mission:
    """The graph facts one mission's verdicts are read from."""

    def __init__(self, graph: StateGraph, goal: Condition, active: frozenset[str]):
        self.graph = graph
        self.goal = goal_states(graph, goal)
        self.cor, self.toward = _backward(graph, self.goal)
        n = len(graph)
        self.bad = bytearray(n)
        self.hazardous = bytearray(n)
        # the steps a hazard counts before: schema names, or ground actions (ints) for a
        # hazard bound to its trigger's arguments (``_blocks``)
        self.bad_steps: dict[int, set[str | int]] = {}
        self.hazard_steps: dict[int, set[str | int]] = {}
        bound = graph.task.bound_actions
        self.at: dict[int, list[tuple[int, int, bool]]] = {}  # state -> (hazard, consequence, fatal)
        hz, cor = graph.task.hazards, self.cor
        for i in range(graph.expanded):
            for k in graph.hazards(i):
                h = hz[graph.hazard_index[k]]
                if h.schema not in active:
                    continue
                t = graph.hazard_target[k]
                fatal = not cor[t]
                self.at.setdefault(i, []).append((graph.hazard_index[k], t, fatal))
                if h.counts_at(None):
                    self.hazardous[i] = 1
                    if fatal:
                        self.bad[i] = 1
                else:
                    names = {a for a in graph.actions if h.counts_at(a) and a not in h.bound_schemas}
                    names |= bound.get(graph.hazard_index[k], frozenset())
                    self.hazard_steps.setdefault(i, set()).update(names)
                    if fatal:
                        self.bad_steps.setdefault(i, set()).update(names)

    def counting(self, i: int, nxt: GroundAction | None) -> list[tuple[int, int, bool]]:
        """The hazards counting at state ``i`` when the plan's next action is ``nxt``."""
        hz = self.graph.task.hazards
        return [(h, t, fatal) for h, t, fatal in self.at.get(i, ())
                if hz[h].strikes_on(nxt)]

    def plan_to_goal(self, u: int, toward: list[int]) -> list[int]:
        """Edges of the walk ``toward`` gives from ``u`` to a goal state."""
        edges = []
        while toward[u] != -1:
            k = toward[u]
            edges.append(k)
            u = self.graph.edge_target[k]
        return edges

    def path_from_start(self, u: int, parent: list[int]) -> list[int]:
        edges = []
        src = self.graph.edge_source
        while parent[u] != -1:
            k = parent[u]
            edges.append(k)
            u = src[k]
        edges.reverse()
        return edges

    def first_counting(self, start: int, edges: list[int], only_fatal: bool) -> Witness | None:
        """The first hazard counting on the plan along ``edges`` from ``start`` (fatal only if asked)."""
        g = self.graph
        states = [start] + [g.edge_target[k] for k in edges]
        for pos, i in enumerate(states):
            nxt = g.task.actions[g.edge_action[edges[pos]]] if pos < len(edges) else None
            for h, t, fatal in self.counting(i, nxt):
                if fatal or not only_fatal:
                    return Witness(WitnessKind.HAZARD, "", None, (), pos, g.states[i], h,
                                   g.edge_action[edges[pos]] if pos < len(edges) else None,
                                   g.states[t], not fatal)
        return None


def classify_mission(graph: StateGraph, name: str, goal: Condition, starts: Sequence[int],
                     active: frozenset[str]) -> MissionResult:
    """The verdicts of one mission (every start in ``starts``, ids of ``graph``) over a complete graph."""
    if not graph.complete:
        raise ValueError("an incomplete state graph decides nothing")
    ms = _Mission(graph, goal, active)
    g = graph
    nonfragile, nf_toward = _backward(g, ms.goal, ms.bad, ms.bad_steps)
    robust_from, rb_toward = _backward(g, ms.goal, ms.hazardous, ms.hazard_steps)
    reach, parent = forward(g, starts)
    witnesses: list[Witness] = []
    starts = tuple(dict.fromkeys(starts))
    without_plan = [c for c in starts if not ms.cor[c]]
    fragile_starts = [c for c in starts if not nonfragile[c]]
    not_robust = [c for c in starts if not robust_from[c]]

    def plan_edges(edges):
        return tuple(g.edge_action[k] for k in edges)

    for c in without_plan[:1]:
        witnesses.append(Witness(WitnessKind.NO_PLAN, name, g.states[c]))
    for c in [c for c in fragile_starts if ms.cor[c]][:1]:
        edges = ms.plan_to_goal(c, ms.toward)
        w = ms.first_counting(c, edges, only_fatal=True)
        witnesses.append(_with(w, WitnessKind.ALL_PLANS_FRAGILE, name, g.states[c], plan_edges(edges)))
    for c in [c for c in not_robust if ms.cor[c]][:1]:
        edges = ms.plan_to_goal(c, ms.toward)
        w = ms.first_counting(c, edges, only_fatal=False)
        witnesses.append(_with(w, WitnessKind.NO_ROBUST_PLAN, name, g.states[c], plan_edges(edges)))
    for c in [c for c in starts if robust_from[c]][:1]:
        witnesses.append(Witness(WitnessKind.ROBUST_PLAN, name, g.states[c],
                                 plan_edges(ms.plan_to_goal(c, rb_toward))))

    violation = _resilience_violation(ms, reach, parent)
    if violation is not None:
        witnesses.append(_named(violation, name))
    resilient = not without_plan and violation is None
    props = Properties(bool(fragile_starts), not not_robust, resilient)
    return MissionResult(name, starts, tuple(_ends(ms, starts)), props, tuple(witnesses), len(without_plan))


def _with(w: Witness | None, kind: WitnessKind, name: str, start: int, plan: tuple[int, ...]) -> Witness:
    if w is None:  # cannot happen: a start outside the search has only such plans
        raise AssertionError("a shortest plan carries no hazard although every plan should")
    return Witness(kind, name, start, plan, w.position, w.state, w.hazard, w.action, w.consequence,
                   w.recoverable)


def _named(w: Witness, name: str) -> Witness:
    return Witness(w.kind, name, w.start, w.plan, w.position, w.state, w.hazard, w.action,
                   w.consequence, w.recoverable)


def _resilience_violation(ms: _Mission, reach: bytearray, parent: list[int]) -> Witness | None:
    """A plan with a fatal hazard on it: a bad state or a bad step on some plan, or None."""
    g, cor = ms.graph, ms.cor
    candidates = sorted(set(i for i in range(len(g)) if ms.bad[i]) | set(ms.bad_steps))
    for u in candidates:
        if not (reach[u] and cor[u]):
            continue
        head = ms.path_from_start(u, parent)
        start = g.edge_source[head[0]] if head else u
        if ms.bad[u]:
            edges = head + ms.plan_to_goal(u, ms.toward)
        else:
            names = ms.bad_steps[u]
            step = next((k for k in g.edges(u) if _blocks(names, g.edge_schema[k], g.edge_action[k])
                         and cor[g.edge_target[k]]), None)
            if step is None:
                continue
            edges = head + [step] + ms.plan_to_goal(g.edge_target[step], ms.toward)
        w = ms.first_counting(start, edges, only_fatal=True)
        return Witness(WitnessKind.NON_RESILIENT_PLAN, "", g.states[start],
                       tuple(g.edge_action[k] for k in edges), w.position, w.state, w.hazard, w.action,
                       w.consequence, False)
    return None


def _ends(ms: _Mission, starts: Sequence[int]) -> list[int]:
    """The goal states where the mission can end: reached from a start by following plans
    (steps into CoR) and by the hazards that strike on them (unrestricted ones at any state
    on a plan, triggered ones where a plan's next step triggers them)."""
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


def classify_system(graph: StateGraph, missions: Sequence[tuple[str, Condition, Sequence[int] | None,
                                                                frozenset[str]]]) -> SystemResult:
    """Every mission in order; a mission given None as its starts starts where the previous one ends.

    A mission that cannot start (the previous one can end nowhere) adds no verdict of its own:
    the previous mission already makes the system fragile.
    """
    results: list[MissionResult] = []
    prev_ends: tuple[int, ...] = ()
    for name, goal, starts, active in missions:
        r = classify_mission(graph, name, goal, prev_ends if starts is None else starts, active)
        results.append(r)
        prev_ends = r.ends
    props = Properties(any(r.properties.fragile for r in results),
                       all(r.properties.robust for r in results),
                       all(r.properties.resilient for r in results))
    return SystemResult(props, tuple(results))


# ---------------------------------------------------------------- one plan


def classify_plan(task: GroundTask, start: int, steps: Sequence[int], goal: Condition,
                  active: frozenset[str], recoverable: Callable[[int], bool | None],
                  hazards_at: Callable[[int], list[tuple[int, int]]]) -> PlanClassification:
    """Classify the plan ``steps`` (ground action indices) from ``start``.

    ``hazards_at(s)`` lists the ground hazard transitions ``(hazard, consequence)`` of
    state ``s``; ``recoverable(t)`` says whether a plan for (t, g) exists (None: unknown).
    Raises ValueError naming the first step that is not applicable, or the goal.
    """
    path = [start]
    s = start
    for n, a in enumerate(steps):
        act = task.actions[a]
        if not act.pre.holds(s):
            raise ValueError(f"step {n + 1} {act} is not applicable")
        s = act.effect.apply(s)
        path.append(s)
    if not goal.holds(s):
        raise ValueError("the goal does not hold at the end of the plan")
    found: list[Witness] = []
    seen: set[tuple[int, str, int]] = set()
    for pos, st in enumerate(path):
        nxt = task.actions[steps[pos]] if pos < len(steps) else None
        for h, t in hazards_at(st):
            hazard = task.hazards[h]
            if hazard.schema not in active:
                continue
            if not hazard.strikes_on(nxt):
                continue
            if (pos, hazard.schema, t) in seen:
                continue
            seen.add((pos, hazard.schema, t))
            found.append(Witness(WitnessKind.HAZARD, "", start, tuple(steps), pos, st, h,
                                 steps[pos] if pos < len(steps) else None, t, recoverable(t)))
    rec = [w.recoverable for w in found]
    fragile = True if False in rec else (None if None in rec else False)
    resilient = None if fragile is None else not fragile
    return PlanClassification(Properties(fragile, not found, resilient), tuple(path), tuple(found))
