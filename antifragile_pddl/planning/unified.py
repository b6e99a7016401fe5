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
never frees the expressions it has built.  Parallel calls through this route
therefore wait for one another; the driver route and separate processes plan
in parallel.
"""

from __future__ import annotations

import io
import threading
import time
import warnings
from contextlib import contextmanager
from typing import Any, Iterator

from ..errors import InputError
from .plan import Plan, Step
from .results import PlanResult, PlanStatus, SearchConfig, failure_reason

ISOLATED = {
    "fast-downward": "IsolatedFastDownward",
    "fast-downward-opt": "IsolatedFastDownwardOptimal",
}

# Guards unified-planning's process-wide global environment (see the module docstring).
_SESSION_LOCK = threading.Lock()


def environment() -> Any:
    """A fresh unified-planning environment with afplan's engines registered."""
    import unified_planning.environment as up_env

    env = up_env.Environment()
    env.credits_stream = None  # no credits banner on stdout
    env.error_used_name = False
    for name, cls in ISOLATED.items():
        env.factory.add_engine(f"afplan-{name}", "antifragile_pddl.planning._up_engines", cls)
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


def _planner_names(env: Any) -> list[str]:
    from unified_planning.engines.mixins.oneshot_planner import OneshotPlannerMixin

    names = []
    for name in env.factory.engines:
        if name.startswith("afplan-") or "[" in name:
            continue
        cls = env.factory.engine(name)
        if isinstance(cls, type) and issubclass(cls, OneshotPlannerMixin):
            names.append(name)
    return names


def planner_names() -> list[str]:
    """The names of every installed unified-planning engine that can plan one-shot."""
    with session() as env:
        return _planner_names(env)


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
    """Read the task with unified-planning's PDDL reader and solve it with ``engine``."""
    with session() as env:
        installed = _planner_names(env)
        if engine not in installed:
            raise InputError(f"unknown planner '{engine}' (installed: {', '.join(installed)})")
        start = time.perf_counter()
        label = f"{engine} (unified-planning{', ' + config.name if config and engine == 'fast-downward' else ''})"
        try:
            problem = _read_task(env, domain_text, problem_text)
        except Exception as e:  # its reader refuses what afplan's accepted (oneof, say)
            return PlanResult(PlanStatus.UNSUPPORTED, None, label, time.perf_counter() - start, str(e),
                              reason=f"unified-planning cannot read the task: {_one_line(e)}")
        name, params = engine, {}
        if engine in ISOLATED:
            name = f"afplan-{engine}"
            if engine == "fast-downward" and config is not None:
                if config.args[0] == "--alias":
                    params = {"fast_downward_alias": config.args[1]}
                else:
                    # up-fast-downward splits a search string at whitespace into separate
                    # arguments, which Fast Downward rejects; its option syntax ignores
                    # whitespace, so none is passed.
                    params = {"fast_downward_search_config": "".join(config.args[1].split())}
        with env.factory.OneshotPlanner(name=name, params=params) as planner:
            result = planner.solve(problem, timeout=timeout, output_stream=io.StringIO())
        seconds = time.perf_counter() - start
        status = _status(result.status)
        plan = None
        if result.plan is not None and status is PlanStatus.SOLVED:
            plan = Plan(tuple(Step(ai.action.name, tuple(str(p) for p in ai.actual_parameters))
                              for ai in result.plan.actions))
    log = "\n".join(m.message for m in result.log_messages or [])
    reason = failure_reason(log) if status.is_failure and status is not PlanStatus.TIMEOUT else ""
    return PlanResult(status, plan, label, seconds, log, reason=reason)


def _one_line(e: Exception) -> str:
    text = " ".join(str(e).split())
    return f"{type(e).__name__}: {text}" if text else type(e).__name__


def validate(domain_text: str, problem_text: str, plan: Plan) -> tuple[bool, str]:
    """unified-planning's sequential plan validator on the task and plan."""
    from unified_planning.engines import ValidationResultStatus
    from unified_planning.io import PDDLReader

    with session() as env:
        problem = _read_task(env, domain_text, problem_text)
        up_plan = PDDLReader(env).parse_plan_string(problem, plan.to_ipc())
        with env.factory.PlanValidator(name="sequential_plan_validator") as v:
            r = v.validate(problem, up_plan)
        return r.status == ValidationResultStatus.VALID, str(getattr(r, "reason", "") or "")
