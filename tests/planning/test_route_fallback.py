"""The route auto never fails where another route succeeds: a task unified-planning cannot
read, or its engine refuses, goes to Fast Downward's driver, which says so (the real
planner, both routes)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from antifragile_pddl.authoring.compiler import ActionSet, compile_task
from antifragile_pddl.authoring.declarations import parse_authored
from antifragile_pddl.pddl.reader import parse_problem
from antifragile_pddl.pddl.sexpr import Source
from antifragile_pddl.planning.results import PlanStatus
from antifragile_pddl.planning.solve import PlanRequest, Route, plan

AFPLAN = (sys.executable, "-m", "antifragile_pddl.cli.main")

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


SURVEY = Path(__file__).parents[1] / "domains" / "survey"


def _read(domain: str, problem: str):
    authored = parse_authored(Source("domain.pddl", domain))
    return compile_task(authored, parse_problem(Source("p.pddl", problem), authored.domain), ActionSet.ALL)


def test_a_type_declared_twice_is_planned_by_the_driver_on_the_cli_plan_and_run():
    """The IPC shape unified-planning refuses ("Type area is declared more than once") plans on
    the route auto, with `afplan plan` (exit 0, the route said) and `afplan run`."""
    task = _read((SURVEY / "domain.pddl").read_text(), (SURVEY / "problem.pddl").read_text())
    auto = plan(task, PlanRequest())
    assert auto.status is PlanStatus.SOLVED and auto.route == "driver"
    assert "Type area is declared more than once" in auto.fallback
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    done = subprocess.run([*AFPLAN, "plan", str(SURVEY / "domain.pddl"), str(SURVEY / "problem.pddl")],
                          capture_output=True, text=True, env=env, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[:2] == ["(move hall lab)", "(survey lab yard)"]
    assert "(driver, lama-first)" in done.stderr
    assert "route auto: unified-planning cannot read the task" in done.stderr  # why, said
    as_json = subprocess.run([*AFPLAN, "plan", str(SURVEY / "domain.pddl"), str(SURVEY / "problem.pddl"),
                              "--json"], capture_output=True, text=True, env=env, timeout=60)
    got = json.loads(as_json.stdout)
    assert got["route"] == "driver" and "declared more than once" in got["fallback"]
    ran = subprocess.run([*AFPLAN, "run", str(SURVEY / "domain.pddl"), "--scenario", str(SURVEY / "scenario.toml")],
                         capture_output=True, text=True, env=env, timeout=120)
    assert ran.returncode == 0, ran.stderr
    assert "1/1 missions achieved" in ran.stdout


# A "wait" action whose effect is empty: unified-planning writes it with no :effect at all,
# which Fast Downward's translator refuses (exit code 31); the driver, on afplan's PDDL,
# plans the task.
WAIT_DOMAIN = """(define (domain depot)
  (:requirements :strips :typing :action-costs)
  (:types room)
  (:predicates (at ?r - room) (link ?a ?b - room))
  (:functions (total-cost) - number)
  (:action move :parameters (?a ?b - room) :precondition (and (at ?a) (link ?a ?b))
    :effect (and (not (at ?a)) (at ?b) (increase (total-cost) 2)))
  (:action wait :parameters (?r - room) :precondition (at ?r) :effect (and)))"""
WAIT_PROBLEM = """(define (problem p) (:domain depot) (:objects a b - room)
  (:init (at a) (link a b) (= (total-cost) 0))
  (:goal (at b)) (:metric minimize (total-cost)))"""


def test_a_task_the_engine_refuses_as_unified_planning_wrote_it_goes_to_the_driver():
    task = _read(WAIT_DOMAIN, WAIT_PROBLEM)
    up = plan(task, PlanRequest(route=Route.UP))
    assert up.status is PlanStatus.UNSUPPORTED and "as unified-planning wrote it" in up.reason
    auto = plan(task, PlanRequest())
    assert auto.status is PlanStatus.SOLVED and auto.route == "driver"
    assert auto.fallback.startswith("Fast Downward's translator refused the task as unified-planning wrote it")
    assert "driver planned it" in auto.fallback
    assert [str(s) for s in auto.plan.steps] == ["(move a b)"]


def test_when_the_driver_refuses_too_its_answer_is_the_one_reported():
    task = _read(WAIT_DOMAIN.replace("(increase (total-cost) 2)", "(increase (total-cost) 1.5)"), WAIT_PROBLEM)
    auto = plan(task, PlanRequest())
    assert auto.status is PlanStatus.UNSUPPORTED and auto.route == "driver"
    assert "Fractional numbers are not supported" in auto.reason
    assert "as unified-planning wrote it" in auto.fallback and "driver answered unsupported" in auto.fallback


def test_a_configuration_the_search_refuses_is_no_reason_for_a_second_call():
    """LM-cut refuses conditional effects in Fast Downward's search, on either route alike."""
    lamp = Path(__file__).parents[1] / "cli" / "conditional"
    task = _read((lamp / "domain.pddl").read_text(), (lamp / "problem.pddl").read_text())
    auto = plan(task, PlanRequest(config="optimal"))
    assert auto.status is PlanStatus.UNSUPPORTED and auto.route == "up" and not auto.fallback


# An action naming an object the domain does not declare (`hall`): the problem names it, or
# nobody does (FOND first-responders' `hurt`).  Both planners refuse such a domain as it is
# ("Undefined object"); afplan writes the name as the domain's constant, and both plan it.
HALL_DOMAIN = """(define (domain dc) (:requirements :strips :typing) (:types room)
  (:predicates (at ?r - room) (link ?a ?b - room))
  (:action move :parameters (?b - room) :precondition (and (at hall) (link hall ?b))
    :effect (and (not (at hall)) (at ?b))))"""


def test_an_object_an_action_names_and_the_domain_does_not_declare_is_written_as_a_constant():
    for objects in ("b - room", "b hall - room"):  # nobody declares it; the problem does
        task = _read(HALL_DOMAIN, f"""(define (problem p) (:domain dc) (:objects {objects})
          (:init (at hall) (link hall b)) (:goal (at b)))""")
        assert [c.name for c in task.domain.constants] == ["hall"]
        assert [o.name for o in task.problem.objects] == ["b"]
        for route in (Route.UP, Route.DRIVER):
            got = plan(task, PlanRequest(route=route))
            assert got.status is PlanStatus.SOLVED and not got.fallback, (route, got.reason)
            assert [str(s) for s in got.plan.steps] == ["(move b)"]
