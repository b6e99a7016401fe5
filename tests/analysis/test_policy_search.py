"""The policy search past the state limit (analysis/policy_search.py) agrees with the full
graph's verdict where both run, and every policy it returns passes the independent validator."""

from __future__ import annotations

import pytest

from policy_validator import validate
from test_deep import deep_from_start, fond_system
from antifragile_pddl.analysis.policy_document import searched_document
from antifragile_pddl.analysis.policy_search import search_policy


def searched(system, budget: int = 100_000):
    choice, ms = system.visible_only(), system.missions[0]
    task = system.ground
    return search_policy(task, choice.actions, [system.start_state(ms, choice)], ms.hazards,
                         task.condition(ms.goal), budget)


@pytest.mark.parametrize("family, problem", [
    ("triangle-tireworld", "p01.pddl"), ("triangle-tireworld", "p02.pddl"), ("triangle-tireworld", "p03.pddl"),
    ("tireworld", "p01.pddl"), ("tireworld", "p03.pddl"), ("faults-ipc08", "p03.pddl"), ("doors", "p02.pddl")])
def test_the_search_agrees_with_the_full_graph_and_its_policy_validates(benchmarks, family, problem):
    domain = "d03.pddl" if family == "faults-ipc08" else "domain.pddl"
    system = fond_system(benchmarks, family, problem, domain)
    full = deep_from_start(system, merge=False)  # the search explores the states themselves
    found = searched(system)
    assert full.complete and found.strong_cyclic is full.strong_cyclic
    if found.strong_cyclic:
        doc = searched_document(system, system.missions[0], system.visible_only(), found)
        validate(doc, system.authored, system.problem)
        assert doc["size"] == len(found.policy) and found.touched <= len(full.missions[0].graph)


def test_a_budget_too_small_decides_nothing(benchmarks):
    system = fond_system(benchmarks, "triangle-tireworld", "p03.pddl")
    assert searched(system, budget=100).strong_cyclic is None


def test_past_the_state_limit_the_deep_analysis_searches(benchmarks):
    system = fond_system(benchmarks, "triangle-tireworld", "p03.pddl")
    r = deep_from_start(system, limit=8000, merge=False)  # 19,562 states (71 merged); the search needs 5,546
    m = r.missions[0]
    assert not m.graph.complete and m.strong_cyclic is True and m.searched is not None
    validate(searched_document(system, system.missions[0], system.visible_only(), m.searched),
             system.authored, system.problem)
