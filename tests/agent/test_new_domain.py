"""A domain nobody here wrote the agent for: a gusty drone, run with the default scenario settings.

No camera, no escalation settings: the agent must identify each gust by matching
what it observed against the declared hazard, and escape the livelock of a
recurring gust (every route east crosses the gusty column) by escalating --
resilient, then robust, then unlocking hover-climb with deploy-stabiliser.
"""

from __future__ import annotations

from dataclasses import replace

import pytest

from antifragile_pddl.agent import designs
from antifragile_pddl.agent.game import options_for, run_game
from antifragile_pddl.agent.knowledge import Knowledge
from antifragile_pddl.authoring.scenario import read_scenario
from antifragile_pddl.planning.solve import PlanRequest

from conftest import ROOT

DRONE = ROOT / "tests/domains/gusty_drone"
REQUEST = PlanRequest(config="optimal")


def _events(run, type_):
    return [e for e in run.trace.events if e["type"] == type_]


@pytest.fixture(scope="module")
def scenario():
    sc = read_scenario(DRONE / "scenario.toml")
    assert not sc.environment.camera  # the default: the agent has no camera
    return sc


@pytest.fixture(scope="module")
def drone(scenario):
    return run_game(scenario, options_for(scenario, designs.ANTIFRAGILE), REQUEST)


def test_every_mission_is_achieved_with_the_default_settings(drone):
    assert drone.all_achieved, drone.trace.events[-3:]


def test_each_gust_is_identified_without_a_camera_and_its_cell_learned(drone):
    hazards = _events(drone, "hazard")
    assert hazards and all(h["hazard"] == "gust" for h in hazards)
    assert all(len(h["inferred"]) <= 1 for h in hazards)
    assert {"(gusty c2_0)"} == set(hazards[0]["inferred"])
    learned = {str(a) for a in drone.summary.knowledge.belief if a.predicate == "gusty"}
    assert learned == {f"(gusty c2_{y})" for y in range(4)}  # every gusty cell it met


def test_a_gust_met_again_at_a_known_source_escalates_instead_of_livelocking(drone):
    hazards = _events(drone, "hazard")
    assert [h["recurring"] for h in hazards[:2]] == [False, True]
    escalations = _events(drone, "escalation")
    assert escalations and escalations[0]["from"] == "recommended" and escalations[0]["to"] == "robust"
    assert escalations[0]["hazard"] == "gust"
    # robust plans with the visible actions run out, so hover-climb is unlocked, once
    on = [e for e in _events(drone, "visibility") if e["on"] and e["predicate"] == "visible-hover-climb"]
    assert len(on) == 1 and on[0]["cause"] == "empowering"
    assert drone.summary.missions[0].hazards == len(hazards) < 12
    # the second mission benefits: robust from the start, no gust
    second = [h for h in hazards if h["mission"] == 2]
    assert not second


def test_the_recurring_gust_livelocks_a_design_that_cannot_escalate(scenario):
    """The visible-only agent, replanning FF-Replan's way, meets the same gust until the cap."""
    capped = replace(options_for(scenario, designs.VISIBLE_ONLY), max_hazards=4)
    run = run_game(replace(scenario, missions=scenario.missions[:1]), capped, REQUEST)
    failed = _events(run, "mission_failed")
    assert failed and "max_hazards = 4" in failed[0]["reason"]
    assert len(_events(run, "hazard")) == 5


def test_what_the_drone_learned_saves_and_loads(drone, scenario):
    k = drone.summary.knowledge
    again = Knowledge.from_json(scenario.authored, scenario.problem, k.to_json())
    assert again == k and again.missions_seen == k.missions_seen
    assert again.to_json() == k.to_json()


def test_the_cap_is_a_scenario_setting(tmp_path):
    text = (DRONE / "scenario.toml").read_text().replace('problem = "problem.pddl"', f'problem = "{DRONE}/problem.pddl"')
    text = text.replace('domain = "domain.pddl"', f'domain = "{DRONE}/domain.pddl"')
    (tmp_path / "capped.toml").write_text(text + "\n[agent]\nmax_hazards = 1\n")
    sc = read_scenario(tmp_path / "capped.toml")
    run = run_game(replace(sc, missions=sc.missions[:1]), options_for(sc, designs.ANTIFRAGILE), REQUEST)
    failed = _events(run, "mission_failed")
    assert failed and "max_hazards = 1" in failed[0]["reason"] and "external support" in failed[0]["reason"]
    assert run.trace.events[0]["max_hazards"] == 1
