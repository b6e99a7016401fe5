"""The planner wrapper: one entry point from a planning task to a validated plan.

Small tasks go through unified-planning's engine interface (any installed
engine by name, Fast Downward by default).  unified-planning's model holds
every grounding of every fluent, so past ``UP_GROUNDINGS_LIMIT`` groundings
Fast Downward is run through its own driver on the PDDL afplan wrote (the
route ``auto`` picks; ``up`` and ``driver`` force one).  Either way the
planner runs in a child process that the request's timeout and memory limit
bound and a Ctrl-C stops.  Whatever ran, the plan is validated against the
task before it is returned.
"""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass, replace
from math import prod

from ..errors import InputError
from ..pddl import model as m
from ..pddl.writer import write_domain, write_problem
from . import fast_downward
from .plans import Plan
from .results import (DEFAULT_CONFIG, REFUSED, REWRITE_REFUSED, UNREADABLE, PlanResult, PlanStatus,
                      SearchConfig, search_config)
from .task import PlanningTask
from .validate import validate

UP_GROUNDINGS_LIMIT = 50_000
FAST_DOWNWARD = "fast-downward"


class Route(enum.Enum):
    AUTO = "auto"
    UP = "up"
    DRIVER = "driver"


@dataclass(frozen=True)
class PlanRequest:
    planner: str = FAST_DOWNWARD
    config: str = DEFAULT_CONFIG  # a name in results.CONFIGS or a Fast Downward search string
    route: Route = Route.AUTO
    timeout: float | None = None  # wall-clock seconds for the whole call
    memory_mb: int | None = None  # the planner's memory, in MiB


def fluent_groundings(domain: m.Domain, problem: m.Problem) -> int:
    """How many ground atoms unified-planning's model would enumerate for the task."""
    from ..pddl.semantics import Semantics

    sem = Semantics(domain, problem)
    return sum(prod(len(sem.objects_of.get(p.type, ())) for p in pred.parameters)
               for pred in (*domain.predicates, *domain.functions))


def choose_route(task: PlanningTask, request: PlanRequest) -> Route:
    if request.route is not Route.AUTO:
        if request.route is Route.DRIVER and request.planner != FAST_DOWNWARD:
            raise InputError(f"the driver route runs Fast Downward only, not '{request.planner}'")
        return request.route
    if request.planner != FAST_DOWNWARD:
        return Route.UP
    big = fluent_groundings(task.domain, task.problem) > UP_GROUNDINGS_LIMIT
    return Route.DRIVER if big else Route.UP


def plan(task: PlanningTask, request: PlanRequest = PlanRequest()) -> PlanResult:
    """Plan for ``task``; a SOLVED result carries a plan valid for the task, with its own cost.

    The request's timeout bounds the whole call; a timeout is a TIMEOUT result.
    """
    deadline = None if request.timeout is None else time.time() + request.timeout
    try:
        config: SearchConfig | None = search_config(request.config)
    except KeyError:
        raise InputError(f"unknown Fast Downward configuration '{request.config}'") from None
    texts = write_domain(task.domain), write_problem(task.problem, task.domain)
    route = choose_route(task, request)
    if route is Route.DRIVER:
        result = fast_downward.run(*texts, config, _left(deadline), request.memory_mb)
        verdict = None
    else:
        result, verdict = _through_unified(task, request, config, texts, deadline)
        if _refused_by_unified_planning(result) and request.route is Route.AUTO \
                and request.planner == FAST_DOWNWARD:
            # the route auto never fails where the driver succeeds: it reads PDDL itself
            result, verdict, route = _on_the_driver(result, texts, config, deadline, request), None, Route.DRIVER
    result = replace(result, route=route.value)
    if result.status is not PlanStatus.SOLVED or result.plan is None:
        return result
    return checked(task, result, verdict)


def _refused_by_unified_planning(result: PlanResult) -> bool:
    """Did unified-planning refuse the task, or Fast Downward's translator what unified-planning
    made of it: its reader (a name it cannot take, a type declared twice), its engine or writer
    raising, or the translator refusing its rewrite (an action with an empty effect is written
    with none)?  Fast Downward's search refusing a configuration's features (LM-cut and axioms)
    answers on the driver as it did there: no second call."""
    return result.status is PlanStatus.UNSUPPORTED and result.reason.startswith((UNREADABLE, REFUSED, REWRITE_REFUSED))


def _on_the_driver(refused: PlanResult, texts: tuple[str, str], config: SearchConfig | None,
                   deadline: float | None, request: PlanRequest) -> PlanResult:
    """The driver's answer on the task unified-planning refused; its ``fallback`` says why."""
    result = fast_downward.run(*texts, config, _left(deadline), request.memory_mb)
    if result.status is PlanStatus.SOLVED:
        why = f"{refused.reason}: Fast Downward's driver planned it"
    else:
        why = f"{refused.reason}: Fast Downward's driver answered {result.status.value}" \
              + (f" ({result.reason})" if result.reason else "")
    return replace(result, fallback=why)


def _left(deadline: float | None) -> float | None:
    return None if deadline is None else max(0.0, deadline - time.time())


def _through_unified(task: PlanningTask, request: PlanRequest, config: SearchConfig,
                     texts: tuple[str, str], deadline: float | None):
    """unified-planning's answer, and its validator's verdict on the plan when affordable."""
    from . import unified

    solve_texts = texts
    if _all_unit_costs(task):
        # unified-planning 1.3.0's PDDL reader crashes (UnboundLocalError on
        # use_plan_length) when every action costs exactly 1, or there is no
        # action at all; plan length is the same objective.
        solve_texts = _without_costs(task)
    engine_config = config if request.planner == FAST_DOWNWARD else None
    check = texts if _quantifiers_affordable(task) else None
    return unified.run(unified.UnifiedCall(*solve_texts, request.planner, engine_config, deadline,
                                           request.memory_mb, check))


def checked(task: PlanningTask, result: PlanResult,
            up_verdict: tuple[bool, str] | None = None) -> PlanResult:
    """Validate the plan of ``result`` against the task; report its own cost and hidden steps.

    ``up_verdict`` is unified-planning's validator's on the same plan, when it ran.
    """
    assert result.plan is not None
    v = validate(task.domain, task.problem, result.plan)
    if not v.valid:
        return _invalid(result, f"the planner returned an invalid plan: {v.message}")
    if up_verdict is not None and not up_verdict[0]:
        return _invalid(result, "unified-planning's validator rejects the plan afplan accepted: "
                                f"{up_verdict[1]}")
    hidden = sum(1 for s in result.plan.steps if s.action in task.hidden_actions)
    own = v.cost - task.penalty * hidden
    plan = Plan(result.plan.steps, int(own) if own == int(own) else own, task.unit_cost)
    return replace(result, plan=plan, hidden_steps=hidden)


def _invalid(result: PlanResult, reason: str) -> PlanResult:
    return replace(result, status=PlanStatus.ERROR, plan=None, reason=reason,
                   log=f"{reason}\n{result.log}")


def _cost_effects(action: m.Action) -> list[m.Increase]:
    return [e for e in m.effect_parts(action.effect) if isinstance(e, m.Increase)]


def _all_unit_costs(task: PlanningTask) -> bool:
    if task.problem.metric is None:
        return False
    return all([e.amount for e in _cost_effects(a)] == [1] for a in task.domain.actions)


def _without_costs(task: PlanningTask) -> tuple[str, str]:
    actions = tuple(replace(a, effect=m.combine_effects(*(e for e in m.effect_parts(a.effect)
                                                            if not isinstance(e, m.Increase))))
                    for a in task.domain.actions)
    functions = tuple(f for f in task.domain.functions if f.name != "total-cost")
    domain = replace(task.domain, actions=actions, functions=functions,
                     requirements=tuple(r for r in task.domain.requirements if r != ":action-costs"))
    problem = replace(task.problem, metric=None,
                      numeric_init=tuple((t, v) for t, v in task.problem.numeric_init if t.name != "total-cost"))
    return write_domain(domain), write_problem(problem, domain)


UP_QUANTIFIER_LIMIT = 10_000


def _quantifiers_affordable(task: PlanningTask) -> bool:
    """Can unified-planning's validator afford the task's quantifiers?

    Its state evaluator expands every quantifier over all objects: "not in the
    source of a six-parameter hazard" is a million terms on the robot grid, and
    takes minutes.  Our simulator joins such formulas against the state instead.
    """
    from ..pddl.semantics import Semantics

    sem = Semantics(task.domain, task.problem)

    def size(f) -> int:
        if isinstance(f, (m.Exists, m.Forall)):
            return prod(len(sem.objects_of.get(p.type, ())) for p in f.parameters) * max(1, size(f.body))
        if isinstance(f, m.Not):
            return size(f.arg)
        if isinstance(f, (m.And, m.Or)):
            return max((size(p) for p in f.parts), default=0)
        if isinstance(f, m.Imply):
            return max(size(f.antecedent), size(f.consequent))
        return 0

    formulas = [task.problem.goal] + [a.precondition for a in task.domain.actions]
    return max(size(f) for f in formulas) <= UP_QUANTIFIER_LIMIT
