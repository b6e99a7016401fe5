"""``afplan run`` as a user runs it: exit codes, the trace, figures, bad scenarios."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest


from conftest import ROOT, afplan, read_trace, without_timings

DOMAIN = "domains/robot/domain.pddl"
BAD = sorted((ROOT / "tests/scenarios/bad").glob("*.toml"))
FAST = ()  # the default route: the task grounded once


def test_the_case_study_replans_by_default_on_the_task_grounded_once(tmp_path):
    trace = tmp_path / "trace.jsonl"
    r = afplan("run", DOMAIN, "--trace", str(trace))
    assert r.returncode == 0, r.stderr
    assert "4/4 missions achieved" in r.stdout
    assert "HAZARD at step" in r.stdout and "oil-slip" in r.stdout
    events = read_trace(trace)
    assert events[0]["type"] == "run" and events[-1]["type"] == "end"
    plans = [e for e in events if e["type"] == "plan"]
    assert plans and all(e["route"] in ("grounded", "cache", "earlier-plan") for e in plans)
    assert all(e["engine"].startswith("grounded") for e in plans if e["route"] == "grounded")
    assert all(isinstance(e["planner_s"], float) for e in plans)


def test_route_up_forces_fresh_unified_planning_calls_that_plan_as_well(tmp_path):
    """The fast path is as good as a fresh call: the same plans' costs, mission by mission."""
    runs = {}
    for route in ("auto", "up"):
        trace = tmp_path / f"{route}.jsonl"
        r = afplan("run", DOMAIN, "--route", route, "--trace", str(trace))
        assert r.returncode == 0, r.stderr
        runs[route] = [e for e in read_trace(trace) if e["type"] == "plan"]
    fresh = [e for e in runs["up"] if e["purpose"] != "continue"]
    assert fresh and all(e["route"] == "up" and "unified-planning" in e["engine"] for e in fresh)
    assert [(e["purpose"], e["cost"]) for e in runs["auto"]] == [(e["purpose"], e["cost"]) for e in runs["up"]]


def test_same_seed_same_trace_apart_from_timings(tmp_path):
    traces = []
    for i in range(2):
        path = tmp_path / f"t{i}.jsonl"
        r = afplan("run", DOMAIN, *FAST, "--seed", "7", "--trace", str(path))
        assert r.returncode == 0, r.stderr
        traces.append([without_timings(e) for e in read_trace(path)])
    assert traces[0] == traces[1]
    assert any(e["type"] == "hazard" for e in traces[0])


def test_a_fragile_visible_only_agent_fails_where_the_antifragile_one_succeeds(tmp_path):
    path = tmp_path / "fragile.jsonl"
    r = afplan("run", DOMAIN, *FAST, "--design", "visible-only", "--trace", str(path))
    assert r.returncode == 1
    events = read_trace(path)
    failed = [e for e in events if e["type"] == "mission_failed"]
    assert failed and failed[0]["mission"] == 1 and "visible actions" in failed[0]["reason"]
    assert events[-1]["type"] == "end" and events[-1]["achieved"] < events[-1]["missions"]
    assert not any(e["type"] == "step" and "small" in e["action"] for e in events)


def test_json_summary(tmp_path):
    r = afplan("run", DOMAIN, *FAST, "--json")
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)
    assert summary["exit"] == 0 and summary["hazards"] == 3
    assert [m["achieved"] for m in summary["missions"]] == [True] * 4
    assert set(summary["visible"]) == {"move", "turn", "small-move", "small-turn"}


def test_figures_are_drawn(tmp_path):
    r = afplan("run", DOMAIN, *FAST, "--figures", str(tmp_path / "figs"))
    assert r.returncode == 0, r.stderr
    files = sorted(p.name for p in (tmp_path / "figs").iterdir())
    assert files == ["fig3a-planned-path.png", "fig3b-hazard-mode.png", "fig4-second-sequence.png", "timeline.png"]
    for name in files:
        data = (tmp_path / "figs" / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


def test_a_planner_failure_mid_run_ends_the_trace_with_a_reason(tmp_path):
    path = tmp_path / "t.jsonl"
    # LM-cut cannot handle the small actions' conditional effects: Fast Downward says
    # unsupported, which no retry mends (the in-process search of the default route does
    # not run Fast Downward's configurations, hence the driver route here)
    r = afplan("run", DOMAIN, "--route", "driver", "--config", "astar(lmcut())", "--trace", str(path))
    assert r.returncode == 3
    assert "planner unsupported" in r.stderr
    last = read_trace(path)[-1]
    assert last["type"] == "stopped" and "unsupported" in last["reason"]


@pytest.mark.parametrize("scenario", BAD, ids=lambda p: p.stem)
def test_bad_scenarios_are_reported_with_their_location(scenario, tmp_path):
    expect = re.match(r"# expect: (\d+):(\d+): (.*)", scenario.read_text().splitlines()[0])
    assert expect, f"{scenario.name} needs an '# expect: LINE:COL: MESSAGE' first line"
    line, col, message = expect.groups()
    trace = tmp_path / "trace.jsonl"
    r = afplan("run", DOMAIN, "--scenario", str(scenario), *FAST, "--trace", str(trace))
    assert r.returncode == 2, r.stdout + r.stderr
    assert r.stderr.startswith(f"{scenario}:{line}:{col}: {message}"), r.stderr
    assert "Traceback" not in r.stderr
    assert not trace.exists()  # nothing half-written
