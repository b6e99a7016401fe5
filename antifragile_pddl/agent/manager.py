"""Autonomic Manager: orchestrates the MAPE-K loop, mission by mission.

For each mission the environment issues: recall what the memory holds, regain the
capabilities it says were unlocked for good, run the empowering plans the concurrent
task prepared (W = Later), observe, then attempt the mission (``attempt.py``) until it
is achieved, fails, or has been reset too often.  An attempt's hazards go through the
response pipeline (``response.py``: assess -> plan within the visible actions ->
Pred_v(h) -> unlock -> replan); every stage returns the Knowledge it leaves and a value,
so what an attempt learned survives whatever ends it -- a planner failure included.
When no action set helps, the mission fails: external support is needed.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

from ..authoring.compiler import determinised_domain, outcome_actions
from ..authoring.scenario import Mission, Scenario
from ..environment.world import World
from ..pddl.semantics import Semantics, State
from .acting import remember, reset, run_empowering
from .attempt import Attempt, attempt
from .executor import Executor
from .knowledge import Knowledge
from .learner import HazardModel
from .learning import quiet
from .memory import Session
from .monitor import Monitor
from .planner import Planner
from .room import Analyzers, Later, MissionOutcome, Room, RunOptions, RunSummary, Stop, agent_view
from .trace import Trace, atoms, formula_text


class Manager:
    def __init__(self, scenario: Scenario, environment: World, options: RunOptions,
                 trace: Trace, planner: Planner, memory: Session | None = None):
        self.scenario, self.env, self.options, self.trace = scenario, environment, options, trace
        self.planner, self.memory = planner, memory
        self.authored = agent_view(scenario.authored, options)
        self.semantics = Semantics(self.authored.domain, scenario.problem)
        self.fluents = frozenset(scenario.authored.fluent_predicates)
        camera = environment.camera if scenario.environment.camera else None
        self.monitor = Monitor(self.authored, self.semantics, self.fluents, camera,
                               cost_tolerance=scenario.cost_tolerance)
        outcomes, semantics = (), self.semantics
        if options.mechanisms.determinises:  # FF-Replan: the hazards' outcomes are steps its plans may take
            outcomes = outcome_actions(self.authored)
            semantics = Semantics(determinised_domain(self.authored), scenario.problem)
            planner.determinise(self.authored, scenario.problem)
        self.executor = Executor(environment, self.monitor, semantics, trace, set(self.fluents),
                                 memo=planner.memo, outcomes=outcomes)

    # ================================================================ the game

    def run(self) -> RunSummary:
        start_visible = self._start_visibility()
        k = Knowledge.initial(self.authored, self.scenario.problem, frozenset(), start_visible)
        if self.options.learning:
            k = k.with_hazard_model(HazardModel.empty(self.authored.domain, self.scenario.problem))
        outcomes: list[MissionOutcome] = []
        with ThreadPoolExecutor(max_workers=1, thread_name_prefix="afplan-later") as pool:
            room = Room(self.scenario, self.options, self.env, self.trace, self.planner, self.monitor,
                        self.executor, Analyzers(self.scenario, self.semantics, self.options), self.semantics,
                        self.fluents, self.authored, Later(pool), start_visible, self.memory)
            if self.options.learning:
                self.executor.on_quiet = lambda k_, before, step: quiet(room, k_, before, step)
            stopped = None
            for number, mission in self.env.missions():
                k = self._regain(room, self._recall(room, k, number), number, mission)
                if room.mechanisms.clairvoyant:  # told which hazards can strike in this mission
                    active = {h.name for h in self.env.active_hazards()}
                    k = k.with_dormant(frozenset(h.name for h in self.authored.hazards if h.name not in active))
                k, outcome, stopped = self._mission(room, k.with_belief(self._observe_all(room, k, mission)),
                                                    number, mission)
                remember(room, k, number)
                outcomes.append(outcome)
                if stopped is not None:
                    break
            room.later.cancel()
        return RunSummary(tuple(outcomes), k.visible_actions(), k, stopped)

    def _start_visibility(self) -> frozenset[str]:
        authored = self.scenario.authored
        if not self.options.mechanisms.partition:
            return frozenset(authored.visibility_predicates)
        return self.scenario.visible if self.scenario.visible is not None else authored.initially_visible()

    # ================================================================ memory

    def _recall(self, room: Room, k: Knowledge, number: int) -> Knowledge:
        """What the memory holds that the agent does not, before mission ``number``."""
        if self.memory is None or not room.mechanisms.learns:
            return k
        k, got = self.memory.recall(k, number)
        if got:
            self.trace.emit("recalled", mission=number, facts=[
                {"kind": r.fact.kind, "key": r.fact.key, "agent": r.agent, "run": r.run,
                 "other_agent": r.agent != self.memory.agent,
                 **({"name": r.fact.body.get("name"), "bound": r.fact.body.get("bound")}
                    if r.fact.kind == "learned" else {})} for r in got])
        return k

    def _regain(self, room: Room, k: Knowledge, number: int, mission: Mission) -> Knowledge:
        """Capabilities recalled as unlocked for good: achieved with the empowering actions
        before the mission, the world of this run not having been empowered yet."""
        needed = k.internal_goals - k.visible
        if not needed or not room.mechanisms.unlocking or room.later.pending:
            return k
        k = k.with_belief(self._observe_all(room, k, mission))
        planned = room.checked(self.planner.empower(k, k.belief, needed))
        if isinstance(planned, Stop) or not planned.found:
            return k
        return run_empowering(room, k, number, planned, "capabilities the memory says were unlocked for good")[0]

    # ================================================================ missions

    def _mission(self, room: Room, k: Knowledge, number: int,
                 mission: Mission) -> tuple[Knowledge, MissionOutcome, str | None]:
        """Attempt a mission until it is achieved, fails, or has been reset too often; the
        third value says why the run stops here (a planner failure that will recur), if it does."""
        attempts, steps, cost, hazards = 0, 0, 0.0, 0
        while True:
            attempts += 1
            k = self._between_missions(room, k, number)
            self.trace.emit("mission", number=number, name=mission.name, attempt=attempts,
                            goal=formula_text(mission.goal), start=atoms(self.env.state, self.fluents),
                            visible=list(k.visible_actions()))
            a = attempt(room, k.saw_mission(k.belief, mission.goal), number, mission.goal)
            k, steps, cost, hazards = a.knowledge, steps + a.steps, cost + a.cost, hazards + a.hazards
            if a.stop is None:
                return k, MissionOutcome(number, mission.name, True, attempts, steps, cost, hazards), None
            if a.stop.planner and not a.stop.halt:  # no planner could answer: back to a waypoint, try again
                k = self._after_planner_failure(room, k, number, a)
            if a.stop.halt:
                outcome = MissionOutcome(number, mission.name, False, attempts, steps, cost, hazards, a.stop.reason)
                return k, outcome, a.stop.reason.removeprefix("planner failure: ")
            if a.stop.reset and attempts < self.options.max_attempts:
                continue
            reason = a.stop.reason
            if a.stop.reset:
                reason = f"reset {attempts} times" + ("" if a.stop.reason == "reset" else f" (last: {a.stop.reason})")
            self.trace.emit("mission_failed", mission=number, reason=reason)
            k = k.with_belief(self._observe_all(room, k))
            return k, MissionOutcome(number, mission.name, False, attempts, steps, cost, hazards, reason), None

    def _after_planner_failure(self, room: Room, k: Knowledge, number: int, a: Attempt) -> Knowledge:
        """What the attempt learned is kept; the agent resets to a waypoint to try again."""
        room.trace_faults()
        self.trace.emit("planner_failure", mission=number, reason=a.stop.reason.removeprefix("planner failure: "),
                        then="reset to a waypoint")
        return reset(room, k, number)

    def _between_missions(self, room: Room, k: Knowledge, number: int) -> Knowledge:
        """Run the empowering plans the concurrent task has prepared (W = Later)."""
        for planned, what in room.later.take():
            planned = room.checked(planned)
            if isinstance(planned, Stop):
                self.trace.emit("planner_failure", mission=number, reason=planned.reason, then="not unlocked")
                continue
            if not planned.found or self.executor.check(planned.plan, k, None) is not None:
                continue  # nothing to run, or the world moved on since it was prepared
            before = k.visible
            k, _ = run_empowering(room, k, number, planned, f"prepared concurrently for {what}")
            if k.switch_off & k.visible:  # D = Current for a capability gained later
                k = k.with_switch_off(k.switch_off | (k.visible - before))
        return k

    def _observe_all(self, room: Room, k: Knowledge, mission: Mission | None = None) -> State:
        """The agent's picture at a mission start: what it was told (the problem's initial
        state at first, its static facts later: the world has moved on), what it learned,
        where the mission starts when it names a start, what it sees.  A clairvoyant agent
        is told the true world too: the scenario's world facts are part of its told facts."""
        init = self.scenario.problem.init + (self.scenario.world_facts if room.mechanisms.clairvoyant else ())
        first = not any(a.predicate in self.fluents for a in k.belief)  # recalled facts are static
        told = frozenset(a for a in init if first or a.predicate not in self.fluents)
        belief = told | k.belief
        if mission is not None:
            belief = self.scenario.start_state(mission, belief)
        return room.sensed(k.with_belief(belief)).belief
