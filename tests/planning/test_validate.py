"""afplan's simulator and unified-planning's validator agree on small tasks, on plans a
planner found and on those plans mutated (steps dropped, swapped, repeated, arguments
changed, the end cut off): same verdict, and for an invalid plan the same kind of
failure (a step not applicable, or the goal not reached)."""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from antifragile_pddl.authoring.compiler import ActionSet, compile_task
from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.pddl.reader import read_problem
from antifragile_pddl.pddl.semantics import Semantics
from antifragile_pddl.pddl.writer import write_domain, write_problem
from antifragile_pddl.planning import unified
from antifragile_pddl.planning.plans import Plan, Step
from antifragile_pddl.planning.solve import PlanRequest, Route, plan
from antifragile_pddl.planning.validate import validate
from conftest import BENCHMARKS, ROOT, require_benchmarks

MUTANTS = 14

# Quantifiers, disjunction, implication, equality, negation, conditional effects,
# constants and a type hierarchy: what the benchmarks lack.
LAB_DOMAIN = """(define (domain lab)
  (:requirements :strips :typing :negative-preconditions :disjunctive-preconditions :equality
                 :existential-preconditions :universal-preconditions :conditional-effects)
  (:types place - object room corridor - place lamp door)
  (:constants hall - corridor)
  (:predicates (at ?p - place) (in ?l - lamp ?p - place) (lit ?l - lamp) (open ?d - door)
               (connects ?d - door ?a ?b - place) (checked ?p - place) (dark ?p - place))
  (:action go
    :parameters (?a ?b - place ?d - door)
    :precondition (and (at ?a) (not (= ?a ?b)) (connects ?d ?a ?b)
                       (or (open ?d) (exists (?l - lamp) (and (in ?l ?a) (lit ?l)))))
    :effect (and (not (at ?a)) (at ?b)))
  (:action open-door
    :parameters (?d - door ?a ?b - place)
    :precondition (and (at ?a) (connects ?d ?a ?b) (not (open ?d)))
    :effect (open ?d))
  (:action switch-on
    :parameters (?p - place)
    :precondition (at ?p)
    :effect (and (forall (?l - lamp) (when (in ?l ?p) (lit ?l))) (when (dark ?p) (not (dark ?p)))))
  (:action check
    :parameters (?p - place)
    :precondition (and (at ?p) (not (dark ?p)) (forall (?l - lamp) (imply (in ?l ?p) (lit ?l))))
    :effect (checked ?p)))
"""
LAB_PROBLEM = """(define (problem rounds) (:domain lab)
  (:objects r1 r2 - room l1 l2 l3 - lamp d1 d2 - door)
  (:init (at hall) (in l1 r1) (in l2 r1) (in l3 r2) (dark r1) (dark r2)
         (connects d1 hall r1) (connects d1 r1 hall) (connects d2 hall r2) (connects d2 r2 hall))
  (:goal (and (checked r1) (checked r2) (at hall))))
"""


def _tasks() -> list:
    out = [pytest.param(("lab", None, ActionSet.ALL), id="lab-adl"),
           pytest.param((ROOT / "domains/warehouse/domain.pddl", ROOT / "problems/warehouse/p01.pddl",
                         ActionSet.COSTS), id="warehouse-costs"),
           pytest.param((ROOT / "domains/warehouse/domain.pddl", ROOT / "problems/warehouse/p01.pddl",
                         ActionSet.ALL), id="warehouse-all")]
    classical = BENCHMARKS / "classical"
    for name, problem in (("blocks-strips-typed", "instance-2"), ("elevators-opt08-strips", "p01"),
                          ("termes-opt18-strips", "p01"), ("logistics00", "probLOGISTICS-4-0")):
        files = (classical / name / "domain.pddl", classical / name / f"{problem}.pddl", ActionSet.VISIBLE)
        out.append(pytest.param(files if classical.is_dir() else None, id=name))
    return out


def _compiled(case, tmp_path: Path):
    domain, problem, action_set = case
    if domain == "lab":
        (tmp_path / "lab.pddl").write_text(LAB_DOMAIN)
        (tmp_path / "rounds.pddl").write_text(LAB_PROBLEM)
        domain, problem = tmp_path / "lab.pddl", tmp_path / "rounds.pddl"
    authored = read_authored(domain)
    return compile_task(authored, read_problem(problem, authored.domain), action_set)


def _mutants(base: Plan, sem: Semantics, rng: random.Random) -> list[Plan]:
    """The plan, its prefixes and random mutations of it, each at most once."""
    steps = list(base.steps)

    def other_args(s: Step) -> Step:
        params = sem.actions[s.action].parameters
        if not params:
            return s
        k = rng.randrange(len(params))
        args = list(s.args)
        args[k] = rng.choice(sem.objects_of[params[k].type])
        return Step(s.action, tuple(args))

    def mutate(p: list[Step]) -> list[Step]:
        p = list(p)
        i, j = rng.randrange(len(p)), rng.randrange(len(p))
        kind = rng.randrange(4)
        if kind == 0:
            del p[i]
        elif kind == 1:
            p[i], p[j] = p[j], p[i]
        elif kind == 2:
            p.insert(i, p[j])
        else:
            p[i] = other_args(p[i])
        return p

    seen, out = set(), []
    for candidate in [steps, steps[:-1], steps[: len(steps) // 2], []] + \
            [mutate(mutate(steps) if rng.random() < 0.3 else steps) for _ in range(MUTANTS)]:
        if tuple(candidate) not in seen:
            seen.add(tuple(candidate))
            out.append(Plan(tuple(candidate)))
    return out


def _up_verdicts(task, plans: list[Plan]) -> list[tuple[bool, str]]:
    """unified-planning's validator on each plan, the task read once."""
    from unified_planning.engines import ValidationResultStatus
    from unified_planning.io import PDDLReader

    with unified.session() as env:
        up_task = PDDLReader(env).parse_problem_string(write_domain(task.domain),
                                                       write_problem(task.problem, task.domain))
        out = []
        with env.factory.PlanValidator(name="sequential_plan_validator") as v:
            for p in plans:
                r = v.validate(up_task, PDDLReader(env).parse_plan_string(up_task, p.to_ipc()))
                out.append((r.status == ValidationResultStatus.VALID, str(r.reason)))
        return out


@pytest.mark.parametrize("case", _tasks())
def test_simulator_and_unified_planning_agree(case, tmp_path):
    if case is None:
        require_benchmarks()
    task = _compiled(case, tmp_path)
    found = plan(task, PlanRequest(route=Route.DRIVER))
    assert found.plan is not None, found.reason
    sem = Semantics(task.domain, task.problem)
    plans = _mutants(found.plan, sem, random.Random(20260))
    ours = [validate(task.domain, task.problem, p, semantics=sem) for p in plans]
    theirs = _up_verdicts(task, plans)
    for p, mine, (valid, reason) in zip(plans, ours, theirs):
        assert mine.valid == valid, f"{[str(s) for s in p.steps]}: afplan says {mine.message}, UP {reason}"
        if not valid:
            expected = "UNSATISFIED_GOALS" if mine.failed_step is None else "INAPPLICABLE_ACTION"
            assert expected in reason, f"{[str(s) for s in p.steps]}: afplan says {mine.message}, UP {reason}"
    # Both verdicts occur, so agreement is not vacuous.
    assert any(v.valid for v in ours) and sum(not v.valid for v in ours) >= 5
