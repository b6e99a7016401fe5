"""A planner that fails is reported as failing (exit 3, saying how), never as "no plan";
and parallel calls through unified-planning's route do not collide.

The tasks are written here: a bank of switches that A* with the blind heuristic cannot
finish in a second (it expands every state closer than the goal, 2^30 of them), and a
domain with a negative action cost, which Fast Downward's translator refuses.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from antifragile_pddl.authoring.compiler import ActionSet, compile_task
from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.pddl.reader import read_problem
from antifragile_pddl.planning.plans import parse_plan
from antifragile_pddl.planning.results import PlanStatus
from antifragile_pddl.planning.validate import validate
from conftest import ROOT, afplan

ROUTES = ("up", "driver")

SWITCHES_DOMAIN = """(define (domain switches)
  (:requirements :strips :typing)
  (:types switch)
  (:predicates (on ?s - switch) (off ?s - switch))
  (:action switch-on :parameters (?s - switch) :precondition (off ?s)
    :effect (and (on ?s) (not (off ?s))))
  (:action switch-off :parameters (?s - switch) :precondition (on ?s)
    :effect (and (off ?s) (not (on ?s)))))
"""

COIN_DOMAIN = """(define (domain coin)
  (:requirements :strips :action-costs)
  (:predicates (heads) (tails))
  (:functions (total-cost) - number)
  (:action flip :parameters () :precondition (and) :effect (and (heads) (increase (total-cost) -1))))
"""
COIN_PROBLEM = ("(define (problem flip) (:domain coin) (:init (= (total-cost) 0)) (:goal (heads))\n"
                "  (:metric minimize (total-cost)))\n")


def switches(directory: Path, n: int) -> tuple[str, str]:
    names = " ".join(f"s{i}" for i in range(n))
    problem = (f"(define (problem all-on) (:domain switches) (:objects {names} - switch)\n"
               f"  (:init {' '.join(f'(off s{i})' for i in range(n))})\n"
               f"  (:goal (and {' '.join(f'(on s{i})' for i in range(n))})))\n")
    (directory / "switches.pddl").write_text(SWITCHES_DOMAIN)
    (directory / f"switches-{n}.pddl").write_text(problem)
    return str(directory / "switches.pddl"), str(directory / f"switches-{n}.pddl")


def _no_plan_claimed(stderr: str) -> None:
    assert "no plan" not in stderr and "Traceback" not in stderr


@pytest.mark.parametrize("route", ROUTES)
def test_a_timeout_is_reported_as_a_timeout(route, tmp_path):
    start = time.perf_counter()
    done = afplan("plan", *switches(tmp_path, 30), "--config", "astar(blind())", "--timeout", "1",
                  "--route", route, "--plan-file", str(tmp_path / "plan"))
    assert done.returncode == 3, done.stderr
    assert "planner timeout after 1 s" in done.stderr
    _no_plan_claimed(done.stderr)
    assert not (tmp_path / "plan").exists()
    assert time.perf_counter() - start < 30  # the limit is honoured (generous: a loaded machine)


@pytest.mark.parametrize("route", ROUTES)
def test_an_unsupported_task_is_reported_as_unsupported(route, tmp_path):
    (tmp_path / "coin.pddl").write_text(COIN_DOMAIN)
    (tmp_path / "flip.pddl").write_text(COIN_PROBLEM)
    done = afplan("plan", str(tmp_path / "coin.pddl"), str(tmp_path / "flip.pddl"), "--route", route)
    assert done.returncode == 3, done.stderr
    assert "planner unsupported" in done.stderr
    _no_plan_claimed(done.stderr)
    if route == "driver":
        assert "translator input error (exit code 31)" in done.stderr
    else:
        assert "translate exit code: 31" in done.stderr


@pytest.mark.parametrize("route", ROUTES)
def test_a_planner_error_is_reported_as_an_error(route, tmp_path):
    done = afplan("plan", *switches(tmp_path, 3), "--config", "astar(no_such_heuristic())", "--route", route,
                  "--json")
    assert done.returncode == 3, done.stderr
    assert "planner error" in done.stderr and "no_such_heuristic" in done.stderr
    _no_plan_claimed(done.stderr)
    assert '"status": "error"' in done.stdout


def _descendants(pid: int) -> list[int]:
    """The processes below ``pid``, from /proc (no name matching: only what we started)."""
    parents: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            parents[int(entry)] = int(stat.rsplit(")", 1)[1].split()[1])
    out, frontier = [], [pid]
    while frontier:
        children = [p for p, pp in parents.items() if pp in frontier]
        out += children
        frontier = children
    return out


def _search_process(pid: int, deadline: float) -> int:
    while time.monotonic() < deadline:
        for child in _descendants(pid):
            try:
                if Path(f"/proc/{child}/exe").resolve().name == "downward":
                    return child
            except OSError:
                continue
        time.sleep(0.1)
    raise AssertionError("the search process never started")


@pytest.mark.parametrize("route", ROUTES)
def test_a_crashed_planner_is_reported_as_an_error(route, tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "antifragile_pddl.cli.main", "plan",
                             *switches(tmp_path, 30), "--config", "astar(blind())", "--route", route],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        os.kill(_search_process(proc.pid, time.monotonic() + 60), signal.SIGSEGV)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 3, err
    assert "planner error" in err and "signal 11" in err
    _no_plan_claimed(err)


def test_failures_are_told_apart_from_answers():
    failures = {s for s in PlanStatus if s.is_failure}
    assert failures == {PlanStatus.TIMEOUT, PlanStatus.MEMOUT, PlanStatus.UNSUPPORTED, PlanStatus.ERROR}


# Run in a fresh interpreter, so that the calls also race to set unified-planning up
# (the first call in a process is where its global environment is created).
PARALLEL = """
import json, sys, threading
from antifragile_pddl.authoring.compiler import ActionSet, compile_task
from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.pddl.reader import read_problem
from antifragile_pddl.planning.solve import PlanRequest, Route, plan

cases = json.loads(sys.argv[1])
tasks = []
for domain, problem, action_set in cases:
    authored = read_authored(domain)
    tasks.append(compile_task(authored, read_problem(problem, authored.domain), ActionSet(action_set)))
results = {}
barrier = threading.Barrier(2 * len(tasks))

def call(k):
    barrier.wait()
    try:
        r = plan(tasks[k % len(tasks)], PlanRequest(route=Route.UP))
        results[k] = [r.status.value, [str(s) for s in r.plan.steps] if r.plan else None, r.reason]
    except Exception as e:
        results[k] = ["crash", None, f"{type(e).__name__}: {e}"]

threads = [threading.Thread(target=call, args=(k,)) for k in range(2 * len(tasks))]
for t in threads:
    t.start()
for t in threads:
    t.join()
print(json.dumps([results[k] for k in range(2 * len(tasks))]))
"""


def test_parallel_calls_through_unified_planning_do_not_collide(tmp_path):
    """Six calls at once in threads (three tasks, twice each): each gets its own plan.

    unified-planning 1.3.0 crashes on concurrent calls through its global environment,
    and its Fast Downward engine writes output.sas into the working directory.
    """
    sw_domain, sw_problem = switches(tmp_path, 6)
    warehouse = (str(ROOT / "domains/warehouse/domain.pddl"), str(ROOT / "problems/warehouse/p01.pddl"))
    cases = [(*warehouse, "costs"), (*warehouse, "all"), (sw_domain, sw_problem, "visible")]
    done = subprocess.run([sys.executable, "-c", PARALLEL, json.dumps(cases)], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    results = json.loads(done.stdout.strip().splitlines()[-1])

    for k, (status, steps, reason) in enumerate(results):
        domain, problem, action_set = cases[k % len(cases)]
        authored = read_authored(domain)
        task = compile_task(authored, read_problem(problem, authored.domain), ActionSet(action_set))
        assert status == "solved", reason
        own = validate(task.domain, task.problem, parse_plan("\n".join(steps)))
        assert own.valid, own.message  # a plan of this task, not of another one
    assert [r[1] for r in results[:3]] == [r[1] for r in results[3:]]  # deterministic, call by call
    assert not list(tmp_path.glob("output.sas*")) and not list(tmp_path.glob("*plan*"))
