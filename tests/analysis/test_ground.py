"""Grounding and the successor generator against the lifted interpreter (pddl/semantics.py).

On real domains -- the warehouse, the robot case study with its slip hazards, and
the classical benchmark instances -- every state of a breadth-first prefix of the
state space must have exactly the successors, and the hazard consequences, that
the interpreter computes from the lifted actions and hazard schemas.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from antifragile_pddl.analysis.graph import explore
from antifragile_pddl.analysis.successors import action_generator, hazard_generator
from antifragile_pddl.analysis.system import HazardKnowledge, System, from_problem, from_scenario
from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.pddl.reader import read_problem
from antifragile_pddl.pddl.semantics import Semantics
from antifragile_pddl.authoring.scenario import read_scenario
from conftest import ROOT, require_benchmarks

# (instance, states compared): the interpreter is slow on grid, whose actions have few fluent atoms
CLASSICAL = [("blocks/probBLOCKS-4-0.pddl", 30), ("blocks-strips-typed/instance-1.pddl", 30),
             ("gripper/prob01.pddl", 30), ("logistics00/probLOGISTICS-4-0.pddl", 30),
             ("visitall-opt11-strips/problem02-full.pddl", 30), ("grid/prob01.pddl", 3),
             ("elevators-opt08-strips/p01.pddl", 30), ("termes-opt18-strips/p01.pddl", 30)]


def reference(system: System, state: frozenset, actions: frozenset[str]) -> dict:
    """(action, args) -> next state, by the interpreter on the compiled task."""
    task = system.task
    sem = Semantics(task.domain, task.problem)
    out = {}
    for a in task.domain.actions:
        if a.name not in actions:
            continue
        for b in sem.satisfying(a.parameters, a.precondition, state):
            args = tuple(b[p.name] for p in a.parameters)
            out[(a.name, args)] = sem.apply_effect(a.effect, state, b).state
    return out


def reference_hazards(system: System, state: frozenset) -> set:
    sem = Semantics(system.task.domain, system.task.problem)
    out = set()
    for h in system.hazards:
        for b in sem.satisfying(h.parameters, h.source, state):
            out.add((h.name, sem.apply_effect(h.effect, state, b).state))
    return out


def check_prefix(system: System, states: int = 40) -> int:
    g = system.ground
    choice = system.everything()
    start = system.start_state(system.missions[0], choice)
    graph = explore(g, choice.actions, [start], frozenset(h.name for h in system.hazards), limit=states)
    succ = action_generator(g, choice.actions)
    hz = hazard_generator(g, frozenset(h.name for h in system.hazards))
    checked = 0
    for s in graph.states[:states]:
        full = g.full_state(s)
        mine = {(g.actions[a].schema, g.actions[a].args): g.full_state(t) for a, t in succ(s)}
        assert mine == reference(system, full, choice.actions)
        assert {(g.hazards[h].schema, g.full_state(t)) for h, t in hz(s)} == reference_hazards(system, full)
        checked += 1
    return checked


def test_warehouse_successors_and_hazards():
    authored = read_authored(ROOT / "domains/warehouse/domain.pddl")
    problem = read_problem(ROOT / "problems/warehouse/p01.pddl", authored.domain)
    assert check_prefix(from_problem(authored, problem, "p01")) > 10


@pytest.mark.parametrize("knowledge", list(HazardKnowledge))
def test_robot_successors_and_slips(knowledge):
    scenario = ROOT / "problems/robot/scenario.toml"
    if not scenario.is_file():
        pytest.skip("the robot scenario is not written yet")
    system = from_scenario(read_scenario(scenario), knowledge)
    assert check_prefix(system, 60) == 60
    if knowledge is HazardKnowledge.ALL:
        assert system.ground.hazards  # the oil spills of the true world


@pytest.mark.parametrize("instance,states", CLASSICAL)
def test_classical_successors(instance, states):
    root = require_benchmarks() / "classical"
    path = root / instance
    authored = read_authored(path.parent / "domain.pddl")
    problem = read_problem(path, authored.domain)
    assert check_prefix(from_problem(authored, problem, str(path)), states) >= 1


def test_static_atoms_are_folded_and_unreachable_bindings_dropped():
    authored = read_authored(ROOT / "domains/warehouse/domain.pddl")
    problem = read_problem(ROOT / "problems/warehouse/p01.pddl", authored.domain)
    g = from_problem(authored, problem, "p01").ground
    assert not any(p in ("road", "aisle", "door", "wet") for p, _ in g.atoms)  # static: folded away
    moves = [a for a in g.actions if a.schema == "move"]
    assert len(moves) == sum(1 for a in problem.init if a.predicate == "road")  # one per road, not per pair
    assert {h.schema for h in g.hazards} == {"skid"}
    assert Path(ROOT / "domains/warehouse/domain.pddl").is_file()


def test_exactly_one_groups_are_packed_only_when_proven():
    from test_classify import system_of

    robot = ROOT / "problems/robot/scenario.toml"
    if robot.is_file():
        g = from_scenario(read_scenario(robot), HazardKnowledge.ALL).ground
        assert {grp.predicate for grp in g.encoding.groups} == {"at", "facing", "fine-pos"}
        assert max(g.encoding.place[i][1] for i in range(len(g.atoms))) < 62  # a machine-word state
    s = system_of("(road start mid) (road mid goal)")
    assert [grp.predicate for grp in s.ground.encoding.groups] == ["at"]
    # an action that adds a place without requiring one could make two true: not packed
    teleport = """{declarations}
(define (domain places) (:requirements :strips :typing) (:types place)
  (:predicates (at ?p - place) (road ?a ?b - place) (lane ?a ?b - place) (risky ?p - place)
               (pit ?a ?b - place))
  (:action move :parameters (?a ?b - place)
    :precondition (and (at ?a) (road ?a ?b)) :effect (and (not (at ?a)) (at ?b)))
  (:action beam :parameters (?b - place) :precondition (risky ?b) :effect (at ?b)))"""
    t = system_of("(road start mid) (risky goal)", declarations="", domain=teleport)
    assert t.ground.encoding.groups == ()
    assert check_prefix(t) >= 2
    start = t.start_state(t.missions[0], t.visible_only())
    both = [t.ground.show(x) for _, x in action_generator(t.ground, frozenset({"beam"}))(start)]
    assert both == [["(at goal)", "(at start)", "(visible-beam)", "(visible-move)"]]
