"""Which way a task goes to the planner: unified-planning's engine interface for small tasks
and other engines, Fast Downward's driver for large ones, without importing unified-planning
(its model would enumerate every grounding of every fluent)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from antifragile_pddl.authoring.compiler import compile_task
from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.errors import InputError
from antifragile_pddl.pddl.reader import read_problem
from antifragile_pddl.planning.solve import (UP_GROUNDINGS_LIMIT, PlanRequest, Route, choose_route,
                                               fluent_groundings)
from conftest import ROOT, afplan

CHAIN_DOMAIN = """(define (domain chain)
  (:requirements :strips)
  (:predicates (at ?p) (next ?a ?b))
  (:action step :parameters (?a ?b) :precondition (and (at ?a) (next ?a ?b))
    :effect (and (not (at ?a)) (at ?b))))
"""


def chain(tmp_path, n: int):
    places = [f"p{i}" for i in range(n)]
    problem = (f"(define (problem walk) (:domain chain) (:objects {' '.join(places)})\n"
               f"  (:init (at p0) {' '.join(f'(next p{i} p{i + 1})' for i in range(n - 1))})\n"
               f"  (:goal (at p{n - 1})))\n")
    (tmp_path / "chain.pddl").write_text(CHAIN_DOMAIN)
    (tmp_path / f"walk-{n}.pddl").write_text(problem)
    return tmp_path / "chain.pddl", tmp_path / f"walk-{n}.pddl"


def _task(domain, problem):
    authored = read_authored(domain)
    return compile_task(authored, read_problem(problem, authored.domain))


def test_the_route_follows_the_size_of_the_task(tmp_path):
    small, large = _task(*chain(tmp_path, 10)), _task(*chain(tmp_path, 230))
    assert fluent_groundings(small.domain, small.problem) < UP_GROUNDINGS_LIMIT
    assert fluent_groundings(large.domain, large.problem) > UP_GROUNDINGS_LIMIT  # 230^2 + 230 + 1
    assert choose_route(small, PlanRequest()) is Route.UP
    assert choose_route(large, PlanRequest()) is Route.DRIVER
    assert choose_route(large, PlanRequest(planner="enhsp")) is Route.UP  # other engines: UP only
    assert choose_route(small, PlanRequest(route=Route.DRIVER)) is Route.DRIVER
    with pytest.raises(InputError, match="the driver route runs Fast Downward only"):
        choose_route(small, PlanRequest(planner="enhsp", route=Route.DRIVER))


def test_a_large_task_is_planned_without_unified_planning(tmp_path):
    domain, problem = chain(tmp_path, 230)
    done = subprocess.run([sys.executable, "-X", "importtime", "-m", "antifragile_pddl.cli.main", "plan",
                           str(domain), str(problem), "--json"], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    result = json.loads(done.stdout)
    assert result["engine"] == "fast-downward (driver, lama-first)"
    assert result["valid"] and result["cost"] == 229
    imported = [ln for ln in done.stderr.splitlines() if ln.startswith("import time:")]
    assert imported and not any("unified_planning" in ln or "up_fast_downward" in ln for ln in imported)


def test_an_unknown_planner_is_a_usage_error_naming_the_installed_ones():
    done = afplan("plan", str(ROOT / "domains/warehouse/domain.pddl"), str(ROOT / "problems/warehouse/p01.pddl"),
                  "--planner", "no-such-planner")
    assert done.returncode == 2, done.stderr
    assert "unknown planner 'no-such-planner' (installed: " in done.stderr and "fast-downward" in done.stderr
