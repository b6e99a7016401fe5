"""Plans with a guarantee against the known hazards: what ``afplan plan --mode`` asks for.

The known hazards are every declared hazard, evaluated on the problem's facts
(what the problem says is where they can strike).  A *robust* plan passes no
hazard source (the compiler forbids a triggering action in its source and
acting in, or ending in, the source of an unrestricted hazard).  A *resilient*
plan may pass sources, provided every consequence on its path still has a plan
to the goal; afplan checks the cheapest plan, and when that one is not
resilient it tries a robust one (robust implies resilient).  Which hazards
count at which state of the path: ``HazardSchema.counts_at``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..authoring.compiler import ActionSet, compile_task
from ..authoring.declarations import AuthoredDomain
from ..authoring.policy import Mode
from ..pddl import model as m
from ..pddl.semantics import Semantics, State
from ..planning.plans import Plan
from ..planning.results import PlanResult, PlanStatus
from ..planning.solve import PlanRequest, plan


@dataclass(frozen=True)
class GuaranteedPlan:
    result: PlanResult  # the planner's answer for the plan returned (or the last call made)
    mode: Mode | None  # the guarantee the plan has (None: none was asked for)
    note: str = ""  # why a resilient request came back robust, or why there is no plan


def plan_in_mode(authored: AuthoredDomain, problem: m.Problem, action_set: ActionSet, mode: Mode | None,
                 request: PlanRequest) -> GuaranteedPlan:
    """A plan for ``problem`` that is robust or resilient with respect to the declared hazards."""
    task = compile_task(authored, problem, action_set)
    if mode is None or not authored.hazards:
        return GuaranteedPlan(plan(task, request), mode)
    if mode is Mode.RESILIENT:
        first = plan(task, request)
        if not _solved(first):
            return GuaranteedPlan(first, mode)
        broken = _first_unrecoverable(authored, problem, action_set, first.plan, request)
        if broken is None:
            return GuaranteedPlan(first, Mode.RESILIENT)
        note = f"the cheapest plan is not resilient ({broken}); a robust plan instead"
    else:
        note = ""
    robust = plan(compile_task(authored, problem, action_set, avoid=authored.hazards), request)
    if not _solved(robust):
        return GuaranteedPlan(robust, mode, note)
    return GuaranteedPlan(robust, Mode.ROBUST, note)


def _solved(r: PlanResult) -> bool:
    return r.status is PlanStatus.SOLVED and r.plan is not None


def _first_unrecoverable(authored: AuthoredDomain, problem: m.Problem, action_set: ActionSet, p: Plan,
                         request: PlanRequest) -> str | None:
    """The first hazard on the plan's path whose consequence has no plan to the goal, if any.

    The path is walked in the compiled task (its empowering steps set visibility
    predicates), so a consequence keeps the visibility the plan had gained and any a
    hazard set or cleared; the plan from there uses what is visible there.
    """
    walk = compile_task(authored, problem, action_set, project=False)
    sem = Semantics(walk.domain, walk.problem)
    state: State = State(walk.problem.init)
    lookup = replace(request, config="lama-first")
    for i in range(len(p.steps) + 1):
        nxt = p.steps[i] if i < len(p.steps) else None
        for h in authored.hazards:
            for t in h.consequences(sem, state, nxt and nxt.action, nxt.args if nxt else ()):
                r = plan(compile_task(authored, problem, action_set, init=t), lookup)
                if r.status.is_failure:
                    return f"the check of {h.name} at step {i} ended in a planner {r.status.value}"
                if r.status is PlanStatus.UNSOLVABLE:
                    return f"{h.name} at step {i} leads where no plan reaches the goal"
                if not _solved(r):
                    return f"{h.name} at step {i} leads where the planner found no plan to the goal"
        if nxt is not None:
            state = sem.apply(p.steps[i].action, p.steps[i].args, state).state
    return None
