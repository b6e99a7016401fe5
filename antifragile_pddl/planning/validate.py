"""Plan validation by simulation with afplan's own semantics (``pddl.semantics``).

``validate`` applies a plan step by step to a domain and problem, from the
problem's initial state or a given one, and checks the goal at the end.  It
reports the first step whose precondition fails (with the atoms missing), the
states visited and the plan's cost under the task's metric.  It uses neither
the planner that made the plan nor unified-planning: every plan a planner
returns is checked here (``solve.checked``); on the unified-planning route,
that library's own validator checks it too when it can afford the task, and
tests/planning/test_validate.py compares the two verdicts.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..pddl import model as m
from ..pddl.semantics import Semantics, State
from .plans import Plan


@dataclass(frozen=True)
class Validation:
    valid: bool
    message: str
    cost: float  # the metric's total-cost when the task has one, else the number of steps
    path: tuple[State, ...]  # states visited, the initial one first (up to the failure)
    failed_step: int | None = None  # 0-based index of the first step that is not applicable


def validate(domain: m.Domain, problem: m.Problem, plan: Plan,
             init: State | None = None, semantics: Semantics | None = None) -> Validation:
    """Simulate ``plan`` from ``init`` (default: the problem's) and check the goal."""
    sem = semantics or Semantics(domain, problem)
    state: State = State(problem.init) if init is None else init
    path = [state]
    cost = 0.0
    for i, step in enumerate(plan.steps):
        action = sem.actions.get(step.action)
        if action is None:
            return Validation(False, f"step {i + 1} {step}: unknown action", cost, tuple(path), i)
        b = sem.binding(action, step.args)
        if b is None:
            return Validation(False, f"step {i + 1} {step}: wrong number or type of arguments",
                              cost, tuple(path), i)
        if not sem.holds(action.precondition, state, b):
            missing = " ".join(_show(c, b) for c in sem.unsatisfied(action.precondition, state, b))
            return Validation(False, f"step {i + 1} {step}: precondition does not hold: {missing}",
                              cost, tuple(path), i)
        out = sem.apply_effect(action.effect, state, b)
        state, cost = out.state, cost + out.cost
        path.append(state)
    if problem.metric is None:
        cost = float(len(plan.steps))
    if not sem.holds(problem.goal, state, {}):
        missing = " ".join(_show(c, {}) for c in sem.unsatisfied(problem.goal, state, {}))
        return Validation(False, f"the goal does not hold after the plan: {missing}", cost, tuple(path))
    return Validation(True, "valid", cost, tuple(path))


def _show(f: m.Formula, b: dict[str, str]) -> str:
    if isinstance(f, m.Atom):
        return str(f.ground(b))
    if isinstance(f, m.Not) and isinstance(f.arg, m.Atom):
        return f"(not {f.arg.ground(b)})"
    return "(a " + type(f).__name__.lower() + " condition)"
