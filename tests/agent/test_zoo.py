"""The zoo: domains a new user wrote from the README alone (tests/domains/zoo), and the
promise between the analysis and the agent on each (docs/analysis.md, "The analysis and the
agent").  Real games, the real Fast Downward, seeds 1..10 with each scenario's settings:

- every mission the agent does not achieve ends asking for external support, and the ask
  is justified where the agent stands: from the true state there, with every action, no
  plan reaches the goal -- or, when it gave up after max_hazards, no plan avoids the
  hazard sources (what strikes there strikes again: a loop no agent escapes);
- where `afplan classify` says pathological and every mission names its start, the agent asks
  for external support (without a start, the analysis starts a mission wherever any plan of
  the one before can end, a dropped cup included; the agent's own plans may never end there);
- where it says an unlock set the agent can obtain makes the system robust, and the agent is
  told where every hazard can strike (no world facts it does not know), it achieves every
  mission.  (What the agent cannot know -- an unseen cold room, an unseen spill -- it learns
  when it strikes, and then only the first clause holds.)
"""

from __future__ import annotations

import functools
import json

import pytest

from antifragile_pddl.agent import designs
from antifragile_pddl.agent.game import load, options_for, run_game
from antifragile_pddl.agent.trace import atom_of
from antifragile_pddl.authoring.compiler import ActionSet, compile_task
from antifragile_pddl.authoring.scenario import Scenario
from antifragile_pddl.planning.results import PlanStatus
from antifragile_pddl.planning.solve import PlanRequest, plan

from conftest import ROOT, afplan

ZOO = ROOT / "tests/domains/zoo"
CASES = sorted(f"{p.parent.name}/{p.name}" for p in ZOO.glob("*/scenario*.toml"))
SEEDS = range(1, 11)
REQUEST = PlanRequest(config="optimal")
EXACT = PlanRequest(config="astar(blind())")  # optimal, and it takes the axioms of "not in a hazard source"
NO_PLAN = (PlanStatus.UNSOLVABLE, PlanStatus.NOT_FOUND)


def _files(case: str) -> tuple[str, str]:
    folder, scenario = case.split("/")
    return str(ZOO / folder / "domain.pddl"), str(ZOO / folder / scenario)


@functools.cache
def verdict(case: str) -> dict:
    domain, scenario = _files(case)
    done = afplan("classify", domain, "--scenario", scenario, "--no-plan", "--json")
    assert done.returncode in (0, 1), f"{case}: classify exit {done.returncode}: {done.stderr[-2000:]}"
    return json.loads(done.stdout)


@functools.cache
def scenario(case: str) -> Scenario:
    return load(*_files(case))


@functools.cache
def games(case: str) -> tuple:
    sc = scenario(case)
    return tuple(run_game(sc, options_for(sc, designs.ANTIFRAGILE), REQUEST, seed=s) for s in SEEDS)


def _failures(run, sc: Scenario) -> list[tuple[dict, frozenset, frozenset]]:
    """(mission_failed event, the true state there, the agent's visibility there) for every
    mission the agent gave up."""
    out, state, visible = [], None, frozenset()
    for e in run.trace.events:
        if e["type"] == "mission":
            state = e["start"]
            visible = frozenset(sc.authored.role(a).visibility for a in e["visible"])
        elif e["type"] in ("step", "reset"):
            state = e["state"]
        elif e["type"] == "visibility":
            visible = visible | {e["predicate"]} if e["on"] else visible - {e["predicate"]}
        elif e["type"] == "mission_failed":
            out.append((e, frozenset(atom_of(a) for a in state), visible))
    return out


def _way_on(sc: Scenario, fluents: frozenset, visible: frozenset, goal, avoid: bool) -> bool:
    """From the true state (its fluents, the true world's static facts), with the agent's
    visible actions and every hidden action its empowering actions can make visible from
    there, does a plan reach ``goal`` -- avoiding every hazard source, with ``avoid``?"""
    a = sc.authored
    static = frozenset(x for x in sc.true_state() if x.predicate not in a.fluent_predicates)
    task = compile_task(a, sc.problem, ActionSet.COSTS, visible=visible, init=fluents | static, goal=goal,
                        avoid=a.hazards if avoid else ())
    result = plan(task, EXACT)
    assert result.status is PlanStatus.SOLVED or result.status in NO_PLAN, result
    return result.status is PlanStatus.SOLVED


def test_the_zoo_has_at_least_ten_domains_of_several_shapes():
    folders = {c.split("/")[0] for c in CASES}
    assert len(folders) >= 10, folders
    for folder in folders:
        assert (ZOO / folder / "problem.pddl").is_file()
        assert (ZOO / folder / "domain.pddl").read_text().startswith(";"), f"{folder}: a header saying what it models"


@pytest.mark.parametrize("case", CASES)
def test_the_zoo_domains_pass_the_linter(case):
    domain, _ = _files(case)
    done = afplan("check", domain, str(ZOO / case.split("/")[0] / "problem.pddl"))
    assert done.returncode == 0, done.stdout + done.stderr


@pytest.mark.parametrize("case", CASES)
def test_every_mission_not_achieved_is_an_external_support_the_world_justifies(case):
    sc = scenario(case)
    goals = {i: m.goal for i, m in enumerate(sc.missions, 1)}
    for seed, run in zip(SEEDS, games(case)):
        assert run.stopped is None, f"{case} seed {seed}: {run.stopped}"
        for failed, state, visible in _failures(run, sc):
            why = failed["reason"]
            assert "external support" in why, f"{case} seed {seed}: mission {failed['mission']}: {why}"
            looped = "hazards in one mission" in why
            assert not _way_on(sc, state, visible, goals[failed["mission"]], avoid=looped), (
                f"{case} seed {seed}: mission {failed['mission']} asked for external support ({why}) "
                f"where the world leaves a way on from {sorted(map(str, state))}")


@pytest.mark.parametrize("case", CASES)
def test_the_agent_keeps_the_analysis_promise(case):
    v, sc = verdict(case), scenario(case)
    runs = games(case)
    if v["pathological"] and all(m.start is not None for m in sc.missions):
        # (a mission without a start starts, for the analysis, wherever any plan of the one
        # before can end -- a dropped cup included -- not only where the agent's plans end)
        said = [f["reason"] for run in runs for f, _, _ in _failures(run, sc)]
        assert any("external support" in why for why in said), \
            f"{case}: the analysis says pathological, and the agent never asked for external support"
        # with the analysis's reason (classify: "the agent cannot obtain any unlock set that helps")
        assert any("cannot obtain any unlock set that helps" in why for why in said), said
        return
    robust = v["visible"]["robust"] or (v["unlock"]["robust"] or {}).get("obtainable")
    told = not sc.world_facts and sc.environment.hazard_probability == 1
    if robust and told:
        for seed, run in zip(SEEDS, runs):
            assert run.all_achieved, f"{case} seed {seed}: {[f['reason'] for f, _, _ in _failures(run, sc)]}"
