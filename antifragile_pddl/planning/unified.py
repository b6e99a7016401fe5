"""Planning and validation through unified-planning's engine interface.

unified-planning is imported here and only here, on first use: importing it
takes over a second, which ``afplan --help`` and large tasks must not pay.
Its Fast Downward engine writes ``output.sas`` into the caller's working
directory, so parallel calls would collide; afplan registers a variant that
keeps that file in the engine's own temporary directory (``--sas-file``).

Every call runs in a *session*: a fresh unified-planning ``Environment`` (about
3 ms once the package is imported), installed as unified-planning's global
environment while the call runs, one call at a time.  unified-planning 1.3.0
needs both.  Parts of it build expressions in the global environment whatever
environment the task lives in (the PDDL reader's ``MinimizeActionCosts``, the
grounder's ``InstantaneousAction`` that the plan validator uses), which fails
with "Expression has a different environment of the expression manager" unless
the two are one; and the global environment is not thread-safe (created
lazily without a lock, its hash-consed expressions shared by every caller).
A fresh environment also keeps memory flat over many calls: an environment
never frees the expressions it has built.  Calls in one process therefore wait
for one another.

Planning goes through ``run``, which does all of that in a child process
(``up_worker``) in a temporary directory of its own: building the model is
unbounded (minutes and gigabytes on a large grid) and pure Python that a
Ctrl-C reaches only late, so the child is killed at the deadline or on the
interrupt instead, with Fast Downward under it.  Calls through ``run`` also
plan in parallel, one process each.  The child is a fork of a server that has
imported unified-planning once (``processes.run_forked``, ``PRELOAD``), so a
call costs a fork, not a new interpreter and a second and a half of imports.
"""

from __future__ import annotations

import io
import pickle
import re
import threading
import time
import warnings
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Iterator

from ..errors import InputError
from . import processes
from .fast_downward import exit_status
from .plans import Plan, Step
from .results import (REFUSED, REWRITE_REFUSED, UNREADABLE, PlanResult, PlanStatus, SearchConfig,
                      failure_reason, out_of_memory)

ISOLATED = {
    "fast-downward": "IsolatedFastDownward",
    "fast-downward-opt": "IsolatedFastDownwardOptimal",
}

# Guards unified-planning's process-wide global environment (see the module docstring).
_SESSION_LOCK = threading.Lock()

JOB, ANSWER = "job.pickle", "answer.pickle"
WORKER = "antifragile_pddl.planning.up_worker:main"
# What the server that forks the workers imports once: the worker, which imports
# unified-planning, Fast Downward's engines and this module.
PRELOAD = ("antifragile_pddl.planning.up_worker",)


@dataclass(frozen=True)
class UnifiedCall:
    """What the child process plans: ``solve``'s arguments, and the task to check a plan on."""

    domain_text: str
    problem_text: str
    engine: str
    config: SearchConfig | None
    deadline: float | None  # time.time(), which the child shares with the parent
    memory_mb: int | None
    check: tuple[str, str] | None  # (domain, problem) texts for unified-planning's validator


Verdict = tuple[bool, str]  # unified-planning's validator: valid, and why not


def run(job: UnifiedCall) -> tuple[PlanResult, Verdict | None]:
    """``solve`` (and ``up_verdict`` on a plan, given ``job.check``) in a child process.

    Bounded by ``job.deadline``; a timeout, a crash of the child or a Ctrl-C
    leaves no process and no file behind.  An InputError in the child is raised here.
    """
    label = engine_label(job.engine, job.config)
    deadline = None if job.deadline is None else time.monotonic() + job.deadline - time.time()
    with processes.workdir("up") as work:
        (work / JOB).write_bytes(pickle.dumps(job))
        done = processes.run_forked(WORKER, work, deadline, PRELOAD)
        answer = _answer(work / ANSWER)
    if done.returncode is None:
        return PlanResult(PlanStatus.TIMEOUT, None, label, done.seconds, done.log), None
    if answer is None:
        return _died(job, label, done), None
    if isinstance(answer, BaseException):
        raise answer
    result, verdict = answer
    if result.status is PlanStatus.ERROR and job.memory_mb is not None and out_of_memory(result.log):
        result = replace(result, status=PlanStatus.MEMOUT)  # Fast Downward died allocating
    return result, verdict


def _answer(path: Path) -> Any:
    # Written under a temporary name and renamed: a file here is complete.
    return pickle.loads(path.read_bytes()) if path.exists() else None


def _died(job: UnifiedCall, label: str, done: processes.Finished) -> PlanResult:
    """The result of a child that exited without an answer."""
    memout = job.memory_mb is not None and out_of_memory(done.log)
    status = PlanStatus.MEMOUT if memout else PlanStatus.ERROR
    code = done.returncode or 0
    how = f"killed by signal {-code}" if code < 0 else f"exit code {code}"
    detail = failure_reason(done.log)
    reason = f"unified-planning's process died ({how})" + (f": {detail}" if detail else "")
    return PlanResult(status, None, label, done.seconds, done.log, reason=reason)


def environment() -> Any:
    """A fresh unified-planning environment with afplan's engines registered."""
    import unified_planning.environment as up_env

    env = up_env.Environment()
    env.credits_stream = None  # no credits banner on stdout
    env.error_used_name = False
    for name, cls in ISOLATED.items():
        env.factory.add_engine(f"afplan-{name}", "antifragile_pddl.planning.up_engines", cls)
    return env


@contextmanager
def session() -> Iterator[Any]:
    """A fresh environment, unified-planning's global one until the block ends."""
    import unified_planning.environment as up_env

    with _SESSION_LOCK, warnings.catch_warnings():
        # "cannot establish whether Fast Downward can solve this problem": we let it
        # try and report what it answers.
        warnings.simplefilter("ignore", UserWarning)
        env = environment()
        saved, up_env.GLOBAL_ENVIRONMENT = up_env.GLOBAL_ENVIRONMENT, env
        try:
            yield env
        finally:
            up_env.GLOBAL_ENVIRONMENT = saved


def planner_names(env: Any) -> list[str]:
    """The one-shot planners installed in ``env``, by their names, but for afplan's own engines."""
    from unified_planning.engines.mixins.oneshot_planner import OneshotPlannerMixin

    names = []
    for name in env.factory.engines:
        if name.startswith("afplan-") or "[" in name:
            continue
        cls = env.factory.engine(name)
        if isinstance(cls, type) and issubclass(cls, OneshotPlannerMixin):
            names.append(name)
    return names


def _read_task(env: Any, domain_text: str, problem_text: str) -> Any:
    from unified_planning.io import PDDLReader

    return PDDLReader(env).parse_problem_string(domain_text, problem_text)


def _status(up_status: Any) -> PlanStatus:
    from unified_planning.engines import PlanGenerationResultStatus as S

    return {
        S.SOLVED_SATISFICING: PlanStatus.SOLVED, S.SOLVED_OPTIMALLY: PlanStatus.SOLVED,
        S.UNSOLVABLE_PROVEN: PlanStatus.UNSOLVABLE, S.UNSOLVABLE_INCOMPLETELY: PlanStatus.NOT_FOUND,
        S.TIMEOUT: PlanStatus.TIMEOUT, S.MEMOUT: PlanStatus.MEMOUT,
        S.INTERNAL_ERROR: PlanStatus.ERROR, S.UNSUPPORTED_PROBLEM: PlanStatus.UNSUPPORTED,
    }.get(up_status, PlanStatus.ERROR)


def solve(domain_text: str, problem_text: str, engine: str, config: SearchConfig | None,
          timeout: float | None = None) -> PlanResult:
    """Read the task with unified-planning's PDDL reader and solve it with ``engine``, here.

    Unbounded while the model is built: callers that need a deadline or Ctrl-C
    use ``run``, which calls this in a child process.
    """
    with session() as env:
        installed = planner_names(env)
        if engine not in installed:
            raise InputError(f"unknown planner '{engine}' (installed: {', '.join(installed)})")
        start = time.perf_counter()
        label = engine_label(engine, config)
        try:
            problem = _read_task(env, domain_text, problem_text)
        except MemoryError:
            raise  # under a memory limit: out of memory, whoever reads the task
        except Exception as e:  # its reader refuses what afplan's accepted (oneof, say)
            return PlanResult(PlanStatus.UNSUPPORTED, None, label, time.perf_counter() - start, str(e),
                              reason=f"{UNREADABLE}: {_one_line(e)}")
        name, params = _engine_choice(engine, config)
        try:
            with env.factory.OneshotPlanner(name=name, params=params) as planner:
                result = planner.solve(problem, timeout=timeout, output_stream=io.StringIO())
        except MemoryError:
            raise
        except Exception as e:  # its writer or engine refuses what its reader made of the task
            return PlanResult(PlanStatus.UNSUPPORTED, None, label, time.perf_counter() - start, str(e),
                              reason=f"{REFUSED}: {_one_line(e)}")
        seconds = time.perf_counter() - start
        status = _status(result.status)
        plan = None
        if result.plan is not None and status is PlanStatus.SOLVED:
            plan = Plan(tuple(Step(ai.action.name, tuple(str(p) for p in ai.actual_parameters))
                              for ai in result.plan.actions))
    log = "\n".join(m.message for m in result.log_messages or [])
    refused = re.search(r"translate exit code: (\d+)", log) if status is PlanStatus.ERROR else None
    translator = bool(refused) and exit_status(int(refused.group(1))) is PlanStatus.UNSUPPORTED
    if translator:
        status = PlanStatus.UNSUPPORTED  # the translator refused the task, as on the driver route
    reason = failure_reason(log) if status.is_failure and status is not PlanStatus.TIMEOUT else ""
    if translator:
        # what it read is unified-planning's rewrite (an empty effect left out, say), not afplan's PDDL
        reason = f"{REWRITE_REFUSED}: {reason}"
    return PlanResult(status, plan, label, seconds, log, reason=reason)


def engine_label(engine: str, config: SearchConfig | None) -> str:
    named = f", {config.name}" if config and engine == "fast-downward" else ""
    return f"{engine} (unified-planning{named})"


def _engine_choice(engine: str, config: SearchConfig | None) -> tuple[str, dict[str, str]]:
    """The factory name and parameters for ``engine``: afplan's isolated variant if there is one."""
    if engine not in ISOLATED:
        return engine, {}
    if engine != "fast-downward" or config is None:
        return f"afplan-{engine}", {}
    if config.args[0] == "--alias":
        return f"afplan-{engine}", {"fast_downward_alias": config.args[1]}
    # up-fast-downward splits a search string at whitespace into separate arguments,
    # which Fast Downward rejects; its option syntax ignores whitespace, so none is passed.
    return f"afplan-{engine}", {"fast_downward_search_config": "".join(config.args[1].split())}


def _one_line(e: Exception) -> str:
    text = " ".join(str(e).split())
    return f"{type(e).__name__}: {text}" if text else type(e).__name__


def up_verdict(domain_text: str, problem_text: str, plan: Plan) -> Verdict:
    """unified-planning's sequential plan validator on the task and plan (afplan's own is
    ``validate.validate``)."""
    from unified_planning.engines import ValidationResultStatus
    from unified_planning.io import PDDLReader

    with session() as env:
        problem = _read_task(env, domain_text, problem_text)
        up_plan = PDDLReader(env).parse_plan_string(problem, plan.to_ipc())
        with env.factory.PlanValidator(name="sequential_plan_validator") as v:
            r = v.validate(problem, up_plan)
        return r.status == ValidationResultStatus.VALID, str(getattr(r, "reason", "") or "")
