"""The policy search past the state limit (analysis/policy_search.py) agrees with the full
graph's verdict where both run, and every policy it returns passes the independent validator."""

from __future__ import annotations

import pytest

from policy_validator import PolicyError, validate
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


# Every shared instance whose whole state graph takes under a second or so: blocksworld and
# tireworld p02, p04-p09 build 10^5 states and more (bench/fond.py compares those).
CHEAP = [(f, f"p{i:02d}.pddl") for f in ("beam-walk", "doors", "faults-ipc08", "triangle-tireworld")
         for i in range(1, 9)] + [("tireworld", "p01.pddl"), ("tireworld", "p03.pddl")]
QUESTIONS = ("k_resilient", "strong_cyclic", "strong")


def _verdicts(r) -> tuple:
    return tuple(getattr(r, q) for q in QUESTIONS)


@pytest.mark.parametrize("family, problem", CHEAP)
def test_the_searches_from_the_start_agree_with_the_enumerating_analysis(benchmarks, family, problem):
    domain = f"d{problem[1:3]}.pddl" if family == "faults-ipc08" else "domain.pddl"
    system = fond_system(benchmarks, family, problem, domain)
    for depth in (None, 1) if problem in ("p01.pddl", "p03.pddl") else (None,):
        oracle = deep_from_start(system, depth)
        found = deep_from_start(system, depth, search=True)
        assert oracle.complete and None not in _verdicts(oracle)
        assert _verdicts(found) == _verdicts(oracle), (depth, _verdicts(found), _verdicts(oracle))
    m = found.missions[0]
    if m.graph is None:  # every question decided by search: its policy passes the validator
        assert m.touched > 0
        if m.searched is not None and problem <= "p03.pddl":  # (replaying a large one takes long)
            validate(searched_document(system, system.missions[0], system.visible_only(), m.searched),
                     system.authored, system.problem)


def test_the_searches_agree_with_the_enumerating_analysis_on_every_zoo_scenario():
    """The zoo's domains of every shape (users' domains: hazards with triggers, unrestricted
    ones, empowering actions), each mission with a start, k-resilience at depth inf and 1."""
    from conftest import ROOT
    from antifragile_pddl.analysis.deep import analyze_depth
    from antifragile_pddl.analysis.system import HazardKnowledge, from_scenario
    from antifragile_pddl.authoring.scenario import read_scenario

    compared = 0
    for scenario in sorted((ROOT / "tests" / "domains" / "zoo").glob("*/scenario*.toml")):
        system = from_scenario(read_scenario(scenario, scenario.parent / "domain.pddl"), HazardKnowledge("all"))
        choice = system.visible_only()
        starts = [[system.start_state(ms, choice)] if ms.start is not None else None for ms in system.missions]
        for depth in (None, 1):
            oracle = analyze_depth(system, depth, starts, choice, search=False)
            found = analyze_depth(system, depth, starts, choice, search=True)
            for a, b in zip(found.missions, oracle.missions):
                assert _verdicts(a) == _verdicts(b), (scenario.parent.name, a.name, depth)
                compared += b.starts_known
    assert compared >= 30


def test_a_merged_policy_is_partial_and_a_broken_one_fails_the_validator(benchmarks):
    system = fond_system(benchmarks, "triangle-tireworld", "p03.pddl")
    m = deep_from_start(system, search=True).missions[0]
    assert m.graph is None and m.searched.project is not None  # decided by search, on relevant parts
    doc = searched_document(system, system.missions[0], system.visible_only(), m.searched)
    assert doc["partial"] is True and doc["kind"] == "strong"
    validate(doc, system.authored, system.problem)
    acting = [s for s in doc["states"] if s["action"] is not None]
    wrong = {**doc, "states": [{**s, "action": acting[1]["action"]} if s is acting[0] else s
                               for s in doc["states"]]}
    with pytest.raises(PolicyError):
        validate(wrong, system.authored, system.problem)
    missing = {**doc, "states": [s for s in doc["states"] if s is not acting[-1]]}
    with pytest.raises(PolicyError):
        validate(missing, system.authored, system.problem)
