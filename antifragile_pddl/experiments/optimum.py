"""The hazard-free optimum of a mission: the yardstick of a cost not conditioned on success.

A mission's optimum is the cost of an optimal plan from the mission's true start state (the
first attempt's, as its ``mission`` event gives the true fluents, with the world's static
facts) to its goal, with every action usable -- no partition, no visibility -- and no hazard:
what an agent that knew everything and met nothing would pay.  It is searched on the scenario's
translation (Fast Downward's translator run once on its envelope task, as the agent's replans
are: a uniform-cost search, optimal) and, when the translation cannot say the question, planned
afresh through the project's planner wrapper (``planning.solve.plan``, configuration
``optimal``: A* with LM-cut); either plan is validated against the task.  No timeout: an
optimal cost is one number whichever process computes it, however loaded.  A task with no
metric counts a step apiece, as ``metrics.mission_metrics`` counts executed cost.

``with_optima(job, scenario_file, missions)`` replaces each mission's ``start`` and ``goal`` (kept
by ``mission_metrics`` for this) with ``optimum``: the cost, or None when the mission was
never reached, the planner found no plan or failed, or the scenario cannot be read.  It
never raises: a record is written whatever happens here.  ``Optima`` keeps the answers of
one process (a batch worker plays the same world and start many times: designs x seeds).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

from .spec import Job

if TYPE_CHECKING:
    from ..authoring.scenario import Scenario

OPTIMUM = "optimum"  # the key of a mission's hazard-free optimum in a record
START, GOAL = "start", "goal"  # what mission_metrics keeps for it: taken out of the record


class Optima:
    """What one process keeps between episodes: each scenario's translation (Fast Downward's
    translator run once on its envelope task, ``authoring/envelope.py``, as the agent's own
    replans are) and the optima found, by (scenario files, start, goal).  Pure values: an
    optimal cost does not depend on what was planned before."""

    KEPT = 20_000  # optima
    TRANSLATIONS = 16

    def __init__(self) -> None:
        self.kept: dict[tuple, float | None] = {}
        self.translations: dict[tuple, Any] = {}  # GroundedTask, or None: the translator failed

    def of(self, scenario: Scenario, key: tuple, start: list[str], goal: str) -> float | None:
        k = (*key, tuple(start), goal)
        if k not in self.kept:
            while len(self.kept) >= self.KEPT:
                del self.kept[next(iter(self.kept))]
            self.kept[k] = mission_optimum(scenario, start, goal, self._translation(scenario, key))
        return self.kept[k]

    def _translation(self, scenario: Scenario, key: tuple):
        if key not in self.translations:
            from ..authoring.envelope import envelope
            from ..errors import PlannerFailure
            from ..planning.grounded import GroundedTask

            while len(self.translations) >= self.TRANSLATIONS:
                del self.translations[next(iter(self.translations))]
            try:
                self.translations[key] = GroundedTask.translate(envelope(scenario.authored, scenario.problem))
            except PlannerFailure:  # every optimum of it by a fresh planner call
                self.translations[key] = None
        return self.translations[key]


def with_optima(job: Job, scenario_file: Callable[[], Path], missions: list[dict],
                optima: Optima | None = None) -> list[dict]:
    """``missions`` with each one's ``optimum`` in place of its ``start`` and ``goal``;
    ``scenario_file`` gives the file ``job`` played (asked only when a mission was reached)."""
    out = [dict(m) for m in missions]
    optima = Optima() if optima is None else optima
    asked = [m for m in out if m.get(START) is not None and m.get(GOAL)]
    if asked:
        try:
            scenario, key = _scenario(job, scenario_file())
        except Exception:  # the episode recorded why it could not read it; no optimum then
            scenario = None
        for m in asked:
            try:
                m[OPTIMUM] = None if scenario is None else optima.of(scenario, key, m[START], m[GOAL])
            except Exception:  # a record is written whatever the planner does
                m[OPTIMUM] = None
    for m in out:
        m.setdefault(OPTIMUM, None)
        m.pop(START, None)
        m.pop(GOAL, None)
    return out


def _scenario(job: Job, path: Path) -> tuple[Scenario, tuple]:
    """The scenario at ``path``, and what names it in ``Optima``: its files and their stamps."""
    import os

    from ..agent.game import load

    problem = job.source.problem is not None
    domain = str(job.source.domain)
    scenario = load(domain, None, problem=str(path)) if problem else load(domain, str(path))
    files = [domain, str(path)]
    if scenario.problem.loc is not None:
        files.append(scenario.problem.loc.file)
    stamps = []
    for f in files:
        st = os.stat(f)
        stamps.append((f, st.st_ino, st.st_size, st.st_mtime_ns))
    return scenario, (problem, *stamps)


def mission_optimum(scenario: Scenario, start: list[str], goal: str, translation=None) -> float | None:
    """The hazard-free optimum from ``start`` (true fluents, as a ``mission`` event lists
    them) to the scenario's mission goal written ``goal``; None: no plan, or no such goal.
    With ``translation`` (the scenario's ``GroundedTask``) it is searched there when the
    translation can say the question (uniform-cost search: optimal), else planned afresh."""
    from ..authoring.compiler import ActionSet, compile_task
    from ..planning.results import PlanStatus
    from ..planning.solve import PlanRequest, checked, plan
    from ..pddl.writer import write_formula

    goals = {write_formula(x.goal): x.goal for x in scenario.missions}
    if goal not in goals:
        return None
    fluents = scenario.authored.fluent_predicates
    static = {a for a in scenario.true_state() if a.predicate not in fluents}
    init = frozenset(static | {_atom(s) for s in start})
    task = compile_task(scenario.authored, scenario.problem, ActionSet.ALL, init=init, goal=goals[goal])
    result = _searched(scenario, init, goals[goal], translation)
    if result is None or result.status.is_failure:
        result = plan(task, PlanRequest(config="optimal"))
    elif result.status is PlanStatus.SOLVED:
        result = checked(task, result)
    if result.status is not PlanStatus.SOLVED or result.plan is None:
        return None
    if scenario.problem.metric is None or result.plan.cost is None:
        return float(len(result.plan.steps))
    return float(result.plan.cost)


def _searched(scenario: Scenario, init: frozenset, goal, translation):
    """The translation's answer with every action usable and no hidden step penalised (None:
    it cannot say it)."""
    if translation is None:
        return None
    from ..planning.grounded import Query
    from ..planning.results import search_config
    from ..pddl import model as m

    authored = scenario.authored
    every = frozenset(a.name for a in authored.domain.actions)
    seen = init | {m.Atom(v) for v in authored.visibility_predicates}
    return translation.solve(Query(seen, goal, every, penalise_hidden=False), search_config("optimal"))


def _atom(text: str) -> Any:
    from ..pddl import model as m

    words = text.strip().strip("()").split()
    return m.Atom(words[0], tuple(words[1:]))
