"""``afplan run --environment``: the agent in a world it did not build, over the JSON Lines protocol."""

from __future__ import annotations

import re
import sys
import time
import uuid

import pytest

from conftest import ROOT, afplan, read_trace, without_timings
from leftovers import MARK, children, marked

ROBOT = ("domains/robot/domain.pddl", "problems/robot/scenario.toml")
WAREHOUSE = ("domains/warehouse/domain.pddl", "problems/warehouse/p01.pddl")  # one mission, no waypoint
EXAMPLE = ROOT / "examples/external_warehouse"
MISBEHAVING = ROOT / "tests/environments/misbehaving.py"


def test_the_served_simulator_plays_the_same_game_over_the_protocol_as_in_process(tmp_path):
    domain, scenario = ROBOT
    served = f"{sys.executable} -m antifragile_pddl.environment.serve {domain} --scenario {scenario}"
    traces = {}
    for name, extra in (("in-process", ()), ("protocol", ("--environment", served))):
        trace = tmp_path / f"{name}.jsonl"
        r = afplan("run", domain, "--scenario", scenario, "--seed", "5", "--trace", str(trace), *extra)
        assert r.returncode == 0, r.stderr
        traces[name] = [without_timings(e) for e in read_trace(trace)]
    assert sum(e["type"] == "hazard" for e in traces["in-process"]) >= 2  # a game with something to agree on
    assert traces["protocol"] == traces["in-process"]


def test_the_agent_plays_the_independent_warehouse_to_success(tmp_path):
    source = (EXAMPLE / "warehouse.py").read_text()
    assert "antifragile" not in source and "afplan" not in source.split('"""', 2)[2]  # written without afplan
    trace = tmp_path / "trace.jsonl"
    r = afplan("run", str(EXAMPLE / "domain.pddl"), "--scenario", str(EXAMPLE / "scenario.toml"), "--trace", str(trace),
               "--environment", f"{sys.executable} {EXAMPLE / 'warehouse.py'}")
    assert r.returncode == 0, r.stderr
    assert "1/1 missions achieved" in r.stdout
    events = read_trace(trace)
    assert {e["hazard"] for e in events if e["type"] == "hazard"} == {"spill", "bump", "drop"}
    assert events[0]["seed"] == 7 and events[-1]["type"] == "end"  # the seed is the environment's


@pytest.mark.parametrize("how, code, said", [
    ("truncated", 2, r"environment stdout:2:1: reply to mission is not JSON"),
    ("unknown-verb", 2, r"environment stdout:2:1: unknown verb 'teleport' where the reply to mission was due"),
    ("wrong-types", 2, r"environment stdout:2:1: reply to mission: atoms must be a list of strings"),
    ("unknown-atom", 2, r"environment stdout:2:1: reply to mission: the domain has no atom \(flying bay\)"),
    ("digest", 2, r"environment stdout:1:1: hello: the environment plays problem 'sha256:0'"),
    ("silent", 3, r"environment stdout:2:1: no reply to mission within 1 s"),
    ("exits", 3, r"environment stdout:1:1: the environment \(\S+\) exited with code 1 before replying to "
                 r"mission; its stderr ends: the world ended"),
])
def test_a_bad_environment_stops_the_agent_cleanly(tmp_path, monkeypatch, how, code, said):
    mark = uuid.uuid4().hex
    monkeypatch.setenv(MARK, mark)  # inherited by the environment and what it starts
    domain, problem = WAREHOUSE
    trace = tmp_path / "trace.jsonl"
    r = afplan("run", domain, "--problem", problem, "--trace", str(trace), "--environment-timeout", "1",
               "--environment", f"{sys.executable} {MISBEHAVING} {how} {ROOT / problem}")
    assert r.returncode == code, r.stderr
    assert re.search(said, r.stderr), r.stderr
    assert "Traceback" not in r.stderr
    end = time.monotonic() + 2
    while marked(mark) and time.monotonic() < end:
        time.sleep(0.05)
    assert marked(mark) == [] and children() == [], "the environment or its child left running"
    if how != "digest":  # the handshake fails before the game (and its trace) begins
        events = read_trace(trace)
        assert events[0]["type"] == "run" and events[-1]["type"] == "stopped"
        assert "environment stdout:" in events[-1]["reason"]


def test_the_learner_cannot_be_given_an_environment():
    r = afplan("run", WAREHOUSE[0], "--problem", WAREHOUSE[1], "--design", "q-learning", "--environment", "true")
    assert r.returncode == 2 and "--environment: the q-learning designs" in r.stderr
