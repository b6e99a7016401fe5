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
from antifragile_pddl.planning.solve import PlanRequest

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
