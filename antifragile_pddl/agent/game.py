"""One game, end to end: scenario, environment, the MAPE-K agent, the trace."""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path

from ..environment import Environment
from ..environment.world import World
from ..errors import InputError, Loc, PlannerFailure
from ..planning.solve import PlanRequest
from ..authoring.declarations import read_authored
from ..authoring.scenario import Scenario, problem_scenario, read_scenario
from ..authoring.schedule import Schedule
from .trace import Trace, TraceLock
from .manager import Manager
from .policy_play import is_unfit, play_by_policy
from .room import RunOptions, RunSummary, agent_view
from .planner import GameMemos, Planner
from .memory import Session
from .designs import Design
from ..authoring.policy import Recommendation


@dataclass(frozen=True)
class RunResult:
    """One game played: the summary, or why it stopped (a planner failure); the CLI picks the exit code."""

    summary: RunSummary | None
    stopped: str | None
    trace: Trace
    elapsed_s: float
    strikes: tuple[dict, ...] = ()  # every hazard that struck, as Environment.strikes logs it

    @property
    def all_achieved(self) -> bool:
        return self.summary is not None and self.summary.all_achieved


def default_scenario(domain: str | Path) -> Path:
    """``problems/<name>/scenario.toml`` for ``domains/<name>/domain.pddl`` (or beside the domain)."""
    d = Path(domain)
    for candidate in (d.parent / "scenario.toml", d.parent.parent.parent / "problems" / d.parent.name / "scenario.toml"):
        if candidate.is_file():
            return candidate
    raise InputError("no scenario given and none found (looked for scenario.toml beside the domain "
                     f"and in problems/{d.parent.name}/): pass --scenario", Loc(str(domain)))


def options_for(scenario: Scenario, design: Design, strategy=None, when=None, duration=None,
                mode=None, hazards: str = "declared") -> RunOptions:
    """The run options: the scenario's, with the design's <W, D, M> and strategy where it sets
    them, and any command-line override, applied to every hazard."""
    fixed = design.recommendation
    when, duration, mode = (when or (fixed and fixed.when), duration or (fixed and fixed.duration),
                            mode or (fixed and fixed.mode))

    def over(rec: Recommendation) -> Recommendation:
        return replace(rec, when=when or rec.when, duration=duration or rec.duration, mode=mode or rec.mode)

    overrides = {h.schema: over(h.recommendation) for h in scenario.hazards if h.recommendation}
    return RunOptions(design, design.strategy or strategy or scenario.strategy, over(scenario.recommendation),
                      overrides, max_hazards=scenario.max_hazards, hazards=hazards)


def run_game(scenario: Scenario, options: RunOptions, request: PlanRequest, seed: int | None = None,
             trace_path: str | Path | TraceLock | None = None, listener=None, memory: Session | None = None,
             schedule: Schedule | None = None, memos: GameMemos | None = None,
             environment: World | None = None) -> RunResult:
    """Play every mission of ``scenario``; the trace always ends with an ``end`` or ``stopped`` event.

    A scenario refused on input (a waypoint nothing reaches) raises before the trace is
    opened, so an earlier trace at the same path stays as it was; a planner failure while
    checking it is a run that stopped, and is traced as one.  With a ``memory`` the
    antifragile agent starts each mission from what it holds and writes back what it learns.
    ``trace_path``: a file, or the lock of a caller holding one (``trace.hold``).  ``memos``:
    those of the games the caller plays (``GameMemos``; None: this game's own).
    ``environment``: the world to play in (an ``ExternalEnvironment``, started and closed by
    the caller); None: afplan's own simulator, seeded with ``seed``."""
    if options.mechanisms.acts_by == "q-learning":  # it plays through antifragile_pddl.gym, a layer above
        raise ValueError("the q-learning designs play through antifragile_pddl.gym.qlearning.run_q_game")
    start = time.perf_counter()
    # the world: the hazards as declared (and injected), or one the agent did not build
    env = Environment(scenario, seed, schedule) if environment is None else environment
    learning, mechanisms = options.learning, options.mechanisms
    view = agent_view(scenario.authored, options)  # the agent's: none, when it learns them
    planner = Planner.for_scenario(view, scenario.problem, request, every_action=not mechanisms.partition,
                                   routes=mechanisms.routes, fluents=scenario.authored.fluent_predicates,
                                   learned=learning, robust=mechanisms.robust, memos=memos)
    try:
        check_reachable(replace(scenario, authored=view) if learning else scenario, planner)
        failure = None
    except PlannerFailure as e:
        failure = e
    trace = Trace(trace_path, listener)
    trace.emit("run", scenario=scenario.path, domain=_source(scenario),
               problem=scenario.problem.loc.file if scenario.problem.loc else None,
               seed=env.seed, design=options.design.name, strategy=options.strategy.value,
               recommendation=str(options.recommendation), max_hazards=options.max_hazards,
               overrides={k: str(v) for k, v in sorted(options.overrides.items())},
               **({"hazards": "learn"} if learning else {}),
               **({} if memory is None else {"memory": {"agent": memory.agent, "run": memory.run,
                                                          "domain": memory.domain, "world": memory.world}}))
    summary = None
    if failure is None:
        try:
            if mechanisms.acts_by:  # a design that acts by a policy plays a game of its own
                summary = play_by_policy(scenario, env, options, trace, planner)
            else:
                summary = Manager(scenario, env, options, trace, planner, memory).run()
        except BaseException as e:
            reason = "interrupted (Ctrl-C)" if isinstance(e, KeyboardInterrupt) else f"{type(e).__name__}: {e}"
            trace.emit("stopped", reason=reason, elapsed_s=time.perf_counter() - start)
            trace.close()
            raise
        if summary.stopped is not None:  # a planner failure that will recur stopped the run
            failure, summary = summary.stopped, None
    if failure is not None:
        why = str(failure) if is_unfit(failure) else f"planner failure: {failure}"
        trace.emit("stopped", reason=why, elapsed_s=time.perf_counter() - start)
    else:
        trace.emit("end", achieved=sum(o.achieved for o in summary.missions), missions=len(summary.missions),
                   visible=list(summary.visible), elapsed_s=time.perf_counter() - start)
    trace.close()
    return RunResult(summary, None if failure is None else str(failure), trace, time.perf_counter() - start,
                     tuple(env.strikes))


def _source(scenario: Scenario) -> str | None:
    src = scenario.authored.source
    return src.name if src is not None else None


def load(domain: str, scenario_path: str | None, allow_domain_mismatch: bool = False,
         problem: str | None = None, intended: dict[str, int] | None = None) -> Scenario:
    """The scenario to play: a scenario file, the one-mission scenario of ``problem``, or
    the domain's default scenario."""
    if problem is not None:
        return problem_scenario(read_authored(domain, intended), problem, allow_domain_mismatch)
    path = Path(scenario_path) if scenario_path else default_scenario(domain)
    return read_scenario(path, domain, allow_domain_mismatch, intended)


def check_reachable(scenario: Scenario, planner: Planner) -> None:
    """Every waypoint (and every mission start given as facts) must be reachable from the
    initial state with the agent's whole action set; else the scenario is in error."""
    from ..pddl import model as m
    from ..planning.results import PlanStatus

    places = [(f"waypoint '{w.name}'", w.facts, w.loc) for w in scenario.waypoints]
    places += [(f"the start of mission '{x.name}'", x.start, x.loc) for x in scenario.missions
               if isinstance(x.start, tuple)]
    for what, facts, loc in places:
        result = planner.with_every_action(scenario.authored, scenario.problem, scenario.true_state(),
                                           m.conjoin(*facts))
        if result.status in (PlanStatus.UNSOLVABLE, PlanStatus.NOT_FOUND):
            raise InputError(f"{what} cannot be reached from the initial state with any action", loc)
        if result.status.is_failure:
            raise PlannerFailure(f"checking {what}: planner {result.status.value}")
