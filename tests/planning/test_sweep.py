"""Whoever survives a SIGKILLed caller sweeps what its planner calls left, on either fresh
route: the caller's planner directories below a root of its own (``PLANNER_ROOT``, as a
batch worker has), a translator stopped under it (so that it outlives its caller however
quick the call), then ``processes.sweep``: no planner process and no directory left."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest
from conftest import ROOT
from leftovers import MARK, cmdline, marked, short_root

from antifragile_pddl.planning import processes
from antifragile_pddl.planning.solve import Route

CALLER = """
import sys
from test_timeouts import grid_task
from antifragile_pddl.planning.solve import PlanRequest, Route, plan

task = grid_task(8)
print("planning", flush=True)
plan(task, PlanRequest(route=Route(sys.argv[1])))
"""


def _caller_env(tmp_path: Path) -> tuple[str, Path, dict[str, str]]:
    """A marker, a short temporary root and the caller's environment: its TMPDIR below the
    root, its planners' directories below another (``PLANNER_ROOT``)."""
    mark, root = uuid.uuid4().hex, short_root(tmp_path)
    (root / "tmp").mkdir()
    path = os.pathsep.join([str(Path(__file__).parent), str(ROOT / "tests"), os.environ.get("PYTHONPATH", "")])
    return mark, root, {**os.environ, MARK: mark, "TMPDIR": str(root / "tmp"), "PYTHONPATH": path,
                        processes.PLANNER_ROOT: str(root / "planners")}


def _state(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return ""


def _stopped_translator(mark: str, within: float) -> int:
    """A translator of the caller's, stopped (SIGSTOP) while it runs."""
    end = time.monotonic() + within
    while time.monotonic() < end:
        for pid in marked(mark):
            if b"fast_downward.translate" not in cmdline(pid) and b"translate.py" not in cmdline(pid):
                continue
            try:
                os.kill(pid, signal.SIGSTOP)
            except ProcessLookupError:
                continue
            while _state(pid) not in ("T", "Z", ""):
                time.sleep(0.005)
            if _state(pid) == "T":
                return pid
        time.sleep(0.01)
    raise AssertionError("no translator of the caller's was seen running")


@pytest.mark.parametrize("route", [Route.UP, Route.DRIVER])
def test_a_sigkilled_callers_planners_are_swept_by_the_survivor(tmp_path, route):
    mark, root, env = _caller_env(tmp_path)
    planners, tmp = root / "planners", root / "tmp"
    proc = subprocess.Popen([sys.executable, "-c", CALLER, route.value], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    translator = None
    try:
        assert proc.stdout.readline().strip() == "planning"
        translator = _stopped_translator(mark, 60)
        assert Path(os.readlink(f"/proc/{translator}/cwd")).is_relative_to(os.path.realpath(planners))
        proc.kill()
        proc.wait()
        time.sleep(0.2)  # the death signals delivered: what is left is what no signal reached
        assert _state(translator) == "T", "the stopped translator did not outlive its caller"
        processes.sweep(planners)
        end = time.monotonic() + 5
        while marked(mark) and time.monotonic() < end:
            time.sleep(0.05)
        assert marked(mark) == [], "a planner process outlived the sweep"
        assert not planners.exists()
        assert all(p.name.startswith("pymp-") for p in tmp.iterdir())  # multiprocessing's own
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        if translator is not None and _state(translator) == "T":
            os.kill(translator, signal.SIGKILL)
