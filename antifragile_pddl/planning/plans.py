"""Plans: ground action sequences, read from and written to the IPC plan format."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError, Loc
from ..pddl import model as m

_STEP = re.compile(r"^\s*(?:\d+(?:\.\d+)?\s*:\s*)?\(([^()]*)\)\s*(?:\[[^\]]*\])?\s*(?:;.*)?$")


@dataclass(frozen=True)
class Step:
    """One ground action of a plan."""

    action: str
    args: tuple[str, ...] = ()
    loc: Loc | None = field(default=None, compare=False, repr=False)

    def __str__(self) -> str:
        return f"({' '.join((self.action,) + self.args)})"


@dataclass(frozen=True)
class Plan:
    steps: tuple[Step, ...]
    cost: int | None = None  # the task's own cost (None until validated)
    unit_cost: bool = True

    def __len__(self) -> int:
        return len(self.steps)

    def to_ipc(self) -> str:
        """The IPC text, complete with its ``; cost = N (unit cost)`` line."""
        cost = len(self.steps) if self.cost is None else self.cost
        kind = "unit cost" if self.unit_cost else "general cost"
        return "".join(f"{s}\n" for s in self.steps) + f"; cost = {cost} ({kind})\n"


def parse_plan(text: str, name: str = "<plan>") -> Plan:
    """Read the steps of an IPC plan (comments and a leading ``t:`` are allowed)."""
    steps = []
    for lineno, line in enumerate(text.splitlines(), 1):
        stripped = line.strip()
        if not stripped or stripped.startswith(";"):
            continue
        match = _STEP.match(line)
        if not match or not match.group(1).split():
            col = len(line) - len(line.lstrip()) + 1
            raise InputError(f"expected a plan step such as (move a b), found '{stripped}'",
                             Loc(name, lineno, col))
        words = match.group(1).lower().split()
        steps.append(Step(words[0], tuple(words[1:]), Loc(name, lineno, line.index("(") + 1)))
    return Plan(tuple(steps))


def read_plan(path: str | Path) -> Plan:
    try:
        text = Path(path).read_text()
    except OSError as e:
        raise InputError(f"cannot read plan: {e.strerror}", Loc(str(path))) from None
    return parse_plan(text, str(path))


def check_plan_names(plan: Plan, domain: m.Domain, objects: set[str]) -> None:
    """Reject a step naming an unknown action or object, or with the wrong arity."""
    arity = {a.name: len(a.parameters) for a in domain.actions}
    for s in plan.steps:
        if s.action not in arity:
            raise InputError(f"unknown action '{s.action}' in plan", s.loc)
        if arity[s.action] != len(s.args):
            raise InputError(f"action '{s.action}' takes {arity[s.action]} arguments, "
                             f"the plan gives {len(s.args)}", s.loc)
        for a in s.args:
            if a not in objects:
                raise InputError(f"unknown object '{a}' in plan step {s}", s.loc)
