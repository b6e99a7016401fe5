"""One action set of one system: explore its state graph from the missions' starts and classify it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from .verdicts import SystemResult, classify_system
from .graph import Progress, StateGraph, explore
from .system import ActionChoice, System


@dataclass(frozen=True)
class Evaluation:
    choice: ActionChoice
    graph: StateGraph
    result: SystemResult | None  # None when the state limit stopped the exploration

    @property
    def complete(self) -> bool:
        return self.result is not None


def evaluate(system: System, choice: ActionChoice, limit: int | None = None,
             progress: Progress | None = None) -> Evaluation:
    """The system's verdicts under ``choice`` (explored from every explicit mission start)."""
    task = system.ground
    starts = [system.start_state(ms, choice) for ms in system.missions]
    hazards = frozenset(h.name for h in system.hazards)
    graph = explore(task, choice.actions, [s for s in starts if s is not None], hazards, limit, progress)
    if not graph.complete:
        return Evaluation(choice, graph, None)
    missions = [(ms.name, task.condition(ms.goal), None if s is None else [graph.ids[s]], ms.hazards)
                for ms, s in zip(system.missions, starts)]
    return Evaluation(choice, graph, classify_system(graph, missions))


class Evaluations:
    """The evaluations of one system's action sets, each explored once.

    Keyed by the actions and the visibility of a set, so "all actions" and "visible +
    every hidden action" share one exploration when they are the same set.
    """

    def __init__(self, system: System, limit: int | None = None, progress: Progress | None = None,
                 say: Callable[[str], None] | None = None):
        self.system, self.limit, self.progress, self.say = system, limit, progress, say
        self._done: dict[tuple[frozenset[str], frozenset[str]], Evaluation] = {}

    def __call__(self, choice: ActionChoice) -> Evaluation:
        key = (choice.actions, choice.visibility)
        if key not in self._done:
            if self.say is not None:
                self.say(f"exploring the state graph of {choice.label}")
            self._done[key] = evaluate(self.system, choice, self.limit, self.progress)
        return self._done[key]

    def complete(self, unlocked: frozenset[str]) -> Evaluation | None:
        """The evaluation after unlocking ``unlocked``, or None past the state limit."""
        e = self(self.system.choice(unlocked))
        return e if e.complete else None
