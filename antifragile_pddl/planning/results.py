"""What a planner call returns, whichever engine ran it."""

from __future__ import annotations

import enum
import re
from dataclasses import dataclass

from .plans import Plan


class PlanStatus(enum.Enum):
    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"  # proven: no plan exists
    NOT_FOUND = "not found"  # the search gave up without a proof
    TIMEOUT = "timeout"
    MEMOUT = "out of memory"
    UNSUPPORTED = "unsupported"  # the engine refused the task
    ERROR = "error"  # the engine crashed or answered nonsense

    @property
    def is_failure(self) -> bool:
        """A failure of the planner, as opposed to an answer about the task."""
        return self not in (PlanStatus.SOLVED, PlanStatus.UNSOLVABLE, PlanStatus.NOT_FOUND)


@dataclass(frozen=True)
class SearchConfig:
    """A Fast Downward configuration: an alias or a search string."""

    name: str
    args: tuple[str, ...]
    honours_costs: bool
    optimal: bool


CONFIGS = {
    "lama-first": SearchConfig("lama-first", ("--alias", "lama-first"), False, False),
    "optimal": SearchConfig("optimal", ("--search", "astar(lmcut())"), True, True),
    "greedy-cost": SearchConfig(
        "greedy-cost", ("--search", "lazy_wastar([ff()], preferred=[ff()], w=3)"), True, False),
    "ff": SearchConfig("ff", ("--search", "lazy_greedy([ff()], preferred=[ff()])"), False, False),
}
DEFAULT_CONFIG = "lama-first"
COST_CONFIG = "optimal"


def search_config(name: str) -> SearchConfig:
    """A named configuration, or a raw Fast Downward search string such as ``astar(blind())``."""
    if name in CONFIGS:
        return CONFIGS[name]
    if "(" in name:
        return SearchConfig(name, ("--search", name), True, name.startswith("astar"))
    raise KeyError(name)


@dataclass(frozen=True)
class PlanResult:
    status: PlanStatus
    plan: Plan | None
    engine: str  # e.g. "fast-downward (driver, lama-first)"
    planner_s: float
    log: str = ""
    hidden_steps: int = 0  # steps that are hidden actions (validated plans only)
    reason: str = ""  # why the planner failed, in one line (failures only)
    route: str = ""  # where the plan came from: "grounded", "cache", "up" or "driver"
    fallback: str = ""  # why another route than the one chosen answered (route auto), if one did


# How a failure reason begins when unified-planning refused the task, or Fast Downward's
# translator what unified-planning made of it (the route auto then asks the driver: solve.py).
UNREADABLE = "unified-planning cannot read the task"
REFUSED = "unified-planning's engine refused the task"
REWRITE_REFUSED = "Fast Downward's translator refused the task as unified-planning wrote it"

# How a process out of memory says so: Python, the dynamic loader mapping a
# library, C++ and the kernel's allocator.
_OUT_OF_MEMORY = ("MemoryError", "failed to map segment", "bad_alloc", "Cannot allocate memory")


def out_of_memory(log: str) -> bool:
    """Does a failed planner's log show that it ran out of memory (under a memory limit)?"""
    return any(sign in log for sign in _OUT_OF_MEMORY)


def failure_reason(log: str) -> str:
    """The line of a planner log that best says why it failed (the last line otherwise)."""
    lines = [ln.strip() for ln in log.splitlines() if ln.strip() and not ln.startswith("INFO")]
    for words in (("Reason:", "No feature", "Unsupported", "unsupported", "not supported"),
                  ("Error", "error")):
        for ln in lines:
            if any(w in ln for w in words) and ln != "Usage error occurred.":
                return ln
    # Fast Downward's own account of a component that died: "search exit code: -11".
    died = [ln for ln in lines if re.fullmatch(r"(translate|search) exit code: -?[1-9]\d*", ln)]
    if died:
        code = int(died[-1].rsplit(" ", 1)[1])
        return died[-1] + (f" (killed by signal {-code})" if code < 0 else "")
    return lines[-1] if lines else ""
