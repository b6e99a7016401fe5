"""The route auto never fails where another route succeeds: a task unified-planning cannot
read goes to Fast Downward's driver, which says so (the real planner, both routes)."""

from __future__ import annotations

from antifragile_pddl.authoring.compiler import ActionSet, compile_task
from antifragile_pddl.authoring.declarations import parse_authored
from antifragile_pddl.pddl.reader import parse_problem
from antifragile_pddl.pddl.sexpr import Source
from antifragile_pddl.planning.results import PlanStatus
from antifragile_pddl.planning.solve import PlanRequest, Route, plan

# An object named like a predicate (the tile `sink` and the predicate `(sink ?t)`): valid
# PDDL that Fast Downward reads, and unified-planning 1.3.0's reader refuses.
DOMAIN = """(define (domain kitchen)
  (:requirements :strips :typing)
  (:types tile)
  (:predicates (at ?t - tile) (link ?a ?b - tile) (sink ?t - tile) (clean))
  (:action move :parameters (?a ?b - tile) :precondition (and (at ?a) (link ?a ?b))
    :effect (and (not (at ?a)) (at ?b)))
  (:action wash :parameters (?t - tile) :precondition (and (at ?t) (sink ?t)) :effect (clean)))"""
PROBLEM = """(define (problem p) (:domain kitchen)
  (:objects counter sink - tile)
  (:init (at counter) (link counter sink) (sink sink))
  (:goal (clean)))"""


def _task():
    authored = parse_authored(Source("kitchen.pddl", DOMAIN))
    return compile_task(authored, parse_problem(Source("p.pddl", PROBLEM), authored.domain), ActionSet.ALL)


def test_a_task_unified_planning_cannot_read_is_planned_by_the_driver_and_says_so():
    up = plan(_task(), PlanRequest(route=Route.UP))
    assert up.status is PlanStatus.UNSUPPORTED and up.reason.startswith("unified-planning cannot read")
    auto = plan(_task(), PlanRequest())
    assert auto.status is PlanStatus.SOLVED and auto.route == "driver"
    assert [str(s) for s in auto.plan.steps] == ["(move counter sink)", "(wash sink)"]
    assert "unified-planning cannot read the task" in auto.fallback and "driver planned it" in auto.fallback
    driver = plan(_task(), PlanRequest(route=Route.DRIVER))
    assert driver.plan.steps == auto.plan.steps and not driver.fallback
