"""The whole analysis of one system, in the order ``afplan classify`` runs it.

1. Classify the visible-only system on its state graph (within the state limit).
2. Reject missions no action set can achieve (bad input, with the mission's location).
3. Find the minimal unlock sets for robustness and resilience (exact for small
   systems, planner-based for large ones) and classify the system after unlocking.
4. Decide antifragility: the visible-only system is fragile implies some unlock set
   *the agent can obtain itself* makes it robust or resilient (``antifragile``);
   ``antifragile_by_design`` asks only that some set a designer grants does.
5. Classify a plan: the one given, or a fresh one from the planner.

Past the state limit nothing is concluded from the graph; the planner still
answers what it can (planned.py) and every verdict it cannot reach is None.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, replace
from typing import Callable

from ..authoring.declarations import Partition
from ..errors import InputError, Loc, PlannerFailure
from ..planning.plans import Plan, check_plan_names
from ..planning.validate import validate
from . import unlock as ul
from .verdicts import PlanClassification, Properties, Verdict, can_reach, classify_plan
from .evaluate import Evaluation, Evaluations
from .successors import hazard_generator
from .graph import Progress
from .limits import DEFAULT_STATE_LIMIT
from .planned import FINDING, ask, compiled, plan_exists, robust_plan_exists, visibility_of_state
from .system import ActionChoice, MissionSpec, System

EXACT_UNLOCK_MAX = 10  # hidden actions up to which the exact subset search runs by default
EXACT_UNLOCK_WORK = 4_000_000  # ... and (subsets x states with every action) up to which it does


class UnlockChoice(enum.Enum):
    AUTO = "auto"
    EXACT = "exact"
    PLANNER = "planner"


@dataclass(frozen=True)
class PlanReport:
    source: str  # the plan file, or the planner that found it
    mission: str
    choice: ActionChoice
    steps: tuple[int, ...]  # ground action indices
    classification: PlanClassification | None
    note: str = ""


@dataclass(frozen=True)
class Analysis:
    system: System
    visible: Evaluation
    properties: Properties  # the visible-only system (None: undecided)
    unlock_robust: ul.Unlock
    unlock_resilient: ul.Unlock
    after_set: tuple[str, ...] | None  # the unlock set the after-unlock verdicts are of
    after_found: bool  # after_set is one of the unlock sets found (not every candidate)
    after: Properties
    antifragile: bool | None  # by the sets the agent can obtain itself
    antifragile_by_design: bool | None  # by the sets a designer may grant
    plan: PlanReport | None
    complete: bool  # every verdict decided on complete state graphs
    notes: tuple[str, ...]  # what the planner answered past the state limit, and other remarks

    @property
    def pathological(self) -> bool:
        """Fragile, and no unlock set the agent can obtain helps: external support is needed."""
        return bool(self.properties.fragile) and self.antifragile is False


Say = Callable[[str], None]


def analyze(system: System, *, plan: Plan | None = None, plan_source: str = "", plan_mission: int = 0,
            fresh_plan: bool = True, state_limit: int = DEFAULT_STATE_LIMIT,
            unlock: UnlockChoice = UnlockChoice.AUTO, timeout: float | None = 60.0,
            progress: Progress | None = None, say: Say | None = None) -> Analysis:
    say = say or (lambda _msg: None)
    notes: list[str] = []
    ev = Evaluations(system, state_limit, progress, say)

    visible = ev(system.visible_only())
    everything = ev(system.everything())
    if not any(h.probability is not None for h in system.hazards):  # else a chance outcome may get there
        _reject_impossible(system, everything, timeout)
    if visible.complete:
        props = visible.result.properties
    else:
        props = _planner_properties(system, system.visible_only(), timeout, notes)
        notes.insert(0, f"state limit {state_limit} reached: {visible.graph.expanded} states expanded, "
                        f"{len(visible.graph)} found, from the starts of the missions with a start")
    work = 2 ** len(system.unlockable()) * len(everything.graph) if everything.complete else None
    robust_u, resilient_u = _unlocks(system, unlock, visible.complete, work, ev, timeout, say)
    after_set, after_found, after = _after(system, robust_u, resilient_u, ev)
    antifragile = _antifragile(props, robust_u, resilient_u, obtained=True)
    by_design = _antifragile(props, robust_u, resilient_u, obtained=False)
    report = _plan_report(system, plan, plan_source, plan_mission, fresh_plan, ev, timeout)
    complete = visible.complete and all(u.proven or u.hidden is not None for u in (robust_u, resilient_u)) \
        and None not in (props.fragile, props.robust, props.resilient)
    return Analysis(system, visible, props, robust_u, resilient_u, after_set, after_found, after, antifragile,
                    by_design, report, complete, tuple(notes))


# ---------------------------------------------------------------- the steps


def _reject_impossible(system: System, everything: Evaluation, timeout: float | None) -> None:
    """Bad input: a mission whose goal no action set reaches from any of its starts."""
    if everything.complete:
        for i, r in enumerate(everything.result.missions):
            if r.starts and r.without_plan == len(r.starts):
                raise InputError(_impossible(system, i, "from its start" if len(r.starts) == 1 else
                                             f"from any of the {len(r.starts)} states where the previous "
                                             "mission can end"), system.mission_loc(i))
        return
    for i, ms in enumerate(system.missions):
        if ms.start is not None:
            a = plan_exists(system, system.everything(), ms.start, ms.goal, timeout=timeout)
            if a.exists is False:
                raise InputError(_impossible(system, i, "from its start (proven by the planner)"),
                                 system.mission_loc(i))


def _impossible(system: System, i: int, where: str) -> str:
    return (f"mission '{system.missions[i].name}' cannot be achieved: no plan reaches its goal {where}, "
            "even with every action (hidden and empowering ones included)")


def _planner_properties(system: System, choice: ActionChoice, timeout: float | None,
                        notes: list[str]) -> Properties:
    """The verdicts the planner can still prove for ``choice`` (None where it cannot)."""
    robust: bool | None = True
    fragile: bool | None = None
    resilient: bool | None = None
    for ms in system.missions:
        if ms.start is None:
            robust = None if robust else robust
            notes.append(f"mission '{ms.name}' has no start: its start states are where the previous "
                         "mission can end, which only the state graph can tell")
            continue
        r = robust_plan_exists(system, choice, ms.start, ms.goal, ms.hazards, timeout=timeout)
        notes.append(f"mission '{ms.name}': a robust plan with {choice.label} (avoid compiled into the "
                     f"task): {_yes_no(r.exists)}")
        if r.exists is False:
            robust = False
            p = plan_exists(system, choice, ms.start, ms.goal, timeout=timeout)
            notes.append(f"mission '{ms.name}': any plan with {choice.label}: {_yes_no(p.exists)}")
            if p.exists is False:
                fragile, resilient = True, False
        elif r.exists is None and robust:
            robust = None
    if robust:
        fragile = False  # the corollary: robust implies not fragile
    return Properties(fragile, robust, resilient)


def _yes_no(b: bool | None) -> str:
    return {True: "yes", False: "no (proven)", None: "no answer"}[b]


def _unlocks(system: System, method: UnlockChoice, visible_complete: bool, work: int | None,
             ev: Evaluations, timeout: float | None, say: Say) -> tuple[ul.Unlock, ul.Unlock]:
    small = (visible_complete and len(system.unlockable()) <= EXACT_UNLOCK_MAX and work is not None
             and work <= EXACT_UNLOCK_WORK)
    if method is UnlockChoice.EXACT or (method is UnlockChoice.AUTO and small):
        found = ul.exact(system, ev, timeout=timeout)
        if found is not None:
            return found
        say("a state graph of the unlock search exceeds the state limit: using the planner-based method")
    say("planner-based unlock search")
    return (ul.with_obtainable(ul.planner_robust(system, timeout), system, ev, timeout),
            ul.with_obtainable(ul.planner_resilient(system, ev, timeout), system, ev, timeout))


def _after(system: System, robust_u: ul.Unlock, resilient_u: ul.Unlock,
           ev: Callable[[ActionChoice], Evaluation]) -> tuple[tuple[str, ...], bool, Properties]:
    """The verdicts after the cheaper of the two unlock sets (robust on ties); with neither,
    after unlocking every hidden action (and ``found`` False)."""
    found = [u for u in (robust_u, resilient_u) if u.hidden is not None]
    if found:
        best = min(found, key=lambda u: (len(u.hidden), u.support_cost, u.target is not Verdict.ROBUST))
        chosen = frozenset(best.hidden)
    else:
        best, chosen = None, frozenset(system.unlockable())
    e = ev(system.choice(chosen))
    if e.complete:
        return tuple(sorted(chosen)), bool(found), e.result.properties
    if best is not None and best.target is Verdict.ROBUST and best.verified:
        return tuple(sorted(chosen)), True, Properties(False, True, None)
    return tuple(sorted(chosen)), bool(found), Properties(None, None, None)


def _antifragile(props: Properties, robust_u: ul.Unlock, resilient_u: ul.Unlock, obtained: bool) -> bool | None:
    """Fragile implies it can become robust or resilient by unlocking hidden actions: sets the
    agent can obtain itself (``obtained``), or any set a designer may grant."""
    if props.fragile is False:
        return True
    units = (robust_u, resilient_u)
    if obtained:
        helps = any(u.obtainable_hidden is not None for u in units)
        none = all(u.obtainable_hidden is None and u.obtainable_proven for u in units)
    else:
        helps = any(u.hidden is not None and u.verified for u in units)
        none = all(u.hidden is None and u.proven for u in units)
    if helps:
        return True
    if props.fragile and none:
        return False
    return None


def _plan_report(system: System, plan: Plan | None, source: str, mission: int, fresh: bool,
                 ev: Callable[[ActionChoice], Evaluation], timeout: float | None) -> PlanReport | None:
    if not 0 <= mission < len(system.missions):
        raise InputError(f"there is no mission {mission + 1} (the system has {len(system.missions)})",
                         Loc(system.source))
    ms = system.missions[mission]
    if plan is None and not fresh:
        return None
    if ms.start is None:
        if plan is None:
            return None
        raise InputError(f"mission '{ms.name}' has no single start state (it starts where the previous "
                         "mission ends): classify a plan of a mission with a start", system.mission_loc(mission))
    if plan is None:
        choice = system.visible_only()
        try:
            a = ask(compiled(system, choice, ms.start, ms.goal), FINDING, timeout)
        except PlannerFailure as e:  # no answer about the plan, and none about the system's verdicts
            return PlanReport(FRESH, ms.name, choice, (), None, f"no fresh plan: {e}")
        if not a.exists:
            return PlanReport(FRESH, ms.name, choice, (), None,
                              "no plan with the visible actions" + (" (proven)" if a.exists is False else ""))
        plan, source = a.plan, FRESH
    choice = _plan_choice(system, plan)
    _check_plan(system, choice, ms, plan, source)
    task = system.ground
    steps = tuple(task.action_index[(s.action, s.args)] for s in plan.steps)
    goal = task.condition(ms.goal)
    recoverable = _recoverable(system, choice, ms, goal, ev(choice), timeout)
    c = classify_plan(task, system.start_state(ms, choice), steps, goal, ms.hazards, recoverable,
                      hazard_generator(task, ms.hazards))
    return PlanReport(source, ms.name, choice, steps, c)


FRESH = "fast-downward (lama-first, visible actions)"


def _check_plan(system: System, choice: ActionChoice, ms: MissionSpec, plan: Plan, source: str) -> None:
    """Bad input unless ``plan`` names the task's actions and objects and is valid for the mission."""
    ct = compiled(system, choice, ms.start, ms.goal)
    check_plan_names(plan, ct.domain,
                     {o.name for o in system.problem.objects} | {c.name for c in system.authored.domain.constants})
    v = validate(ct.domain, ct.problem, plan)
    if not v.valid:
        loc = plan.steps[v.failed_step].loc if v.failed_step is not None else Loc(source)
        raise InputError(f"the plan is not valid for mission '{ms.name}' with {choice.label}: {v.message}", loc)


def _recoverable(system: System, choice: ActionChoice, ms: MissionSpec, goal, e: Evaluation,
                 timeout: float | None) -> Callable[[int], bool | None]:
    """Whether a plan for (t, g) exists from a hazard consequence t: on the graph, or by the planner."""
    if e.complete:
        cor = can_reach(e.graph, goal)
        return lambda t: bool(cor[e.graph.ids[t]])
    task = system.ground

    def by_planner(t: int) -> bool | None:
        atoms, _ = system.authored.split_visibility(task.full_state(t))
        return plan_exists(system, replace(choice, visibility=visibility_of_state(system, t)), atoms, ms.goal,
                           timeout=timeout).exists
    return by_planner


def _plan_choice(system: System, plan: Plan) -> ActionChoice:
    """The action set a plan is judged under: visible actions, the hidden ones it uses (unlocked)
    with their empowering actions, and any other empowering action it uses."""
    roles = {r.action: r for r in system.authored.roles}
    used = {s.action for s in plan.steps if s.action in roles}
    hidden = frozenset(a for a in used if roles[a].partition is Partition.HIDDEN)
    base = system.choice(hidden)
    extra = frozenset(a for a in used if roles[a].partition is Partition.EMPOWERING)
    return replace(base, actions=base.actions | extra)
