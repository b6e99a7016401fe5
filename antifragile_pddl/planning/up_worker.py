"""The child process of the unified-planning route: ``main``, forked by ``unified.run``.

Its module is what the forking server imports once (``unified.PRELOAD``), so
it imports everything a call needs, unified-planning and its Fast Downward
engines included, and builds one throwaway environment (which imports the
engines' modules): the forked child starts with all of it loaded.  (Also
runnable as ``python -m antifragile_pddl.planning.up_worker`` in such a
directory, by hand.)

``main`` runs in a fresh directory holding ``job.pickle``; leaves its answer
in ``answer.pickle``: the result and the validator's verdict, or the
InputError to raise in the parent.  A memory limit is the address-space
limit of this process, set once unified-planning is imported (a limit below
what the import maps would fail the import, not the planning); Fast
Downward's processes under it inherit it.
"""

from __future__ import annotations

import os
import pickle
import resource
import time
from pathlib import Path

import unified_planning.engines  # noqa: F401
import unified_planning.io  # noqa: F401

from ..errors import InputError
from . import up_engines  # noqa: F401
from .results import PlanStatus
from .unified import ANSWER, JOB, UnifiedCall, environment, planner_names, solve, up_verdict

try:
    planner_names(environment())  # imports the engines' modules, builds nothing that lasts
except Exception:  # noqa: BLE001 - a call reports whatever this was, in its own process
    pass


def main() -> None:
    job: UnifiedCall = pickle.loads(Path(JOB).read_bytes())
    if job.memory_mb is not None:
        limit = job.memory_mb * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    try:
        answer: object = _work(job)
    except InputError as e:
        answer = e
    except MemoryError:
        os.write(2, b"MemoryError\n")  # for the parent's log; printing a traceback may fail
        raise
    part = Path(ANSWER + ".part")
    part.write_bytes(pickle.dumps(answer))
    part.replace(ANSWER)


def _work(job: UnifiedCall):
    timeout = None if job.deadline is None else max(0.01, job.deadline - time.time())
    result = solve(job.domain_text, job.problem_text, job.engine, job.config, timeout)
    if job.check is None or result.status is not PlanStatus.SOLVED or result.plan is None:
        return result, None
    return result, up_verdict(*job.check, result.plan)


if __name__ == "__main__":
    main()
