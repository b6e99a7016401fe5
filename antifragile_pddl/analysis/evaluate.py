"""One action set of one system: explore its state graph from the missions' starts and classify it."""

from __future__ import annotations

from dataclasses import dataclass

from .classify import SystemResult, classify_system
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
