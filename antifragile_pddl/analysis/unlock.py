"""Minimal unlock sets: the fewest hidden actions whose unlocking makes the system robust (or resilient).

Unlocking a set U of hidden actions gives the action set "visible + U + the
empowering actions that make U visible", with U's visibility on (system.py).
Sets are ordered by cardinality, then support cost (U's costs and its empowering
actions'), then names; the answer is the first set in that order that makes the
system robust (resilient).  This is the optimisation the paper leaves open.

Two methods:

- ``exact``: subsets in that order, each classified exactly on its state graph;
  the first that passes is the minimum (proven), and when none passes, none
  exists (proven).  Pruning is sound only where it is proven: when every mission
  has an explicit start and no hazard mentions a hidden action's visibility
  predicate, unlocking more actions keeps every plan a plan and every robust plan
  robust (plan existence and robustness are monotone in U), so: if unlocking
  every candidate leaves a mission without plan (without robust plan), no set
  helps; and a candidate without which that happens belongs to every answer.
  Resilience is not monotone (more actions, more plans that may be fragile), so
  it is never pruned that way.
- ``planner``: for large systems.  Robust: a plan with the fewest hidden steps
  (action costs, ``compile_task(COSTS)``, A* with LM-cut) avoiding the hazard
  sources, per mission; the union of their hidden actions is the candidate; the
  planner verifies it (a robust plan per mission under exactly that set) and
  proves it minimal by refuting every set before it in the order (proven
  unsolvable for some mission), as far as ``budget`` planner calls go.
  Resilient: the union over missions of the fewest-hidden plans and, for every
  hazard on them, of the fewest-hidden recovery plans from its consequence;
  "every plan is resilient" is not a planning question, so it is verified (and
  minimality proven) only on the exact state graph, when that fits the state
  limit.  Missions without a start are planned from where the previous
  mission's plan ended: then nothing is proven.

These are design-time answers (a designer granting U).  Whether the agent can
obtain U itself -- reach, with its own actions, a state where each action of U is
visible, and still achieve the mission from there, on every mission that needs U --
is ``obtainable``; the exact search also finds the first set in the order that
passes and is obtainable, which is what antifragility rests on.
"""

from __future__ import annotations

import enum
from collections import deque
from dataclasses import dataclass, field, replace
from itertools import combinations
from typing import Iterator

from ..authoring.compiler import CompiledTask
from ..pddl import model as m
from .verdicts import Properties, Verdict, can_reach
from .evaluate import Evaluation, Evaluations
from .graph import StateGraph
from .ground import GroundAction
from .planned import FINDING, PROVING_AVOID, Answer, ask, compiled, hazards_of, visibility_of_state
from .system import ActionChoice, System


class UnlockMethod(enum.Enum):
    EXACT = "exact"
    PLANNER = "planner"


@dataclass(frozen=True)
class Unlock:
    """The answer for one target verdict (robust or resilient).

    ``hidden`` is the design-time answer: a designer granting these actions (their
    visibility on from the start, their empowering actions supported) gives the
    target verdict.  ``obtainable`` says whether the agent can obtain that set
    itself (see ``obtainable``); ``obtainable_hidden`` is the first set in the
    order that gives the target verdict *and* that the agent can obtain
    (``obtainable_proven``: proven the first, or with None proven that none exists).
    """

    target: Verdict
    method: UnlockMethod
    hidden: tuple[str, ...] | None  # None: no set found
    empowering: tuple[str, ...] = ()
    support_cost: int | None = None
    proven: bool = False  # minimum proven (or, with hidden None, proven that no set exists)
    verified: bool = False  # the set is checked to give the target verdict
    checked: int = 0  # sets examined
    properties: Properties | None = None  # the verdicts after unlocking, when known
    note: str = ""
    obtainable: bool | None = None  # can the agent obtain ``hidden`` itself (None: unknown or no set)
    obtainable_hidden: tuple[str, ...] | None = None
    obtainable_proven: bool = False


TARGETS = (Verdict.ROBUST, Verdict.RESILIENT)


def order(system: System, candidates: tuple[str, ...]) -> Iterator[frozenset[str]]:
    """Every subset of ``candidates``: by cardinality, then support cost, then names."""
    for k in range(len(candidates) + 1):
        level = [frozenset(c) for c in combinations(sorted(candidates), k)]
        level.sort(key=lambda u: (system.support_cost(u), sorted(u)))
        yield from level


def _monotone(system: System) -> bool:
    hidden_vis = {r.visibility for r in system.authored.roles if r.action in system.unlockable()}
    mentioned = {a.predicate for h in system.authored.hazards
                 for a in (*m.atoms_of(h.source), *m.atoms_of(h.effect))}
    return all(ms.start is not None for ms in system.missions) and not (hidden_vis & mentioned)


def _has_plans(ev: Evaluation) -> bool:
    return all(ms.without_plan == 0 for ms in ev.result.missions)


def _answer(system: System, target: Verdict, method: UnlockMethod, u: frozenset[str] | None,
            proven: bool, verified: bool, checked: int, props: Properties | None, note: str = "") -> Unlock:
    if u is None:
        return Unlock(target, method, None, (), None, proven, False, checked, props, note)
    return Unlock(target, method, tuple(sorted(u)), system.empowering_for(u), system.support_cost(u),
                  proven, verified, checked, props, note)


def _passes(props: Properties, target: Verdict) -> bool:
    return bool(props.robust if target is Verdict.ROBUST else props.resilient)


# ---------------------------------------------------------------- what the agent can obtain


def needs(system: System, target: Verdict, evaluations: Evaluations) -> tuple[bool, ...]:
    """Per mission: is an unlock set for ``target`` needed on it?

    With the visible actions alone a mission needs it when it lacks the target verdict, or
    is not resilient (a hazard on some plan can leave no visible plan: there the agent must
    obtain the set to achieve the mission at all), or cannot start (the previous mission can
    end nowhere, so it has no verdict of its own).  Past the state limit every mission does.
    """
    e = evaluations(system.visible_only())
    if not e.complete:
        return (True,) * len(system.missions)
    out = []
    for r in e.result.missions:
        p = r.properties
        has = p.robust if target is Verdict.ROBUST else p.resilient
        out.append(not (r.starts and has and p.resilient))
    return tuple(out)


def obtainable(system: System, unlocked: frozenset[str], evaluations: Evaluations, target: Verdict,
               timeout: float | None = None) -> bool | None:
    """Can the agent obtain ``unlocked`` itself and still achieve every mission that needs it?

    For every mission that needs the set (``needs``) and each of its start states c: with
    the actions the agent has while it sets out (``System.obtaining``: the visible-only set,
    gated by each state's visibility and hazards' gains included, the empowering actions of
    ``unlocked``, and the actions of ``unlocked`` once visible), some state s reachable from
    c has every visibility predicate of ``unlocked``, and from s a goal state of the mission
    is reachable with the visible actions and ``unlocked`` -- the same actions, visibility
    being part of the state.  Only action edges count: a hazard is not the agent's to cause.
    A mission without a start starts where the previous one can end with these actions.
    Decided on the explicit state graph of that set, or past the state limit by the
    planner (None when it cannot say).
    """
    choice = system.obtaining(unlocked)
    e = evaluations(choice)
    wanted = needs(system, target, evaluations)
    predicates = [system.authored.role(a).visibility for a in sorted(unlocked)]
    if e.complete:
        return _usable_on_graph(system, e, wanted, predicates)
    return _planner_usable(system, choice, wanted, predicates, timeout)


def _usable_on_graph(system: System, e: Evaluation, wanted: tuple[bool, ...], predicates: list[str]) -> bool:
    g, task = e.graph, system.ground
    visible = task.condition(m.conjoin(*(m.Atom(p) for p in predicates))) if predicates else None
    for ms, r, need in zip(system.missions, e.result.missions, wanted):
        if not need:
            continue
        cor = can_reach(g, task.condition(ms.goal))
        usable = bytearray(1 if cor[i] and (visible is None or visible.holds(s)) else 0
                           for i, s in enumerate(g.states))
        reaching = _reaching(g, usable)
        if not all(reaching[c] for c in r.starts):
            return False
    return True


def _reaching(graph: StateGraph, targets: bytearray) -> bytearray:
    """The states from which a walk along action edges (no hazard) reaches one of ``targets``."""
    mark = bytearray(targets)
    queue = deque(i for i in range(len(graph)) if mark[i])
    offsets, into = graph.reverse
    src = graph.edge_source
    while queue:
        v = queue.popleft()
        for r in range(offsets[v], offsets[v + 1]):
            u = src[into[r]]
            if not mark[u]:
                mark[u] = 1
                queue.append(u)
    return mark


def _planner_usable(system: System, choice: ActionChoice, wanted: tuple[bool, ...], predicates: list[str],
                    timeout: float | None) -> bool | None:
    """One task per mission that needs the set: from its start to its goal and every visibility
    predicate of the set at once.  No action clears a visibility predicate (only hazards do), so
    a plan to both exists iff a state holding the predicates reaches the goal."""
    unknown = False
    for ms, need in zip(system.missions, wanted):
        if not need:
            continue
        if ms.start is None:  # its starts are where the previous mission can end: only the graph knows
            unknown = True
            continue
        goal = m.conjoin(ms.goal, *(m.Atom(p) for p in predicates))
        task = compiled(system, choice, ms.start, goal)
        # LM-cut supports no axioms, which a goal beyond a conjunction of atoms compiles to
        config = None if all(isinstance(q, m.Atom) for q in m.conjuncts(goal)) else PROVING_AVOID
        exists = ask(task, config, timeout).exists
        if exists is False and not clears_visibility(task, predicates):
            return False
        unknown |= exists is not True
    return None if unknown else True


def clears_visibility(task: CompiledTask, predicates: list[str]) -> bool:
    """Does an action of ``task`` delete one of ``predicates``?  Then a planner's "no" to goal and
    visibility together proves nothing.  The declarations refuse a domain that mentions a
    visibility predicate, so none does today; the planner's "no" must not rest on that alone."""
    wanted = set(predicates)
    return any(isinstance(x, m.Delete) and x.atom.predicate in wanted
               for a in task.domain.actions for x in m.literals(a.effect))


def with_obtainable(u: Unlock, system: System, evaluations: Evaluations, timeout: float | None) -> Unlock:
    """A planner-based answer with whether the agent can obtain its set (no further sets are searched)."""
    if u.hidden is None:
        return replace(u, obtainable_proven=u.proven)
    if not u.verified:
        ob = None
    elif not u.hidden:
        # the empty set passes only when every mission has the verdict, so every mission that
        # needs it already has a plan from each of its starts
        ob = True
    else:
        ob = obtainable(system, frozenset(u.hidden), evaluations, u.target, timeout)
    return replace(u, obtainable=ob, obtainable_hidden=u.hidden if ob else None,
                   obtainable_proven=bool(ob and u.proven))


# ---------------------------------------------------------------- exact


@dataclass
class _Scan:
    """The exact search's state: the first passing set per target, and the first obtainable one."""

    required: dict[Verdict, frozenset[str]]
    impossible: set[Verdict]
    notes: list[str]
    found: dict[Verdict, frozenset[str]] = field(default_factory=dict)
    found_obtainable: dict[Verdict, frozenset[str]] = field(default_factory=dict)
    obtained: dict[tuple[frozenset[str], Verdict], bool | None] = field(default_factory=dict)
    unsure: set[Verdict] = field(default_factory=set)  # a passing set's obtainability stayed unknown
    checked: int = 0
    exhausted: bool = True

    def open(self, u: frozenset[str]) -> list[Verdict]:
        """The targets still open that ``u`` may answer."""
        return [t for t in TARGETS if t not in self.impossible and self.required[t] <= u
                and (t not in self.found or t not in self.found_obtainable)]

    def done(self) -> bool:
        return all(t in self.impossible or (t in self.found and t in self.found_obtainable) for t in TARGETS)


def _prune(system: System, ev, candidates: tuple[str, ...]) -> _Scan | None:
    """What monotonicity proves before the search (see the module doc); None past the state limit."""
    scan = _Scan({t: frozenset() for t in TARGETS}, set(), [])
    if not _monotone(system):
        return scan
    everything = frozenset(candidates)
    top = ev(everything)
    if top is None:
        return None
    if not _has_plans(top):
        scan.impossible |= set(TARGETS)
    elif not top.result.properties.robust:
        scan.impossible.add(Verdict.ROBUST)
    if len(candidates) >= 3 and not scan.impossible:
        for h in candidates:
            e = ev(everything - {h})
            if e is None:
                return None
            if not _has_plans(e):
                scan.required = {t: r | {h} for t, r in scan.required.items()}
            elif not e.result.properties.robust:
                scan.required[Verdict.ROBUST] |= {h}
    scan.notes.append("monotone: plans and robust plans persist when actions are added")
    return scan


def _search(system: System, scan: _Scan, evaluations: Evaluations, candidates: tuple[str, ...],
            budget: int, timeout: float | None) -> bool:
    """Every set in order until each target has its first passing and first obtainable passing set;
    False past the state limit."""
    for u in order(system, candidates):
        if scan.done():
            break
        todo = scan.open(u)
        if not todo:
            continue
        if scan.checked >= budget:
            scan.exhausted = False
            break
        e = evaluations.complete(u)
        scan.checked += 1
        if e is None:
            return False
        for t in todo:
            if _passes(e.result.properties, t):
                scan.found.setdefault(t, u)
                if t not in scan.found_obtainable and _obtained(system, scan, u, t, evaluations, timeout):
                    scan.found_obtainable[t] = u
    return True


def _obtained(system: System, scan: _Scan, u: frozenset[str], t: Verdict, evaluations: Evaluations,
              timeout: float | None) -> bool:
    if (u, t) not in scan.obtained:
        scan.obtained[(u, t)] = obtainable(system, u, evaluations, t, timeout)
    if scan.obtained[(u, t)] is None:
        scan.unsure.add(t)  # a later set found obtainable is then not proven the first
    return scan.obtained[(u, t)] is True


def _exact_answer(system: System, scan: _Scan, t: Verdict, evaluations: Evaluations) -> Unlock:
    u = scan.found.get(t)
    proven = scan.exhausted or t in scan.impossible or t in scan.found_obtainable
    if u is None and not proven:
        return _answer(system, t, UnlockMethod.EXACT, None, False, False, scan.checked, None,
                       f"gave up after {scan.checked} subsets")
    props = evaluations.complete(u).result.properties if u is not None else None
    a = _answer(system, t, UnlockMethod.EXACT, u, True, u is not None, scan.checked, props, "; ".join(scan.notes))
    ob_set = scan.found_obtainable.get(t)
    ob_proven = (ob_set is not None or scan.exhausted or t in scan.impossible) and t not in scan.unsure
    return replace(a, obtainable=scan.obtained.get((u, t)) if u is not None else None,
                   obtainable_hidden=tuple(sorted(ob_set)) if ob_set is not None else None,
                   obtainable_proven=ob_proven)


def exact(system: System, evaluations: Evaluations | None = None, budget: int = 4096,
          timeout: float | None = None) -> tuple[Unlock, Unlock] | None:
    """The minimum unlock sets for robustness and resilience by exact subset search, and the
    first sets in the same order that the agent can obtain itself.

    Returns None when a state graph exceeds the state limit (nothing is then proven);
    past ``budget`` subsets the answers say so and are not proven.
    """
    evaluations = evaluations or Evaluations(system)
    candidates = system.unlockable()
    scan = _prune(system, evaluations.complete, candidates)
    if scan is None or not _search(system, scan, evaluations, candidates, budget, timeout):
        return None
    robust, resilient = (_exact_answer(system, scan, t, evaluations) for t in TARGETS)
    return robust, resilient


# ---------------------------------------------------------------- planner-based


def _starts(system: System, choice: ActionChoice,
            timeout: float | None) -> list[tuple[int, frozenset[m.Atom], bool]]:
    """(mission index, start atoms, exact?) per mission; a mission without a start is
    planned from where a plan of the previous one ends (not exact)."""
    out: list[tuple[int, frozenset[m.Atom], bool]] = []
    for i, ms in enumerate(system.missions):
        if ms.start is not None:
            out.append((i, ms.start, True))
            continue
        _, prev, _ = out[-1]
        a = ask(compiled(system, choice, prev, system.missions[i - 1].goal), FINDING, timeout)
        if not a.exists:
            break
        out.append((i, _end_state(system, choice, prev, a), False))
    return out


def _path(system: System, choice: ActionChoice, start: frozenset[m.Atom],
          answer: Answer) -> tuple[list[int], list[GroundAction]]:
    """The encoded states a planned path visits, and the ground actions it takes."""
    g = system.ground
    s = g.encode(start | {m.Atom(v) for v in choice.visibility})
    path, taken = [s], []
    for step in answer.plan.steps:
        act = g.actions[g.action_index[(step.action, step.args)]]
        s = act.effect.apply(s)
        path.append(s)
        taken.append(act)
    return path, taken


def _without_visibility(system: System, atoms) -> frozenset[m.Atom]:
    return system.authored.split_visibility(atoms)[0]


def _end_state(system: System, choice: ActionChoice, start: frozenset[m.Atom], answer: Answer) -> frozenset[m.Atom]:
    path, _ = _path(system, choice, start, answer)
    return _without_visibility(system, system.ground.full_state(path[-1]))


def _before(system: System, v: frozenset[str], key: tuple) -> bool:
    return (len(v), system.support_cost(v), sorted(v)) < key


def _key(system: System, u: frozenset[str]) -> tuple:
    return (len(u), system.support_cost(u), sorted(u))


class _RobustPlans:
    """Fewest-hidden robust plans per mission, by the planner (``avoid`` compiled into the task)."""

    def __init__(self, system: System, timeout: float | None):
        self.system, self.timeout = system, timeout
        self.candidates = system.unlockable()
        self.top = system.choice(frozenset(self.candidates))
        self.starts = _starts(system, self.top, timeout)
        self.all_exact = len(self.starts) == len(system.missions) and all(e for _, _, e in self.starts)
        self.calls = 0

    def plan(self, choice: ActionChoice, i: int, start: frozenset[m.Atom]) -> Answer:
        self.calls += 1
        ms = self.system.missions[i]
        return ask(compiled(self.system, choice, start, ms.goal, avoid=hazards_of(self.system, ms.hazards)),
                   timeout=self.timeout)

    def robust_under(self, u: frozenset[str]) -> bool | None:
        """A robust plan for every mission under exactly ``u`` (None: some answer is missing)."""
        unknown = False
        for i, start, _ in self.starts:
            a = self.plan(self.system.choice(u), i, start)
            if a.exists is False:
                return False
            unknown |= a.exists is None
        return None if unknown else True

    def union(self) -> tuple[set[str] | None, Unlock | None]:
        """The hidden actions of the fewest-hidden robust plans with every candidate, or the answer
        when some mission has none."""
        union: set[str] = set()
        for i, start, exact_start in self.starts:
            a = self.plan(self.top, i, start)
            name = self.system.missions[i].name
            if a.exists is False:
                return None, _answer(self.system, Verdict.ROBUST, UnlockMethod.PLANNER, None, exact_start, False,
                                     self.calls, None, f"mission '{name}' has no robust plan even with every "
                                     "hidden action (proven)")
            if a.exists is None:
                return None, _answer(self.system, Verdict.ROBUST, UnlockMethod.PLANNER, None, False, False,
                                     self.calls, None, f"the planner gave no answer for mission '{name}' "
                                     f"({a.status.value})")
            union |= a.hidden
        return union, None


def _refute_before(system: System, candidates: tuple[str, ...], best: frozenset[str] | None, budget: int,
                   passes) -> tuple[frozenset[str] | None, bool, int]:
    """Scan the sets before ``best`` in the order (every set when ``best`` is None) for one that
    ``passes`` (True, False, or None: unknown); returns the answer, whether the scan proved it
    the first, and the sets checked."""
    proven, checked = True, 1
    for v in order(system, candidates):
        if best is not None and not _before(system, v, _key(system, best)):
            break
        if checked >= budget:
            return best, False, checked
        checked += 1
        r = passes(v)
        if r is True:
            return v, proven, checked
        if r is None:
            proven = False
    return best, proven, checked


def planner_robust(system: System, timeout: float | None = None, budget: int = 64) -> Unlock:
    """The robust unlock set from fewest-hidden robust plans, verified and refuted by the planner."""
    rp = _RobustPlans(system, timeout)
    union, failed = rp.union()
    if failed is not None:
        return failed
    best = frozenset(union)
    union_verified = rp.robust_under(best) is True
    best, proven, checked = _refute_before(system, rp.candidates, best, budget, rp.robust_under)
    verified = union_verified or best != frozenset(union)
    proven = proven and union_verified
    note = f"{rp.calls} planner calls"
    if not rp.all_exact:
        note += "; missions without a start were planned from where the previous plan ended"
    if not verified:
        return _answer(system, Verdict.ROBUST, UnlockMethod.PLANNER, None, False, False, checked, None,
                       note + "; no candidate set verified")
    return _answer(system, Verdict.ROBUST, UnlockMethod.PLANNER, best, proven and rp.all_exact, True, checked,
                   None, note)


def _first_hazards(system: System, top: ActionChoice, starts, timeout: float | None
                   ) -> tuple[set[str], list[tuple[int, int]], Unlock | None]:
    """The hidden actions of fewest-hidden plans with every candidate, per mission, and the hazard
    consequences counting on them (mission index, state); or the answer when a mission has no plan."""
    g = system.ground
    all_exact = len(starts) == len(system.missions) and all(e for _, _, e in starts)
    union: set[str] = set()
    recover: list[tuple[int, int]] = []
    for i, start, _ in starts:
        ms = system.missions[i]
        a = ask(compiled(system, top, start, ms.goal), timeout=timeout)
        if not a.exists:
            return union, recover, _answer(system, Verdict.RESILIENT, UnlockMethod.PLANNER, None,
                                           a.exists is False and all_exact, False, 0, None,
                                           f"mission '{ms.name}' has no plan even with every hidden action")
        union |= a.hidden
        path, taken = _path(system, top, start, a)
        for pos, st in enumerate(path):
            nxt = taken[pos] if pos < len(taken) else None
            recover += [(i, h.effect.apply(st)) for h in g.hazards
                        if h.schema in ms.hazards and h.source.holds(st) and h.strikes_on(nxt)]
    return union, recover, None


def _recovery_rounds(system: System, top: ActionChoice, union: set[str], recover: list[tuple[int, int]],
                     ev, timeout: float | None, rounds: int) -> tuple[bool, bool]:
    """Add the hidden actions of fewest-hidden recovery plans from the hazard consequences (and from
    the fatal ones the exact check finds), up to ``rounds`` times; returns (verified resilient, the
    exact graph fit the state limit)."""
    g = system.ground
    for _ in range(rounds):
        for i, t in dict.fromkeys(recover):
            ms = system.missions[i]
            start = _without_visibility(system, g.full_state(t))
            a = ask(compiled(system, top, start, ms.goal, visibility=visibility_of_state(system, t)),
                    timeout=timeout)
            if a.exists:
                union |= a.hidden
        e = ev(frozenset(union))
        if e is None:
            return False, False
        if e.result.properties.resilient:
            return True, True
        recover = [(i, c) for i, r in enumerate(e.result.missions) for c in
                   (w.consequence for w in r.witnesses if w.consequence is not None and w.recoverable is False)]
        if not recover:
            break
    return False, True


def planner_resilient(system: System, evaluations: Evaluations | None = None, timeout: float | None = None,
                      rounds: int = 4, budget: int = 64) -> Unlock:
    """The resilient unlock set from fewest-hidden plans and recovery plans (see the module doc)."""
    ev = (evaluations or Evaluations(system)).complete
    candidates = system.unlockable()
    top = system.choice(frozenset(candidates))
    starts = _starts(system, top, timeout)
    all_exact = len(starts) == len(system.missions) and all(e for _, _, e in starts)
    union, recover, failed = _first_hazards(system, top, starts, timeout)
    if failed is not None:
        return failed
    verified, fits = _recovery_rounds(system, top, union, recover, ev, timeout, rounds)
    if not fits:
        return _answer(system, Verdict.RESILIENT, UnlockMethod.PLANNER, None, False, False, 1, None,
                       f"candidate {sorted(union)} from plans and recovery plans; the state graph "
                       "is too large to verify that every plan is resilient")

    def resilient(v: frozenset[str]) -> bool | None:
        e = ev(v)
        return None if e is None else (True if e.result.properties.resilient else False)

    # The candidate bounds the scan: every set before it in the order is refuted on the exact
    # graph (or is the answer); an unverified candidate bounds nothing, so every set is scanned.
    best, proven, checked = _refute_before(system, candidates, frozenset(union) if verified else None,
                                           budget, resilient)
    proven = proven and all_exact
    if best is None:
        return _answer(system, Verdict.RESILIENT, UnlockMethod.PLANNER, None, proven, False, checked, None,
                       f"the candidate {sorted(union)} from plans and recovery plans is not resilient, "
                       "nor is any set (refuted on the exact state graph)")
    return _answer(system, Verdict.RESILIENT, UnlockMethod.PLANNER, best, proven, True, checked,
                   ev(best).result.properties, "verified and refuted on the exact state graph")
