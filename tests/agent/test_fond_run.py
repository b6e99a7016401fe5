"""The agent on FOND benchmarks: a problem file's one-mission scenario, chance outcomes as hazards.

Triangle-tireworld is the FOND planners' classic trap: the shortest road has no spare
tyres, so a replanner that takes it (FF-Replan's way: the visible-only design) is
stranded by a flat; the antifragile agent follows resilient routes (every outcome on
the way leaves a route) and always arrives.  Real Fast Downward, real files.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from antifragile_pddl.agent import designs
from antifragile_pddl.agent.game import load, options_for, run_game
from antifragile_pddl.agent.planner import GameMemos
from antifragile_pddl.planning.solve import PlanRequest
from antifragile_pddl.planning.validate import validate

FOND = Path(__file__).resolve().parents[3] / "shared" / "benchmarks" / "fond"
pytestmark = pytest.mark.skipif(not FOND.is_dir(), reason=f"the FOND benchmarks are absent ({FOND})")
TRIANGLE = (str(FOND / "triangle-tireworld" / "domain.pddl"), str(FOND / "triangle-tireworld" / "p01.pddl"))
SEEDS = range(1, 13)


def play(design: designs.Design, seed: int, files=TRIANGLE, memos: GameMemos | None = None):
    scenario = load(files[0], None, problem=files[1])
    return scenario, run_game(scenario, options_for(scenario, design), PlanRequest(config="optimal"), seed=seed,
                              memos=memos)


def test_the_antifragile_agent_always_arrives_and_the_replanner_is_stranded_sometimes():
    stranded = 0
    for seed in SEEDS:
        _, result = play(designs.ANTIFRAGILE, seed)
        events = result.trace.events
        assert result.all_achieved, f"seed {seed}: {events[-2:]}"
        plans = [e for e in events if e["type"] == "plan" and e["purpose"] != "continue"]
        assert plans and all(e["route"] in ("resilient-route", "cache") for e in plans), \
            "every plan is a resilient route"
        _, baseline = play(designs.VISIBLE_ONLY, seed)
        stranded += not baseline.all_achieved
    assert stranded >= 1, "the shortest road has no spares: a replanner is stranded on some seeds"


def test_every_route_the_agent_takes_is_a_valid_plan_from_where_the_hazard_left_it():
    from antifragile_pddl.authoring.compiler import ActionSet, compile_task
    from antifragile_pddl.pddl import model as m
    from antifragile_pddl.planning.plans import Plan, Step

    scenario, result = play(designs.ANTIFRAGILE, 3)
    fluents = scenario.authored.fluent_predicates
    static = frozenset(a for a in scenario.problem.init if a.predicate not in fluents)
    state, checked = frozenset(scenario.problem.init), 0
    for e in result.trace.events:
        if e["type"] == "hazard":
            state = static | {m.Atom(*_atom(a)) for a in e["actual"]}
        elif e["type"] == "plan" and e["purpose"] != "continue":
            task = compile_task(scenario.authored, scenario.problem, ActionSet.ALL, init=state)
            plan = Plan(tuple(Step(*_atom(s)) for s in e["actions"]))
            assert validate(task.domain, task.problem, plan).valid, e
            checked += 1
    assert checked >= 2, "a flat on the way: the agent replanned"


def _atom(text: str) -> tuple[str, tuple[str, ...]]:
    name, *args = text.strip("()").split()
    return name, tuple(args)


def test_the_same_seed_gives_the_same_game():
    def played(seed):
        _, r = play(designs.ANTIFRAGILE, seed)
        return [{k: v for k, v in e.items() if not k.endswith("_s")} for e in r.trace.events]

    assert played(5) == played(5)
    assert played(5) != played(6)


def test_afplan_run_with_a_problem_file():
    done = subprocess.run([sys.executable, "-m", "antifragile_pddl", "run", *TRIANGLE[:1], "--problem", TRIANGLE[1],
                           "--seed", "2", "--json"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["missions"][0]["achieved"] and summary["missions"][0]["name"] == "triangle-tire-1"
    both = subprocess.run([sys.executable, "-m", "antifragile_pddl", "run", TRIANGLE[0], "--problem", TRIANGLE[1],
                           "--scenario", "x.toml"], capture_output=True, text=True)
    assert both.returncode == 2 and "not both" in both.stderr


def test_a_game_plays_the_same_whatever_the_process_played_before():
    """The outcome graphs behind the routes are kept for the games one player plays (the
    games of a batch worker share them), explored from wherever the first game asked: a
    route must not depend on it."""
    files = (str(FOND / "triangle-tireworld" / "domain.pddl"), str(FOND / "triangle-tireworld" / "p03.pddl"))

    def trace(seed, memos):
        _, r = play(designs.ANTIFRAGILE, seed, files, memos)
        return [{k: v for k, v in e.items() if not k.endswith("_s")} for e in r.trace.events]

    fresh = {seed: trace(seed, GameMemos()) for seed in (7, 8)}
    played = GameMemos()
    for seed in (3, 4, 5):
        trace(seed, played)
    assert {seed: trace(seed, played) for seed in (8, 7)} == fresh
