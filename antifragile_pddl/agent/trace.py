"""The run trace: one JSON object per line, in the order things happened.

Event types: ``run``, ``mission``, ``plan``, ``step``, ``hazard``, ``analysis``,
``visibility``, ``reset``, ``goal_achieved``, ``mission_failed`` and a final
``end`` (or ``stopped``, saying why a run ended early).  Every wall-clock
measurement sits under a key ending in ``_s``: drop those keys and two runs
with the same seed give identical traces.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import IO, Any, Callable

from ..pddl import model as m


def atoms(state, keep=None) -> list[str]:
    """A state as sorted atom strings (only predicates in ``keep`` when given)."""
    return sorted(str(a) for a in state if keep is None or a.predicate in keep)


class Trace:
    """Collects events; writes them as JSON Lines as they come when given a file."""

    def __init__(self, path: str | Path | None = None,
                 listener: Callable[[dict[str, Any]], None] | None = None):
        self.events: list[dict[str, Any]] = []
        self._file: IO[str] | None = open(path, "w") if path else None
        self._listener = listener  # e.g. the CLI printing the account as the run goes

    def emit(self, type_: str, **fields: Any) -> dict[str, Any]:
        event = {"type": type_, **fields}
        self.events.append(event)
        if self._file:
            self._file.write(json.dumps(event, sort_keys=False) + "\n")
            self._file.flush()
        if self._listener:
            self._listener(event)
        return event

    def close(self) -> None:
        if self._file:
            self._file.close()
            self._file = None

    def of_type(self, type_: str) -> list[dict[str, Any]]:
        return [e for e in self.events if e["type"] == type_]


def without_timings(event: Any) -> Any:
    """The event with every ``*_s`` key dropped (recursively)."""
    if isinstance(event, dict):
        return {k: without_timings(v) for k, v in event.items() if not k.endswith("_s")}
    if isinstance(event, list):
        return [without_timings(v) for v in event]
    return event


def read_trace(path: str | Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in Path(path).read_text().splitlines() if line.strip()]


def formula_text(f: m.Formula) -> str:
    from ..pddl.writer import write_formula

    return write_formula(f)
