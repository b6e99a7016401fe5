"""The paper's case study, step by step, asserted from the trace of real runs.

Each run plans with the real Fast Downward (the driver route keeps the suite
fast; test_run_cli.py runs the default route through unified-planning).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from antifragile_pddl.agent import designs
from antifragile_pddl.authoring.policy import Mode, Strategy
from antifragile_pddl.agent.planner import Planner
from antifragile_pddl.agent.game import options_for, run_game
from antifragile_pddl.pddl import model as m
from antifragile_pddl.render.account import lines
from antifragile_pddl.pddl.semantics import Semantics
from antifragile_pddl.planning.solve import PlanRequest
from antifragile_pddl.authoring.scenario import read_scenario

from conftest import ROOT

SCENARIO = ROOT / "problems/robot/scenario.toml"
REQUEST = PlanRequest(config="optimal")
SPILL_A = {"c1_1", "c2_1", "c3_1", "c1_0", "c2_0", "c3_0"}
SPILL_B = {"c2_4", "c2_5"}


def _cell(state: list[str]) -> str:
    return next(a[4:-1] for a in state if a.startswith("(at "))


def _events(run, type_, **match):
    return [e for e in run.trace.events if e["type"] == type_ and all(e.get(k) == v for k, v in match.items())]


@pytest.fixture(scope="module")
def scenario():
    return read_scenario(SCENARIO)


@pytest.fixture(scope="module")
def case_study(scenario):
    return run_game(scenario, options_for(scenario, designs.ANTIFRAGILE), REQUEST)


@pytest.fixture(scope="module")
def first_mission_runs(scenario):
    first = replace(scenario, missions=scenario.missions[:1])
    return {s: run_game(first, options_for(first, designs.ANTIFRAGILE, strategy=s), REQUEST) for s in Strategy}


def test_every_mission_is_achieved(case_study):
    assert case_study.all_achieved
    assert [e["mission"] for e in _events(case_study, "goal_achieved")] == [1, 2, 3, 4]
    assert case_study.trace.events[-1]["type"] == "end"


def test_hazard_detected_at_the_spill_with_expected_and_actual_state(case_study):
    hazard = _events(case_study, "hazard", mission=1)[0]
    assert hazard["hazard"] == "oil-slip"
    assert _cell(hazard["source"]) in SPILL_A  # the robot was in the spill when it moved
    assert hazard["action"].startswith("(move ")
    expected, actual = _cell(hazard["expected"]), _cell(hazard["actual"])
    assert expected != actual  # e: where the plan said; c: where the slip left it
    assert "(fine-pos mid)" in hazard["expected"] and "(fine-pos mid)" not in hazard["actual"]
    # the Monitor saw the cell, not the fine position (the fine sensors were off)
    assert not any(a.startswith("(fine-pos") for a in hazard["observed"])
    assert _cell(hazard["observed"]) == actual


def test_move_and_turn_are_hidden_in_the_spill(case_study):
    """Domain knowledge: MOVE and TURN cannot be used in the oil.  A planning constraint, not
    a removal: they stay visible and are used everywhere the oil is not."""
    events = case_study.trace.events
    first_hazard = events.index(_events(case_study, "hazard")[0])
    assert not any(e["type"] == "visibility" and not e["on"] for e in events)  # nothing switched off
    recovery = next(e for e in events[first_hazard:] if e["type"] == "plan" and e["purpose"].startswith("recovery"))
    assert recovery["forbidden"]["oil-slip"] == ["move", "turn"] and {"move", "turn"} <= set(recovery["visible"])
    assert "move turn not used where oil-slip strikes" in "\n".join(lines(recovery))
    later = [e for e in events if e["type"] == "plan" and e["mission"] > 1 and e["purpose"] == "mission"]
    assert later and not any("forbidden" in e for e in later)  # outside the spill: no constraint
    # once the agent knows the spill, no MOVE or TURN starts inside a known spill cell
    known, cell = set(), None
    for e in events:
        if e["type"] == "hazard":
            known |= {a[5:-1] for a in e["camera"] if a.startswith("(oil ")}
        if e["type"] == "mission":
            cell = _cell(e["start"])
        if e["type"] == "step":
            name = e["action"].split()[0][1:]
            if name in ("move", "turn") and known:
                assert cell not in known, f"{e['action']} from the known spill cell {cell}"
            cell = _cell(e["state"])


def test_empowering_comes_before_any_small_action(case_study):
    steps = [e["action"] for e in _events(case_study, "step")]
    first_small = next(i for i, a in enumerate(steps) if a.startswith(("(small-move", "(small-turn")))
    assert "(enable-fine-sensors)" in steps[:first_small]
    on = [e for e in _events(case_study, "visibility") if e["on"] and e["cause"] == "empowering"]
    assert {e["predicate"] for e in on} == {"visible-small-move", "visible-small-turn"}


def test_each_recovery_strategy_reaches_the_goal_by_its_own_route(first_mission_runs):
    routes = {}
    for strategy, run in first_mission_runs.items():
        assert run.all_achieved, strategy
        hazard_at = run.trace.events.index(_events(run, "hazard")[0])
        routes[strategy] = [_cell(e["state"]) for e in run.trace.events[hazard_at:] if e["type"] == "step"]
    assert len({tuple(r) for r in routes.values()}) == 3  # three different ways back
    # rejoin: back to the earlier plan's first state past the spill, then its remaining steps
    rejoin = first_mission_runs[Strategy.REJOIN]
    assert any(e["purpose"] == "continue" for e in _events(rejoin, "plan"))
    assert "c4_1" in routes[Strategy.REJOIN]
    # leave-first: out of the spill first, by the nearest exit
    leave = routes[Strategy.LEAVE_FIRST]
    first_out = next(c for c in leave if c not in SPILL_A)
    assert first_out == "c0_0"
    assert any(e["purpose"] == "recovery:leave" for e in _events(first_mission_runs[Strategy.LEAVE_FIRST], "plan"))
    # direct: straight to the goal, never back onto the earlier plan
    direct = first_mission_runs[Strategy.DIRECT]
    assert not any(e["purpose"] in ("continue", "recovery:rejoin") for e in _events(direct, "plan"))


def test_the_second_sequence_first_plan_avoids_the_known_spill(case_study):
    plan = _events(case_study, "plan", mission=2, purpose="mission")[0]
    assert plan["mode"] == "robust"
    cells = {a.split()[2] for a in plan["actions"] if a.startswith(("(move", "(small-move"))}
    assert not cells & SPILL_A


def test_a_new_spill_is_handled_at_once_with_no_empowering_when_d_is_all(case_study):
    """Spill B, unknown, is met once the small actions are visible (on the way back round
    spill A, whose cells MOVE and TURN are not used in): handled at once, as the known
    class, with the actions the agent has -- no fresh analysis, no second empowering."""
    events = case_study.trace.events
    hazard = next(e for e in events if e["type"] == "hazard" and _cell(e["source"]) in SPILL_B)
    assert hazard["class_known"] and hazard["hazard"] == "oil-slip"
    after = events[events.index(hazard):]
    assert [e["action"] for e in events if e["type"] == "step"].count("(enable-fine-sensors)") == 1
    assert not [e for e in after if e["type"] == "analysis"]
    recovery = next(e for e in after if e["type"] == "plan")
    assert recovery["note"] == "within the visible actions"
    assert {"small-move", "small-turn"} <= set(recovery["visible"])


def test_the_through_spill_route_is_chosen_when_cheaper(case_study, scenario):
    plan = _events(case_study, "plan", mission=3, purpose="mission")[0]
    through = [a for a in plan["actions"] if a.startswith("(small-move") and a.split()[2] in SPILL_B]
    assert through, "the third mission's plan crosses the known spill B with small steps"
    # the cheapest plan that keeps out of spill B altogether costs more
    problem = scenario.problem
    start = next(e for e in case_study.trace.events if e["type"] == "mission" and e["number"] == 3)
    known = {m.Atom("oil", (c,)) for c in SPILL_A | SPILL_B}
    belief = frozenset(a for a in problem.init if a.predicate not in ("at", "facing", "fine-pos")) | known
    belief |= {m.Atom(*_parts(a)) for a in start["start"]}
    without_b = frozenset(a for a in belief if not (a.predicate == "free" and a.args[0] in SPILL_B))
    from antifragile_pddl.agent.knowledge import Knowledge

    k = Knowledge.initial(scenario.authored, problem, without_b,
                          frozenset(scenario.authored.visibility_predicates)).plan_around("oil-slip")
    avoid_b = Planner(REQUEST, Semantics(scenario.authored.domain, problem)).plan(
        k, without_b, m.Atom("at", ("c0_0",)), Mode.ROBUST)
    assert avoid_b.found and avoid_b.guarantee.value == "robust"
    assert avoid_b.plan.cost > plan["cost"]


def _parts(text: str) -> tuple[str, tuple[str, ...]]:
    words = text.strip("()").split()
    return words[0], tuple(words[1:])


def test_ice_is_handled_as_the_oil_class_without_fresh_analysis(case_study):
    hazard = _events(case_study, "hazard", mission=4)[0]
    assert hazard["hazard"] == "ice-slip" and hazard["hazard_class"] == "slippery"
    assert hazard["class_known"]
    assert not [e for e in _events(case_study, "analysis") if e["hazard"] == "ice-slip" and e["fresh"]]
    assert _events(case_study, "goal_achieved", mission=4)


def test_the_first_analysis_generalises_oil_to_its_class(case_study):
    analysis = _events(case_study, "analysis")[0]
    assert analysis["fresh"] and analysis["hazard_class"] == "slippery"
    assert set(analysis["handle"]) == {"oil-slip", "ice-slip", "sand-slip"}
