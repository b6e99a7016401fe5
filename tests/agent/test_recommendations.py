"""Every <W, D, M> combination, end to end, with its observable difference.

W: when the hidden actions become visible (at the hazard, or after a reset,
between missions); D: whether they stay visible after the goal; M: robust plans
avoid the known spill, resilient ones may cross it with the coarse actions.
"""

from __future__ import annotations

from dataclasses import replace
from itertools import product

import pytest

from antifragile_pddl.agent import designs
from antifragile_pddl.authoring.policy import Duration, Mode, Timing
from antifragile_pddl.agent.game import options_for, run_game
from antifragile_pddl.planning.solve import PlanRequest
from antifragile_pddl.authoring.scenario import read_scenario

from conftest import ROOT

REQUEST = PlanRequest(config="optimal")
SPILL_A = {"c1_1", "c2_1", "c3_1", "c1_0", "c2_0", "c3_0"}
COMBINATIONS = list(product(Timing, Duration, Mode))


@pytest.fixture(scope="module")
def runs():
    full = read_scenario(ROOT / "problems/robot/scenario.toml")
    two = replace(full, missions=full.missions[:2])
    return {(w, d, mo): run_game(two, options_for(two, designs.ANTIFRAGILE, when=w, duration=d, mode=mo), REQUEST)
            for w, d, mo in COMBINATIONS}


def _of(run, type_, **match):
    return [e for e in run.trace.events if e["type"] == type_ and all(e.get(k) == v for k, v in match.items())]


@pytest.mark.parametrize("w,d,mode", COMBINATIONS, ids=lambda v: v.value)
def test_combination(runs, w, d, mode):
    run = runs[(w, d, mode)]
    assert run.all_achieved, run.trace.events[-3:]
    events = run.trace.events
    analysis = _of(run, "analysis", mission=1)[0]
    assert (analysis["when"], analysis["duration"], analysis["mode"]) == (w.value, d.value, mode.value)
    first_hazard = events.index(_of(run, "hazard", mission=1)[0])
    first_enable = next(i for i, e in enumerate(events)
                        if e["type"] == "step" and e["action"] == "(enable-fine-sensors)")
    resets = _of(run, "reset", mission=1)
    if w is Timing.NOW:  # empowered at the hazard point, no reset
        assert not resets and first_hazard < first_enable
        assert not _of(run, "mission", number=1, attempt=2)
    else:  # reset now, empowered by the concurrently prepared plan before the goal is issued again
        reset_at = events.index(resets[0])
        retry_at = events.index(_of(run, "mission", number=1, attempt=2)[0])
        assert first_hazard < reset_at < first_enable < retry_at
        assert any("prepared concurrently" in e["note"] for e in _of(run, "plan", purpose="empower"))
    achieved_at = events.index(_of(run, "goal_achieved", mission=1)[0])
    switched_off = [e for e in events[achieved_at:] if e["type"] == "visibility" and not e["on"]
                    and "D=current" in e["reason"]]
    m2 = _of(run, "mission", number=2)[0]
    if d is Duration.ALL:  # the new actions stay: the second mission starts with them
        assert not switched_off
        assert {"small-move", "small-turn"} <= set(m2["visible"])
    else:
        assert {e["predicate"] for e in switched_off} >= {"visible-small-move"}
        assert "small-move" not in m2["visible"]
    if d is Duration.ALL:
        plan = _of(run, "plan", mission=2, purpose="mission")[0]
        cells = {a.split()[2] for a in plan["actions"] if a.startswith(("(move", "(small-move"))}
        coarse_in_a = [a for a in plan["actions"] if a.startswith("(move") and a.split()[1] in SPILL_A]
        escalated = [e for e in _of(run, "escalation") if e["mission"] == 1 and e["to"] != "recommended"]
        if mode is Mode.ROBUST or escalated:  # keeps out of the known spill's hazard sources
            assert plan["mode"] == "robust" and not coarse_in_a  # (escalated: the class is handled robustly)
        else:  # may cross it with MOVE: every slip there can be recovered from
            assert plan["mode"] == "resilient" and coarse_in_a and cells & SPILL_A
