"""Planning takes a plain task: a domain, a problem, and which actions carry a penalty per
step to take off the reported cost.  It knows nothing of the compiler that usually makes
them (planning is below authoring in the layers), and the compiler's task plans as is."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import antifragile_pddl.planning as planning
from antifragile_pddl.authoring.compiler import ActionSet, compile_task
from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.pddl.reader import parse_domain, parse_problem, read_problem
from antifragile_pddl.pddl.sexpr import Source
from antifragile_pddl.planning.results import PlanStatus
from antifragile_pddl.planning.solve import PlanRequest, Route, plan
from antifragile_pddl.planning.task import PlainTask
from conftest import ROOT

# Two ways from a to c: two walks (cost 3 each) or one jump, which costs 2 of its own and a
# penalty of 100 on top.  The cheapest plan in the task walks; with the penalty taken off,
# the jump would be cheaper, and its reported cost must be its own.
DOMAIN = """(define (domain hops)
  (:requirements :strips :action-costs)
  (:predicates (at ?p) (next ?a ?b) (far ?a ?b))
  (:functions (total-cost) - number)
  (:action walk :parameters (?a ?b) :precondition (and (at ?a) (next ?a ?b))
    :effect (and (not (at ?a)) (at ?b) (increase (total-cost) 3)))
  (:action jump :parameters (?a ?b) :precondition (and (at ?a) (far ?a ?b))
    :effect (and (not (at ?a)) (at ?b) (increase (total-cost) 102))))
"""
PROBLEM = """(define (problem hop) (:domain hops) (:objects a b c)
  (:init (at a) (next a b) (next b c) (far a c) (= (total-cost) 0))
  (:goal (at c)) (:metric minimize (total-cost)))
"""
LAYERS_ABOVE_PLANNING = ("authoring", "analysis", "agent", "render", "cli")


def hops(penalised: frozenset[str] = frozenset({"jump"}), penalty: int = 100) -> PlainTask:
    domain = parse_domain(Source("hops.pddl", DOMAIN))
    problem = parse_problem(Source("hop.pddl", PROBLEM), domain)
    return PlainTask(domain, problem, penalised, penalty, unit_cost=False)


def imported_modules(path: Path) -> set[str]:
    """The absolute names of the antifragile_pddl modules a planning module imports."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:  # relative to antifragile_pddl.planning
                base = ["antifragile_pddl", "planning"][: 3 - node.level]
                found.add(".".join(base + ([node.module] if node.module else [])))
            elif node.module:
                found.add(node.module)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
    return {name for name in found if name.startswith("antifragile_pddl")}


def test_planning_imports_no_layer_above_it():
    files = sorted(Path(planning.__file__).parent.glob("*.py"))
    assert len(files) > 5
    for path in files:
        for name in imported_modules(path):
            layer = name.split(".")[1] if "." in name else ""
            assert layer not in LAYERS_ABOVE_PLANNING, f"{path.name} imports {name}"


@pytest.mark.parametrize("route", [Route.UP, Route.DRIVER], ids=lambda r: r.value)
def test_a_plain_task_plans_with_its_own_costs(route):
    r = plan(hops(), PlanRequest(config="optimal", route=route, timeout=120))
    assert r.status is PlanStatus.SOLVED, r.reason
    assert [str(s) for s in r.plan.steps] == ["(walk a b)", "(walk b c)"]
    assert r.plan.cost == 6 and r.hidden_steps == 0 and not r.plan.unit_cost


def test_the_penalty_of_each_penalised_step_is_taken_off_the_cost():
    # Without walks, the jump is the only plan: the task's cost 102, its own 2.
    task = hops()
    domain = task.domain.with_actions(tuple(a for a in task.domain.actions if a.name == "jump"))
    r = plan(PlainTask(domain, task.problem, task.hidden_actions, task.penalty, False),
             PlanRequest(config="optimal", route=Route.DRIVER, timeout=120))
    assert r.status is PlanStatus.SOLVED, r.reason
    assert [str(s) for s in r.plan.steps] == ["(jump a c)"]
    assert r.plan.cost == 2 and r.hidden_steps == 1


def test_without_a_penalty_the_task_cost_is_reported():
    task = hops()
    domain = task.domain.with_actions(tuple(a for a in task.domain.actions if a.name == "jump"))
    r = plan(PlainTask(domain, task.problem), PlanRequest(config="optimal", route=Route.DRIVER))
    assert r.plan is not None and r.plan.cost == 102 and r.hidden_steps == 0


def test_the_compilers_task_plans_as_a_plain_task():
    authored = read_authored(ROOT / "domains/warehouse/domain.pddl")
    prob = read_problem(ROOT / "problems/warehouse/p01.pddl", authored.domain)
    compiled = compile_task(authored, prob, ActionSet.COSTS)
    request = PlanRequest(config="optimal", route=Route.DRIVER, timeout=120)
    direct, plain = plan(compiled, request), plan(PlainTask.of(compiled), request)
    assert direct.status is PlanStatus.SOLVED, direct.reason
    assert (plain.status, plain.plan, plain.hidden_steps) == (direct.status, direct.plan, direct.hidden_steps)
    # The penalty is the compiler's, and none of it is left in the reported cost.
    assert compiled.penalty > 0 and direct.plan.cost < compiled.penalty
