"""Faults leave nothing behind, on both routes: a timeout bounds the whole call (building
unified-planning's model included), a tiny memory limit is an out-of-memory result, a
planner killed from outside is an error, and a Ctrl-C stops the call promptly (well under a second on an idle machine);
after each, no planner process is left and no temporary file.

Every process a test starts carries a marker in its environment (inherited by Fast
Downward's translator and search), so a survivor is found in /proc even once it has
been orphaned.  Temporary files go to a fresh directory (``tempfile.tempdir`` in this
process, ``TMPDIR`` in a child), which must end empty.

unified-planning's children are forked by multiprocessing's forkserver (with its
resource tracker, a child of this process that lives as long as it does): they are
the server's children, not ours, and carry the server's environment in /proc, not
the marker; they are found as the server's children instead.  The server and its
socket's directory (``pymp-*``) are multiprocessing's, left until this process exits;
the tests in a fresh interpreter check that they go then, SIGKILL included.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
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
from antifragile_pddl.authoring.robot_grid import SURFACES, GridMap, cell, problem
from conftest import ROOT
from leftovers import (MARK, assert_nothing_left, children, cmdline, forked, interruptible,
                       marked, parent_of, pids, servers, short_root)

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
        ours = [p for p in children() if p in marked(mark)] + forked()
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
PROMPT_S = 3.0  # well under a second on an idle machine; the suite runs on every core, beside other tests


@pytest.mark.parametrize("route", ROUTES, ids=lambda r: r.value)
def test_ctrl_c_stops_the_call_promptly(tmp_path, route):
    mark, root = uuid.uuid4().hex, short_root(tmp_path)
    env = {**os.environ, MARK: mark, "TMPDIR": str(root),
           "PYTHONPATH": os.pathsep.join([str(Path(__file__).parent), str(ROOT / "tests"),
                                          os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen([sys.executable, "-c", CTRL_C, route.value, str(BIG)], env=env,
                            preexec_fn=interruptible, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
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
    assert seconds < PROMPT_S
    assert_nothing_left(mark, root, ours=False)


def _fresh_interpreter(tmp_path: Path) -> tuple[str, Path, dict[str, str]]:
    """A marker, a temporary root and an environment for a Python process of a test's own."""
    mark, root = uuid.uuid4().hex, short_root(tmp_path)
    env = {**os.environ, MARK: mark, "TMPDIR": str(root),
           "PYTHONPATH": os.pathsep.join([str(Path(__file__).parent), str(ROOT / "tests"),
                                          os.environ.get("PYTHONPATH", "")])}
    return mark, root, env


def _forks_of_the_server(stop: threading.Event, seen: list[tuple[int, int, bytes, bytes]]) -> None:
    """Record (child, server, child's cmdline, server's cmdline) for the forkserver's children."""
    while not stop.is_set():
        for server in servers():
            if b"multiprocessing.forkserver" in cmdline(server):
                seen += [(p, server, cmdline(p), cmdline(server))
                         for p in pids() if parent_of(p) == server]
        time.sleep(0.01)


def _maps(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return ""


def test_up_calls_are_forks_of_one_warm_server(big, isolated):
    """Each unified-planning call has a process of its own, forked (not exec'd: the same
    command line) by the one forkserver of this process, which has unified-planning's
    native libraries (scipy's) loaded: the call does not import it again."""
    mark, root = isolated
    # The first call of a process also waits for the server's imports, out of its timeout.
    assert plan(grid_task(3), PlanRequest(route=Route.UP)).status is PlanStatus.SOLVED
    calls = []
    for _ in range(2):
        seen: list[tuple[int, int, bytes, bytes]] = []
        stop = threading.Event()
        watcher = threading.Thread(target=_forks_of_the_server, args=(stop, seen))
        watcher.start()
        try:
            r = plan(big, PlanRequest(route=Route.UP, timeout=1.0))
        finally:
            stop.set()
            watcher.join()
        assert r.status is PlanStatus.TIMEOUT, (r.status, r.reason)
        assert seen, "no child of the forkserver seen during the call"
        calls.append(seen)
    servers_seen = {server for seen in calls for _, server, _, _ in seen}
    assert len(servers_seen) == 1, servers_seen
    (server,) = servers_seen
    assert server in servers(), "the server ended with the calls"
    assert "scipy" in _maps(server)
    assert all(child_cmd in (server_cmd, b"") for seen in calls  # b"": a zombie
               for _, _, child_cmd, server_cmd in seen), {c for s in calls for _, _, c, _ in s}
    firsts = {seen[-1][0] for seen in calls}
    assert len(firsts) == 2, "both calls in one process"
    assert_nothing_left(mark, root)


SIGKILLED = """
import sys
from test_timeouts import grid_task
from antifragile_pddl.planning.solve import PlanRequest, Route, plan

task = grid_task(int(sys.argv[1]))
print("planning", flush=True)
plan(task, PlanRequest(route=Route.UP))
"""


def test_a_sigkilled_caller_leaves_no_server_and_no_planner(tmp_path):
    """multiprocessing's forkserver exits with the process it serves, and the call's child,
    its death signal set, with the server.  (The directories of a process killed so are
    left: nothing runs to remove them.)"""
    mark, root, env = _fresh_interpreter(tmp_path)
    proc = subprocess.Popen([sys.executable, "-c", SIGKILLED, str(BIG)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "planning"
        end = time.monotonic() + 30
        while not forked(proc.pid) and time.monotonic() < end:
            time.sleep(0.05)
        assert forked(proc.pid), "the call's child was never seen"
        time.sleep(0.5)  # into the model build
        assert marked(mark), "the caller's processes are not marked"
    finally:
        proc.kill()
        proc.wait()
    end = time.monotonic() + 5
    while marked(mark) and time.monotonic() < end:
        time.sleep(0.05)
    assert marked(mark) == [], "a server or a planner outlived its SIGKILL'd caller"


IN_A_POOL = """
import multiprocessing
from test_timeouts import grid_task
from antifragile_pddl.planning.solve import PlanRequest, Route, plan

def call(n):
    return plan(grid_task(n), PlanRequest(route=Route.UP)).status.value

if __name__ == "__main__":
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        print(pool.apply(call, (3,)), flush=True)
"""


def test_a_pool_worker_plans_through_a_fresh_interpreter(tmp_path):
    """A daemonic process may start no multiprocessing child; it plans the slow way."""
    mark, root, env = _fresh_interpreter(tmp_path)
    script = tmp_path / "pool.py"
    script.write_text(IN_A_POOL)
    done = subprocess.run([sys.executable, str(script)], env=env, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["solved"], done.stderr
    assert_nothing_left(mark, root, ours=False)


UNGUARDED = """
from test_timeouts import grid_task
from antifragile_pddl.planning.solve import PlanRequest, Route, plan

for _ in range(2):
    print(plan(grid_task(3), PlanRequest(route=Route.UP)).status.value, flush=True)
"""


def test_a_script_without_a_main_guard_plans_once_per_call(tmp_path):
    """The forked child does not run the caller's script again (multiprocessing would), and
    once the script has ended, neither its forkserver nor any file of its is left."""
    mark, root, env = _fresh_interpreter(tmp_path)
    script = tmp_path / "unguarded.py"
    script.write_text(UNGUARDED)
    done = subprocess.run([sys.executable, str(script)], env=env, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["solved", "solved"], done.stderr
    assert_nothing_left(mark, root, ours=False)


def test_a_temporary_directory_too_deep_for_a_socket_plans_the_slow_way(tmp_path):
    """multiprocessing's forkserver cannot bind its Unix socket below a long TMPDIR (it failed
    with 'AF_UNIX path too long'); the call plans through a fresh interpreter instead."""
    mark, _, env = _fresh_interpreter(tmp_path)
    deep = tmp_path / ("d" * 60) / ("e" * 60)
    deep.mkdir(parents=True)
    script = tmp_path / "deep.py"
    script.write_text(UNGUARDED)
    done = subprocess.run([sys.executable, str(script)], env={**env, "TMPDIR": str(deep)},
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["solved", "solved"], done.stderr
    assert_nothing_left(mark, deep, ours=False)
