"""What the planner answers about a system without exploring its state space.

Each question is one Fast Downward call on the task compiled for an action set
(the same action set, visibility and start state as the exact analysis):

- does a plan exist for a mission (c, g)?  Solved: yes; proven unsolvable: no;
- does a *robust* plan exist?  The same question on the task with "never be in a
  hazard source" compiled in (``compile_task(avoid=...)``: an unrestricted
  hazard's source may not be visited, the goal state included, and an action
  that triggers a hazard may not be taken in its source) -- exactly the
  definition of a robust plan;
- from a hazard consequence t, does a plan for (t, g) exist?

Only a proof of unsolvability counts as "no"; a search that gives up answers
nothing, and a planner that times out or fails raises ``PlannerFailure`` (the
analysis cannot go on without its answer; ``afplan classify`` exits 3).  Whether *every* plan is resilient is not a planning
question (it quantifies over plans), so the planner never decides resilience
of a system, only of the plans it is shown.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..authoring.compiler import ActionSet, CompiledTask, compile_task
from ..authoring.hazards import HazardSchema
from ..errors import PlannerFailure
from ..pddl import model as m
from ..planning.solve import PlanRequest, Route, plan
from ..planning.plans import Plan
from ..planning.results import PlanResult, PlanStatus
from .system import ActionChoice, System

PROVING = "optimal"  # A* with LM-cut: complete, so "unsolvable" is a proof, and cost-optimal
# Avoiding hazard sources compiles to negated existentials, which Fast Downward turns into
# axioms; LM-cut does not support them, blind A* does (and is just as complete and optimal).
PROVING_AVOID = "astar(blind())"
FINDING = "lama-first"


@dataclass(frozen=True)
class Answer:
    """A planner's answer: True (a plan, given), False (proven none), None (no answer)."""

    exists: bool | None
    plan: Plan | None = None
    hidden: frozenset[str] = frozenset()  # hidden actions the plan uses
    status: PlanStatus | None = None


def compiled(system: System, choice: ActionChoice, start: frozenset[m.Atom], goal: m.Formula,
             avoid: tuple[HazardSchema, ...] = (), visibility: frozenset[str] | None = None) -> CompiledTask:
    """The task of ``choice`` from ``start`` (visibility atoms of ``start`` are ignored; the
    choice's visibility, or ``visibility`` when given, holds) to ``goal``."""
    init, _ = system.authored.split_visibility(start)
    task = compile_task(system.authored, system.problem, ActionSet.COSTS,
                        visible=choice.visibility if visibility is None else visibility,
                        init=init, goal=goal, avoid=avoid)
    actions = tuple(a for a in task.domain.actions if a.name in choice.actions)
    return replace(task, domain=task.domain.with_actions(actions),
                   hidden_actions=task.hidden_actions & choice.actions)


def ask(task: CompiledTask, config: str | None = None, timeout: float | None = None) -> Answer:
    """Plan for ``task`` (by default completely and cost-optimally, so a failure is a proof)."""
    if config is None:
        config = PROVING_AVOID if _has_negated_quantifiers(task) else PROVING
    r = plan(task, PlanRequest(config=config, route=Route.DRIVER, timeout=timeout))
    _raise_on_failure(r, timeout)
    if r.status is PlanStatus.SOLVED and r.plan is not None:
        used = frozenset(s.action for s in r.plan.steps if s.action in task.hidden_actions)
        return Answer(True, r.plan, used, r.status)
    return Answer(False if r.status is PlanStatus.UNSOLVABLE else None, None, frozenset(), r.status)


def _raise_on_failure(result: PlanResult, timeout: float | None) -> None:
    """A planner that fails answers nothing about the task: the analysis cannot go on."""
    if result.status is PlanStatus.TIMEOUT:
        within = f" within {timeout:g} s" if timeout is not None else ""
        raise PlannerFailure(f"planner timeout: Fast Downward gave no answer{within} (raise --timeout)")
    if result.status.is_failure:
        why = f": {result.reason}" if result.reason else ""
        raise PlannerFailure(f"planner failure: Fast Downward ended with '{result.status.value}'{why}")


def _has_negated_quantifiers(task: CompiledTask) -> bool:
    def walk(f, negated: bool) -> bool:
        if isinstance(f, m.Not):
            return walk(f.arg, not negated)
        if isinstance(f, (m.Exists, m.Forall)):
            return True
        if isinstance(f, (m.And, m.Or)):
            return any(walk(p, negated) for p in f.parts)
        if isinstance(f, m.Imply):
            return walk(f.antecedent, not negated) or walk(f.consequent, negated)
        return False

    return any(walk(a.precondition, False) for a in task.domain.actions) or walk(task.problem.goal, False)


def hazards_of(system: System, names: frozenset[str]) -> tuple[HazardSchema, ...]:
    return tuple(h for h in system.authored.hazards if h.name in names)


def plan_exists(system: System, choice: ActionChoice, start: frozenset[m.Atom], goal: m.Formula,
                config: str | None = None, timeout: float | None = None) -> Answer:
    return ask(compiled(system, choice, start, goal), config, timeout)


def robust_plan_exists(system: System, choice: ActionChoice, start: frozenset[m.Atom], goal: m.Formula,
                       hazards: frozenset[str], config: str | None = None,
                       timeout: float | None = None) -> Answer:
    return ask(compiled(system, choice, start, goal, avoid=hazards_of(system, hazards)), config, timeout)


def visibility_of_state(system: System, state: int) -> frozenset[str]:
    return system.authored.split_visibility(system.ground.fluents(state))[1]
