"""Fast Downward run straight through its driver, on PDDL files afplan wrote.

This is the planning path for tasks too large for unified-planning's model
(which enumerates every grounding of every fluent).  The driver and planner
binary are the ones up-fast-downward ships; they are found without importing
up_fast_downward, which would import unified-planning (over a second).
Each call runs in a temporary directory and a process group of its own (see
``processes``), so parallel calls never share ``output.sas`` and a timeout, a
Ctrl-C or a crash leaves no planner process and no file behind.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

from ..errors import PlannerFailure
from . import processes
from .plans import Plan, parse_plan
from .results import PlanResult, PlanStatus, SearchConfig, failure_reason, out_of_memory

# The driver's exit codes (driver/returncodes.py).  A translator input error is
# Fast Downward refusing PDDL that afplan's reader accepted (oneof, numeric
# fluents): the task is unsupported.  A component killed on its CPU limit
# (SIGXCPU) makes the driver exit with 256 - 24.
_EXIT = {
    0: PlanStatus.SOLVED, 1: PlanStatus.SOLVED, 2: PlanStatus.SOLVED, 3: PlanStatus.SOLVED,
    10: PlanStatus.UNSOLVABLE, 11: PlanStatus.UNSOLVABLE, 12: PlanStatus.NOT_FOUND,
    13: PlanStatus.NOT_FOUND, 20: PlanStatus.MEMOUT, 21: PlanStatus.TIMEOUT,
    22: PlanStatus.MEMOUT, 23: PlanStatus.TIMEOUT, 24: PlanStatus.MEMOUT,
    31: PlanStatus.UNSUPPORTED, 34: PlanStatus.UNSUPPORTED, 37: PlanStatus.UNSUPPORTED,
    232: PlanStatus.TIMEOUT, -24: PlanStatus.TIMEOUT,
}
_EXIT_NAMES = {
    30: "translator critical error", 31: "translator input error", 32: "search critical error",
    33: "search input error", 34: "search unsupported", 35: "driver critical error",
    36: "driver input error", 37: "driver unsupported",
}


def exit_status(code: int) -> PlanStatus:
    """What a driver (or component) exit code means."""
    return _EXIT.get(code, PlanStatus.ERROR)


def downward_dir() -> Path:
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise PlannerFailure("up-fast-downward is not installed: run 'make install'")
    return Path(list(spec.submodule_search_locations)[0]).resolve() / "downward"


def driver_path() -> Path:
    return downward_dir() / "fast-downward.py"


def run(domain_text: str, problem_text: str, config: SearchConfig,
        timeout: float | None = None, memory_mb: int | None = None) -> PlanResult:
    """Plan with the driver; the plan is returned unvalidated."""
    engine = f"fast-downward (driver, {config.name})"
    deadline = processes.deadline_after(timeout)
    with processes.workdir("fd") as work:
        (work / "domain.pddl").write_text(domain_text)
        (work / "problem.pddl").write_text(problem_text)
        done = processes.run(command(config, timeout, memory_mb), work, deadline)
        if done.returncode is None:
            return PlanResult(PlanStatus.TIMEOUT, None, engine, done.seconds, done.log)
        status = status_of(done.returncode, done.log, memory_mb)
        plan = read_found_plan(work) if status is PlanStatus.SOLVED else None
    reason = "" if status is PlanStatus.SOLVED else failure(done.returncode, done.log)
    if status is PlanStatus.SOLVED and plan is None:
        status, reason = PlanStatus.ERROR, "Fast Downward reported a plan but wrote no plan file"
    return PlanResult(status, plan, engine, done.seconds, done.log, reason=reason)


def command(config: SearchConfig, timeout: float | None, memory_mb: int | None) -> list[str]:
    """The driver's command line, run in a directory holding domain.pddl and problem.pddl."""
    cmd = [sys.executable, str(driver_path()), "--plan-file", "sas_plan"]
    if timeout is not None:
        # The driver's limits are CPU seconds per component, rounded down to whole
        # seconds: a 1 s overall limit gives the translator 0 s and it dies at once.
        # afplan keeps the wall-clock limit itself; the driver's, a second longer,
        # only stops a planner whose caller has gone.
        cmd += ["--overall-time-limit", f"{math.ceil(timeout) + 1}s"]
    if memory_mb is not None:
        cmd += ["--overall-memory-limit", f"{memory_mb}M"]
    if config.args[0] == "--alias":  # driver options come before the task files
        return cmd + [*config.args, "domain.pddl", "problem.pddl"]
    return cmd + ["domain.pddl", "problem.pddl", *config.args]


def status_of(code: int, log: str, memory_mb: int | None) -> PlanStatus:
    """What an exit code of the driver (or of the search binary: the same codes) means."""
    status = exit_status(code)
    if status is PlanStatus.ERROR and memory_mb is not None and (out_of_memory(log) or code == -11):
        # A component that died allocating, not on the limit's check; under a limit too
        # small to load the binary, the dynamic loader dies of SIGSEGV.
        status = PlanStatus.MEMOUT
    return status


def failure(code: int, log: str) -> str:
    what = _EXIT_NAMES.get(code, f"exit code {code}")
    if code in _EXIT_NAMES:
        what += f" (exit code {code})"
    elif code < 0 or code > 128:
        what = f"killed by signal {256 - code if code > 0 else -code}"
    detail = failure_reason(log)
    return f"Fast Downward {what}" + (f": {detail}" if detail else "")


def read_found_plan(work: Path) -> Plan | None:
    """The plan file; for anytime configurations, the last (best) one."""
    single = work / "sas_plan"
    if single.exists():
        return parse_plan(single.read_text(), "sas_plan")
    numbered = sorted(work.glob("sas_plan.*"), key=lambda p: int(p.suffix[1:]))
    return parse_plan(numbered[-1].read_text(), numbered[-1].name) if numbered else None
