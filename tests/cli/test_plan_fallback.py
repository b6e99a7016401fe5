"""``afplan plan --config optimal`` on a task LM-cut refuses (conditional effects, or the axioms
robust planning makes of "not in a hazard source") falls back to blind A*, and says so: never a
bare exit 3.  With the real Fast Downward."""

from __future__ import annotations

import json

from antifragile_pddl.analysis.guarantee import plan_in_mode
from antifragile_pddl.authoring.compiler import ActionSet
from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.authoring.policy import Mode
from antifragile_pddl.pddl.reader import read_problem
from antifragile_pddl.planning.results import PlanStatus
from antifragile_pddl.planning.solve import PlanRequest
from conftest import ROOT, afplan

LAMP = [str(ROOT / "tests/cli/conditional/domain.pddl"), str(ROOT / "tests/cli/conditional/problem.pddl")]
WAREHOUSE = [str(ROOT / "domains/warehouse/domain.pddl"), str(ROOT / "problems/warehouse/p01.pddl")]
FELL_BACK = "config 'optimal' refuses the task's features ({}): fell back to astar(blind())"


def test_lm_cut_really_refuses_them():
    """The premise, so that the fallback below is not tested on a task LM-cut would take."""
    authored = read_authored(LAMP[0])
    lamp = plan_in_mode(authored, read_problem(LAMP[1], authored.domain), ActionSet.VISIBLE, None,
                        PlanRequest(config="optimal"))
    assert lamp.result.status is PlanStatus.UNSUPPORTED
    authored = read_authored(WAREHOUSE[0])
    robust = plan_in_mode(authored, read_problem(WAREHOUSE[1], authored.domain), ActionSet.COSTS, Mode.ROBUST,
                          PlanRequest(config="optimal"))
    assert robust.result.status is PlanStatus.UNSUPPORTED


def test_conditional_effects_fall_back_to_blind_a_star():
    done = afplan("plan", *LAMP, "--config", "optimal")
    assert done.returncode == 0, done.stderr
    assert FELL_BACK.format("conditional effects") in done.stderr
    assert done.stdout == "(plug-in)\n(press)\n; cost = 2 (unit cost)\n"


def test_robust_planning_falls_back_on_both_routes():
    for route in ("up", "driver"):
        done = afplan("plan", *WAREHOUSE, "--hidden", "allow", "--mode", "robust", "--config", "optimal",
                      "--route", route, "--json")
        assert done.returncode == 0, done.stderr
        assert FELL_BACK.format("axioms") in done.stderr
        out = json.loads(done.stdout)
        assert out["mode"] == "robust" and "astar(blind())" in out["engine"]
        assert out["cost"] == 4  # blind A* is exact: the three crawls after lowering the chassis


def test_a_configuration_that_takes_the_task_plans_without_a_note():
    done = afplan("plan", *LAMP, "--config", "lama-first")
    assert done.returncode == 0, done.stderr
    assert "fell back" not in done.stderr
