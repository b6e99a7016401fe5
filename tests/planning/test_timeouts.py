"""Faults leave nothing behind, on both routes: a timeout bounds the whole call (building
unified-planning's model included), a tiny memory limit is an out-of-memory result, a
planner killed from outside is an error, and a Ctrl-C stops the call within a second;
after each, no planner process is left and no temporary file.

Every process a test starts carries a marker in its environment (inherited by Fast
Downward's translator and search), so a survivor is found in /proc even once it has
been orphaned.  Temporary files go to a fresh directory (``tempfile.tempdir`` in this
process, ``TMPDIR`` in a child), which must end empty.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
import uuid
from pathlib import Path

import pytest

from antifragile_pddl.authoring.compiler import compile_task
from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.pddl import model as m
from antifragile_pddl.planning.results import PlanStatus
from antifragile_pddl.planning.solve import PlanRequest, Route, plan
from antifragile_pddl.render.robot_grid import SURFACES, GridMap, cell, problem
from conftest import ROOT

MARK = "AFPLAN_TEST_MARK"
BOUND_S = 10.0  # not a performance test: only "bounded"
ROUTES = [Route.UP, Route.DRIVER]


def grid_task(n: int):
    """The robot on an empty n x n grid, from one corner to the other (visible actions)."""
    authored = read_authored(ROOT / "domains/robot/domain.pddl")
    grid = GridMap(n, n, frozenset(), {s: frozenset() for s in SURFACES})
    prob = problem(f"grid-{n}", grid, (0, 0), "east", m.Atom("at", (cell(n - 1, n - 1),)))
    return compile_task(authored, prob)


# 60 x 60: Fast Downward's driver takes seconds, unified-planning's model build minutes.
BIG = 60


@pytest.fixture(scope="module")
def big():
    return grid_task(BIG)


@pytest.fixture
def isolated(tmp_path, monkeypatch):
    """A fresh marker and temporary root for this test's planner processes."""
    mark = uuid.uuid4().hex
    root = tmp_path / "tmp"
    root.mkdir()
    monkeypatch.setenv(MARK, mark)
    monkeypatch.setattr(tempfile, "tempdir", str(root))
    return mark, root


def marked(mark: str) -> list[int]:
    """Live processes whose environment carries ``mark`` (zombies have none)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            environ = (entry / "environ").read_bytes()
        except OSError:
            continue  # gone, or not ours
        if f"{MARK}={mark}".encode() in environ.split(b"\0"):
            found.append(int(entry.name))
    return found


def children() -> list[int]:
    """This process's children, zombies included."""
    found = []
    for entry in Path("/proc").iterdir():
        try:
            stat = (entry / "stat").read_text() if entry.name.isdigit() else ""
        except OSError:
            continue
        if stat and int(stat.rsplit(")", 1)[1].split()[1]) == os.getpid():
            found.append(int(entry.name))
    return found


def assert_nothing_left(mark: str, root: Path, grace: float = 1.0) -> None:
    # A process sent SIGKILL can take a moment to vanish from /proc.
    end = time.monotonic() + grace
    while (marked(mark) or children()) and time.monotonic() < end:
        time.sleep(0.05)
    assert marked(mark) == [], "planner processes left running"
    assert children() == [], "unreaped children left"
    assert list(root.iterdir()) == [], "temporary files left"


@pytest.mark.parametrize("route", ROUTES, ids=lambda r: r.value)
def test_a_timeout_bounds_the_whole_call(big, isolated, route):
    mark, root = isolated
    start = time.monotonic()
    r = plan(big, PlanRequest(route=route, timeout=0.5))
    seconds = time.monotonic() - start
    assert r.status is PlanStatus.TIMEOUT and r.plan is None, (r.status, r.reason)
    assert r.status.is_failure  # a timeout is never "no plan"
    assert seconds < BOUND_S
    assert_nothing_left(mark, root)


@pytest.mark.parametrize("route", ROUTES, ids=lambda r: r.value)
def test_a_tiny_memory_limit_is_out_of_memory(isolated, route):
    mark, root = isolated
    r = plan(grid_task(5), PlanRequest(route=route, timeout=60, memory_mb=1))
    assert r.status is PlanStatus.MEMOUT, (r.status, r.reason)
    assert_nothing_left(mark, root)


def test_the_memory_limit_lets_a_small_task_plan(isolated):
    # The control: the limit of the test above is what failed it, not the limit itself.
    mark, root = isolated
    r = plan(grid_task(5), PlanRequest(route=Route.DRIVER, timeout=60, memory_mb=2000))
    assert r.status is PlanStatus.SOLVED, (r.status, r.reason)
    assert_nothing_left(mark, root)


def _kill_the_planner(mark: str, killed: list[float], after: float) -> None:
    """SIGKILL this process's child (the planner's group leader) once it has run ``after`` s."""
    end = time.monotonic() + 30
    while time.monotonic() < end:
        ours = [p for p in children() if p in marked(mark)]
        if ours:
            time.sleep(after)
            os.kill(ours[0], signal.SIGKILL)
            killed.append(time.monotonic())
            return
        time.sleep(0.02)


@pytest.mark.parametrize("route", ROUTES, ids=lambda r: r.value)
def test_a_planner_killed_from_outside_is_an_error(big, isolated, route):
    """The child dies; its own children (Fast Downward's translator, on the driver route)
    are orphaned, and must neither survive the call nor hold it up."""
    mark, root = isolated
    killed: list[float] = []
    killer = threading.Thread(target=_kill_the_planner, args=(mark, killed, 1.0))
    killer.start()
    r = plan(big, PlanRequest(route=route, timeout=60))
    returned = time.monotonic()
    killer.join()
    assert killed, "the planner process was never seen"
    assert returned - killed[0] < 1.0  # not waiting for what the dead planner started
    assert r.status is PlanStatus.ERROR and r.plan is None, (r.status, r.reason)
    assert "signal 9" in r.reason
    assert_nothing_left(mark, root)


CTRL_C = """
import sys
from test_timeouts import grid_task
from antifragile_pddl.planning.solve import PlanRequest, Route, plan

task = grid_task(int(sys.argv[2]))
print("planning", flush=True)
plan(task, PlanRequest(route=Route(sys.argv[1])))
print("finished", flush=True)
"""


# When the interrupt comes: well into unified-planning's model build (where, in the
# planning process itself, unwinding takes over a second and grows with the model), and
# in Fast Downward's translator on the driver route.
INTERRUPT_AFTER = {Route.UP: 6.0, Route.DRIVER: 1.5}


@pytest.mark.parametrize("route", ROUTES, ids=lambda r: r.value)
def test_ctrl_c_stops_the_call_within_a_second(tmp_path, route):
    mark, root = uuid.uuid4().hex, tmp_path / "tmp"
    root.mkdir()
    env = {**os.environ, MARK: mark, "TMPDIR": str(root),
           "PYTHONPATH": os.pathsep.join([str(Path(__file__).parent), str(ROOT / "tests"),
                                          os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen([sys.executable, "-c", CTRL_C, route.value, str(BIG)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "planning"
        time.sleep(INTERRUPT_AFTER[route])
        assert proc.poll() is None, "the call ended before the interrupt"
        proc.send_signal(signal.SIGINT)
        start = time.monotonic()
        out, err = proc.communicate(timeout=BOUND_S)
        seconds = time.monotonic() - start
    finally:
        proc.kill()
        proc.wait()
    assert "KeyboardInterrupt" in err and "finished" not in out
    assert seconds < 1.0
    assert_nothing_left(mark, root)
