"""Autonomic Manager: orchestrates the MAPE-K loop, step by step as the paper numbers them.

1. New goal: plan with the visible actions, the current state, the known hazards
   and the recommendations.
2. Hazard: identify it (Monitor's (e, c), camera), then first look for a
   resilient plan within the visible actions.  If none, ask the Analyzer for
   <W, D, M>, and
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
"""

from __future__ import annotations

from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field

from ..authoring.declarations import Partition
from ..environment import Environment
from ..pddl import model as m
from ..pddl.semantics import Semantics, State
from ..planning.plan import Plan
from ..planning.solve import PlanRequest
from ..authoring.scenario import Mission, Scenario
from .trace import Trace, atoms, formula_text
from .analyzer import Analyzer
from .executor import Execution, Executor, InvalidPlan
from .knowledge import Knowledge, LearnedClass
from .design import Design
from ..authoring.policy import Duration, Mode, Recommendation, Strategy, When
from .monitor import Monitor
from .planner import Guarantee, Planned, Planner
from .strategy import EarlierPlan, Leg, in_hazard_area, legs


@dataclass(frozen=True)
class RunOptions:
    design: Design = Design.ANTIFRAGILE
    strategy: Strategy = Strategy.REJOIN
    recommendation: Recommendation = Recommendation()
    overrides: dict[str, Recommendation] = field(default_factory=dict)
    max_hazards: int = 12  # per mission attempt, before the agent asks for help
    max_attempts: int = 3  # per mission, counting retries after a reset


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

    @property
    def all_achieved(self) -> bool:
        return all(o.achieved for o in self.missions)


class _Reset(Exception):
    """W = Later: the mission is interrupted by a reset; it is issued again later."""

    def __init__(self, knowledge: Knowledge, progress: tuple[int, float, int]):
        super().__init__("reset")
        self.knowledge, self.progress = knowledge, progress


class _Failed(Exception):
    def __init__(self, reason: str, knowledge: Knowledge | None = None):
        super().__init__(reason)
        self.reason, self.knowledge = reason, knowledge


class Manager:
    def __init__(self, scenario: Scenario, environment: Environment, options: RunOptions,
                 trace: Trace, request: PlanRequest):
        self.scenario, self.env, self.options, self.trace = scenario, environment, options, trace
        authored = scenario.authored
        self.semantics = Semantics(authored.domain, scenario.problem)
        self.fluents = _fluent_predicates(authored)
        self.monitor = Monitor(authored, self.semantics)
        self.analyzer = Analyzer(authored, self.semantics, options.overrides, options.recommendation)
        self.planner = Planner(request, self.semantics, unit_cost=scenario.problem.metric is None)
        self.executor = Executor(environment, self.monitor, self.semantics, trace, self.fluents)
        self._pending: list[tuple[Future, str]] = []
        self._hidden_here: set[str] = set()  # visibility predicates hidden by domain knowledge
        self._switch_off: set[str] = set()  # D = Current: visibility to drop at the goal
        self._last_knowledge: Knowledge | None = None  # kept when a mission fails part-way

    # ================================================================ the game

    def run(self) -> RunSummary:
        authored = self.scenario.authored
        visible = self.scenario.visible if self.scenario.visible is not None else authored.initially_visible()
        if self.options.design is Design.ALL_VISIBLE:
            visible = frozenset(authored.visibility_predicates)
        k = Knowledge.initial(authored, self.scenario.problem, frozenset(), visible)
        outcomes = []
        with ThreadPoolExecutor(max_workers=1, thread_name_prefix="afplan-later") as pool:
            self._pool = pool
            for number, mission in self.env.missions():
                k = k.with_belief(self._observe_all(k))
                attempts, steps, cost, hazards = 0, 0, 0.0, 0
                while True:
                    attempts += 1
                    k = self._sync_hazard_area(self._between_missions(k, number))
                    self.trace.emit("mission", number=number, name=mission.name, attempt=attempts,
                                    goal=formula_text(mission.goal), start=atoms(self.env.state, self.fluents),
                                    visible=list(k.visible_actions()))
                    try:
                        k, s, c, h = self._pursue(k, number, mission)
                        steps, cost, hazards = steps + s, cost + c, hazards + h
                        outcomes.append(MissionOutcome(number, mission.name, True, attempts, steps, cost, hazards))
                        break
                    except _Reset as r:
                        k = r.knowledge  # what the hazard taught stays learned
                        s, c, h = r.progress
                        steps, cost, hazards = steps + s, cost + c, hazards + h
                        if attempts < self.options.max_attempts:
                            continue
                        reason = f"reset {attempts} times"
                    except _Failed as f:
                        reason = f.reason
                        k = f.knowledge or k  # what the mission taught, up to where it failed
                    self.trace.emit("mission_failed", mission=number, reason=reason)
                    outcomes.append(MissionOutcome(number, mission.name, False, attempts, steps, cost,
                                                   hazards, reason))
                    k = k.with_belief(self._observe_all(k))
                    break
            for future, _ in self._pending:
                future.cancel()
        return RunSummary(tuple(outcomes), k.visible_actions())

    def _observe_all(self, k: Knowledge) -> State:
        """The agent's picture at a mission start: what it was told, what it learned, what it sees."""
        told = frozenset(self.scenario.problem.init)
        learned = frozenset(a for a in k.belief if a.predicate not in self.fluents)
        observation = self.monitor.observe(self.env.state, k.visible_actions())
        return Monitor.merge(told | learned | frozenset(a for a in k.belief if a.predicate in self.fluents),
                             observation)

    # ================================================================ 1. a new goal

    def _pursue(self, k: Knowledge, number: int, mission: Mission):
        try:
            return self._pursue_goal(k.saw_mission(k.belief, mission.goal), number, mission)
        except _Failed as f:
            raise _Failed(f.reason, f.knowledge or self._last_knowledge) from None

    def _pursue_goal(self, k: Knowledge, number: int, mission: Mission):
        goal = mission.goal
        self._last_knowledge = k
        steps, cost, hazards = 0, 0.0, 0
        planned = self.planner.plan(k, k.belief, goal, self._mode(k))
        if not planned.found:
            self._planner_failure(planned)
            if self.options.design is not Design.ANTIFRAGILE:
                raise _Failed("no plan with the visible actions")
            k, planned = self._improve(k, number, goal, None, self.options.recommendation,
                                       "no plan with the visible actions for a new goal")
        else:
            self._emit_plan(number, "mission", planned, k)
        earlier = EarlierPlan(planned.plan, tuple(self.planner.path(k.belief, planned.plan)))
        todo = [Leg("goal", goal, planned.plan)]
        reached = 0  # the last index of the earlier plan the robot has been on
        on_earlier = True
        while todo:
            leg = todo[0]
            before = k.belief
            ex = self.executor.run(leg.plan, k, number, leg.target if leg.purpose != "continue" else None,
                                   self._visibility, self._left_hazard_area)
            k = self._last_knowledge = ex.knowledge
            steps += ex.steps
            cost += self.planner.cost(before, Plan(leg.plan.steps[:ex.steps]))
            if on_earlier:
                reached += ex.steps
            if ex.completed:
                todo.pop(0)
                if todo:
                    k = self._sync_hazard_area(k)
                    todo[0] = self._planned_leg(k, number, todo[0], goal)
                    on_earlier = todo[0].purpose == "continue"
                    if on_earlier:
                        reached = len(earlier.plan) - len(todo[0].plan)
                continue
            if ex.interrupted:  # left the hazard area: the coarse actions are back
                k = self._sync_hazard_area(k)
                if leg.purpose == "leave":
                    todo.pop(0)
                    leg = todo[0]
                todo[0] = self._planned_leg(k, number, Leg(leg.purpose, leg.target or goal, None), goal)
                on_earlier = todo[0].purpose == "continue"
                continue
            hazards += 1
            if hazards > self.options.max_hazards:
                raise _Failed(f"{hazards} hazards in one mission: external support needed")
            k, todo = self._on_hazard(k, number, goal, ex, earlier, reached, (steps, cost, hazards))
            on_earlier = False
        if not self.semantics.holds(goal, self.env.state, {}):
            raise _Failed("the plan ran to its end but the goal does not hold in the world")
        self.trace.emit("goal_achieved", mission=number, steps=steps, cost=cost, hazards=hazards)
        k = self._goal_achieved(k)
        return k, steps, cost, hazards

    def _mode(self, k: Knowledge) -> Mode | None:
        if not k.classes:
            return None
        return Mode.ROBUST if any(c.recommendation.mode is Mode.ROBUST for c in k.classes) else Mode.RESILIENT

    # ================================================================ 2. a hazard

    def _on_hazard(self, k: Knowledge, number: int, goal: m.Formula, ex: Execution,
                   earlier: EarlierPlan, reached: int, progress) -> tuple[Knowledge, list[Leg]]:
        record = ex.hazard
        assert record is not None and ex.before is not None and ex.observation is not None
        antifragile = self.options.design is Design.ANTIFRAGILE
        identified, camera = None, frozenset()
        if antifragile:
            places = {x for a in (*ex.before, *record.actual) if a.predicate in self.fluents for x in a.args}
            camera = self.env.camera(places)
            k = k.learn_facts(camera)
            identified = self.analyzer.identify(ex.before | camera, record.action, ex.observation,
                                                record.expected | camera)
        if identified:  # the consequence tells what the Monitor cannot see yet
            belief = _fluent_atoms(identified.consequence, self.fluents) | \
                (k.belief - _fluent_atoms(k.belief, self.fluents))
        else:
            belief = record.actual | camera
        schema = identified.schema if identified else None
        hclass = self.scenario.authored.hazard(schema).hazard_class if schema else None
        k = k.with_belief(belief).identify_last(schema, hclass)
        self.trace.emit("hazard", mission=number, step=record.step, action=str(record.action),
                        expected=atoms(record.expected, self.fluents), actual=atoms(self.env.state, self.fluents),
                        observed=atoms(ex.observation.atoms, self.fluents), hazard=schema,
                        hazard_class=hclass, class_known=bool(schema and k.learned_class(schema)),
                        source=atoms(ex.before, self.fluents), camera=atoms(camera))
        if antifragile and schema:
            k = k.plan_around(schema)  # a known hazard source from now on
        k = self._sync_hazard_area(k)
        strategy = self.options.strategy if antifragile else Strategy.DIRECT
        todo = legs(strategy, goal, earlier, reached, k.hazards_to_avoid(), self.semantics, self.fluents, k.belief)
        # First: a plan within the current visible actions that copes, robust first
        # when the hazard's recommendation asks for it (robust implies resilient).
        mode = self.analyzer.recommend(k, schema).mode
        planned = self.planner.plan(k, k.belief, todo[0].target, mode)
        if planned.found and (planned.guarantee is not Guarantee.BEST_EFFORT or not antifragile):
            self._emit_plan(number, f"recovery:{todo[0].purpose}", planned, k, note="within the visible actions")
            todo[0] = Leg(todo[0].purpose, todo[0].target, planned.plan)
            return k, todo
        self._planner_failure(planned)
        if not antifragile:
            raise _Failed("no plan with the visible actions after the hazard")
        analysis = self.analyzer.analyse(k, identified)
        rec = analysis.recommendation
        self.trace.emit("analysis", mission=number, hazard=schema, hazard_class=analysis.hazard_class,
                        fresh=analysis.fresh, handle=list(analysis.handle), when=rec.when.value,
                        duration=rec.duration.value, mode=rec.mode.value,
                        visibility=sorted(analysis.learned.visibility) if analysis.learned else None)
        k, planned = self._improve(k, number, goal, analysis, rec, "hazard", progress, todo)
        todo[0] = Leg(todo[0].purpose, todo[0].target, planned.plan)
        return k, todo

    def _improve(self, k: Knowledge, number: int, goal: m.Formula, analysis, rec: Recommendation,
                 why: str, progress=(0, 0.0, 0), todo: list[Leg] | None = None) -> tuple[Knowledge, Planned]:
        """Steps (a)-(d): make hidden actions visible, now or later, for now or for good."""
        target = todo[0].target if todo else goal
        if analysis is not None and analysis.learned is not None and analysis.learned.visibility:
            pred_v = analysis.learned.visibility  # the class is known: no fresh analysis
        else:
            found, pred_v = self.planner.fewest_hidden(k, k.belief, target, rec.mode)
            self._planner_failure(found)
            if not found.found:
                raise _Failed("external support needed: no plan even with every hidden action")
            pred_v, scope = self._for_all_missions(k, pred_v, rec)
            self._emit_plan(number, "fewest-hidden", found, k,
                            note=f"not executed: it names Pred_v(h) = {', '.join(sorted(pred_v))} ({scope})")
        if analysis is not None and analysis.identified is not None:
            k = k.learn_class(LearnedClass(analysis.hazard_class or analysis.identified.schema,
                                           frozenset(analysis.handle), rec, frozenset(pred_v)))
        needed = frozenset(pred_v) - k.visible
        k = k.with_internal_goals(k.internal_goals | needed)
        if needed and rec.when is When.LATER:
            snapshot, waypoint = self.executor.reset(k, None)
            self.trace.emit("reset", mission=number, waypoint=waypoint,
                            state=atoms(self.env.state, self.fluents))
            future = self._pool.submit(self.planner.empower, snapshot, snapshot.belief, needed)
            self._pending.append((future, ",".join(sorted(needed))))
            if rec.duration is Duration.CURRENT:
                self._switch_off |= needed
            raise _Reset(snapshot, progress)
        if needed:
            before = k.visible
            k = self._empower(k, number, needed)
            if rec.duration is Duration.CURRENT:  # everything the empowering made visible
                self._switch_off |= needed | (k.visible - before)
        k = self._sync_hazard_area(k)
        planned = self.planner.plan(k, k.belief, target, rec.mode)
        self._planner_failure(planned)
        if not planned.found:
            raise _Failed("external support needed: no plan after making hidden actions visible")
        self._emit_plan(number, f"recovery:{todo[0].purpose}" if todo else "mission", planned, k)
        return k, planned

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
            self._planner_failure(found)
            if not found.found:
                return pred_v, "the current mission: not every earlier mission can be served"
            union |= more
        return frozenset(union), f"all {len(earlier) + 1} missions so far"

    def _empower(self, k: Knowledge, number: int, needed: frozenset[str]) -> Knowledge:
        planned = self.planner.empower(k, k.belief, needed)
        self._planner_failure(planned)
        if not planned.found:
            raise _Failed(f"external support needed: no empowering plan achieves {sorted(needed)}")
        self._emit_plan(number, "empower", planned, k)
        ex = self.executor.run(planned.plan, k, number, None, self._visibility)
        if not ex.completed:
            raise _Failed("a hazard struck while empowering")
        return ex.knowledge.with_internal_goals(ex.knowledge.internal_goals - ex.knowledge.visible)

    # ================================================================ (b) later, (d) current

    def _between_missions(self, k: Knowledge, number: int) -> Knowledge:
        """Run the empowering plans the concurrent task has prepared (W = Later)."""
        while self._pending:
            future, what = self._pending.pop(0)
            planned: Planned = future.result()  # waiting keeps the trace the same run after run
            self._planner_failure(planned)
            if not planned.found:
                continue
            self._emit_plan(number, "empower", planned, k, note=f"prepared concurrently for {what}")
            before = k.visible
            ex = self.executor.run(planned.plan, k, number, None, self._visibility)
            k = ex.knowledge.with_internal_goals(ex.knowledge.internal_goals - ex.knowledge.visible)
            if self._switch_off & k.visible:  # D = Current for a capability gained later
                self._switch_off |= k.visible - before
        return k

    def _goal_achieved(self, k: Knowledge) -> Knowledge:
        for pred in sorted(self._switch_off):
            if pred in k.visible:
                k = self._visibility(k, pred, False, "manager", "D=current: the goal is achieved")
        self._switch_off.clear()
        return k

    # ================================================================ visibility

    def _visibility(self, k: Knowledge, pred: str, on: bool, cause: str, reason: str) -> Knowledge:
        if (pred in k.visible) == on:
            return k
        self.trace.emit("visibility", predicate=pred, on=on, cause=cause, reason=reason)
        return k.with_visibility(pred, on)

    def _sync_hazard_area(self, k: Knowledge) -> Knowledge:
        """Hide the triggers of known hazards inside their sources; show them again outside."""
        if self.options.design is not Design.ANTIFRAGILE:
            return k
        roles = {r.action: r for r in self.scenario.authored.roles}
        should_hide: dict[str, str] = {}
        for h in k.hazards_to_avoid():
            if h.triggers and in_hazard_area(self.semantics, (h,), k.belief):
                for t in h.triggers:
                    should_hide.setdefault(roles[t].visibility, f"{t} triggers {h.name} here")
        for pred, reason in sorted(should_hide.items()):
            if pred in k.visible:
                k = self._visibility(k, pred, False, "manager", f"domain knowledge: {reason}")
                self._hidden_here.add(pred)
        for pred in sorted(self._hidden_here - set(should_hide)):
            k = self._visibility(k, pred, True, "manager", "left the hazard area")
            self._hidden_here.discard(pred)
        return k

    def _left_hazard_area(self, k: Knowledge) -> bool:
        return bool(self._hidden_here) and not any(
            in_hazard_area(self.semantics, (h,), k.belief) for h in k.hazards_to_avoid())

    # ================================================================ plans

    def _planned_leg(self, k: Knowledge, number: int, leg: Leg, goal: m.Formula) -> Leg:
        if leg.purpose == "continue":
            try:
                self.executor.check(leg.plan, k, None)
                self.trace.emit("plan", mission=number, purpose="continue", actions=[str(s) for s in leg.plan.steps],
                                visible=list(k.visible_actions()), mode="earlier plan", cost=self.planner.cost(k.belief, leg.plan),
                                hidden_steps=0, engine="", note="the rest of the earlier plan", planner_s=0.0)
                return leg
            except InvalidPlan:  # the world moved on (new capabilities, new knowledge): plan afresh
                leg = Leg("goal", goal)
        planned = self.planner.plan(k, k.belief, leg.target, self._mode(k))
        self._planner_failure(planned)
        if not planned.found:
            raise _Failed(f"no plan for the {leg.purpose} leg")
        self._emit_plan(number, f"recovery:{leg.purpose}", planned, k)
        return Leg(leg.purpose, leg.target, planned.plan)

    def _emit_plan(self, number: int, purpose: str, planned: Planned, k: Knowledge, note: str = "") -> None:
        assert planned.plan is not None
        self.trace.emit("plan", mission=number, purpose=purpose, actions=[str(s) for s in planned.plan.steps],
                        visible=list(planned.visible_actions), mode=planned.guarantee.value if planned.guarantee else None,
                        cost=planned.plan.cost, hidden_steps=planned.hidden_steps, engine=planned.engine,
                        note=note, planner_s=round(planned.planner_s, 4))

    def _planner_failure(self, planned: Planned) -> None:
        if planned.failure:
            raise PlannerError(planned.failure)


class PlannerError(Exception):
    """The planner itself failed (timeout, crash): reported as such, never as a verdict."""


def _fluent_atoms(state: State, fluents: set[str]) -> State:
    return State(a for a in state if a.predicate in fluents)


def _fluent_predicates(authored) -> set[str]:
    """Predicates some action or hazard changes (visibility predicates aside)."""
    preds: set[str] = set()
    for a in authored.domain.actions:
        for part in _effect_atoms(a.effect):
            preds.add(part)
    for h in authored.hazards:
        preds |= set(_effect_atoms(h.effect))
    return preds - set(authored.visibility_predicates)


def _effect_atoms(e: m.Effect):
    for x in m.atoms_of(e):
        yield x.predicate
