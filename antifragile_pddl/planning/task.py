"""What planning takes: a plain PDDL task and how to report the cost of its plans.

Planning does not know how a task was made.  A compiler that makes some
actions dearer on purpose (a penalty per step, so that a cost-optimal plan
uses as few of them as it can) says which actions and by how much, and the
planner subtracts that from the cost it reports.  Anything with these
attributes plans (the authoring compiler's task has them); ``PlainTask`` is
the value for a task written by hand.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from ..pddl import model as m


class PlanningTask(Protocol):
    @property
    def domain(self) -> m.Domain: ...

    @property
    def problem(self) -> m.Problem: ...

    @property
    def hidden_actions(self) -> frozenset[str]:
        """The actions whose every step costs ``penalty`` more than its own cost."""
        ...

    @property
    def penalty(self) -> int: ...

    @property
    def unit_cost(self) -> bool:
        """True when the task's own actions all cost 1 (the plan file says so)."""
        ...


@dataclass(frozen=True)
class PlainTask:
    """A ``PlanningTask`` as a value."""

    domain: m.Domain
    problem: m.Problem
    hidden_actions: frozenset[str] = frozenset()
    penalty: int = 0
    unit_cost: bool = True

    @classmethod
    def of(cls, task: PlanningTask) -> "PlainTask":
        return cls(task.domain, task.problem, task.hidden_actions, task.penalty, task.unit_cost)
