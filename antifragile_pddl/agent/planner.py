"""Planner (P of MAPE-K): plans over the visible actions, in the mode the Analyzer asks for.

Every call regenerates a PDDL task from the Knowledge -- the belief as initial
state, the visible set as the action set (the rest projected away), the hazards
to avoid compiled in -- and plans with Fast Downward through the foundation's
wrapper (unified-planning's engine interface for tasks this small).

Modes and fallbacks, in the paper's order: a robust plan avoids every known
hazard source; a resilient plan may pass them, provided every consequence
still has a plan to the goal; robust falls back to resilient, resilient to
best effort (a plan, no guarantee); with no plan at all, the case is
pathological: external support is needed.
"""

from __future__ import annotations

import enum
import functools
from dataclasses import dataclass, replace
from typing import NamedTuple

import threading
import time

from ..authoring.compiler import ActionSet, compile_task, determinised_domain, outcome_actions
from ..authoring.declarations import AuthoredDomain, Partition
from ..authoring.hazards import HazardSchema
from ..authoring.envelope import envelope
from ..errors import PlannerFailure
from ..pddl import model as m
from ..pddl.semantics import Semantics, State
from ..planning.grounded import Avoid, AvoidSteps, GroundedTask, Query
from ..planning.plans import Plan, Step
from ..planning.solve import PlanRequest, Route, checked, plan as run_planner
from ..planning.results import PlanResult, PlanStatus, search_config
from .determinised import outcome_triggers, outcome_view
from .knowledge import Knowledge
from .routes import GameRoutes, ResilientRoutes
from ..authoring.policy import Mode


BLIND = "astar(blind())"


class Guarantee(enum.Enum):
    ROBUST = "robust"
    RESILIENT = "resilient"
    BEST_EFFORT = "best-effort"
    NONE_NEEDED = "no known hazards"
    OPTIMISTIC = "optimistic"  # on the all-outcomes determinisation: counting on the hazards that help


@dataclass(frozen=True)
class Planned:
    """A plan the Planner stands behind, or why there is none."""

    plan: Plan | None
    guarantee: Guarantee | None
    visible_actions: tuple[str, ...]
    planner_s: float
    engine: str = ""
    hidden_steps: int = 0
    failure: str | None = None  # set when the planner itself failed (timeout, crash)
    route: str = ""  # where the plan came from: grounded, cache, up, driver or resilient-route
    transient: bool = False  # the failure may not recur (a timeout, out of memory, a crash)
    hazard_bound: str | None = None  # learned hazards: the bound of those planned against (None: none)
    forbidden: tuple[tuple[str, tuple[str, ...]], ...] = ()  # (met hazard, its triggers) not taken where it strikes

    @property
    def found(self) -> bool:
        return self.plan is not None


class Question(NamedTuple):
    """What one planner call asks (the key of the answers a game keeps)."""

    state: State
    goal: m.Formula
    action_set: ActionSet
    avoid: tuple[HazardSchema, ...]
    visible: frozenset[str]
    config: str | None

    @property
    def task(self) -> tuple:
        """What the compiled task depends on (the configuration aside)."""
        return self[:5]


# A resilience check asks, for every consequence of a known hazard on the plan's way, whether
# the goal is still reachable.  Most answers are searches on the grounded task (milliseconds);
# a consequence the translation cannot hold (a learned hazard whose complete bound may leave
# the robot in any cell, a shelf included) is a fresh planner call of a second or more.  Past
# this many fresh calls in one check the plan is not shown resilient (the agent falls back to
# its best-effort plan): a count, not a clock, so the same seed gives the same game.
MAX_FRESH_IN_CHECK = 4
FRESH_ROUTES = ("up", "driver")


class HashedOnce(tuple):
    """A tuple that computes its hash once: a hazard's ground sources (hundreds of atoms) are
    part of every query that avoids it, and a query is hashed at every lookup."""

    def __hash__(self) -> int:
        known = self.__dict__.get("hash")
        if known is None:
            known = self.__dict__["hash"] = tuple.__hash__(self)
        return known


class GameMemo:
    """What is the same in every game on one domain and problem, kept for the games one
    player plays on them (``GameMemos``: the episodes of a batch play one scenario again and again).

    Pure computations only: the envelope task's translation, the ground sources of a
    hazard, the states a plan visits and a hazard's
    consequences by the agent's model, verdicts of the validator on a plan for an exact
    question (the same plan, from the same state, for the same task), and the answers of
    the search on the translation kept here where nothing but the query decides them (no
    timeout, no memory limit; a plan, or its proven absence: the same query searched again
    gives the same answer).  Never a planner's answer that a clock or a limit could have
    changed: a search may time out or fail, and a game must not play differently for what
    the process played before.
    """

    ENTRIES_KEPT = 1024  # per table, the oldest dropped first

    def __init__(self):
        # Hazards are keyed by name when they are the author's (one schema per name in a
        # game), by the schema itself when learned (a name's schema is refined as it learns)
        self.by_schema = False
        self.sources: dict[tuple, tuple | None] = {}  # (ground_sources or ground_trigger_sources, hazard key, static facts) -> its answer
        self.validated: dict[tuple, tuple[Plan, int]] = {}  # (question's task, steps) -> plan with its cost, hidden steps
        self.checks: dict[tuple, str | None] = {}  # (visible, belief, goal, steps) -> None if valid, else why not
        self.grounded: GroundedTask | None = None  # the envelope translated (not kept when the translator failed)
        self.grounded_outcomes: GroundedTask | None = None  # FF-Replan's: the envelope of ``outcome_view``
        self.searched: dict[tuple, PlanResult] = {}  # (all-outcomes task?, query, config) -> the search's answer
        self.walks: dict[tuple, tuple] = {}  # (state, steps) -> the states visited, the total-cost
        self.consequences: dict[tuple, tuple] = {}  # (hazard name, state, next step) -> the states it leaves
        self.routes: ResilientRoutes | None = None  # FOND domains: the resilient routes' outcome graphs

    def hazard_key(self, h: HazardSchema):
        return h if self.by_schema else h.name

    _lock = threading.Lock()  # the Manager's concurrent task (W = Later) plans too

    @staticmethod
    def keep(table: dict, key, value) -> None:
        with GameMemo._lock:
            while len(table) >= GameMemo.ENTRIES_KEPT:
                del table[next(iter(table))]
            table[key] = value


class GameMemos:
    """The game memos of whoever plays many games (a command, a batch worker), by domain and
    problem: created by it and handed to every game it plays (``run_game``), so no game
    shares a memo with a game it was not given to.  The oldest is dropped past ``kept``
    (a batch worker plays one world at a time)."""

    GAMES_KEPT = 4

    def __init__(self, kept: int = GAMES_KEPT):
        self.kept = kept
        self._memos: dict[tuple[AuthoredDomain, m.Problem], GameMemo] = {}
        self._lock = threading.Lock()

    def of(self, authored: AuthoredDomain, problem: m.Problem) -> GameMemo:
        """The memo of the games on ``authored`` and ``problem`` (equal values share one)."""
        key = (authored, problem)
        with self._lock:
            memo = self._memos.get(key)
            if memo is None:
                while len(self._memos) >= self.kept:
                    del self._memos[next(iter(self._memos))]
                memo = self._memos[key] = GameMemo()
            return memo


def hazard_bound(knowledge: Knowledge) -> str | None:
    """The bound of the learned hazards the agent plans around: "complete", "sound" or
    "mixed" (None: none, or its hazards are declared)."""
    bounds = dict(knowledge.hazard_bounds)
    used = {bounds[h.name] for h in knowledge.hazards_to_avoid() if h.name in bounds}
    return None if not used else used.pop() if len(used) == 1 else "mixed"


def _compiled(knowledge: Knowledge, q: Question):
    """The task of ``q``, compiled when first asked for (a lookup or a grounded search needs none)."""
    return functools.cache(lambda: compile_task(knowledge.authored, knowledge.problem, q.action_set,
                                                visible=q.visible, init=q.state, goal=q.goal, avoid=q.avoid))


class Planner:
    def __init__(self, request: PlanRequest, semantics: Semantics, unit_cost: bool = False,
                 fluents: frozenset[str] = frozenset(), every_action: bool = False,
                 memo: GameMemo | None = None, routes: bool = False, robust: bool = True):
        self.request = request
        # The agent's own plans: over its visible actions, or (no partition: the all-visible
        # design) over every action, the empowering ones included, none hidden.
        self.own = ActionSet.ALL if every_action else ActionSet.VISIBLE
        self.semantics = semantics
        self.routes = routes  # follow resilient routes where actions have chance outcomes (the antifragile agent)
        self.robust = robust  # plans around the known hazards (else: plans as if there were none)
        self.unit_cost = unit_cost  # the task has no metric: a plan costs its length
        self.fluents = fluents  # predicates actions or hazards change: the rest is static
        # FF-Replan (``determinise``): the unrestricted hazards' outcome actions; the domain whose
        # envelope is the all-outcomes task grounded once (None: none is); outcome -> trigger
        self.after_a_step: frozenset[str] = frozenset()
        self.outcome_view: AuthoredDomain | None = None
        self.outcome_triggers: dict[str, str] = {}
        self._exists_cache: dict[tuple, bool] = {}
        self._answers: dict[tuple, PlanResult] = {}  # query -> validated answer (route "cache")
        self._asked: dict[tuple, PlanResult] = {}  # the same question asked again: a lookup
        self.memo = GameMemo() if memo is None else memo  # shared by the games on one domain and problem
        self._last_static: tuple[State, State] | None = None
        self.faults: list[str] = []  # fast-path failures a fresh call stood in for (the Manager traces them)
        self._grounded: GroundedTask | None | bool = None  # False: the translation failed
        self._grounded_outcomes: GroundedTask | None | bool = None  # the all-outcomes task's, likewise
        self._routes: GameRoutes | None = None  # this game's resilient routes (the memo's graphs)
        self._lock = threading.Lock()

    @classmethod
    def for_scenario(cls, authored: AuthoredDomain, problem: m.Problem, request: PlanRequest,
                     every_action: bool = False, routes: bool = False,
                     fluents: frozenset[str] | None = None, learned: bool = False,
                     robust: bool = True, memos: GameMemos | None = None) -> "Planner":
        """``learned``: the agent learns its hazards (``authored`` its own view, none declared):
        the memo keys hazards by their schemas, and no resilient routes (built once per memo).
        ``memos``: the memos of the games its player plays (None: this game's own)."""
        memo = (GameMemos() if memos is None else memos).of(authored, problem)
        if learned:
            memo.by_schema = True
        return cls(request, Semantics(authored.domain, problem), unit_cost=problem.metric is None,
                   fluents=authored.fluent_predicates if fluents is None else fluents, every_action=every_action,
                   memo=memo, routes=routes and not learned, robust=robust)

    def determinise(self, authored: AuthoredDomain, problem: m.Problem) -> None:
        """From now on, plan on the all-outcomes determinisation of ``authored``'s hazards
        (FF-Replan): the visible actions and every hazard's outcome as an action the plan
        may take, each plan a fresh call (the game's grounded task holds no outcome), the
        plan's steps walked by a model that knows the outcome actions."""
        self.own = ActionSet.ALL_OUTCOMES
        self.semantics = Semantics(determinised_domain(authored), problem)
        self.after_a_step = frozenset(o.action.name for o in outcome_actions(authored) if o.trigger is None)
        self.outcome_view, self.outcome_triggers = outcome_view(authored), outcome_triggers(authored)

    def with_every_action(self, authored: AuthoredDomain, problem: m.Problem, state: State,
                          goal: m.Formula) -> PlanResult:
        """A plan from ``state`` with every action visible (a waypoint's reachability)."""
        k = Knowledge.initial(authored, problem, state, frozenset(authored.visibility_predicates))
        return self._call(k, state, goal, ActionSet.COSTS, config="lama-first")

    # ---------------------------------------------------------------- one call

    def _call(self, knowledge: Knowledge, state: State, goal: m.Formula, action_set: ActionSet,
              avoid: tuple[HazardSchema, ...] = (), config: str | None = None) -> PlanResult:
        """One planner call: the answer kept for the same question, else the fast path or a fresh call."""
        start = time.perf_counter()
        avoid = avoid + tuple(h for h in self.forbidden(knowledge, state) if h not in avoid)
        key = Question(state, goal, action_set, avoid, knowledge.visible, config)
        known = self._asked.get(key)
        if known is not None:  # a lookup: nothing compiled, nothing grounded
            return replace(known, route="cache", planner_s=time.perf_counter() - start)
        result = self._answer(knowledge, key)
        if self.request.route is Route.AUTO and (not result.status.is_failure
                                                 or result.status is PlanStatus.UNSUPPORTED):
            self._asked[key] = result
        return result

    def _answer(self, knowledge: Knowledge, q: Question) -> PlanResult:
        """The answer to ``q``; its task is compiled only when a fresh call or the validator needs it."""
        task = _compiled(knowledge, q)
        request = self.request if q.config is None else replace(self.request, config=q.config)
        result = self._solve(knowledge, q, task, request)
        if result.status is PlanStatus.UNSUPPORTED and request.config == "optimal":
            # LM-cut supports neither conditional effects nor the axioms Fast Downward
            # makes of "not in a hazard source"; blind A* supports both and is as exact.
            result = self._solve(knowledge, q, task, replace(request, config=BLIND))
        return result

    def _solve(self, knowledge: Knowledge, q: Question, task, request: PlanRequest) -> PlanResult:
        """The fast path (a lookup, or a search on the task grounded once), else a fresh call."""
        if request.route is not Route.AUTO:
            return self._fresh(task(), request)
        start = time.perf_counter()
        query = self._query(knowledge, q.state, q.goal, q.action_set, q.avoid)
        grounded = self._grounding(knowledge, q.action_set) if query is not None else None
        if grounded is None:
            return self._fresh(task(), request)
        key = (query, request.config)
        known = self._answers.get(key)
        if known is not None:
            return replace(known, route="cache", planner_s=time.perf_counter() - start)
        result = self._searched(grounded, q.action_set, query, request, start)
        if result is None:
            return self._fresh(task(), request)
        if result.status.is_failure and result.status is not PlanStatus.UNSUPPORTED:
            # the fast path failed (an unsupported configuration is the caller's to change):
            # a fresh call, which may answer
            fresh = self._fresh(task(), request)
            self.faults.append(f"{result.engine}: {result.status.value}"
                               + (f" ({result.reason})" if result.reason else "")
                               + f"; fell back to a fresh call, route {fresh.route}: {fresh.status.value}")
            return fresh
        if result.status is PlanStatus.SOLVED:
            result = self._validated(q, task, result)
        if not result.status.is_failure or result.status is PlanStatus.UNSUPPORTED:  # answers, kept
            self._answers[key] = result
        return result

    def _searched(self, grounded: GroundedTask, action_set: ActionSet, query: Query, request: PlanRequest,
                  start: float) -> PlanResult | None:
        """``grounded.solve``: the search's answer, kept in the game memo when nothing but the
        query decides it -- no timeout, no memory limit, a plan or its proven absence -- so
        that a game asking the same query of the same translation reads it (its route and
        engine as searched: the game plays as it would have searched)."""
        pure = request.timeout is None and request.memory_mb is None
        key = (action_set is ActionSet.ALL_OUTCOMES, query, request.config)
        known = self.memo.searched.get(key) if pure else None
        if known is not None:
            return replace(known, planner_s=time.perf_counter() - start)
        result = grounded.solve(query, search_config(request.config), request.timeout, request.memory_mb)
        if pure and result is not None and result.status in (PlanStatus.SOLVED, PlanStatus.UNSOLVABLE):
            self.memo.keep(self.memo.searched, key, result)
        return result

    def _fresh(self, task, request: PlanRequest) -> PlanResult:
        """A fresh planner call; when the route auto had another route answer (unified-planning
        could not read the task, the driver planned it), that is traced as a fault."""
        result = run_planner(task, request)
        if result.fallback:
            self.faults.append(f"{result.fallback} (route {result.route})")
        return result

    def _validated(self, q: Question, task, result: PlanResult) -> PlanResult:
        """``solve.checked``: the plan validated against the task of ``q``, once per game memo
        for the same task and steps (the verdict, cost and hidden steps are the same in every game)."""
        key = (q.task, result.plan.steps)
        known = self.memo.validated.get(key)
        if known is not None:
            plan, hidden = known
            return replace(result, plan=plan, hidden_steps=hidden)
        result = checked(task(), result)
        if result.status is PlanStatus.SOLVED:
            self.memo.keep(self.memo.validated, key, (result.plan, result.hidden_steps))
        return result

    def _query(self, knowledge: Knowledge, state: State, goal: m.Formula, action_set: ActionSet,
               avoid: tuple[HazardSchema, ...]) -> Query | None:
        domain = knowledge.authored.domain
        if action_set is ActionSet.ALL_OUTCOMES:  # the visible actions and their hazards' outcomes
            if avoid or self.outcome_view is None:
                return None
            visible_actions = frozenset(knowledge.visible_actions())
            schemas = visible_actions | {o for o, t in self.outcome_triggers.items() if t in visible_actions}
        elif action_set is ActionSet.VISIBLE:
            schemas = frozenset(knowledge.visible_actions())
        else:  # every action: behind its visibility predicate (costs), or with all of them true
            schemas = frozenset(a.name for a in domain.actions)
        world, _ = knowledge.authored.split_visibility(state)  # visibility the state holds: `visible` says it
        visible = knowledge.authored.visibility_predicates if action_set is ActionSet.ALL else knowledge.visible
        init = world | {m.Atom(v) for v in visible}
        avoided, steps = [], []
        for h in avoid:
            if h.trigger_args:  # bound to its trigger's arguments: a guard on ground steps
                bound = self._grounded_sources("trigger", h, state)
                if bound is None:
                    return None
                steps.append(AvoidSteps(bound))
                continue
            sources = self._grounded_sources("source", h, state)
            if sources is None:
                return None
            avoided.append(Avoid(frozenset(a.name for a in domain.actions if h.counts_at(a.name)),
                                 h.counts_at(None), sources))
        goal, outside = self._outside_sources(knowledge, goal, state)
        if outside is None:
            return None
        return Query(init, goal, schemas, action_set is ActionSet.COSTS, tuple(avoided) + outside, tuple(steps))

    def _outside_sources(self, knowledge: Knowledge, goal: m.Formula, state: State):
        """A goal's "not in a source of h" parts (``HazardSchema.source_at``: leaving a hazard
        area) as goal-state guards, which a translated task can hold; the rest of the goal."""
        parts = goal.parts if isinstance(goal, m.And) else (goal,)
        rest, guards = [], []
        for p in parts:
            h = None if not isinstance(p, m.Not) else \
                next((h for h in knowledge.authored.hazards if p == m.Not(h.source_at())), None)
            if h is None:
                rest.append(p)
                continue
            sources = self._grounded_sources("source", h, state)
            if sources is None:
                return goal, None
            guards.append(Avoid(frozenset(), True, sources))
        return m.conjoin(*rest), tuple(guards)

    def _grounded_sources(self, kind: str, h: HazardSchema, state: State):
        """``h.ground_sources`` (``kind`` "source") or ``h.ground_trigger_sources`` ("trigger"),
        kept in the game memo per hazard and static facts; None (a fresh call) when the source
        is not a conjunction of literals, or a trigger is not bound to its arguments."""
        key = (kind, self.memo.hazard_key(h), self._static(state))
        sources = self.memo.sources
        if key not in sources:
            ground = h.ground_sources if kind == "source" else h.ground_trigger_sources
            found = ground(self.semantics, state, self.fluents)
            self.memo.keep(sources, key, None if found is None else HashedOnce(found))
        return sources[key]

    def forbidden(self, knowledge: Knowledge, state: State) -> tuple[HazardSchema, ...]:
        """The met hazards in whose area ``state`` is: a plan from there does not take their
        triggers where they strike (domain knowledge: MOVE and TURN cannot be used in the oil
        spill), and may anywhere else -- a planning constraint, never a removal.  Not a chance
        outcome of its trigger (FOND): the step may work next time."""
        if not self.robust:
            return ()
        return tuple(h for h in knowledge.met_hazards() if h.triggers is not None and not knowledge.is_chance(h)
                     and h.in_area(self.semantics, state))

    def known(self, knowledge: Knowledge, state: State) -> tuple[HazardSchema, ...]:
        """The known hazards that may strike somewhere, by what ``state`` holds of their static
        facts (no oil known, no slip to plan around)."""
        if not self.robust:
            return ()
        hazards = knowledge.hazards_to_avoid()
        if not self.fluents:  # no fluents given: every atom would count as a static fact
            return hazards
        return tuple(h for h in hazards if self._grounded_sources("source", h, state) != ())

    def _static(self, state: State) -> State:
        """The atoms of ``state`` no action or hazard changes (for the last state asked about)."""
        kept = self._last_static
        if kept is None or kept[0] is not state:
            kept = self._last_static = (state, frozenset(state).difference(
                [a for a in state if a.predicate in self.fluents]))
        return kept[1]

    def _grounding(self, knowledge: Knowledge, action_set: ActionSet = ActionSet.VISIBLE) -> GroundedTask | None:
        """The game's task grounded once (None if the translator could not); for the
        all-outcomes task, the envelope of the domain's ``outcome_view``."""
        if action_set is ActionSet.ALL_OUTCOMES:
            return self._outcome_grounding(knowledge)
        with self._lock:
            if self._grounded is None:
                try:
                    self._grounded = self.memo.grounded or GroundedTask.translate(
                        envelope(knowledge.authored, knowledge.problem), self.request.timeout)
                except PlannerFailure:
                    self._grounded = False
                else:
                    self.memo.grounded = self._grounded
            return self._grounded or None

    def _outcome_grounding(self, knowledge: Knowledge) -> GroundedTask | None:
        with self._lock:
            if self._grounded_outcomes is None:
                try:
                    self._grounded_outcomes = self.memo.grounded_outcomes or GroundedTask.translate(
                        envelope(self.outcome_view, knowledge.problem), self.request.timeout)
                except PlannerFailure:
                    self._grounded_outcomes = False
                else:
                    self.memo.grounded_outcomes = self._grounded_outcomes
            return self._grounded_outcomes or None

    def _planned(self, knowledge: Knowledge, state: State, result, guarantee: Guarantee | None) -> Planned:
        failure = None
        if result.status.is_failure:
            failure = f"planner {result.status.value} ({result.engine})"
        plan = result.plan if result.status is PlanStatus.SOLVED else None
        return Planned(plan, guarantee if plan else None, knowledge.visible_actions(), result.planner_s,
                       result.engine, result.hidden_steps, failure, result.route,
                       result.status in (PlanStatus.TIMEOUT, PlanStatus.MEMOUT, PlanStatus.ERROR),
                       hazard_bound(knowledge), self._forbidden_names(knowledge, state))

    def _forbidden_names(self, knowledge: Knowledge, state: State) -> tuple[tuple[str, tuple[str, ...]], ...]:
        return tuple((h.name, h.triggers) for h in self.forbidden(knowledge, state))

    # ---------------------------------------------------------------- missions

    def plan(self, knowledge: Knowledge, state: State, goal: m.Formula, mode: Mode | None,
             fallback: bool = True, hide: bool = True) -> Planned:
        """A plan with the visible actions: robust or resilient w.r.t. the known hazards.

        With ``fallback``, robust falls back to resilient (and resilient to robust),
        then to best effort; without it, only the mode asked for will do.  Without ``hide``,
        the met hazards' triggers may be taken where they strike (``forbidden``): the last
        resort, so that the constraint never removes the only way on."""
        if not hide:
            knowledge = replace(knowledge, avoid=frozenset())
        hazards = self.known(knowledge, state)
        routed = self._route(knowledge, state, goal, hazards) if mode is not Mode.ROBUST else None  # robust: no route
        if routed is not None:
            return self._planned(knowledge, state, routed, Guarantee.RESILIENT)
        if not hazards:
            r = self._call(knowledge, state, goal, self.own)
            optimistic = self.own is ActionSet.ALL_OUTCOMES
            return self._planned(knowledge, state, r, Guarantee.OPTIMISTIC if optimistic else Guarantee.NONE_NEEDED)
        order = [Guarantee.ROBUST, Guarantee.RESILIENT] if mode is Mode.ROBUST else \
            [Guarantee.RESILIENT, Guarantee.ROBUST]
        spent, plain = 0.0, None
        for g in order if fallback else order[:1]:
            if g is Guarantee.ROBUST:
                r = self._call(knowledge, state, goal, self.own, avoid=hazards)
                found = r if r.status is PlanStatus.SOLVED or r.status.is_failure else None
            else:
                if plain is None:
                    plain = self._call(knowledge, state, goal, self.own)
                    spent += plain.planner_s
                r, found = plain, None
                if plain.status.is_failure:
                    found = plain
                elif plain.status is PlanStatus.SOLVED:
                    ok, seconds = self.resilient(knowledge, state, goal, plain.plan)
                    spent += seconds
                    found = plain if ok else None
                else:
                    break  # no plan at all: robust cannot exist either
            spent += r.planner_s if r is not plain else 0.0
            if found is not None:
                return replace(self._planned(knowledge, state, found, g), planner_s=spent)
        if fallback and plain is not None and plain.status is PlanStatus.SOLVED:
            return replace(self._planned(knowledge, state, plain, Guarantee.BEST_EFFORT), planner_s=spent)
        return Planned(None, None, knowledge.visible_actions(), spent, hazard_bound=hazard_bound(knowledge),
                       forbidden=self._forbidden_names(knowledge, state))

    def _route(self, knowledge: Knowledge, state: State, goal: m.Formula,
               hazards: tuple[HazardSchema, ...]) -> PlanResult | None:
        """A resilient route, validated, where the domain has chance outcomes (FOND): a plan
        that every outcome on the way leaves another such plan for (``routes.py``)."""
        if not self.routes:
            return None
        if self._routes is None:
            shared = self.memo.routes
            if shared is None:
                shared = self.memo.routes = ResilientRoutes(knowledge.authored, knowledge.problem)
            self._routes = shared.for_game()
        routes = self._routes
        if not routes or self.own is not ActionSet.VISIBLE:
            return None
        start = time.perf_counter()
        plan = routes.route(state, goal, knowledge.visible, frozenset(h.name for h in hazards))
        if plan is None:
            return None
        q = Question(state, goal, self.own, (), knowledge.visible, None)
        task = _compiled(knowledge, q)
        result = PlanResult(PlanStatus.SOLVED, plan, "afplan (resilient route, deep analysis)",
                            time.perf_counter() - start, route="resilient-route")
        result = self._validated(q, task, result)
        return result if result.status is PlanStatus.SOLVED else None

    def fewest_hidden(self, knowledge: Knowledge, state: State, goal: m.Formula, mode: Mode | None,
                      hide: bool = True) -> Planned:
        """Step (a): a plan over visible and hidden actions with the fewest hidden steps (the
        visibility predicates of the hidden actions it uses are Pred_v(h)); ``hide`` as for ``plan``."""
        if not hide:
            knowledge = replace(knowledge, avoid=frozenset())
        avoid = self.known(knowledge, state) if mode is Mode.ROBUST else ()
        r = self._call(knowledge, state, goal, ActionSet.COSTS, avoid=avoid, config="optimal")
        if avoid and r.status is not PlanStatus.SOLVED and not r.status.is_failure:  # no robust one: any
            r, avoid = self._call(knowledge, state, goal, ActionSet.COSTS, config="optimal"), ()
        return self._planned(knowledge, state, r, Guarantee.ROBUST if avoid else Guarantee.BEST_EFFORT)

    def empower(self, knowledge: Knowledge, state: State, pred_v: frozenset[str]) -> Planned:
        """A plan of empowering actions that achieves the visibility predicates ``pred_v``."""
        goal = m.conjoin(*(m.Atom(v) for v in sorted(pred_v)))
        r = self._call(knowledge, state, goal, ActionSet.COSTS, config="optimal")
        return self._planned(knowledge, state, r, None)

    # ---------------------------------------------------------------- resilience

    def resilient(self, knowledge: Knowledge, state: State, goal: m.Formula, plan: Plan) -> tuple[bool, float]:
        """Does every known hazard source on the plan's path leave a plan to the goal?
        (Which hazards count where: ``HazardSchema.counts_at``.)"""
        seconds, fresh = 0.0, 0
        for i, s in enumerate(self.path(state, plan)):
            nxt = plan.steps[i] if i < len(plan.steps) else None
            for t in self.consequences(knowledge, s, nxt):
                ok, spent, route = self.reachable(knowledge, t, goal)
                seconds += spent
                fresh += route in FRESH_ROUTES
                if not ok or fresh > MAX_FRESH_IN_CHECK:
                    return False, seconds  # past the budget: not shown resilient
        return True, seconds

    def path(self, state: State, plan: Plan) -> list[State]:
        """The states a plan visits from ``state``, by the agent's model of the actions."""
        return list(self._walk(state, plan.steps)[0])

    def cost(self, state: State, plan: Plan) -> float:
        """What ``plan`` costs from ``state``: its total-cost, or its length for a task without a
        metric (the agent's steps: an unrestricted hazard's outcome is none)."""
        if self.unit_cost:
            return float(sum(s.action not in self.after_a_step for s in plan.steps))
        return self._walk(state, plan.steps)[1]

    def _walk(self, state: State, steps: tuple[Step, ...]) -> tuple[tuple[State, ...], float]:
        """The states ``steps`` visit from ``state`` and their total-cost (kept in the game memo)."""
        key = (state, steps)
        known = self.memo.walks.get(key)
        if known is None:
            states, total = [state], 0.0
            for step in steps:
                out = self.semantics.apply(step.action, step.args, states[-1])
                states.append(out.state)
                total += out.cost
            known = (tuple(states), total)
            self.memo.keep(self.memo.walks, key, known)
        return known

    def consequences(self, knowledge: Knowledge, s: State, nxt: Step | None) -> list[State]:
        """Where the known hazards can leave the agent from ``s`` when its next step is ``nxt``
        (each hazard's, kept in the game memo)."""
        out = []
        for h in self.known(knowledge, s):
            key = (self.memo.hazard_key(h), s, nxt)
            known = self.memo.consequences.get(key)
            if known is None:
                known = tuple(h.consequences(self.semantics, s, nxt and nxt.action, nxt.args if nxt else ()))
                self.memo.keep(self.memo.consequences, key, known)
            out += known
        return out

    def reachable(self, knowledge: Knowledge, t: State, goal: m.Formula) -> tuple[bool, float]:
        """Is there a plan from ``t`` to the goal?  Also the planner time, and the route that
        answered (None: this game asked before)."""
        key = (t, goal, knowledge.visible)
        if key in self._exists_cache:
            return self._exists_cache[key], 0.0, None
        r = self._call(knowledge, t, goal, self.own, config="lama-first")
        ok = r.status is PlanStatus.SOLVED
        self._exists_cache[key] = ok
        return ok, r.planner_s, r.route
