"""A hazard that sets a visibility predicate is used as found (the paper's adrenaline)."""

from __future__ import annotations

from antifragile_pddl.agent.design import Design
from antifragile_pddl.agent.episode import options_for, run_game
from antifragile_pddl.planning.solve import PlanRequest, Route
from antifragile_pddl.authoring.scenario import read_scenario

from conftest import ROOT


def test_a_jolt_that_makes_crawling_visible_is_used_without_empowering():
    scenario = read_scenario(ROOT / "tests/domains/jolt/scenario.toml")
    run = run_game(scenario, options_for(scenario, Design.ANTIFRAGILE),
                   PlanRequest(config="optimal", route=Route.DRIVER))
    assert run.all_achieved
    events = run.trace.events
    gained = [e for e in events if e["type"] == "visibility" and e["predicate"] == "visible-crawl"]
    assert gained and gained[0]["on"] and gained[0]["cause"] == "hazard"
    hazard = next(e for e in events if e["type"] == "hazard")
    assert hazard["hazard"] == "jolt" and "(chassis-low)" in hazard["actual"]
    steps = [e["action"] for e in events if e["type"] == "step"]
    assert any(s.startswith("(crawl") for s in steps[steps.index("(move bay c1)"):])
    assert "(lower-chassis)" not in steps  # the gain came from the hazard, not from empowering
