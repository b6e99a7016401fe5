"""Autonomic Manager: orchestrates the MAPE-K loop, step by step as the paper numbers them.

1. New goal: plan with the visible actions, the current state, the known hazards
   and the recommendations.
2. Hazard: the Monitor hands over one observation; the Analyzer identifies the
   hazard and recommends <W, D, M> (escalated when the hazard strikes again at a
   source the agent knew: resilient, then robust, then unlocking).  First look
   for a plan within the visible actions that copes.  If none,
   (a) plan with visible and hidden actions, fewest hidden steps, and record
       Pred_v(h), the visibility predicates of the hidden actions used;
   (b) W = Later: reset now; a concurrent task plans to achieve Pred_v(h), and
       that plan runs between missions (before the interrupted goal is issued again);
   (c) W = Now: achieve Pred_v(h) with empowering actions first, then replan;
   (d) D = Current: switch those visibility predicates off once the goal is achieved.
Domain knowledge: the triggers of a known hazard cannot be used in its source
(MOVE and TURN in the oil): they are hidden there, and leaving the area makes
them visible again.  Hazards that set visibility predicates are used as found.
When no action set helps, the mission fails: external support is needed.

Every step returns a value -- a plan, an execution, a ``Stop`` saying why the
attempt ends -- and the Knowledge it leaves; nothing else carries state.
"""

from __future__ import annotations

import time
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field, replace

from ..authoring.policy import Duration, Mode, Recommendation, Strategy, Timing
from ..authoring.declarations import AuthoredDomain, HazardSchema, Partition
from ..authoring.writer import write_hazards
from ..authoring.scenario import Mission, Scenario
from ..environment import Environment
from ..errors import PlannerFailure
from ..pddl import model as m
from ..pddl.semantics import Semantics, State
from ..planning.plans import Plan
from .analyzer import Analyzer, Assessment
from .design import Design
from .executor import Execution, Executor, InvalidPlan
from .knowledge import Knowledge, LearnedClass, Response
from .learner import HazardModel, Transition
from .memory import Session
from .monitor import Monitor, covered, merge
from .planner import Guarantee, Planned, Planner, hazard_bound
from .strategy import EarlierPlan, Leg, in_hazard_area, legs
from .trace import Trace, atoms, formula_text


@dataclass(frozen=True)
class RunOptions:
    design: Design = Design.ANTIFRAGILE
    strategy: Strategy = Strategy.REJOIN
    recommendation: Recommendation = Recommendation()
    overrides: dict[str, Recommendation] = field(default_factory=dict)
    max_hazards: int = 12  # per mission attempt, before the agent asks for external support
    max_attempts: int = 3  # per mission, counting retries after a reset
    hazards: str = "declared"  # "learn": the agent is given no hazard and learns them (the world keeps them)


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

    @property
    def all_achieved(self) -> bool:
        return all(o.achieved for o in self.missions)


@dataclass(frozen=True)
class Stop:
    """Why a mission attempt ends before its goal: a reset (W = Later, retried) or a failure."""

    reason: str
    reset: bool = False


@dataclass(frozen=True)
class Attempt:
    """One attempt at a mission: what it cost, and the Stop that ended it (None: achieved)."""

    knowledge: Knowledge
    steps: int = 0
    cost: float = 0.0
    hazards: int = 0
    stop: Stop | None = None


class TransientFailure(PlannerFailure):
    """A planner failure that may not recur (a timeout, out of memory, a crash): the
    Manager resets to a waypoint and tries the mission again.  Any other failure (a
    configuration the planner does not support) stops the run."""


def agent_view(authored: AuthoredDomain, options: RunOptions) -> AuthoredDomain:
    """The domain as the agent is given it: with --hazards learn, without the hazards."""
    return replace(authored, hazards=()) if options.hazards == "learn" else authored


def declarations(authored: AuthoredDomain, model: HazardModel) -> str:
    """The agent's learned hazards as ``;@ (:hazard ...)`` lines (as ``learner.to_declarations``
    writes one bound's)."""
    if not authored.hazards:
        return ""
    header = (f"hazards learned from {model.strikes} strike(s) and "
              f"{len(model.observations) - model.strikes} quiet step(s)")
    return write_hazards(authored.hazards, header)


class Manager:
    def __init__(self, scenario: Scenario, environment: Environment, options: RunOptions,
                 trace: Trace, planner: Planner, memory: Session | None = None):
        self.scenario, self.env, self.options, self.trace = scenario, environment, options, trace
        self.memory = memory
        self._number = 0  # the mission being played
        self.learning = options.hazards == "learn"
        # the agent's own view of the domain: with --hazards learn, no hazard is declared to it
        authored = self.authored = agent_view(scenario.authored, options)
        self.antifragile = options.design is Design.ANTIFRAGILE
        self.semantics = Semantics(authored.domain, scenario.problem)
        self.fluents = set(scenario.authored.fluent_predicates)
        camera = environment.camera if scenario.environment.camera else None
        self.monitor = Monitor(authored, self.semantics, frozenset(self.fluents), camera,
                               cost_tolerance=scenario.cost_tolerance)
        self.analyzer = self._analyzer_for(authored)
        self.planner = planner
        self.executor = Executor(environment, self.monitor, self.semantics, trace, self.fluents,
                                 memo=planner.memo)
        self._pending: list[tuple[Future, str]] = []  # (b): empowering plans being prepared
        if self.learning:
            self.executor.on_quiet = self._quiet

    def _analyzer_for(self, authored: AuthoredDomain) -> Analyzer:
        return Analyzer(authored, self.semantics, self.options.overrides, self.options.recommendation,
                        self.scenario.environment.camera, self.scenario.problem.init)

    # ================================================================ the game

    def run(self) -> RunSummary:
        self.start_visible = self._start_visibility()
        k = Knowledge.initial(self.authored, self.scenario.problem, frozenset(), self.start_visible)
        if self.learning:
            k = replace(k, hazard_model=HazardModel.empty(self.authored.domain, self.scenario.problem))
        outcomes = []
        with ThreadPoolExecutor(max_workers=1, thread_name_prefix="afplan-later") as pool:
            self._pool = pool
            for number, mission in self.env.missions():
                self._number = number
                k = self._recall(k, number)
                k = self._regain(k, number, mission)
                k, outcome = self._mission(k.with_belief(self._observe_all(k, mission)), number, mission)
                self._remember(k)
                outcomes.append(outcome)
            for future, _ in self._pending:
                future.cancel()
        return RunSummary(tuple(outcomes), k.visible_actions(), k)

    # ================================================================ memory

    def _recall(self, k: Knowledge, number: int) -> Knowledge:
        """What the memory holds that the agent does not, before mission ``number``."""
        if self.memory is None or not self.antifragile:
            return k
        k, got = self.memory.recall(k, number)
        if got:
            self.trace.emit("recalled", mission=number, facts=[
                {"kind": r.fact.kind, "key": r.fact.key, "agent": r.agent, "run": r.run,
                 "other_agent": r.agent != self.memory.agent,
                 **({"name": r.fact.body.get("name"), "bound": r.fact.body.get("bound")}
                    if r.fact.kind == "learned" else {})} for r in got])
        return k

    def _regain(self, k: Knowledge, number: int, mission: Mission) -> Knowledge:
        """Capabilities recalled as unlocked for good: achieved with the empowering actions
        before the mission, the world of this run not having been empowered yet."""
        needed = k.internal_goals - k.visible
        if not needed or not self.antifragile or self._pending:
            return k
        k = k.with_belief(self._observe_all(k, mission))
        planned = self._checked(self.planner.empower(k, k.belief, needed))
        if not planned.found:
            return k
        return self._run_empowering(k, number, planned, "capabilities the memory says were unlocked for good")[0]

    def _remember(self, k: Knowledge) -> None:
        """Write what the agent has learned and the memory does not hold yet."""
        if self.memory is None or not self.antifragile:
            return
        new = self.memory.remember(k, self.start_visible, self._number)
        if new:
            self.trace.emit("remembered", mission=self._number, facts=[
                {"kind": f.kind, "key": f.key} for f in new])

    def _start_visibility(self) -> frozenset[str]:
        authored = self.scenario.authored
        if self.options.design is Design.ALL_VISIBLE:
            return frozenset(authored.visibility_predicates)
        return self.scenario.visible if self.scenario.visible is not None else authored.initially_visible()

    def _mission(self, k: Knowledge, number: int, mission: Mission) -> tuple[Knowledge, MissionOutcome]:
        """Attempt a mission until it is achieved, fails, or has been reset too often."""
        attempts, steps, cost, hazards = 0, 0, 0.0, 0
        while True:
            attempts += 1
            k = self._sync_hazard_area(self._between_missions(k, number))
            self.trace.emit("mission", number=number, name=mission.name, attempt=attempts,
                            goal=formula_text(mission.goal), start=atoms(self.env.state, self.fluents),
                            visible=list(k.visible_actions()))
            try:
                a = self._attempt(k.saw_mission(k.belief, mission.goal), number, mission.goal)
            except TransientFailure as e:  # no planner could answer: back to a waypoint, try again
                a = self._after_planner_failure(k, number, e)
            k, steps, cost, hazards = a.knowledge, steps + a.steps, cost + a.cost, hazards + a.hazards
            if a.stop is None:
                return k, MissionOutcome(number, mission.name, True, attempts, steps, cost, hazards)
            if a.stop.reset and attempts < self.options.max_attempts:
                continue
            reason = a.stop.reason
            if a.stop.reset:
                reason = f"reset {attempts} times" + ("" if a.stop.reason == "reset" else f" (last: {a.stop.reason})")
            self.trace.emit("mission_failed", mission=number, reason=reason)
            k = k.with_belief(self._observe_all(k))
            return k, MissionOutcome(number, mission.name, False, attempts, steps, cost, hazards, reason)

    def _after_planner_failure(self, k: Knowledge, number: int, failure: PlannerFailure) -> Attempt:
        self._trace_faults()
        self.trace.emit("planner_failure", mission=number, reason=str(failure), then="reset to a waypoint")
        k, waypoint = self.executor.reset(k, None)
        self.trace.emit("reset", mission=number, waypoint=waypoint, state=atoms(self.env.state, self.fluents))
        return Attempt(k, stop=Stop(f"planner failure: {failure}", reset=True))

    def _trace_faults(self) -> None:
        while self.planner.faults:
            self.trace.emit("planner_fault", fault=self.planner.faults.pop(0))

    def _observe_all(self, k: Knowledge, mission: Mission | None = None) -> State:
        """The agent's picture at a mission start: what it was told (the problem's initial
        state at first, its static facts later: the world has moved on), what it learned,
        where the mission starts when it names a start, what it sees."""
        init = self.scenario.problem.init
        first = not any(a.predicate in self.fluents for a in k.belief)  # recalled facts are static
        told = frozenset(a for a in init if first or a.predicate not in self.fluents)
        belief = told | k.belief
        if mission is not None:
            belief = self.scenario.start_state(mission, belief)
        return merge(belief, self.monitor.observe(self.env.state, k.visible_actions()))

    # ================================================================ 1. a new goal

    def _attempt(self, k: Knowledge, number: int, goal: m.Formula) -> Attempt:
        k, first = self._plan_new_goal(k, number, goal)
        if isinstance(first, Stop):
            return Attempt(k, stop=first)
        earlier = EarlierPlan(first.plan, tuple(self.planner.path(k.belief, first.plan)))
        self._prepare_contingencies(k, number, goal, earlier)
        todo = [Leg("goal", goal, first.plan)]
        steps, cost, hazards = 0, 0.0, 0
        reached, on_earlier = 0, True  # the last index of the earlier plan the agent has been on
        while todo:
            leg, before = todo[0], k.belief
            ex = self.executor.run(leg.plan, k, number, leg.target if leg.purpose != "continue" else None,
                                   self._visibility, self._left_hazard_area)
            k = ex.knowledge
            steps += ex.steps
            cost += self.planner.cost(before, Plan(leg.plan.steps[:ex.steps]))
            reached += ex.steps if on_earlier else 0
            if ex.completed or ex.interrupted:
                k, nxt = self._next_leg(k, number, goal, todo, ex)
                if isinstance(nxt, Stop):
                    return Attempt(k, steps, cost, hazards, nxt)
                todo = nxt
                on_earlier = bool(todo) and todo[0].purpose == "continue"
                if on_earlier and ex.completed:
                    reached = len(earlier.plan) - len(todo[0].plan)
                continue
            hazards += 1
            if self.options.design is Design.PLAN_ONCE:
                k, _ = self._hazard(k, number, ex)  # traced as every hazard is
                return Attempt(k, steps, cost, hazards, Stop("a deviation from its only plan (plan-once never replans)"))
            if hazards > self.options.max_hazards:
                k, _ = self._hazard(k, number, ex)
                return Attempt(k, steps, cost, hazards, Stop(
                    f"{hazards} hazards in one mission (max_hazards = {self.options.max_hazards}): "
                    "external support needed"))
            k, recovery = self._on_hazard(k, number, goal, ex, earlier, reached)
            if isinstance(recovery, Stop):
                return Attempt(k, steps, cost, hazards, recovery)
            todo, on_earlier = recovery, False
        if not self.env.achieved(goal):
            return Attempt(k, steps, cost, hazards,
                           Stop("the plan ran to its end but the goal does not hold in the world"))
        self.trace.emit("goal_achieved", mission=number, steps=steps, cost=cost, hazards=hazards)
        return Attempt(self._goal_achieved(k), steps, cost, hazards)

    def _plan_new_goal(self, k: Knowledge, number: int, goal: m.Formula) -> tuple[Knowledge, Planned | Stop]:
        planned = self._checked(self.planner.plan(k, k.belief, goal, self._mode(k)))
        if planned.found:
            self._emit_plan(number, "mission", planned)
            return k, planned
        if not self.antifragile:
            return k, Stop("no plan with the visible actions")
        return self._improve(k, number, goal, None, self.options.recommendation, None)

    def _next_leg(self, k: Knowledge, number: int, goal: m.Formula, todo: list[Leg],
                  ex: Execution) -> tuple[Knowledge, list[Leg] | Stop]:
        """After a leg ran to its end, or stopped because the agent left a hazard area."""
        k = self._sync_hazard_area(k)
        rest = todo[1:]
        if ex.interrupted:  # the coarse actions are back: plan this leg (or the next) afresh
            leg = todo[0] if todo[0].purpose != "leave" else rest.pop(0)
            rest.insert(0, Leg("goal", goal) if leg.purpose == "continue" else Leg(leg.purpose, leg.target, None))
        if not rest:
            return k, rest
        k, leg = self._planned_leg(k, number, rest[0], goal)
        return (k, leg) if isinstance(leg, Stop) else (k, [leg, *rest[1:]])

    def _mode(self, k: Knowledge) -> Mode | None:
        if not k.classes:
            return None
        return Mode.ROBUST if any(c.recommendation.mode is Mode.ROBUST for c in k.classes) else Mode.RESILIENT

    # ================================================================ 2. a hazard

    def _on_hazard(self, k: Knowledge, number: int, goal: m.Formula, ex: Execution, earlier: EarlierPlan,
                   reached: int) -> tuple[Knowledge, list[Leg] | Stop]:
        k, a = self._hazard(k, number, ex)
        strategy = self.options.strategy if self.antifragile else Strategy.DIRECT
        todo = legs(strategy, goal, earlier, reached, k.hazards_to_avoid(), self.semantics, self.fluents, k.belief)
        if a.response < Response.UNLOCK:  # first: a plan within the current visible actions
            strict = a.response >= Response.ROBUST
            planned = self._checked(self.planner.plan(k, k.belief, todo[0].target, a.recommendation.mode,
                                                      fallback=not strict))
            if planned.found and (planned.guarantee is not Guarantee.BEST_EFFORT or not self.antifragile):
                self._emit_plan(number, f"recovery:{todo[0].purpose}", planned, note="within the visible actions")
                return k, [Leg(todo[0].purpose, todo[0].target, planned.plan), *todo[1:]]
        if not self.antifragile:
            return k, Stop("no plan with the visible actions after the hazard")
        rec = a.recommendation
        self.trace.emit("analysis", mission=number, hazard=a.schema, hazard_class=a.hazard_class,
                        fresh=a.fresh, handle=list(a.handle), when=rec.when.value,
                        duration=rec.duration.value, mode=rec.mode.value, response=a.response.name.lower(),
                        visibility=sorted(a.learned.visibility) if a.learned else None)
        k, planned = self._improve(k, number, goal, a, rec, todo)
        if isinstance(planned, Stop):
            return k, planned
        return k, [Leg(todo[0].purpose, todo[0].target, planned.plan), *todo[1:]]

    def _prepare_contingencies(self, k: Knowledge, number: int, goal: m.Formula, earlier: EarlierPlan) -> None:
        """Where the plan passes a known hazard source, plan the recovery now, so that
        reacting is a lookup: the replan after a known source strikes again (robust, no
        fallback, to the strategy's first target from where the hazard leaves the agent)."""
        hazards = k.hazards_to_avoid()
        if not self.antifragile or not hazards:
            return
        start, prepared = time.perf_counter(), 0
        for i, s in enumerate(earlier.states):
            nxt = earlier.plan.steps[i] if i < len(earlier.plan.steps) else None
            for t in self.planner.consequences(k, s, nxt):
                todo = legs(self.options.strategy, goal, earlier, i, hazards, self.semantics, self.fluents, t)
                self.planner.plan(k.with_belief(t), t, todo[0].target, Mode.ROBUST, fallback=False)
                prepared += 1
        if prepared:
            self._trace_faults()
            self.trace.emit("contingencies", mission=number, prepared=prepared,
                            planner_s=round(time.perf_counter() - start, 4))

    def _hazard(self, k: Knowledge, number: int, ex: Execution) -> tuple[Knowledge, Assessment]:
        """A deviation: learned from (--hazards learn), assessed, recorded.  A strike a recalled
        prior schema explains confirms it: the learner learns what the priors did not know
        (fed it as well, it would lump the surfaces the priors keep apart into one schema)."""
        if self.learning:
            priors = {h.name for h, _ in k.prior_hazards}
            a = self._assess(k, ex) if priors else None
            if a is None or a.schema not in priors:
                k = self._observe_strike(k, number, ex)
                a = self._assess(k, ex)
        else:
            a = self._assess(k, ex)
        return self._learn_from(k, number, ex, a), a

    def _assess(self, k: Knowledge, ex: Execution) -> Assessment:
        if self.antifragile:
            if k.authored is not self.analyzer.authored:  # learned hazards: the Analyzer of this set
                self.analyzer = self._analyzer_for(k.authored)
            return self.analyzer.assess(k, ex.observation, self.fluents)
        return Assessment(None, None, (), self.options.recommendation, True, None, ex.observation.actual)

    def _learn_from(self, k: Knowledge, number: int, ex: Execution, a: Assessment) -> Knowledge:
        """Record what the hazard was, where, and how hard to push back from now on."""
        record, o = ex.hazard, ex.observation
        hazard_class = k.authored.hazard(a.schema).hazard_class if a.schema else None
        named = replace(record, hazard=a.schema, hazard_class=hazard_class,
                        source_facts=a.identified.source_facts if a.identified else frozenset())
        k = replace(k, history=k.history[:-1] + (named,)).with_belief(a.belief)
        self.trace.emit("hazard", mission=number, step=record.step, action=str(record.action),
                        expected=atoms(record.expected, self.fluents), actual=atoms(self.env.state, self.fluents),
                        observed=atoms(o.atoms, self.fluents), hazard=a.schema, hazard_class=hazard_class,
                        class_known=bool(a.schema and k.learned_class(a.schema)), recurring=a.recurring,
                        source=atoms(o.before, self.fluents), camera=atoms(o.camera),
                        inferred=atoms(a.identified.inferred) if a.identified else [],
                        **({"injected": True} if self.env.last_strike and self.env.last_strike.injected else {}),
                        **({"cost_violation": {"expected": o.cost[0], "executed": o.cost[1]}}
                           if o.cost is not None else {}))
        if a.schema:
            k = k.plan_around(a.schema)  # a known hazard source from now on
        if a.hazard_class and a.response > k.response(a.hazard_class):
            self.trace.emit("escalation", mission=number, step=record.step, hazard=a.schema,
                            hazard_class=a.hazard_class, **{"from": k.response(a.hazard_class).name.lower()},
                            to=a.response.name.lower(),
                            reason=f"{a.schema} struck again at a known source")
            k = k.escalate(a.hazard_class, a.response)
        k = self._sync_hazard_area(k)
        self._remember(k)
        return k

    # ================================================================ --hazards learn

    def _observe_strike(self, k: Knowledge, number: int, ex: Execution) -> Knowledge:
        """The learner fed the deviation: the state before, the step, e and c (what the camera
        recognised around the agent, static facts, held before the step as after it)."""
        o = ex.observation
        seen = o.camera
        extra = o.cost[1] - o.cost[0] if o.cost is not None else 0.0  # a cost violation: what it added
        model = k.hazard_model.observe(Transition(o.before | seen, o.action, o.expected | seen, o.actual | seen,
                                                  extra))
        k = self._adopt(k, model)
        bounds = dict(k.hazard_bounds)
        self.trace.emit("learned", mission=number, step=ex.hazard.step, strikes=model.strikes,
                        quiet=len(model.observations) - model.strikes,
                        hazards=[{"name": h.name, "hazard_class": h.hazard_class, "bound": bounds[h.name]}
                                 for h in k.authored.hazards],
                        declarations=declarations(k.authored, model))
        return k

    def _quiet(self, k: Knowledge, before: State, step) -> Knowledge:
        """A step that went as expected: a negative for the hazards its action may trigger (the
        learned schemas are recomputed only when it is the trigger of one)."""
        model = k.hazard_model.observe_quiet(before, step)
        if any(h.counts_at(step.action) for h in k.authored.hazards):
            return self._adopt(k, model)
        return replace(k, hazard_model=model)

    def _adopt(self, k: Knowledge, model: HazardModel) -> Knowledge:
        """The agent's hazards: each learned schema of the complete bound where its source names
        a literal, else of the sound bound (a complete ``(and)`` would forbid every execution
        of its trigger, with consequences anywhere), its trigger's precondition written into
        its source (the learner leaves it to the trigger: here it says where the hazard's area
        is, and what the Analyzer may match)."""
        sound = {h.name: h for h in model.schemas("sound")}
        chosen, bounds = [], []
        for h in model.schemas("complete"):
            use_complete = bool(m.conjuncts(h.source)) or h.name not in sound
            chosen.append(self._with_trigger(h if use_complete else sound[h.name]))
            bounds.append((h.name, "complete" if use_complete else "sound"))
        return k.with_learned_hazards(model, tuple(chosen), tuple(bounds))

    def _with_trigger(self, h: HazardSchema) -> HazardSchema:
        if len(h.trigger_args) != 1:
            return h
        name, terms = h.trigger_args[0]
        action = self.semantics.actions.get(name)
        if action is None or terms != tuple(p.name for p in action.parameters):
            return h  # a repeated argument: the precondition's parameters are not the schema's
        parts = dict.fromkeys((*m.conjuncts(action.precondition), *m.conjuncts(h.source)))
        return replace(h, source=m.conjoin(*parts))

    def _sense_more(self, k: Knowledge, number: int) -> tuple[Knowledge, bool]:
        """Make every hidden action visible with the empowering actions, for the sensors that
        come with them (--hazards learn: what a learned hazard's effect does not say)."""
        empowerable = {self.authored.role(t).visibility for r in self.authored.roles
                       if r.partition is Partition.EMPOWERING for t in r.makes_visible}
        # not a visible action switched off in a hazard's area (TURN on ice): no empowering brings it back
        needed = frozenset(v for v in self.authored.visibility_predicates if v not in k.visible and v in empowerable)
        if not needed:
            return k, False
        planned = self._checked(self.planner.empower(k, k.belief, needed))
        if not planned.found:
            return k, False
        k, ex = self._run_empowering(k, number, planned, "to sense what the learned hazard left unknown")
        if not ex.completed:
            return k, False
        return k.with_belief(merge(k.belief, self.monitor.observe(self.env.state, k.visible_actions()))), True

    def _improve(self, k: Knowledge, number: int, goal: m.Formula, a: Assessment | None, rec: Recommendation,
                 todo: list[Leg] | None) -> tuple[Knowledge, Planned | Stop]:
        """Steps (a)-(d): make hidden actions visible, now or later, for now or for good."""
        target = todo[0].target if todo else goal
        k, pred_v = self._pred_v(k, number, target, a, rec)
        if isinstance(pred_v, Stop):
            return k, pred_v
        if a is not None and a.identified is not None:
            k = k.learn_class(LearnedClass(a.hazard_class, frozenset(a.handle), rec, frozenset(pred_v)))
            self._remember(k)
        needed = frozenset(pred_v) - k.visible
        k = k.with_internal_goals(k.internal_goals | needed)
        if needed and rec.when is Timing.LATER:
            return self._later(k, number, needed, rec)
        if needed:
            before = k.visible
            k, stop = self._empower(k, number, needed)
            if stop is not None:
                return k, stop
            if rec.duration is Duration.CURRENT:  # everything the empowering made visible
                k = k.with_switch_off(k.switch_off | needed | (k.visible - before))
        k = self._sync_hazard_area(k)
        strict = a is not None and a.response >= Response.ROBUST
        planned = self._checked(self.planner.plan(k, k.belief, target, rec.mode, fallback=not strict))
        if not planned.found:
            return k, Stop("external support needed: no plan after making hidden actions visible")
        self._emit_plan(number, f"recovery:{todo[0].purpose}" if todo else "mission", planned)
        return k, planned

    def _pred_v(self, k: Knowledge, number: int, target: m.Formula, a: Assessment | None,
                rec: Recommendation) -> tuple[Knowledge, frozenset[str] | Stop]:
        """(a) Pred_v(h): the learned class's, or from a fewest-hidden plan for every mission so far."""
        if a is not None and a.learned is not None and a.learned.visibility and a.response < Response.UNLOCK:
            return k, a.learned.visibility  # the class is known: no fresh analysis
        found, pred_v = self.planner.fewest_hidden(k, k.belief, target, rec.mode)
        self._checked(found)
        if not found.found and self.learning:
            # a hazard nobody declared leaves what the visible actions' sensors cannot see
            # unknown (the robot's fine position): sense with every capability, then look again
            k, sensed = self._sense_more(k, number)
            if sensed:
                found, pred_v = self.planner.fewest_hidden(k, k.belief, target, rec.mode)
                self._checked(found)
        if not found.found:
            return k, Stop("external support needed: no plan even with every hidden action")
        pred_v, scope = self._for_all_missions(k, pred_v, rec)
        self._emit_plan(number, "fewest-hidden", found,
                        note=f"not executed: it names Pred_v(h) = {', '.join(sorted(pred_v)) or 'nothing'} ({scope})")
        return k, pred_v

    def _for_all_missions(self, k: Knowledge, pred_v: frozenset[str], rec: Recommendation):
        """Pred_v(h) that serves every mission so far, falling back to the current mission.

        The earlier missions are planned again from where they started, with what is
        known now; the visibility their fewest-hidden plans need is added.  If one of
        them has no plan even so, the current mission's Pred_v(h) stands alone.
        """
        earlier = k.missions_seen[:-1]
        if not earlier:
            return pred_v, "the current mission"
        union = set(pred_v)
        learned = frozenset(a for a in k.belief if a.predicate not in self.fluents)
        for start, goal in earlier:
            state = frozenset(a for a in start if a.predicate in self.fluents) | learned
            found, more = self.planner.fewest_hidden(k, state, goal, rec.mode)
            if not self._checked(found).found:
                return pred_v, "the current mission: not every earlier mission can be served"
            union |= more
        return frozenset(union), f"all {len(earlier) + 1} missions so far"

    def _empower(self, k: Knowledge, number: int, needed: frozenset[str]) -> tuple[Knowledge, Stop | None]:
        """(c) W = Now: achieve Pred_v(h) with empowering actions."""
        planned = self._checked(self.planner.empower(k, k.belief, needed))
        if not planned.found:
            return k, Stop(f"external support needed: no empowering plan achieves {sorted(needed)}")
        k, ex = self._run_empowering(k, number, planned)
        return k, None if ex.completed else Stop("a hazard struck while empowering")

    def _run_empowering(self, k: Knowledge, number: int, planned: Planned,
                        note: str = "") -> tuple[Knowledge, Execution]:
        """Trace and execute an empowering plan; the internal goals it achieved are dropped."""
        self._emit_plan(number, "empower", planned, note=note)
        ex = self.executor.run(planned.plan, k, number, None, self._visibility)
        o = ex.observation
        if o is not None and ex.steps == len(planned.plan) and self._newly_sensed(k, o):
            # its last step done, the new sensors see what the belief could not hold (a learned
            # hazard's effect guessed the fine position): no hazard, a better belief
            done = replace(ex.knowledge, history=ex.knowledge.history[:-1]).with_belief(o.actual)
            ex = replace(ex, knowledge=done, completed=True, observation=None)
        return ex.knowledge.with_internal_goals(ex.knowledge.internal_goals - ex.knowledge.visible), ex

    def _newly_sensed(self, before: Knowledge, o) -> bool:
        """Is the deviation only in what the sensors before the step could not see?"""
        old = self.monitor.patterns(before.visible_actions())
        return covered(o.expected, old) == covered(o.atoms, old) and o.atoms - covered(o.atoms, old)

    # ================================================================ (b) later, (d) current

    def _later(self, k: Knowledge, number: int, needed: frozenset[str],
               rec: Recommendation) -> tuple[Knowledge, Stop]:
        """(b) W = Later: reset now; a concurrent task plans to achieve Pred_v(h)."""
        k, waypoint = self.executor.reset(k, None)
        self.trace.emit("reset", mission=number, waypoint=waypoint, state=atoms(self.env.state, self.fluents))
        future = self._pool.submit(self.planner.empower, k, k.belief, needed)
        self._pending.append((future, ",".join(sorted(needed))))
        if rec.duration is Duration.CURRENT:
            k = k.with_switch_off(k.switch_off | needed)
        return k, Stop("reset", reset=True)

    def _between_missions(self, k: Knowledge, number: int) -> Knowledge:
        """Run the empowering plans the concurrent task has prepared (W = Later)."""
        while self._pending:
            future, what = self._pending.pop(0)
            planned = self._checked(future.result())  # waiting keeps the trace the same run after run
            if not planned.found:
                continue
            before = k.visible
            k, _ = self._run_empowering(k, number, planned, f"prepared concurrently for {what}")
            if k.switch_off & k.visible:  # D = Current for a capability gained later
                k = k.with_switch_off(k.switch_off | (k.visible - before))
        return k

    def _goal_achieved(self, k: Knowledge) -> Knowledge:
        for pred in sorted(k.switch_off):
            if pred in k.visible:
                k = self._visibility(k, pred, False, "manager", "D=current: the goal is achieved")
        return k.with_switch_off(frozenset())

    # ================================================================ visibility

    def _visibility(self, k: Knowledge, pred: str, on: bool, cause: str, reason: str) -> Knowledge:
        if (pred in k.visible) == on:
            return k
        self.trace.emit("visibility", predicate=pred, on=on, cause=cause, reason=reason)
        return k.with_visibility(pred, on)

    def _sync_hazard_area(self, k: Knowledge) -> Knowledge:
        """Hide the triggers of known hazards inside their sources; show them again outside."""
        if not self.antifragile:
            return k
        authored = self.scenario.authored
        should_hide: dict[str, str] = {}
        for h in k.hazards_to_avoid():
            if h.probability is not None:
                continue  # a chance outcome of its trigger (FOND): no area to leave, the action may work next time
            if self._in_hazard_area(h, k.belief):
                for r in authored.roles:
                    if r.visibility and h.counts_at(r.action) and not h.strikes_after_steps:
                        should_hide.setdefault(r.visibility, f"{r.action} triggers {h.name} here")
        hidden = set(k.hidden_here)
        for pred, reason in sorted(should_hide.items()):
            if pred in k.visible:
                k = self._visibility(k, pred, False, "manager", f"domain knowledge: {reason}")
                hidden.add(pred)
        for pred in sorted(hidden - set(should_hide)):
            k = self._visibility(k, pred, True, "manager", "left the hazard area")
            hidden.discard(pred)
        return k.with_hidden_here(frozenset(hidden))

    def _left_hazard_area(self, k: Knowledge) -> bool:
        return bool(k.hidden_here) and not any(self._in_hazard_area(h, k.belief) for h in k.hazards_to_avoid())

    def _in_hazard_area(self, h: HazardSchema, belief: State) -> bool:
        """``in_hazard_area`` for one hazard, kept in the game memo by the belief's fluent atoms
        and static facts (these change only when the agent learns a fact: one object each)."""
        memo = self.planner.memo
        fluent = frozenset([a for a in belief if a.predicate in self.fluents])
        key = (memo.hazard_key(h), fluent, memo.interned(belief - fluent))
        if key not in memo.areas:
            memo.keep(memo.areas, key, in_hazard_area(self.semantics, (h,), belief))
        return memo.areas[key]

    # ================================================================ plans

    def _planned_leg(self, k: Knowledge, number: int, leg: Leg, goal: m.Formula) -> tuple[Knowledge, Leg | Stop]:
        if leg.purpose == "continue":
            try:
                self.executor.check(leg.plan, k, None)
                self.trace.emit("plan", mission=number, purpose="continue", actions=[str(s) for s in leg.plan.steps],
                                visible=list(k.visible_actions()), mode="earlier plan",
                                cost=self.planner.cost(k.belief, leg.plan), hidden_steps=0, engine="",
                                note="the rest of the earlier plan", planner_s=0.0, route="cache",
                                **({"hazard_bound": hazard_bound(k)} if self.learning else {}))
                return k, leg
            except InvalidPlan:  # the world moved on (new capabilities, new knowledge): plan afresh
                leg = Leg("goal", goal)
        planned = self._checked(self.planner.plan(k, k.belief, leg.target, self._mode(k)))
        if not planned.found:
            return k, Stop(f"no plan for the {leg.purpose} leg")
        self._emit_plan(number, f"recovery:{leg.purpose}", planned)
        return k, Leg(leg.purpose, leg.target, planned.plan)

    def _emit_plan(self, number: int, purpose: str, planned: Planned, note: str = "") -> None:
        self.trace.emit("plan", mission=number, purpose=purpose, actions=[str(s) for s in planned.plan.steps],
                        visible=list(planned.visible_actions), mode=planned.guarantee.value if planned.guarantee else None,
                        cost=planned.plan.cost, hidden_steps=planned.hidden_steps, engine=planned.engine,
                        note=note, planner_s=round(planned.planner_s, 4), route=planned.route,
                        **({"hazard_bound": planned.hazard_bound} if self.learning else {}))

    def _checked(self, planned: Planned) -> Planned:
        """A planner failure (timeout, crash) is reported as such, never as a verdict."""
        self._trace_faults()
        if planned.failure:
            raise (TransientFailure if planned.transient else PlannerFailure)(planned.failure)
        return planned
