"""The designs that act by a precomputed policy: ``policy`` (the deep analysis's) and
``mdp-optimal`` (value iteration), played by their own game (agent/policy_play.py) in the
real Environment, every step validated by the Executor.

On the chain of tests/domains/chain (values worked out in tests/analysis/test_mdp.py), on
FOND triangle-tireworld and on the robot case study.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from antifragile_pddl.agent import designs, policy_solvers
from antifragile_pddl.agent.game import load, options_for, run_game
from antifragile_pddl.planning.solve import PlanRequest

from conftest import ROOT, without_timings

CHAIN = ROOT / "tests" / "domains" / "chain"
FOND = ROOT.parent / "shared" / "benchmarks" / "fond" / "triangle-tireworld"
POLICY, MDP = designs.design("policy"), designs.design("mdp-optimal")


def _play(design, domain, scenario=None, problem=None, seed=1):
    sc = load(str(domain), None if scenario is None else str(scenario), problem=None if problem is None else str(problem))
    return run_game(sc, options_for(sc, design), PlanRequest(config="optimal"), seed=seed)


def _events(result, kind):
    return [e for e in result.trace.events if e["type"] == kind]


def test_the_designs_are_registered_with_the_mechanism_the_game_reads():
    assert POLICY.mechanisms.acts_by == "strong-cyclic" and POLICY.mechanisms.partition
    assert MDP.mechanisms.acts_by == "mdp" and not MDP.mechanisms.partition
    assert designs.ANTIFRAGILE.mechanisms.acts_by is None


@pytest.mark.parametrize("design", [POLICY, MDP], ids=lambda d: d.name)
def test_on_the_strong_cyclic_chain_every_mission_is_achieved_at_probability_one_half(design):
    hazards = 0
    for seed in range(1, 9):
        result = _play(design, CHAIN / "domain.pddl", CHAIN / "scenario.toml", seed=seed)
        assert result.all_achieved, (seed, result.trace.events[-3:])
        plans = _events(result, "plan")
        assert [p["purpose"] for p in plans] == ["policy"] * 3
        assert {p["route"] for p in plans} == {"policy" if design is POLICY else "mdp"}
        hazards += len(_events(result, "hazard"))
        assert all(h["hazard"] == "slip" for h in _events(result, "hazard"))
    assert hazards > 0, "half the walks on from c1 slip back: some seed meets the hazard"
    mode = _events(result, "plan")[0]["mode"]
    assert mode == ("strong-cyclic policy" if design is POLICY else "mdp-optimal")


def test_the_mdp_agent_says_its_expected_cost_and_walks_where_walking_is_optimal():
    plan = _events(_play(MDP, CHAIN / "domain.pddl", CHAIN / "scenario.toml"), "plan")[0]
    assert plan["policy"]["expected_cost"] == pytest.approx(4.0) and plan["actions"][0] == "(walk c0 c1)"
    assert plan["policy"]["states"] == 3 and plan["policy"]["converged"]


def test_no_policy_is_said_and_fails_the_mission_before_a_step():
    result = _play(POLICY, CHAIN / "domain.pddl", problem=CHAIN / "crumbling.pddl")
    (failed,) = _events(result, "mission_failed")
    assert failed["reason"].startswith("no policy from the mission's start: no strong-cyclic policy, and not "
                                       "1-resilient")
    assert not _events(result, "step") and not _events(result, "plan") and not result.all_achieved
    mdp = _play(MDP, CHAIN / "domain.pddl", problem=CHAIN / "crumbling.pddl")  # it knows the jump
    assert mdp.all_achieved and [e["action"] for e in _events(mdp, "step")] == ["(jump c0 c2)"]


def test_without_a_strong_cyclic_policy_the_k_resilient_one_with_the_largest_k():
    # a bump at c1 dents the walker (it stays), a second breaks it: 1-resilient, no more
    result = _play(POLICY, CHAIN / "domain.pddl", problem=CHAIN / "bumpy.pddl")
    plan = _events(result, "plan")[0]
    assert plan["mode"] == "1-resilient policy" and plan["policy"]["k"] == 1
    assert [h["hazard"] for h in _events(result, "hazard")] == ["dent", "break"]  # both certain here
    (failed,) = _events(result, "mission_failed")
    assert failed["reason"].startswith("no policy off the policy, from where it is: no plan")


@pytest.mark.parametrize("design", [POLICY, MDP], ids=lambda d: d.name)
def test_past_the_state_limit_the_game_stops_saying_it_does_not_fit(design, monkeypatch):
    monkeypatch.setattr(policy_solvers, "STATE_LIMIT", 1)
    result = _play(design, CHAIN / "domain.pddl", CHAIN / "scenario.toml")
    assert result.summary is None and result.stopped.startswith("does not fit: ")
    stopped = result.trace.events[-1]
    assert stopped["type"] == "stopped" and stopped["reason"] == result.stopped
    assert not _events(result, "step") and not _events(result, "mission_failed")


def test_a_batch_record_says_the_episode_does_not_fit(tmp_path, monkeypatch):
    from antifragile_pddl.experiments.episode import run_episode
    from antifragile_pddl.experiments.experiment_file import read_experiment
    from antifragile_pddl.experiments.spec import jobs

    exp = tmp_path / "exp.toml"
    exp.write_text(f'name = "unfit"\nseeds = [1]\ndesigns = ["mdp-optimal"]\n\n[[scenario]]\nname = "chain"\n'
                   f'domain = "{CHAIN / "domain.pddl"}"\nfile = "{CHAIN / "scenario.toml"}"\n')
    monkeypatch.setattr(policy_solvers, "STATE_LIMIT", 1)
    (job,) = jobs(read_experiment(exp))
    record = run_episode(job, str(tmp_path / "out"))
    assert record["status"] == "failed" and record["error"].startswith("the game stopped: does not fit: ")


@pytest.mark.skipif(not FOND.is_dir(), reason=f"the FOND benchmarks are absent ({FOND})")
@pytest.mark.parametrize("problem, expected", [("p01.pddl", 5.5), ("p02.pddl", None)])
def test_triangle_tireworld_by_policy_and_by_the_mdp(problem, expected):
    """The strong policy always arrives; so does the MDP agent, whose expected cost on p01 is
    4 moves and a change for each of the 3 flats that can strike off the goal at 1/2: 5.5."""
    for seed in range(1, 7):
        for design in (POLICY, MDP):
            result = _play(design, FOND / "domain.pddl", problem=FOND / problem, seed=seed)
            assert result.all_achieved, (design.name, seed, result.trace.events[-2:])
    plan = _events(_play(MDP, FOND / "domain.pddl", problem=FOND / problem), "plan")[0]
    if expected is not None:
        assert plan["policy"]["expected_cost"] == pytest.approx(expected)
    assert _events(_play(POLICY, FOND / "domain.pddl", problem=FOND / problem), "plan")[0]["mode"] == "strong policy"


@pytest.fixture(scope="module")
def case_study():
    return {d.name: _play(d, ROOT / "domains/robot/domain.pddl") for d in (POLICY, MDP)}


def test_on_the_case_study_the_mdp_agent_achieves_every_mission_knowing_the_oil(case_study):
    result = case_study["mdp-optimal"]
    assert result.all_achieved
    plans = _events(result, "plan")
    assert len(plans) == 4 and all(p["route"] == "mdp" and p["policy"]["converged"] for p in plans)
    for p, g in zip(plans, _events(result, "goal_achieved")):
        assert p["policy"]["expected_cost"] > 0 and g["cost"] > 0
    assert all(h["hazard"] in ("oil-slip", "ice-slip") and h["recurring"] for h in _events(result, "hazard"))


def test_on_the_case_study_the_policy_agent_is_thrown_off_its_policy_by_the_unknown_oil(case_study):
    result = case_study["policy"]
    first = _events(result, "hazard")[0]
    assert first["hazard"] is None and not first["recurring"]  # nothing it was told explains the slip
    assert _events(result, "mission_failed")[0]["reason"].startswith("no policy off the policy")
    assert not result.all_achieved


@pytest.mark.parametrize("design", [POLICY, MDP], ids=lambda d: d.name)
def test_the_same_seed_gives_the_same_game(design, case_study):
    again = _play(design, ROOT / "domains/robot/domain.pddl")
    assert [without_timings(e) for e in again.trace.events] == \
        [without_timings(e) for e in case_study[design.name].trace.events]


def test_afplan_run_plays_the_mdp_design(run_afplan, tmp_path: Path):
    trace = tmp_path / "t.jsonl"
    done = run_afplan("run", str(CHAIN / "domain.pddl"), "--scenario", str(CHAIN / "scenario.toml"),
                      "--design", "mdp-optimal", "--trace", str(trace))
    assert done.returncode == 0, done.stderr
    assert "plan (policy, mdp-optimal; expected cost 4 over 3 states" in done.stdout
    assert "3/3 missions achieved" in done.stdout


def test_afplan_batch_records_the_policy_designs_and_afplan_report_reads_them(run_afplan, tmp_path: Path):
    exp = tmp_path / "exp.toml"
    exp.write_text(f'name = "policies"\nseeds = [1, 2]\ndesigns = ["policy", "mdp-optimal"]\n\n[[scenario]]\n'
                   f'name = "chain"\ndomain = "{CHAIN / "domain.pddl"}"\nfile = "{CHAIN / "scenario.toml"}"\n')
    done = run_afplan("batch", str(exp), "-o", str(tmp_path / "out"), "--workers", "1")
    assert done.returncode == 0, done.stderr
    records = [json.loads(line) for line in (tmp_path / "out" / "episodes.jsonl").read_text().splitlines()]
    assert sorted(r["id"] for r in records) == [f"chain/0/{d}/{s}" for d in ("mdp-optimal", "policy") for s in (1, 2)]
    assert all(r["status"] == "ok" and len(r["missions"]) == 3 and all(m["achieved"] for m in r["missions"])
               for r in records)
    report = run_afplan("report", str(tmp_path / "out"), "-o", str(tmp_path / "report"))
    assert report.returncode == 0, report.stderr
    rows = (tmp_path / "report" / "summary.csv").read_text().splitlines()
    assert {row.split(",")[0] for row in rows[1:]} == {"policy", "mdp-optimal"}
