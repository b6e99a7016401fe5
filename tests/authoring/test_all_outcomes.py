"""The all-outcomes action set (FF-Replan's determinisation): each declared hazard's outcome an
action the planner may choose, built from the hazard model, checked by afplan's validator."""

from __future__ import annotations

from antifragile_pddl.authoring.compiler import AFTER_STEP, ActionSet, compile_task, outcome_actions
from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.pddl import model as m
from antifragile_pddl.pddl.reader import read_problem
from antifragile_pddl.planning.plans import Plan, Step
from antifragile_pddl.planning.validate import validate

from conftest import ROOT

CONVEYOR = ROOT / "tests/domains/conveyor"
CAFE = ROOT / "tests/domains/zoo/cafe_bump"


def _task(folder, problem: str, domain: str = "domain.pddl"):
    authored = read_authored(str(folder / domain))
    return authored, compile_task(authored, read_problem(str(folder / problem), authored.domain),
                                  ActionSet.ALL_OUTCOMES)


def _plan(*steps: str) -> Plan:
    return Plan(tuple(Step(s.split()[0], tuple(s.split()[1:])) for s in steps))


def test_a_bound_trigger_shares_the_hazards_terms_and_its_cost_is_charged():
    authored, task = _task(CAFE, "problem.pddl")
    bump = {o.action.name: o for o in outcome_actions(authored)}["bump-instead-of-move"]
    assert [p.name for p in bump.action.parameters] == ["?from", "?to", "?c"]
    assert bump.trigger_step(("t1", "t2", "cup")) == ("move", ("t1", "t2"))
    parts = m.conjuncts(bump.action.precondition)
    assert m.Atom("crowded", ("?to",)) in parts and m.Atom("link", ("?from", "?to")) in parts
    assert m.Increase(m.FunctionTerm("total-cost"), 1) in m.effect_parts(bump.action.effect)
    compiled = {a.name: a for a in task.domain.actions}
    assert m.Atom("visible-move") in m.conjuncts(compiled["bump-instead-of-move"].precondition)  # gated
    assert "carry-high" not in compiled and not any(p.name == AFTER_STEP.predicate for p in task.domain.predicates)


def test_an_unbound_trigger_keeps_its_own_parameters():
    authored, _ = _task(CONVEYOR, "problem.pddl")
    belt = {o.action.name: o for o in outcome_actions(authored)}["belt-ride-instead-of-step"]
    assert [p.name for p in belt.action.parameters] == ["?p", "?q", "?from", "?to"]
    assert belt.trigger_step(("b", "g", "b", "c")) == ("step", ("b", "c"))


def test_an_unrestricted_hazards_outcome_follows_a_step_of_the_agents():
    _, task = _task(CONVEYOR, "lift.pddl", "lift-domain.pddl")
    assert AFTER_STEP not in task.problem.init
    assert validate(task.domain, task.problem, _plan("step s b", "lift-ride-after-a-step b g")).valid
    for plan in (_plan("lift-ride-after-a-step b g"),  # nothing before it
                 _plan("step s b", "lift-ride-after-a-step b g", "lift-ride-after-a-step b g")):
        assert not validate(task.domain, task.problem, plan).valid
    assert validate(task.domain, task.problem, _plan("step s a1", "step a1 a2", "step a2 a3", "step a3 g")).valid


def test_what_a_hazard_makes_visible_is_no_part_of_its_outcome():
    """The jolt makes crawling visible (an opportunistic gain): the environment reports that to
    the agent; the outcome action changes the world only, and the task declares nothing more."""
    authored, task = _task(ROOT / "tests/domains/jolt", "p01.pddl")
    (jolt,) = outcome_actions(authored)
    assert [str(x.atom) for x in m.literals(jolt.action.effect)] == ["(chassis-low)"]
    compiled = {a.name: a for a in task.domain.actions}[jolt.action.name]
    assert not any(authored.is_visibility(x.predicate) for x in m.atoms_of(compiled.effect))
