"""``afplan classify`` end to end: the real command, its JSON, its exit codes and its errors."""

from __future__ import annotations

import json
import re
import shlex
from pathlib import Path

import pytest

from conftest import ROOT, afplan

WAREHOUSE = ["domains/warehouse/domain.pddl", "--problem", "problems/warehouse/p01.pddl"]
ROBOT_SCENARIO = ROOT / "problems/robot/scenario.toml"
KEYS = {"visible", "antifragile", "min_unlock_robust", "min_unlock_resilient", "after_unlock", "witnesses",
        "states", "hazards"}

TRAP_DOMAIN = """\
;@ (:visible move)
;@ (:hidden (crawl :cost 2))
;@ (:empowering (kneel :makes-visible (crawl)))
;@ (:hazard fall :parameters (?p ?q - place)
;@   :source (and (at ?p) (hole ?p ?q)) :effect (and (not (at ?p)) (at ?q)))
(define (domain trap)
  (:requirements :strips :typing)
  (:types place)
  (:predicates (at ?p - place) (road ?a ?b - place) (low ?a ?b - place) (hole ?p ?q - place) (knees))
  (:action move :parameters (?a ?b - place)
    :precondition (and (at ?a) (road ?a ?b)) :effect (and (not (at ?a)) (at ?b)))
  (:action crawl :parameters (?a ?b - place)
    :precondition (and (at ?a) (low ?a ?b) (knees)) :effect (and (not (at ?a)) (at ?b)))
  (:action kneel :parameters () :precondition (and) :effect (knees)))
"""


def run_json(*args: str):
    proc = afplan("classify", *args, "--json")
    return proc, (json.loads(proc.stdout) if proc.stdout.strip() else None)


def trap(tmp_path: Path, init: str) -> list[str]:
    (tmp_path / "trap.pddl").write_text(TRAP_DOMAIN)
    (tmp_path / "p.pddl").write_text(f"""(define (problem p) (:domain trap)
      (:objects home mid goal pit - place) (:init (at home) {init}) (:goal (at goal)))""")
    return [str(tmp_path / "trap.pddl"), "--problem", str(tmp_path / "p.pddl")]


def test_help_has_an_example_that_runs_from_the_repository_root():
    proc = afplan("classify", "--help")
    assert proc.returncode == 0
    example = re.search(r"Example:\s+(afplan classify [^\n]+)", proc.stdout)
    assert example, proc.stdout
    run = afplan(*shlex.split(example.group(1))[1:])
    assert run.returncode == 0, run.stderr
    assert "visible actions:" in run.stdout


def test_warehouse_json():
    proc, out = run_json(*WAREHOUSE, "--no-plan")
    assert proc.returncode == 0, proc.stderr
    assert KEYS <= set(out)
    assert out["visible"] == {"fragile": True, "robust": False, "resilient": False}
    assert out["min_unlock_robust"] == ["crawl"] and out["min_unlock_resilient"] == ["push-through"]
    assert out["unlock"]["robust"]["empowering"] == ["lower-chassis"]
    assert out["unlock"]["robust"]["proven_minimal"] and out["unlock"]["resilient"]["proven_minimal"]
    assert out["antifragile"] is True and out["pathological"] is False
    # after the cheaper set (push-through, cost 3): resilient but not robust
    assert out["after_unlock_set"] == ["push-through"]
    assert out["after_unlock"] == {"fragile": False, "robust": False, "resilient": True}
    assert out["witnesses"][0]["kind"] == "no-plan"
    assert isinstance(out["states"], int) and out["states"] > 0 and out["plan"] is None


def test_a_plan_file_is_classified_under_the_actions_it_uses(tmp_path):
    plan = tmp_path / "long-way.plan"
    plan.write_text("(extend-arm)\n(move bay c1)\n(move c1 c2)\n(move c2 c3)\n(move c3 c4)\n(move c4 c5)\n"
                    "(move c5 west)\n(push-through west east)\n(move east dock)\n; cost = 9 (unit cost)\n")
    proc, out = run_json(*WAREHOUSE, "--plan", str(plan))
    assert proc.returncode == 0, proc.stderr
    p = out["plan"]
    assert p["actions"] == "visible actions + push-through"
    assert (p["fragile"], p["robust"], p["resilient"]) == (False, False, True)
    skid = p["hazards_on_path"]
    assert [h["hazard"].split("(")[0] for h in skid] == ["skid", "skid"]  # back to c2, or on to c4
    assert all(h["position"] == 4 and h["action"] == "(move c3 c4)" for h in skid)
    assert all(h["goal_reachable_from_consequence"] for h in skid)


def test_an_invalid_plan_is_bad_input_with_its_location(tmp_path):
    plan = tmp_path / "bad.plan"
    plan.write_text("(move bay c1)\n(move c1 c3)\n")
    proc = afplan("classify", *WAREHOUSE, "--plan", str(plan))
    assert proc.returncode == 2
    assert f"{plan}:2:1:" in proc.stderr and "not valid" in proc.stderr


def test_pathological_exit_1_when_no_unlock_set_helps(tmp_path):
    # the only way crosses a hole; the hidden crawl does not lead out of it
    proc, out = run_json(*trap(tmp_path, "(road home mid) (road mid goal) (hole mid pit) (low home mid)"),
                         "--no-plan")
    assert proc.returncode == 1, proc.stderr
    assert out["visible"]["fragile"] and out["antifragile"] is False and out["pathological"]
    assert out["min_unlock_robust"] is None and out["min_unlock_resilient"] is None
    assert out["unlock"]["robust"]["proven_minimal"]  # proven: no set exists
    assert out["after_unlock"]["fragile"] is True


def test_antifragile_exit_0_when_an_unlock_set_helps(tmp_path):
    proc, out = run_json(*trap(tmp_path, "(road home mid) (road mid goal) (hole mid pit) (low pit goal)"),
                         "--no-plan")
    assert proc.returncode == 0, proc.stderr
    assert out["visible"]["fragile"] and out["antifragile"] is True
    assert out["min_unlock_resilient"] == ["crawl"] and out["min_unlock_robust"] is None


def test_both_problem_and_scenario_is_a_usage_error():
    proc = afplan("classify", "domains/warehouse/domain.pddl")
    assert proc.returncode == 2 and "exactly one of --problem and --scenario" in proc.stderr


def test_a_hazard_with_an_unknown_predicate_is_bad_input(tmp_path):
    bad = TRAP_DOMAIN.replace("(hole ?p ?q))", "(crack ?p ?q))")
    (tmp_path / "bad.pddl").write_text(bad)
    (tmp_path / "p.pddl").write_text("(define (problem p) (:domain trap) (:objects a - place) "
                                     "(:init (at a)) (:goal (at a)))")
    proc = afplan("classify", str(tmp_path / "bad.pddl"), "--problem", str(tmp_path / "p.pddl"))
    assert proc.returncode == 2
    assert re.search(rf"{re.escape(str(tmp_path / 'bad.pddl'))}:5:\d+: unknown predicate 'crack'", proc.stderr)


def scenario(tmp_path: Path, missions: str) -> Path:
    path = tmp_path / "scenario.toml"
    path.write_text(f"""problem = "{ROOT / 'problems/warehouse/p01.pddl'}"
domain = "{ROOT / 'domains/warehouse/domain.pddl'}"

[[waypoint]]
name = "bay"
state = ["(at bay)"]
{missions}
[world]
facts = ["(wet c4)"]
""")
    return path


def test_an_impossible_mission_is_bad_input_at_its_scenario_entry(tmp_path):
    # the robot cannot be in two places at once: no action set achieves the second goal
    path = scenario(tmp_path, """
[[mission]]
name = "to the dock"
goal = "(at dock)"

[[mission]]
name = "in two places at once"
goal = "(and (at bay) (at dock))"
""")
    proc = afplan("classify", "domains/warehouse/domain.pddl", "--scenario", str(path))
    assert proc.returncode == 2
    assert f"{path}:12:1: mission 'in two places at once' cannot be achieved" in proc.stderr


def test_missions_without_a_start_start_where_the_previous_can_end(tmp_path):
    path = scenario(tmp_path, """
[[mission]]
name = "to c5"
goal = "(at c5)"

[[mission]]
name = "back to the bay"
goal = "(at bay)"
""")
    proc, out = run_json("domains/warehouse/domain.pddl", "--scenario", str(path), "--no-plan")
    assert proc.returncode == 0, proc.stderr
    first, second = out["missions"]
    assert first["ends"] == 1 and second["starts"] == 1
    # with the true world the road is wet at c3 and c4; skids only send the robot back: resilient
    assert out["visible"] == {"fragile": False, "robust": False, "resilient": True}
    proc, known = run_json("domains/warehouse/domain.pddl", "--scenario", str(path), "--no-plan",
                           "--hazards", "known")
    assert known["hazards"] < out["hazards"]


@pytest.fixture
def robot():
    if not ROBOT_SCENARIO.is_file():
        pytest.skip("the robot scenario is not written yet")
    return ["domains/robot/domain.pddl", "--scenario", str(ROBOT_SCENARIO)]


def test_robot_case_study(robot):
    proc, out = run_json(*robot)
    assert proc.returncode == 0, proc.stderr
    assert out["visible"] == {"fragile": True, "robust": False, "resilient": False}
    assert out["min_unlock_robust"] == ["small-move"] and out["min_unlock_resilient"] == ["small-move"]
    assert out["unlock"]["resilient"]["empowering"] == ["enable-fine-sensors"]
    assert out["antifragile"] is True
    assert out["after_unlock"] == {"fragile": False, "robust": True, "resilient": True}
    # the plan the agent would make with its visible actions runs into the oil, and is fragile
    assert out["plan"]["fragile"] is True
    assert any(h["hazard"].startswith("oil-slip") and h["goal_reachable_from_consequence"] is False
               for h in out["plan"]["hazards_on_path"])
    proc, known = run_json(*robot, "--hazards", "known", "--no-plan")
    assert known["visible"]["fragile"] is False


def test_past_the_state_limit_the_planner_proves_what_it_can():
    # no visible plan at all (proven by the planner): fragile; unlocking crawl gives a robust plan
    proc, out = run_json(*WAREHOUSE, "--state-limit", "3", "--no-plan")
    assert proc.returncode == 0, proc.stderr
    assert out["complete"] is False
    assert out["visible"] == {"fragile": True, "robust": False, "resilient": False}
    assert out["unlock"]["robust"]["method"] == "planner" and out["min_unlock_robust"] == ["crawl"]
    assert out["unlock"]["robust"]["proven_minimal"] is True
    assert out["min_unlock_resilient"] is None  # "every plan is resilient" needs the state graph
    assert out["antifragile"] is True
    assert any("state limit 3 reached" in n for n in out["notes"])
    assert "state limit 3 reached" in proc.stderr
    assert any("any plan with visible actions: no (proven)" in n for n in out["notes"])


def test_past_the_state_limit_a_robust_plan_proves_not_fragile(tmp_path):
    from test_unlock import AVOIDABLE, grid_system

    s = grid_system(tmp_path, AVOIDABLE)
    proc, out = run_json("domains/robot/domain.pddl", "--problem", s.source, "--state-limit", "20", "--no-plan")
    assert proc.returncode == 0, proc.stderr
    # the planner finds a plan round the oil with "never be in a hazard source" compiled in:
    # robust, hence not fragile; whether every plan is resilient it cannot say
    assert out["visible"] == {"fragile": False, "robust": True, "resilient": None}
    assert out["min_unlock_robust"] == [] and out["antifragile"] is True
    assert any("robust plan" in n and "yes" in n for n in out["notes"])


def test_past_the_state_limit_an_open_verdict_exits_3(tmp_path):
    # every plan meets the hole (so no robust plan), and the limit hides whether all are fragile
    proc, out = run_json(*trap(tmp_path, "(road home mid) (road mid goal) (hole mid pit) (low pit goal)"),
                         "--no-plan", "--state-limit", "1", "--unlock", "planner")
    assert proc.returncode == 3, proc.stderr
    assert out["visible"]["robust"] is False and out["visible"]["fragile"] is None
    assert "undecided" in proc.stderr
