"""``afplan classify``'s exit code is the system's verdicts' only: the same with ``--plan``, with
the fresh plan and with ``--no-plan`` (docs/analysis.md, section 5)."""

from __future__ import annotations

import json

from conftest import ROOT, afplan

GAIN = [str(ROOT / "tests/domains/opportunistic_gain/domain.pddl"),
        str(ROOT / "tests/domains/opportunistic_gain/problem.pddl")]
WAREHOUSE = [str(ROOT / "domains/warehouse/domain.pddl"), str(ROOT / "problems/warehouse/p01.pddl")]


def _plan_file(task: list[str], path, *hidden: str) -> str:
    done = afplan("plan", *task, *hidden, "--plan-file", str(path))
    assert done.returncode == 0, done.stderr
    return str(path)


def _codes(task: list[str], plan: str, *options: str) -> dict[str, tuple[int, dict]]:
    out = {}
    for name, extra in (("fresh", ()), ("no plan", ("--no-plan",)), ("--plan", ("--plan", plan))):
        done = afplan("classify", *task, *options, *extra, "--json")
        out[name] = done.returncode, (json.loads(done.stdout) if done.stdout.strip() else {}), done.stderr
    return out


def test_undecided_by_the_state_limit_is_3_with_or_without_a_plan(tmp_path):
    plan = _plan_file(GAIN, tmp_path / "gain.plan")
    codes = _codes(GAIN, plan, "--state-limit", "2")
    assert {name: code for name, (code, _, _) in codes.items()} == {"fresh": 3, "no plan": 3, "--plan": 3}
    _, given, err = codes["--plan"]
    assert given["antifragile"] is None and "undecided within the state limit" in err
    assert given["plan"]["fragile"] is False  # the plan's own verdict is decided: it changes nothing


def test_a_fresh_plan_out_of_time_is_no_exit_3_when_the_system_is_decided(tmp_path):
    """The warehouse's verdicts come from its complete state graph, without the planner; only the
    fresh plan needs Fast Downward, which cannot answer in 0.05 s (a fresh process).  It used to
    exit 3 without --plan and 0 with it."""
    plan = _plan_file(WAREHOUSE, tmp_path / "warehouse.plan", "--hidden", "allow")
    codes = _codes(WAREHOUSE, plan, "--timeout", "0.05")
    assert {name: code for name, (code, _, _) in codes.items()} == {"fresh": 0, "no plan": 0, "--plan": 0}
    _, fresh, _ = codes["fresh"]
    assert fresh["antifragile"] is True and fresh["plan"]["note"].startswith("no fresh plan: planner timeout")
    assert "fragile" not in fresh["plan"]  # no plan, no verdict on it
    assert codes["--plan"][1]["antifragile"] is True
