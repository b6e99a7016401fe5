"""Our warehouse domain end to end: visible actions cannot reach the dock, hidden ones can,
and ``--hidden minimize`` needs strictly fewer of them than ``--hidden allow``."""

from __future__ import annotations

import json

import pytest

from antifragile_pddl.authoring.compiler import ActionSet, compile_task
from antifragile_pddl.authoring.declarations import Partition, read_authored
from antifragile_pddl.pddl.reader import read_problem
from antifragile_pddl.planning.plans import parse_plan
from antifragile_pddl.planning.validate import validate
from conftest import ROOT, afplan

DOMAIN = str(ROOT / "domains/warehouse/domain.pddl")
PROBLEM = str(ROOT / "problems/warehouse/p01.pddl")


@pytest.fixture(scope="module")
def authored():
    return read_authored(DOMAIN)


def _plan(hidden: str, *extra: str) -> tuple[dict, str, int]:
    done = afplan("plan", DOMAIN, PROBLEM, "--hidden", hidden, "--json", *extra)
    assert "Traceback" not in done.stderr
    return (json.loads(done.stdout) if done.stdout else {}), done.stderr, done.returncode


def test_forbid_finds_no_plan_with_visible_actions(tmp_path):
    result, err, code = _plan("forbid", "--plan-file", str(tmp_path / "plan"))
    assert code == 1, err
    assert "no plan with visible actions" in err and "proven" in err
    assert result["status"] == "unsolvable" and result["plan"] is None
    assert not (tmp_path / "plan").exists()


def _hidden_steps(authored, steps: list[str]) -> int:
    hidden = set(authored.actions_in(Partition.HIDDEN))
    return sum(parse_plan(s).steps[0].action in hidden for s in steps)


def _check_valid(authored, steps: list[str]) -> None:
    """Valid for the compiled visible+hidden task, by afplan's simulator, outside the CLI."""
    task = compile_task(authored, read_problem(PROBLEM, authored.domain), ActionSet.COSTS)
    v = validate(task.domain, task.problem, parse_plan("\n".join(steps)))
    assert v.valid, v.message


@pytest.fixture(scope="module")
def allowed(tmp_path_factory):
    plan_file = tmp_path_factory.mktemp("allow") / "plan"
    return (*_plan("allow", "--plan-file", str(plan_file)), plan_file)


def test_allow_reaches_the_dock_with_hidden_actions(authored, allowed):
    result, err, code, plan_file = allowed
    assert code == 0, err
    assert result["status"] == "solved" and result["valid"]
    assert result["hidden_steps"] == _hidden_steps(authored, result["plan"]) > 0
    _check_valid(authored, result["plan"])
    text = plan_file.read_text()
    assert text.endswith(f"; cost = {result['cost']} (unit cost)\n")
    assert [ln for ln in text.splitlines() if not ln.startswith(";")] == result["plan"]


def test_minimize_uses_strictly_fewer_hidden_steps_than_allow(authored, allowed):
    minimal, err, code = _plan("minimize")
    assert code == 0, err
    assert "optimal" in minimal["engine"]  # the configuration that honours costs
    _check_valid(authored, minimal["plan"])
    assert minimal["hidden_steps"] == _hidden_steps(authored, minimal["plan"])
    assert minimal["hidden_steps"] < allowed[0]["hidden_steps"]
    assert minimal["hidden_steps"] == 1  # one push through the door; the aisle needs three crawls
    assert "(extend-arm)" in minimal["plan"]  # the empowering action comes first


def test_minimize_ignoring_costs_is_not_minimal(authored):
    """lama-first ignores action costs: asked to minimise with it, it crawls (3 hidden steps)."""
    result, err, code = _plan("minimize", "--config", "lama-first")
    assert code == 0, err
    assert result["hidden_steps"] == 3
