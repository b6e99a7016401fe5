"""Executor (E of MAPE-K): runs a plan step by step with the Monitor.

A plan is validated against the agent's model before its first step.  Before
each action the Monitor checks the world; on a hazard the Executor halts and
returns it to the Manager, who appends it to the history.  The Manager may
also ask it to stop early (``interrupt``), e.g. when the robot has left a
spill and MOVE and TURN can be used again.  It also executes *reset*.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..authoring.declarations import Partition
from ..environment import Environment, Strike
from ..pddl import model as m
from ..pddl.semantics import Semantics, State
from ..planning.plan import Plan
from ..authoring.scenario import override
from .trace import Trace, atoms
from .knowledge import HazardRecord, Knowledge
from .monitor import Monitor, Observation


@dataclass(frozen=True)
class Execution:
    knowledge: Knowledge
    steps: int  # steps carried out
    completed: bool  # every step done and the goal (if any) observed to hold
    hazard: HazardRecord | None = None
    before: State | None = None  # the belief just before the step whose outcome was unexpected
    observation: Observation | None = None
    interrupted: bool = False


class InvalidPlan(Exception):
    """A plan that does not hold in the agent's model: never executed."""


class Executor:
    def __init__(self, environment: Environment, monitor: Monitor, semantics: Semantics, trace: Trace,
                 fluents: set[str]):
        self.env = environment
        self.monitor = monitor
        self.semantics = semantics
        self.trace = trace
        self.fluents = fluents

    def check(self, plan: Plan, knowledge: Knowledge, goal: m.Formula | None) -> None:
        """Validate ``plan`` from the belief: each step visible (or empowering) and applicable."""
        roles = {r.action: r for r in knowledge.authored.roles}
        state = knowledge.belief
        visible = set(knowledge.visible)
        for i, step in enumerate(plan.steps):
            role = roles.get(step.action)
            if role is None:
                raise InvalidPlan(f"step {i + 1} {step}: unknown action")
            if role.partition is not Partition.EMPOWERING and role.visibility not in visible:
                raise InvalidPlan(f"step {i + 1} {step}: '{step.action}' is not visible")
            if not self.semantics.applicable(step.action, step.args, state):
                raise InvalidPlan(f"step {i + 1} {step}: precondition does not hold")
            state = self.semantics.apply(step.action, step.args, state).state
            if role.partition is Partition.EMPOWERING:
                visible |= {roles[t].visibility for t in role.makes_visible}
        if goal is not None and not self.semantics.holds(goal, state, {}):
            raise InvalidPlan("the goal does not hold after the plan")

    def run(self, plan: Plan, knowledge: Knowledge, mission: int, goal: m.Formula | None,
            on_visibility: Callable[[Knowledge, str, bool, str, str], Knowledge],
            interrupt: Callable[[Knowledge], bool] | None = None) -> Execution:
        self.check(plan, knowledge, goal)
        roles = {r.action: r for r in knowledge.authored.roles}
        for i, step in enumerate(plan.steps):
            before = knowledge.belief
            expected = self.semantics.apply(step.action, step.args, before).state
            strike = self.env.execute(step)
            self.trace.emit("step", mission=mission, index=i, action=str(step),
                            state=atoms(self.env.state, self.fluents))
            role = roles[step.action]
            if role.partition is Partition.EMPOWERING:
                for t in role.makes_visible:
                    knowledge = on_visibility(knowledge, roles[t].visibility, True, "empowering",
                                              f"executed {step}")
            if strike is not None:
                knowledge = self._gains(knowledge, strike, on_visibility)
            observation = self.monitor.observe(self.env.state, knowledge.visible_actions())
            nxt = plan.steps[i + 1] if i + 1 < len(plan.steps) else None
            if not self.monitor.consistent(expected, observation, nxt):
                record = HazardRecord(expected, Monitor.merge(expected, observation), i, step, mission)
                return Execution(knowledge.record(record), i + 1, False, record, before, observation)
            knowledge = knowledge.with_belief(Monitor.merge(expected, observation))
            if interrupt is not None and nxt is not None and interrupt(knowledge):
                return Execution(knowledge, i + 1, False, interrupted=True)
        done = goal is None or self.semantics.holds(goal, knowledge.belief, {})
        return Execution(knowledge, len(plan.steps), done)

    def _gains(self, knowledge: Knowledge, strike: Strike, on_visibility) -> Knowledge:
        """Opportunistic gain: visibility a hazard itself set or cleared."""
        for pred, on in strike.visibility:
            knowledge = on_visibility(knowledge, pred, on, "hazard", f"{strike.hazard} struck")
        return knowledge

    def reset(self, knowledge: Knowledge, waypoint: str | None) -> tuple[Knowledge, str | None]:
        """Execute reset; the agent knows where it leads, and observes the rest."""
        wp = self.env.reset(waypoint)
        facts = wp.facts if wp is not None else tuple(self.env.scenario.problem.init)
        observation = self.monitor.observe(self.env.state, knowledge.visible_actions())
        belief = Monitor.merge(override(knowledge.belief, facts), observation)
        return knowledge.with_belief(belief), (wp.name if wp is not None else None)
