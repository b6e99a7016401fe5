"""A planner that fails during a replan leaves the agent in a defined state.

The fast path is forced onto Fast Downward's search binary (a process per replan), and
once the first hazard has struck every search gets a fault: a tiny time limit, a tiny
memory limit, or a SIGKILL from outside.  The trace records the fault, a fresh call
stands in for it, and the missions are still achieved; when the fresh call fails too,
the agent resets to a waypoint and tries again.  After each, no planner process and no
temporary file is left (``leftovers``), and a Ctrl-C mid-episode leaves nothing either.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time
from dataclasses import replace
from pathlib import Path

import pytest

from antifragile_pddl.agent import planner as planner_module
from antifragile_pddl.agent import designs
from antifragile_pddl.agent.game import load, options_for, run_game
from antifragile_pddl.planning import grounded
from antifragile_pddl.planning.solve import PlanRequest
from conftest import ROOT
from leftovers import MARK, assert_nothing_left, children, cmdline, interruptible, short_root, zombie

DOMAIN = str(ROOT / "domains/robot/domain.pddl")


class Faults:
    """A fault for every search from the first hazard until the agent has a plan again
    (``once``: until a fault has landed and the agent has planned since; the query the fault
    hits is answered by a fresh call, which its ``planner_fault`` event names), or for every
    search while ``on``."""

    def __init__(self, kind: str, mark: str, once: bool = True):
        self.kind, self.mark, self.once = kind, mark, once
        self.on, self.injected, self.landed, self.killed, self.hazards = False, 0, 0, 0, 0

    def listener(self, event: dict) -> None:
        if event["type"] == "hazard":
            self.hazards += 1
            self.on = self.on or self.hazards == 1
        if event["type"] == "plan" and self.once and self.landed:
            self.on = False  # (a fault is tried until one has landed: a quick search can beat it)

    def search_binary(self, real):
        def faulty(task, config, timeout=None, memory_mb=None):
            if not self.on:
                return real(task, config, timeout, memory_mb)
            self.injected += 1
            result = self._faulty(real, task, config, timeout, memory_mb)
            self.landed += result.status.is_failure
            return result
        return faulty

    def _faulty(self, real, task, config, timeout, memory_mb):
        if self.kind == "timeout":
            return real(task, config, 0.001, memory_mb)
        if self.kind == "memory":
            return real(task, config, timeout, 1)
        done = threading.Event()
        killer = threading.Thread(target=self._kill, args=(done,))
        killer.start()
        try:
            return real(task, config, timeout, memory_mb)
        finally:
            done.set()
            killer.join()

    def _kill(self, done: threading.Event) -> None:
        """SIGKILL the search process (this process's running downward child) as soon as it is seen."""
        while not done.is_set():
            ours = [p for p in children() if b"downward" in cmdline(p) and not zombie(p)]
            if ours:
                os.kill(ours[0], signal.SIGKILL)
                self.killed += 1
                return


def _game(monkeypatch, faults: Faults, request: PlanRequest = PlanRequest(config="optimal")):
    monkeypatch.setattr(grounded, "IN_PROCESS_MAX_OPERATORS", 0)  # every search in a process
    monkeypatch.setattr(grounded, "search_binary", faults.search_binary(grounded.search_binary))
    scenario = load(DOMAIN, None)
    return run_game(scenario, options_for(scenario, designs.ANTIFRAGILE), request, seed=1, listener=faults.listener)


@pytest.mark.parametrize("kind", ["timeout", "memory", "killed"])
def test_a_failed_replan_is_traced_and_a_fresh_call_stands_in(monkeypatch, isolated, kind):
    mark, root = isolated
    faults = Faults(kind, mark)
    result = _game(monkeypatch, faults)
    assert faults.injected > 0
    if kind == "killed":
        assert faults.killed > 0
    events = result.trace.events
    fault = {"timeout": "timeout", "memory": "out of memory", "killed": "error"}[kind]
    traced = [e for e in events if e["type"] == "planner_fault"]
    assert traced and all("search, " in e["fault"] and "fell back to a fresh call" in e["fault"] for e in traced)
    assert any(f": {fault}" in e["fault"] for e in traced), traced[0]
    # the fresh call answered the query the fault hit (the plan executed next may be another
    # query's: a decision asks several, and a kill can miss a quick search on a busy machine)
    # (a verdict, not a fault: the query hit may be one no plan answers, a constrained one)
    assert all(re.search(r"fresh call, route (up|driver): (solved|unsolvable|unsupported)$", e["fault"])
               for e in traced), traced
    assert result.stopped is None and result.summary.all_achieved
    assert_nothing_left(mark, root)


def test_when_the_fresh_call_fails_too_the_agent_resets_to_a_waypoint(monkeypatch, isolated):
    mark, root = isolated
    faults = Faults("timeout", mark, once=False)
    real = planner_module.run_planner

    def fresh(task, request):
        return real(task, replace(request, timeout=0.001) if faults.on else request)

    def listener(event):
        faults.listener(event)
        if event["type"] == "planner_failure":
            faults.on = False  # the retry after the reset plans normally

    monkeypatch.setattr(planner_module, "run_planner", fresh)
    monkeypatch.setattr(grounded, "IN_PROCESS_MAX_OPERATORS", 0)
    monkeypatch.setattr(grounded, "search_binary", faults.search_binary(grounded.search_binary))
    scenario = load(DOMAIN, None)
    result = run_game(scenario, options_for(scenario, designs.ANTIFRAGILE), PlanRequest(config="optimal"),
                      seed=1, listener=listener)
    events = result.trace.events
    kinds = [e["type"] for e in events]
    failure = kinds.index("planner_failure")
    assert "timeout" in events[failure]["reason"] and events[failure]["then"] == "reset to a waypoint"
    assert kinds[failure + 1] == "reset"
    retried = events[failure + 2]
    assert retried["type"] == "mission" and retried["attempt"] == 2
    assert result.stopped is None and result.summary.all_achieved
    # what the failed attempt learned survives the failure: the slip is in the history, the
    # spill it revealed in the belief, and the retry plans around it from its first plan
    k = result.summary.knowledge
    first = k.history[0]
    assert first.mission == 1 and first.hazard == "oil-slip"
    assert first.source_facts <= k.belief and "oil-slip" in k.avoid
    struck = [e for e in events[:failure] if e["type"] == "hazard"]
    assert struck and struck[0]["hazard"] == "oil-slip"
    retry_plan = next(e for e in events[failure:] if e["type"] == "plan" and e["purpose"] == "mission")
    spill = {a[5:-1] for a in struck[0]["camera"] if a.startswith("(oil ")}
    assert not any(a.startswith("(move ") and a.split()[1] in spill for a in retry_plan["actions"])
    # and its steps and cost count in the mission's outcome
    steps_before = sum(1 for e in events[:failure] if e["type"] == "step" and e["mission"] == 1)
    assert steps_before > 0 and result.summary.missions[0].steps >= steps_before + len(retry_plan["actions"]) - 1
    assert_nothing_left(mark, root)


EPISODE = """
import sys
from antifragile_pddl.agent import designs
from antifragile_pddl.agent.game import load, options_for, run_game
from antifragile_pddl.planning import grounded
from antifragile_pddl.planning.solve import PlanRequest

grounded.IN_PROCESS_MAX_OPERATORS = 0
scenario = load(sys.argv[1], None)
def listener(event):
    if event["type"] == "hazard":
        print("hazard", flush=True)
while True:
    run_game(scenario, options_for(scenario, designs.ANTIFRAGILE), PlanRequest(config="optimal"), seed=1,
             listener=listener)
"""


def test_ctrl_c_mid_episode_leaves_nothing_behind(tmp_path):
    mark, root = "ctrl-c-" + str(os.getpid()), short_root(tmp_path)
    env = {**os.environ, MARK: mark, "TMPDIR": str(root)}
    proc = subprocess.Popen([sys.executable, "-c", EPISODE, DOMAIN], env=env, cwd=ROOT, preexec_fn=interruptible,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "hazard"
        time.sleep(0.05)  # replanning after the hazard, a search process running or about to
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=10)
    finally:
        proc.kill()
        proc.wait()
    assert "KeyboardInterrupt" in err
    assert_nothing_left(mark, root, ours=False)
    assert not list(Path(root).iterdir())
