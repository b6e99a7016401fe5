"""Baselines from the literature as registry designs: the clairvoyant bound and FF-Replan.

Real games with the real Fast Downward: the clairvoyant agent on the case study knows every
hazard source of the true world and meets none; FF-Replan (Yoon, Fern and Givan 2007)
plans on the all-outcomes determinisation of the declared hazards and replans when the
state is not the one its plan predicted.
"""

from __future__ import annotations

import pytest

from antifragile_pddl.agent import designs
from antifragile_pddl.agent.game import load, options_for, run_game
from antifragile_pddl.planning.solve import PlanRequest, Route

from conftest import ROOT

REQUEST = PlanRequest(config="optimal")


@pytest.fixture(scope="module")
def case():
    return load(str(ROOT / "domains/robot/domain.pddl"), None)


def _play(scenario, name: str, seed: int = 1):
    return run_game(scenario, options_for(scenario, designs.design(name)), REQUEST, seed=seed)


def _events(run, kind):
    return [e for e in run.trace.events if e["type"] == kind]


def _costs(run):
    return [o.cost for o in run.summary.missions]


@pytest.fixture(scope="module")
def antifragile(case):
    return _play(case, "antifragile")


@pytest.fixture(scope="module")
def clairvoyant(case):
    return _play(case, "clairvoyant")


def test_the_clairvoyant_agent_is_told_the_true_world_and_meets_no_hazard(case, clairvoyant):
    assert clairvoyant.all_achieved
    assert not _events(clairvoyant, "hazard")  # every source known: no declared hazard surprises it
    assert not clairvoyant.strikes
    assert set(case.world_facts) <= clairvoyant.summary.knowledge.belief
    first = _events(clairvoyant, "mission")[0]
    assert {"small-move", "small-turn"} <= set(first["visible"])  # no partition
    plans = _events(clairvoyant, "plan")
    assert plans and all(e["mode"] == "robust" for e in plans)  # robust from mission 1
    assert not [e for e in plans if e["purpose"] == "empower"] and not _events(clairvoyant, "visibility")


def test_the_clairvoyant_agent_knows_when_a_hazard_becomes_active(clairvoyant):
    """The ice strikes from mission 4 on: before, MOVE leaves the ice cell; from then, it does not."""
    plans = {e["mission"]: e["actions"] for e in _events(clairvoyant, "plan") if e["purpose"] == "mission"}
    assert any(a.startswith("(move c0_4 ") for a in plans[1])
    assert not any(a.startswith(("(move c0_4 ", "(turn ")) for a in plans[4])  # small steps on the ice


def test_the_clairvoyant_cost_is_at_most_the_antifragile_agents_on_the_case_study(clairvoyant, antifragile):
    # measured: [42, 44, 42, 22] = 150 against [87, 44, 42, 25] = 198 (seed 1)
    assert antifragile.all_achieved
    assert sum(_costs(clairvoyant)) <= sum(_costs(antifragile))
    assert all(c <= a for c, a in zip(_costs(clairvoyant), _costs(antifragile)))
    assert sum(_costs(clairvoyant)) < sum(_costs(antifragile))  # the first mission's slips cost it


# ---------------------------------------------------------------- FF-Replan

CONVEYOR = ROOT / "tests/domains/conveyor"


@pytest.fixture(scope="module")
def belt():
    return load(str(CONVEYOR / "domain.pddl"), str(CONVEYOR / "scenario.toml"))


def _both_ways(scenario, hazard: str) -> dict[bool, object]:
    """A game in which the hazard the plan counts on happens, and one in which it does not
    (seeds in order: it happens half the time)."""
    found: dict[bool, object] = {}
    for seed in range(1, 13):
        run = _play(scenario, "ff-replan", seed)
        found.setdefault(any(s["hazard"] == hazard for s in run.strikes), run)
        if len(found) == 2:
            return found
    raise AssertionError(f"{hazard} struck in every game or in none")


def test_ff_replan_plans_through_a_helpful_hazard_and_replans_when_it_does_not_happen(belt):
    games = _both_ways(belt, "belt-ride")
    for run in games.values():
        assert run.all_achieved
        first = _events(run, "plan")[0]
        assert first["mode"] == "optimistic" and first["route"] == "grounded"  # the all-outcomes task grounded once
        assert first["actions"] == ["(step s b)", "(belt-ride-instead-of-step b g b c)"]  # 2, not 4 steps
        steps = _events(run, "step")
        assert [s["action"] for s in steps[:2]] == ["(step s b)", "(step b c)"]  # the trigger is executed
        assert steps[1]["outcomes"] == ["belt-ride"]
    carried, missed = games[True], games[False]
    assert not _events(carried, "hazard") and len(_events(carried, "plan")) == 1
    assert carried.summary.missions[0].steps == 2
    deviation = _events(missed, "hazard")
    assert len(deviation) == 1 and deviation[0]["expected"] == ["(at g)"] and deviation[0]["actual"] == ["(at c)"]
    replan = _events(missed, "plan")[1]
    assert replan["purpose"] == "recovery:goal" and replan["actions"] == ["(step c d)", "(step d e)", "(step e g)"]
    assert missed.summary.missions[0].steps == 5


def test_the_grounded_all_outcomes_task_plans_as_a_fresh_call_does(belt):
    fresh = run_game(belt, options_for(belt, designs.design("ff-replan")),
                     PlanRequest(config="optimal", route=Route.DRIVER), seed=2)
    assert {e["route"] for e in _events(fresh, "plan")} == {"driver"}

    def game(r):
        return [{k: v for k, v in e.items() if not k.endswith("_s") and k not in ("route", "engine")}
                for e in r.trace.events[1:]]

    assert game(fresh) == game(_play(belt, "ff-replan", 2))


def test_without_the_determinisation_the_replanner_takes_the_direct_way(belt):
    run = _play(belt, "visible-only", 2)
    assert _events(run, "plan")[0]["actions"] == ["(step s a1)", "(step a1 a2)", "(step a2 a3)", "(step a3 g)"]
    assert run.summary.missions[0].steps == 4


def test_ff_replan_counts_on_an_unrestricted_hazard_only_after_a_step():
    """The lift comes after the step to b, or not: the plan never begins with it."""
    lift = load(str(CONVEYOR / "lift-domain.pddl"), str(CONVEYOR / "lift.toml"))
    games = _both_ways(lift, "lift-ride")
    for run in games.values():
        plan = _events(run, "plan")[0]
        assert plan["actions"] == ["(step s b)", "(lift-ride-after-a-step b g)"]
        assert plan["route"] in ("up", "driver")  # no grounded task holds an outcome that must follow a step
        assert _events(run, "step")[0]["outcomes"] == ["lift-ride"]
    assert games[True].summary.missions[0].steps == 1  # the lift is not a step of the agent's
    missed = games[False]
    assert _events(missed, "plan")[1]["actions"] == ["(step b c)", "(step c d)", "(step d e)", "(step e g)"]
    assert missed.summary.missions[0].steps == 5 and missed.summary.missions[0].cost == 5


def test_ff_replan_on_the_case_study_is_a_replanner_that_never_unlocks(case):
    """No hazard source is known there: nothing to count on, the visible-only replanner's game."""
    run = _play(case, "ff-replan")
    for kind in ("analysis", "visibility", "escalation"):
        assert not _events(run, kind)
    plans = _events(run, "plan")
    assert plans and all(e["purpose"] != "empower" and e["mode"] == "optimistic" for e in plans)
    bare = _play(case, "visible-only")

    def game(r):
        return [{k: v for k, v in e.items() if not k.endswith("_s") and k not in ("route", "engine", "mode")}
                for e in r.trace.events[1:]]

    assert game(run) == game(bare)
