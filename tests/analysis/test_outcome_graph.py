"""The outcome graph's index of the hazards that strike on an action agrees with asking
``GroundHazard.strikes_on`` hazard by hazard (the rule's one home)."""

from __future__ import annotations

from conftest import ROOT
from antifragile_pddl.analysis.outcome_graph import OutcomeBuilder
from antifragile_pddl.analysis.system import HazardKnowledge, from_scenario
from antifragile_pddl.authoring.scenario import read_scenario


def test_the_striking_index_agrees_with_each_hazards_own_rule():
    pairs = bound = 0
    for scenario in sorted((ROOT / "tests" / "domains" / "zoo").glob("*/scenario*.toml")):
        system = from_scenario(read_scenario(scenario, scenario.parent / "domain.pddl"), HazardKnowledge("all"))
        task, choice = system.ground, system.visible_only()
        for ms in system.missions:
            b = OutcomeBuilder(task, choice.actions, ms.hazards, task.condition(ms.goal))
            for a, action in enumerate(task.actions):
                asked = frozenset(h for h in b._triggered_ids if task.hazards[h].strikes_on(action))
                assert b.striking(a) == asked, (scenario.parent.name, str(action))
                pairs += 1
                bound += any(task.hazards[h].bound is not None for h in asked)
    assert pairs > 1000 and bound > 0  # triggers bound to their arguments among them (sample_rover)
