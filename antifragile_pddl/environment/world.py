"""The world as the agent meets it: what the agent calls on an environment, and no more.

Two implement it: ``Environment`` (afplan's own simulator, in process) and
``external.ExternalEnvironment`` (any program speaking the JSON Lines protocol of
docs/environments.md).  ``state`` is what the world lets the agent observe -- the
simulator's whole state, or the atoms an external environment reports -- and the Monitor
senses of it what the visible actions let it (agent/monitor.py).
"""

from __future__ import annotations

from typing import Iterator, Protocol

from ..authoring.hazards import HazardSchema
from ..authoring.scenario import Mission, Scenario, Waypoint
from ..pddl import model as m
from ..pddl.semantics import State
from ..planning.plans import Step


class World(Protocol):
    scenario: Scenario  # the agent's: domain, problem, missions, waypoints (not the hidden world)
    seed: int | None
    state: State  # what the world shows after the last message
    step_cost: float  # the executed cost of the last step
    last_strike: object | None  # the Strike of the last step, as the world reported it
    strikes: list[dict]  # every strike reported: mission, step, hazard, binding, injected

    def missions(self) -> Iterator[tuple[int, Mission]]: ...

    def achieved(self, goal: m.Formula) -> bool: ...

    def active_hazards(self) -> list[HazardSchema]: ...

    def execute(self, step: Step) -> object | None: ...

    def reset(self, waypoint: str | None = None) -> Waypoint | None: ...

    def camera(self, places: set[str]) -> frozenset[m.Atom]: ...
