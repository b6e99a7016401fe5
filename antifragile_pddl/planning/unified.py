"""Planning and validation through unified-planning's engine interface.

unified-planning is imported here and only here, on first use: importing it
takes over a second, which ``afplan --help`` and large tasks must not pay.
Its Fast Downward engine writes ``output.sas`` into the caller's working
directory, so parallel calls would collide; afplan registers a variant that
keeps that file in the engine's own temporary directory (``--sas-file``).
"""

from __future__ import annotations

import io
import time
import warnings
from functools import lru_cache
from typing import Any

from ..errors import InputError
from .plan import Plan, Step
from .results import PlanResult, PlanStatus, SearchConfig

ISOLATED = {
    "fast-downward": "IsolatedFastDownward",
    "fast-downward-opt": "IsolatedFastDownwardOptimal",
}


@lru_cache(maxsize=1)
def environment() -> Any:
    import unified_planning.environment as up_env

    env = up_env.get_environment()
    env.credits_stream = None  # no credits banner on stdout
    env.error_used_name = False
    for name, cls in ISOLATED.items():
        if f"afplan-{name}" not in env.factory.engines:
            env.factory.add_engine(f"afplan-{name}", "antifragile_pddl.planning._up_engines", cls)
    return env


def planner_names() -> list[str]:
    """The names of every installed unified-planning engine that can plan one-shot."""
    from unified_planning.engines.mixins.oneshot_planner import OneshotPlannerMixin

    env = environment()
    names = []
    for name in env.factory.engines:
        if name.startswith("afplan-") or "[" in name:
            continue
        cls = env.factory.engine(name)
        if isinstance(cls, type) and issubclass(cls, OneshotPlannerMixin):
            names.append(name)
    return names


def read_task(domain_text: str, problem_text: str) -> Any:
    from unified_planning.io import PDDLReader

    return PDDLReader(environment()).parse_problem_string(domain_text, problem_text)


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
    env = environment()
    if engine not in planner_names():
        raise InputError(f"unknown planner '{engine}' (installed: {', '.join(planner_names())})")
    start = time.perf_counter()
    problem = read_task(domain_text, problem_text)
    name, params = engine, {}
    if engine in ISOLATED:
        name = f"afplan-{engine}"
        if engine == "fast-downward" and config is not None:
            key = "fast_downward_alias" if config.args[0] == "--alias" else "fast_downward_search_config"
            params = {key: config.args[1]}
    label = f"{engine} (unified-planning{', ' + config.name if config and engine == 'fast-downward' else ''})"
    with warnings.catch_warnings():
        # "cannot establish whether Fast Downward can solve this problem": we let it try
        # and report what it answers.
        warnings.simplefilter("ignore", UserWarning)
        with env.factory.OneshotPlanner(name=name, params=params) as planner:
            result = planner.solve(problem, timeout=timeout, output_stream=io.StringIO())
    seconds = time.perf_counter() - start
    log = "\n".join(m.message for m in result.log_messages or [])
    status = _status(result.status)
    plan = None
    if result.plan is not None and status is PlanStatus.SOLVED:
        plan = Plan(tuple(Step(ai.action.name, tuple(str(p) for p in ai.actual_parameters))
                          for ai in result.plan.actions))
    return PlanResult(status, plan, label, seconds, log)


def validate(domain_text: str, problem_text: str, plan: Plan) -> tuple[bool, str]:
    """unified-planning's sequential plan validator on the task and plan."""
    from unified_planning.io import PDDLReader

    env = environment()
    problem = read_task(domain_text, problem_text)
    up_plan = PDDLReader(env).parse_plan_string(problem, plan.to_ipc())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        with env.factory.PlanValidator(name="sequential_plan_validator") as v:
            r = v.validate(problem, up_plan)
    from unified_planning.engines import ValidationResultStatus

    return r.status == ValidationResultStatus.VALID, str(getattr(r, "reason", "") or "")
