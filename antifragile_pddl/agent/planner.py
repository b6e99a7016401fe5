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
from dataclasses import dataclass, replace

from ..authoring.compiler import ActionSet, CompiledTask, compile_task
from ..authoring.declarations import HazardSchema, Partition
from ..pddl import model as m
from ..pddl.semantics import Semantics, State
from ..planning.plans import Plan
from ..planning.solve import PlanRequest, plan as run_planner
from ..planning.results import PlanStatus
from .knowledge import Knowledge
from ..authoring.policy import Mode


BLIND = "astar(blind())"


class Guarantee(enum.Enum):
    ROBUST = "robust"
    RESILIENT = "resilient"
    BEST_EFFORT = "best-effort"
    NONE_NEEDED = "no known hazards"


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

    @property
    def found(self) -> bool:
        return self.plan is not None


class Planner:
    def __init__(self, request: PlanRequest, semantics: Semantics, unit_cost: bool = False):
        self.request = request
        self.semantics = semantics
        self.unit_cost = unit_cost  # the task has no metric: a plan costs its length
        self._exists_cache: dict[tuple, bool] = {}

    # ---------------------------------------------------------------- one call

    def _call(self, knowledge: Knowledge, state: State, goal: m.Formula, action_set: ActionSet,
              avoid: tuple[HazardSchema, ...] = (), config: str | None = None) -> tuple[CompiledTask, object]:
        task = compile_task(knowledge.authored, knowledge.problem, action_set, visible=knowledge.visible,
                            init=state, goal=goal, avoid=avoid)
        request = self.request if config is None else replace(self.request, config=config)
        result = run_planner(task, request)
        if result.status is PlanStatus.UNSUPPORTED and request.config == "optimal":
            # LM-cut supports neither conditional effects nor the axioms Fast Downward
            # makes of "not in a hazard source"; blind A* supports both and is as exact.
            result = run_planner(task, replace(request, config=BLIND))
        return task, result

    def _planned(self, knowledge: Knowledge, result, guarantee: Guarantee | None) -> Planned:
        failure = None
        if result.status.is_failure:
            failure = f"planner {result.status.value} ({result.engine})"
        plan = result.plan if result.status is PlanStatus.SOLVED else None
        return Planned(plan, guarantee if plan else None, knowledge.visible_actions(), result.planner_s,
                       result.engine, result.hidden_steps, failure)

    # ---------------------------------------------------------------- missions

    def plan(self, knowledge: Knowledge, state: State, goal: m.Formula, mode: Mode | None,
             fallback: bool = True) -> Planned:
        """A plan with the visible actions: robust or resilient w.r.t. the known hazards.

        With ``fallback``, robust falls back to resilient (and resilient to robust),
        then to best effort; without it, only the mode asked for will do."""
        hazards = knowledge.hazards_to_avoid()
        if not hazards:
            _, r = self._call(knowledge, state, goal, ActionSet.VISIBLE)
            return self._planned(knowledge, r, Guarantee.NONE_NEEDED)
        order = [Guarantee.ROBUST, Guarantee.RESILIENT] if mode is Mode.ROBUST else \
            [Guarantee.RESILIENT, Guarantee.ROBUST]
        spent, plain = 0.0, None
        for g in order if fallback else order[:1]:
            if g is Guarantee.ROBUST:
                _, r = self._call(knowledge, state, goal, ActionSet.VISIBLE, avoid=hazards)
                found = r if r.status is PlanStatus.SOLVED or r.status.is_failure else None
            else:
                if plain is None:
                    _, plain = self._call(knowledge, state, goal, ActionSet.VISIBLE)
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
                return replace(self._planned(knowledge, found, g), planner_s=spent)
        if fallback and plain is not None and plain.status is PlanStatus.SOLVED:
            return replace(self._planned(knowledge, plain, Guarantee.BEST_EFFORT), planner_s=spent)
        return Planned(None, None, knowledge.visible_actions(), spent)

    def fewest_hidden(self, knowledge: Knowledge, state: State, goal: m.Formula,
                      mode: Mode | None) -> tuple[Planned, frozenset[str]]:
        """Step (a): a plan over visible and hidden actions with the fewest hidden steps,
        and Pred_v(h), the visibility predicates of the hidden actions it uses."""
        avoid = knowledge.hazards_to_avoid() if mode is Mode.ROBUST else ()
        _, r = self._call(knowledge, state, goal, ActionSet.COSTS, avoid=avoid, config="optimal")
        if avoid and r.status is not PlanStatus.SOLVED and not r.status.is_failure:
            _, r = self._call(knowledge, state, goal, ActionSet.COSTS, config="optimal")
        planned = self._planned(knowledge, r, Guarantee.ROBUST if avoid else Guarantee.BEST_EFFORT)
        if planned.plan is None:
            return planned, frozenset()
        roles = {x.action: x for x in knowledge.authored.roles}
        pred_v = frozenset(roles[s.action].visibility for s in planned.plan.steps
                           if roles[s.action].partition is Partition.HIDDEN)
        return planned, pred_v

    def empower(self, knowledge: Knowledge, state: State, pred_v: frozenset[str]) -> Planned:
        """A plan of empowering actions that achieves the visibility predicates ``pred_v``."""
        goal = m.conjoin(*(m.Atom(v) for v in sorted(pred_v)))
        _, r = self._call(knowledge, state, goal, ActionSet.COSTS, config="optimal")
        return self._planned(knowledge, r, None)

    # ---------------------------------------------------------------- resilience

    def resilient(self, knowledge: Knowledge, state: State, goal: m.Formula, plan: Plan) -> tuple[bool, float]:
        """Does every known hazard source on the plan's path leave a plan to the goal?
        (Which hazards count where: ``HazardSchema.counts_at``.)"""
        seconds = 0.0
        for i, s in enumerate(self.path(state, plan)):
            nxt = plan.steps[i] if i < len(plan.steps) else None
            for t in self.consequences(knowledge, s, nxt.action if nxt else None):
                ok, spent = self.reachable(knowledge, t, goal)
                seconds += spent
                if not ok:
                    return False, seconds
        return True, seconds

    def path(self, state: State, plan: Plan) -> list[State]:
        """The states a plan visits from ``state``, by the agent's model of the actions."""
        out = [state]
        for step in plan.steps:
            out.append(self.semantics.apply(step.action, step.args, out[-1]).state)
        return out

    def cost(self, state: State, plan: Plan) -> float:
        """What ``plan`` costs from ``state``: its total-cost, or its length for a task without a metric."""
        if self.unit_cost:
            return float(len(plan))
        total, s = 0.0, state
        for step in plan.steps:
            out = self.semantics.apply(step.action, step.args, s)
            total, s = total + out.cost, out.state
        return total

    def consequences(self, knowledge: Knowledge, s: State, next_action: str | None) -> list[State]:
        out = []
        for h in knowledge.hazards_to_avoid():
            if not h.counts_at(next_action):
                continue
            out += h.consequences(self.semantics, s)
        return out

    def reachable(self, knowledge: Knowledge, t: State, goal: m.Formula) -> tuple[bool, float]:
        key = (t, goal, knowledge.visible)
        if key in self._exists_cache:
            return self._exists_cache[key], 0.0
        _, r = self._call(knowledge, t, goal, ActionSet.VISIBLE, config="lama-first")
        ok = r.status is PlanStatus.SOLVED
        self._exists_cache[key] = ok
        return ok, r.planner_s
