"""The agent room: the components one game's Manager works with, and the values its
stages pass.

``Room`` holds the MAPE-K components of one game (Monitor, Analyzers, Planner, Executor,
the trace, the environment) and what the design switches on; it holds no state of the
game -- that is the Knowledge, passed from stage to stage.  Every stage returns the
Knowledge it leaves and a value: a plan it stands behind (``Planned``), or a ``Stop``
saying why the attempt ends.  A planner failure is such a Stop (``checked``), carrying
what the attempt learned up to it, never an exception.
"""

from __future__ import annotations

from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field, replace

from ..authoring.declarations import AuthoredDomain
from ..authoring.policy import Recommendation, Strategy
from ..authoring.scenario import Scenario
from ..environment.world import World
from ..pddl.semantics import Semantics
from .analyzer import Analyzer
from .designs import ANTIFRAGILE, Design, Mechanisms
from .executor import Executor
from .knowledge import Knowledge
from .memory import Session
from .monitor import Monitor, merge
from .planner import Planned, Planner
from .trace import Trace


@dataclass(frozen=True)
class RunOptions:
    design: Design = ANTIFRAGILE
    strategy: Strategy = Strategy.REJOIN
    recommendation: Recommendation = Recommendation()
    overrides: dict[str, Recommendation] = field(default_factory=dict)
    max_hazards: int = 12  # per mission attempt, before the agent asks for external support
    max_attempts: int = 3  # per mission, counting retries after a reset
    hazards: str = "declared"  # "learn": the agent is given no hazard and learns them (the world keeps them)

    @property
    def mechanisms(self) -> Mechanisms:
        return self.design.mechanisms

    @property
    def learning(self) -> bool:
        return self.hazards == "learn" or self.design.mechanisms.learns_schemas


def agent_view(authored: AuthoredDomain, options: RunOptions) -> AuthoredDomain:
    """The domain as the agent is given it: when it learns its hazards, without them."""
    return replace(authored, hazards=()) if options.learning else authored


@dataclass(frozen=True)
class Stop:
    """Why a mission attempt ends before its goal.

    ``reset``: back to a waypoint and the mission is tried again (W = Later, or a planner
    failure that may not recur); ``halt``: the run stops (a planner failure that will
    recur: a configuration the planner does not support).  Otherwise the mission fails."""

    reason: str
    reset: bool = False
    halt: bool = False
    planner: bool = False  # a planner failure (traced as ``planner_failure``)


@dataclass(frozen=True)
class MissionOutcome:
    number: int
    name: str
    achieved: bool
    attempts: int
    steps: int
    cost: float
    hazards: int
    reason: str = ""


@dataclass(frozen=True)
class RunSummary:
    missions: tuple[MissionOutcome, ...]
    visible: tuple[str, ...]  # the actions visible at the end
    knowledge: Knowledge | None = field(default=None, compare=False, repr=False)
    stopped: str | None = None  # why the run stopped before its last mission (a planner failure)

    @property
    def all_achieved(self) -> bool:
        return self.stopped is None and all(o.achieved for o in self.missions)


class Later:
    """(b) W = Later: the concurrent task that prepares empowering plans while the agent
    goes on; the plans are run between missions, in the order they were asked for."""

    def __init__(self, pool: ThreadPoolExecutor):
        self.pool = pool
        self.pending: list[tuple[Future, str]] = []

    def submit(self, fn, *args, what: str) -> None:
        self.pending.append((self.pool.submit(fn, *args), what))

    def take(self) -> list[tuple[Planned, str]]:
        """The prepared plans, waited for (so that the trace is the same run after run)."""
        out = [(future.result(), what) for future, what in self.pending]
        self.pending.clear()
        return out

    def cancel(self) -> None:
        for future, _ in self.pending:
            future.cancel()


class Analyzers:
    """The Analyzer of the agent's hazard set: one per set (learned hazards change it)."""

    def __init__(self, scenario: Scenario, semantics: Semantics, options: RunOptions):
        self.scenario, self.semantics, self.options = scenario, semantics, options
        self._current: Analyzer | None = None

    def of(self, authored: AuthoredDomain) -> Analyzer:
        if self._current is None or self._current.authored is not authored:
            self._current = Analyzer(authored, self.semantics, self.options.overrides, self.options.recommendation,
                                     self.scenario.environment.camera, self.scenario.problem.init)
        return self._current


@dataclass(frozen=True)
class Room:
    """The components of one game, and what the design switches on."""

    scenario: Scenario
    options: RunOptions
    env: World
    trace: Trace
    planner: Planner
    monitor: Monitor
    executor: Executor
    analyzers: Analyzers
    semantics: Semantics
    fluents: frozenset[str]
    authored: AuthoredDomain  # the agent's view (no hazards when it learns them)
    later: Later
    start_visible: frozenset[str]  # the visibility the agent started the game with
    memory: Session | None = None

    @property
    def mechanisms(self) -> Mechanisms:
        return self.options.mechanisms

    @property
    def learning(self) -> bool:
        return self.options.learning

    def sensed(self, k: Knowledge) -> Knowledge:
        """``k`` with what the sensors of its visible actions now see of the world."""
        return k.with_belief(merge(k.belief, self.monitor.observe(self.env.state, k.visible_actions())))

    def checked(self, planned: Planned) -> Planned | Stop:
        """The plan, or the planner's failure as a Stop (a timeout or crash is reported as
        such, never as a verdict); the fast path's faults are traced first."""
        self.trace_faults()
        if not planned.failure:
            return planned
        reason = f"planner failure: {planned.failure}"
        return Stop(reason, reset=planned.transient, halt=not planned.transient, planner=True)

    def trace_faults(self) -> None:
        while self.planner.faults:
            self.trace.emit("planner_fault", fault=self.planner.faults.pop(0))
