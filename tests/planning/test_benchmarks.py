"""Every classical benchmark instance, read as an all-visible domain: afplan agrees with
the stock Fast Downward driver run on the raw files.

Per instance: the driver on the raw files, ``afplan plan`` (route auto, which is
unified-planning's engine interface for tasks this small) and ``afplan compile``; on
the first instance of each domain the driver also runs on the compiled files (on
every instance it would double the planning time for no new code path: the writer is
deterministic).  All must report the same cost, and afplan's plan must be valid for
the raw task.

`make test` plays two instances of each domain -- the first and the last in name order,
16 of 60: the smallest and the largest of each -- to keep the suite within CI's time; ``AFPLAN_ALL_BENCHMARKS=1`` plays every instance (about four minutes on two cores).

The instances run in the background in two worker processes (two cores), in the
order the tests ask for them; each test checks its own.  The workers run the afplan
commands in-process through click's runner (our whole command, error handling
included), so unified-planning is imported twice, not once per instance: that
import is most of a small task's time.  Other tests run afplan as a real process.

The configuration is lama-first, the default of ``afplan plan``: deterministic, and the
fastest over these instances (ff takes minutes on grid/prob05, A* on termes).  With it
the unified-planning route reproduces the driver's plan cost on every instance,
although unified-planning rewrites the task before Fast Downward sees it.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
from click.testing import CliRunner

from antifragile_pddl.cli.main import main
from antifragile_pddl.pddl.reader import read_domain, read_problem
from antifragile_pddl.planning.fast_downward import driver_path
from antifragile_pddl.planning.plans import read_plan
from antifragile_pddl.planning.validate import validate
from conftest import BENCHMARKS, require_benchmarks

CONFIG = "lama-first"
TIMEOUT = 300

# The parser edge cases the issue names, each checked on its compiled domain.
EDGE_CASES = {
    "blocks-strips-typed": "uppercase keywords",
    "gripper": "no :requirements",
    "elevators-opt08-strips": "action costs",
    "termes-opt18-strips": "negative preconditions",
}


@dataclass(frozen=True)
class Case:
    domain: Path
    problem: Path
    first: bool  # the first instance of its domain

    @property
    def name(self) -> str:
        return f"{self.domain.parent.name}/{self.problem.stem}"


@dataclass(frozen=True)
class Run:
    """One afplan command as the worker ran it."""

    code: int
    stdout: str
    stderr: str


@dataclass(frozen=True)
class Outcome:
    raw_cost: int
    plan: Run
    plan_file: Path
    compile: Run
    compiled: Path
    compiled_cost: int | None


def _cases() -> list:
    classical = BENCHMARKS / "classical"
    if not classical.is_dir():
        return [pytest.param(None, id="benchmarks-absent")]
    out = []
    for d in sorted(p for p in classical.iterdir() if p.is_dir()):
        problems = sorted(p for p in d.glob("*.pddl") if p.name != "domain.pddl")
        if not os.environ.get("AFPLAN_ALL_BENCHMARKS"):
            problems = list(dict.fromkeys([problems[0], problems[-1]]))
        for k, prob in enumerate(problems):
            case = Case(d / "domain.pddl", prob, k == 0)
            out.append(pytest.param(case, id=case.name))
    return out


def _driver_cost(domain: Path, problem: Path, work: Path) -> int:
    """Plan with the stock driver from the command line; the cost its plan file states."""
    work.mkdir(parents=True)
    cmd = [sys.executable, str(driver_path()), "--plan-file", "sas_plan", "--alias", CONFIG,
           str(domain), str(problem)]
    done = subprocess.run(cmd, cwd=work, capture_output=True, text=True, timeout=TIMEOUT)
    assert done.returncode == 0, done.stdout[-2000:]
    match = re.search(r"^; cost = (\d+) \((?:unit|general) cost\)$", (work / "sas_plan").read_text(), re.M)
    assert match, "the driver's plan file has no cost line"
    return int(match.group(1))


def _afplan(*args: str) -> Run:
    result = CliRunner().invoke(main, list(args), catch_exceptions=False)
    return Run(result.exit_code, result.stdout, result.stderr)


def _run(case: Case, work: Path) -> Outcome:
    raw_cost = _driver_cost(case.domain, case.problem, work / "raw")
    plan_file = work / "afplan.plan"
    plan = _afplan("plan", str(case.domain), str(case.problem), "--config", CONFIG, "--json",
                   "--plan-file", str(plan_file))
    compiled = work / "compiled"
    done = _afplan("compile", str(case.domain), str(case.problem), "-o", str(compiled))
    compiled_cost = None
    if case.first and done.code == 0:
        compiled_cost = _driver_cost(compiled / "domain.pddl", compiled / "problem.pddl", work / "fd")
    return Outcome(raw_cost, plan, plan_file, done, compiled, compiled_cost)


@pytest.fixture(scope="module")
def outcomes(request, tmp_path_factory):
    """Every selected instance, submitted at once to two worker processes."""
    cases = [item.callspec.params["case"] for item in request.session.items
             if item.module is sys.modules[__name__] and hasattr(item, "callspec")
             and isinstance(item.callspec.params.get("case"), Case)]
    # Forked, so the workers start with what this process has imported.
    pool = multiprocessing.get_context("fork").Pool(processes=2)
    # Largest first, so that the two workers finish together rather than one waiting
    # for the other's termes/p05 at the end.
    cases.sort(key=lambda c: -c.problem.stat().st_size)
    futures = {c.name: pool.apply_async(_run, (c, tmp_path_factory.mktemp(c.name.replace("/", "-"))))
               for c in cases}
    yield futures
    pool.terminate()
    pool.join()


@pytest.mark.parametrize("case", _cases())
def test_compile_and_plan_agree_with_the_driver(case, outcomes):
    require_benchmarks()
    out = outcomes[case.name].get(timeout=900)
    assert out.plan.code == 0, out.plan.stderr
    assert out.compile.code == 0, out.compile.stderr
    result = json.loads(out.plan.stdout)
    assert result["status"] == "solved" and result["valid"]
    assert "unified-planning" in result["engine"]  # auto picks the engine interface for these
    assert result["cost"] == out.raw_cost
    kind = "unit" if result["unit_cost"] else "general"
    assert out.plan_file.read_text().endswith(f"; cost = {out.raw_cost} ({kind} cost)\n")
    if case.first:
        assert out.compiled_cost == out.raw_cost

    # Valid for the raw task too, by the simulator, at the same cost.
    raw_domain = read_domain(case.domain)
    check = validate(raw_domain, read_problem(case.problem, raw_domain), read_plan(out.plan_file))
    assert check.valid, check.message
    assert check.cost == out.raw_cost

    if case.domain.parent.name in EDGE_CASES:
        _check_edge_case(case.domain.parent.name, (out.compiled / "domain.pddl").read_text())


def _check_edge_case(name: str, compiled_domain: str) -> None:
    requirements = re.search(r"\(:requirements ([^)]*)\)", compiled_domain).group(1).split()
    if name == "blocks-strips-typed":  # written in lower case, whatever the file's case
        assert compiled_domain == compiled_domain.lower()
    elif name == "gripper":
        assert requirements == [":strips"]
    elif name == "elevators-opt08-strips":
        assert ":action-costs" in requirements and "(increase (total-cost) (travel-slow" in compiled_domain
    elif name == "termes-opt18-strips":
        preconditions = compiled_domain.split(":precondition", 1)[1]
        assert ":negative-preconditions" in requirements and "(not (" in preconditions
