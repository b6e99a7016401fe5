"""Fast Downward run straight through its driver, on PDDL files afplan wrote.

This is the planning path for tasks too large for unified-planning's model
(which enumerates every grounding of every fluent).  The driver and planner
binary are the ones up-fast-downward ships; they are found without importing
up_fast_downward, which would import unified-planning (over a second).
Each call runs in a temporary directory of its own, so parallel calls never
share ``output.sas``.
"""

from __future__ import annotations

import importlib.util
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ..errors import PlannerFailure
from .plan import Plan, parse_plan
from .results import PlanResult, PlanStatus, SearchConfig

_EXIT = {
    0: PlanStatus.SOLVED, 1: PlanStatus.SOLVED, 2: PlanStatus.SOLVED, 3: PlanStatus.SOLVED,
    10: PlanStatus.UNSOLVABLE, 11: PlanStatus.UNSOLVABLE, 12: PlanStatus.NOT_FOUND,
    13: PlanStatus.NOT_FOUND, 20: PlanStatus.MEMOUT, 21: PlanStatus.TIMEOUT,
    22: PlanStatus.MEMOUT, 23: PlanStatus.TIMEOUT, 24: PlanStatus.MEMOUT,
    34: PlanStatus.UNSUPPORTED, 37: PlanStatus.UNSUPPORTED,
}


def downward_dir() -> Path:
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise PlannerFailure("up-fast-downward is not installed: run 'make install'")
    return Path(list(spec.submodule_search_locations)[0]).resolve() / "downward"


def driver_path() -> Path:
    return downward_dir() / "fast-downward.py"


def run(domain_text: str, problem_text: str, config: SearchConfig,
        timeout: float | None = None, keep_dir: Path | None = None) -> PlanResult:
    """Plan with the driver; the plan is returned unvalidated."""
    engine = f"fast-downward (driver, {config.name})"
    with tempfile.TemporaryDirectory(prefix="afplan-fd-") as tmp:
        work = Path(tmp)
        (work / "domain.pddl").write_text(domain_text)
        (work / "problem.pddl").write_text(problem_text)
        cmd = [sys.executable, str(driver_path()), "--plan-file", "sas_plan"]
        if timeout is not None:
            cmd += ["--overall-time-limit", f"{max(1, int(timeout + 0.999))}s"]
        if config.args[0] == "--alias":  # driver options come before the task files
            cmd += [*config.args, "domain.pddl", "problem.pddl"]
        else:
            cmd += ["domain.pddl", "problem.pddl", *config.args]
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, start_new_session=True)
        try:
            log, _ = proc.communicate(timeout=None if timeout is None else timeout + 5)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            log, _ = proc.communicate()
            return PlanResult(PlanStatus.TIMEOUT, None, engine, time.perf_counter() - start, log)
        except BaseException:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            raise
        seconds = time.perf_counter() - start
        status = _EXIT.get(proc.returncode, PlanStatus.ERROR)
        plan = _read_plan(work) if status is PlanStatus.SOLVED else None
        if status is PlanStatus.SOLVED and plan is None:
            status = PlanStatus.ERROR
        if keep_dir is not None:
            keep_dir.mkdir(parents=True, exist_ok=True)
            (keep_dir / "fast-downward.log").write_text(log)
        if status is PlanStatus.ERROR:
            log = f"Fast Downward exited with code {proc.returncode}\n{log}"
        return PlanResult(status, plan, engine, seconds, log)


def _read_plan(work: Path) -> Plan | None:
    """The plan file; for anytime configurations, the last (best) one."""
    single = work / "sas_plan"
    if single.exists():
        return parse_plan(single.read_text(), "sas_plan")
    numbered = sorted(work.glob("sas_plan.*"), key=lambda p: int(p.suffix[1:]))
    return parse_plan(numbered[-1].read_text(), numbered[-1].name) if numbered else None
