"""Executor (E of MAPE-K): runs a plan step by step with the Monitor.

A plan is validated before its first step, by the validator ``afplan plan`` uses,
against the compiled task of the agent's model (every action gated by its visibility
predicate, the belief as initial state).  After each action the Monitor checks the
world; on a deviation the Executor halts and hands the Monitor's observation back in the
``Execution`` -- the Analyzer says what it was, the response records it.  The Monitor is
also given the step's executed cost (the environment's) beside the cost the agent's
model expects of it: a cost violation is a hazard like any other.  What an empowering
step makes visible, and what a hazard sets or clears, is traced here as visibility
events.  It also executes *reset*.

On FF-Replan's all-outcomes plans (``outcomes``) a step may be a hazard's outcome: the
Executor takes its trigger's step and expects the hazard's outcome instead, and expects an
unrestricted hazard's outcome after the step before it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..authoring.compiler import ActionSet, OutcomeAction, compile_task
from ..authoring.scenario import override
from ..environment import Strike
from ..environment.world import World
from ..errors import InternalError
from ..pddl import model as m
from ..pddl.semantics import Semantics
from ..planning.plans import Plan, Step
from ..planning.validate import Validation, validate
from .knowledge import Knowledge
from .monitor import Monitor, Observation, merge
from .planner import GameMemo
from .trace import Trace, atoms

@dataclass(frozen=True)
class Execution:
    """The outcome of running a plan: how far it got, and why it stopped."""

    knowledge: Knowledge
    steps: int  # steps carried out
    completed: bool  # every step done and the goal (if any) observed to hold
    observation: Observation | None = None  # the deviation, when a hazard halted the plan (at step ``steps`` - 1)


class InvalidPlan(InternalError):
    """A plan that does not hold in the agent's model: never executed."""


class Executor:
    def __init__(self, environment: World, monitor: Monitor, semantics: Semantics, trace: Trace,
                 fluents: set[str], memo: GameMemo | None = None, outcomes: tuple[OutcomeAction, ...] = ()):
        self.env = environment
        self.monitor = monitor
        self.semantics = semantics
        self.trace = trace
        self.fluents = fluents
        self.memo = GameMemo() if memo is None else memo  # the Planner's: shared by the games on one problem
        # --hazards learn: told of every step that went as expected (knowledge, belief before, step)
        self.on_quiet: Callable[[Knowledge, frozenset, Step], Knowledge] | None = None
        # FF-Replan: a plan's steps may be hazards' outcomes (``semantics`` knows their actions)
        self.outcomes = {o.action.name: o for o in outcomes}
        self.action_set = ActionSet.ALL_OUTCOMES if outcomes else ActionSet.COSTS

    def check(self, plan: Plan, knowledge: Knowledge, goal: m.Formula | None) -> str | None:
        """Validate ``plan`` from the belief: each step visible (or empowering) and applicable.
        None when it is valid, else why not.

        The same plan from the same belief, visible set and goal has the same verdict: it is
        validated once per game memo."""
        goal = m.TRUE if goal is None else goal
        key = (self.action_set, knowledge.visible, knowledge.belief, goal, plan.steps)
        checks = self.memo.checks
        if key not in checks:
            self.memo.keep(checks, key, self._verdict(plan, knowledge, goal))
        return checks[key]

    def _verdict(self, plan: Plan, knowledge: Knowledge, goal: m.Formula) -> str | None:
        """None when ``plan`` is valid against the compiled task of the agent's model, else why not."""
        task = compile_task(knowledge.authored, knowledge.problem, self.action_set, visible=knowledge.visible,
                            init=knowledge.belief, goal=goal, project=False)
        found = validate(task.domain, task.problem, plan)
        return None if found.valid else _wording(found, plan, knowledge)

    def run(self, plan: Plan, knowledge: Knowledge, mission: int, goal: m.Formula | None) -> Execution:
        """Execute ``plan``; it must be valid (``check``): the Planner made it from this Knowledge."""
        why = self.check(plan, knowledge, goal)
        if why is not None:
            raise InvalidPlan(f"the agent was about to execute a plan its own model refuses: {why}")
        for i, step in enumerate(plan.steps):
            if self._after_a_step(step):  # expected with the step before it
                continue
            before = knowledge.belief
            j, expected, cost = self._predicted(plan, i, before)
            taken = self._taken(step)
            strike = self.env.execute(taken)
            expects = [self.outcomes[s.action].hazard for s in plan.steps[i:j] if s.action in self.outcomes]
            self.trace.emit("step", mission=mission, index=i, action=str(taken),
                            state=atoms(self.env.state, self.fluents),
                            **({"injected": strike.hazard} if strike is not None and strike.injected else {}),
                            **({"outcomes": expects} if expects else {}))
            knowledge = self._visibility_of_step(knowledge, taken, strike)
            nxt = self._taken(plan.steps[j]) if j < len(plan.steps) else None
            seen = self.monitor.after_step(self.env.state, knowledge.visible_actions(), before, taken,
                                           expected, nxt, (cost, self.env.step_cost))
            if seen.deviation:
                return Execution(knowledge, j, False, seen)
            knowledge = knowledge.with_belief(seen.actual)
            if self.on_quiet is not None:
                knowledge = self.on_quiet(knowledge, before, taken)
        done = goal is None or self.semantics.holds(goal, knowledge.belief, {})
        return Execution(knowledge, len(plan.steps), done)

    def _predicted(self, plan: Plan, i: int, before) -> tuple[int, frozenset, float]:
        """What the plan predicts after its step ``i`` and the unrestricted hazards' outcomes it
        counts on after that step: the index past them, the state, the cost."""
        predicted = self.semantics.apply(plan.steps[i].action, plan.steps[i].args, before)
        j, expected, cost = i + 1, predicted.state, predicted.cost
        while j < len(plan.steps) and self._after_a_step(plan.steps[j]):
            after = self.semantics.apply(plan.steps[j].action, plan.steps[j].args, expected)
            j, expected, cost = j + 1, after.state, cost + after.cost
        return j, expected, cost

    def agent_steps(self, steps: tuple[Step, ...]) -> int:
        """How many of a plan's ``steps`` are the agent's (an unrestricted hazard's outcome is not)."""
        return sum(not self._after_a_step(s) for s in steps)

    def _after_a_step(self, step: Step) -> bool:
        """Is ``step`` an unrestricted hazard's outcome (FF-Replan: it strikes after a step)?"""
        o = self.outcomes.get(step.action)
        return o is not None and o.trigger is None

    def _taken(self, step: Step) -> Step:
        """The agent's step for a plan step: a triggered hazard's outcome is its trigger's step."""
        o = self.outcomes.get(step.action)
        if o is None:
            return step
        action, args = o.trigger_step(step.args)
        return Step(action, args)

    def _visibility_of_step(self, knowledge: Knowledge, step, strike: Strike | None) -> Knowledge:
        """What an empowering step made visible, and what a hazard set or cleared (opportunistic gain)."""
        if strike is None or strike.trigger is None:  # a triggered hazard struck instead of the step
            for pred in knowledge.authored.made_visible_by(step.action):
                knowledge = self.set_visibility(knowledge, pred, True, "empowering", f"executed {step}")
        for pred, on in (strike.visibility if strike is not None else ()):
            knowledge = self.set_visibility(knowledge, pred, on, "hazard", f"{strike.hazard} struck")
        return knowledge

    def set_visibility(self, knowledge: Knowledge, pred: str, on: bool, cause: str, reason: str) -> Knowledge:
        """Switch a visibility predicate on or off, traced (nothing happens if it already is)."""
        if (pred in knowledge.visible) == on:
            return knowledge
        self.trace.emit("visibility", predicate=pred, on=on, cause=cause, reason=reason)
        return knowledge.with_visibility(pred, on)

    def reset(self, knowledge: Knowledge, waypoint: str | None) -> tuple[Knowledge, str | None]:
        """Execute reset; the agent knows where it leads, and observes the rest."""
        wp = self.env.reset(waypoint)
        facts = wp.facts if wp is not None else tuple(self.env.scenario.problem.init)
        observation = self.monitor.observe(self.env.state, knowledge.visible_actions())
        belief = merge(override(knowledge.belief, facts), observation)
        return knowledge.with_belief(belief), (wp.name if wp is not None else None)


def _wording(found: Validation, plan: Plan, knowledge: Knowledge) -> str:
    """The validator's finding, said in the agent's terms: a gated step is "not visible"."""
    i = found.failed_step
    if i is None:
        return found.message
    step = plan.steps[i]
    try:
        role = knowledge.authored.role(step.action)
    except KeyError:
        return f"step {i + 1} {step}: unknown action"
    if role.visibility and m.Atom(role.visibility) not in found.path[i]:
        return f"step {i + 1} {step}: '{step.action}' is not visible"
    return found.message
