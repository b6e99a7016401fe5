"""Faults during a run are reported as such, in the trace too."""

from __future__ import annotations


from conftest import ROOT, afplan, read_trace

DOMAIN = str(ROOT / "domains/robot/domain.pddl")


def test_a_planner_timeout_before_the_first_mission_still_writes_the_trace(tmp_path):
    trace = tmp_path / "t.jsonl"
    r = afplan("run", DOMAIN, "--timeout", "0.05", "--trace", str(trace))
    assert r.returncode == 3 and "planner timeout" in r.stderr and "Traceback" not in r.stderr
    events = read_trace(trace)
    assert [e["type"] for e in events] == ["run", "stopped"]
    assert "timeout" in events[-1]["reason"]


def test_a_waypoint_no_action_reaches_is_bad_input_and_leaves_no_trace(tmp_path):
    text = (ROOT / "problems/robot/scenario.toml").read_text()
    text = text.replace('"(at c4_0)", "(facing north)"', '"(at c2_2)", "(facing north)"')  # a shelf cell
    text = text.replace('problem = "warehouse.pddl"', f'problem = "{ROOT}/problems/robot/warehouse.pddl"')
    text = text.replace('domain = "../../domains/robot/domain.pddl"', f'domain = "{DOMAIN}"')
    (tmp_path / "s.toml").write_text(text)
    trace = tmp_path / "out" / "t.jsonl"
    r = afplan("run", DOMAIN, "--scenario", str(tmp_path / "s.toml"), "--trace", str(trace))
    assert r.returncode == 2, r.stderr
    assert "cannot be reached" in r.stderr and "s.toml:" in r.stderr
    assert not trace.exists() and not trace.parent.exists()
