"""A hazard that sets a visibility predicate is used as found (the paper's adrenaline)."""

from __future__ import annotations

import json

from antifragile_pddl.agent import designs
from antifragile_pddl.agent.game import options_for, run_game
from antifragile_pddl.planning.solve import PlanRequest
from antifragile_pddl.authoring.scenario import read_scenario

from conftest import ROOT, afplan


def test_a_jolt_that_makes_crawling_visible_is_used_without_empowering():
    scenario = read_scenario(ROOT / "tests/domains/jolt/scenario.toml")
    run = run_game(scenario, options_for(scenario, designs.ANTIFRAGILE),
                   PlanRequest(config="optimal"))
    assert run.all_achieved
    events = run.trace.events
    gained = [e for e in events if e["type"] == "visibility" and e["predicate"] == "visible-crawl"]
    assert gained and gained[0]["on"] and gained[0]["cause"] == "hazard"
    hazard = next(e for e in events if e["type"] == "hazard")
    assert hazard["hazard"] == "jolt" and "(chassis-low)" in hazard["actual"]
    steps = [e["action"] for e in events if e["type"] == "step"]
    assert any(s.startswith("(crawl") for s in steps[steps.index("(move bay c1)"):])
    assert "(lower-chassis)" not in steps  # the gain came from the hazard, not from empowering


def test_the_agent_and_the_analysis_agree_when_a_hazard_unlocks_the_way():
    """The only visible way crosses a crumbling ledge; the fall sets visible-climb, and from the
    pit the agent climbs to the goal.  The analysis calls the visible system resilient, not
    fragile, and the agent, with the same visible actions, achieves the mission."""
    path = ROOT / "tests/domains/opportunistic_gain"
    r = afplan("classify", str(path / "domain.pddl"), "--scenario", str(path / "scenario.toml"), "--json")
    verdict = json.loads(r.stdout)["visible"]
    assert verdict["fragile"] is False and verdict["resilient"] is True, verdict
    scenario = read_scenario(path / "scenario.toml")
    run = run_game(scenario, options_for(scenario, designs.ANTIFRAGILE), PlanRequest(config="optimal"))
    assert run.all_achieved
    events = run.trace.events
    assert [e["cause"] for e in events if e["type"] == "visibility" and e["predicate"] == "visible-climb"] == ["hazard"]
    steps = [e["action"] for e in events if e["type"] == "step"]
    assert any(s.startswith("(climb") for s in steps)
    assert not any(e["type"] == "analysis" for e in events)  # no hidden action had to be unlocked
