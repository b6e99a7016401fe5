"""The hazard response, and the improvement a new goal may need, as a pipeline of stages.

The paper's step 2, in order (docs/agent.md has the diagram):

    assess -> plan within the visible actions -> Pred_v(h) -> unlock (now or later) -> replan

Each stage is a function ``(room, knowledge, situation) -> (knowledge, outcome)`` whose
outcome is the situation for the next stage, a plan the Planner stands behind
(``Planned``: the response is over) or a ``Stop`` saying why the attempt ends -- a
planner failure among them, carrying the Knowledge learned up to it.  ``respond`` runs
them for a hazard; ``improve`` runs the last three for a new goal with no plan within the
visible actions (step 1).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..authoring.declarations import Partition
from ..authoring.policy import Duration, Recommendation, Timing
from ..pddl import model as m
from .acting import emit_plan, remember, reset, run_empowering
from .analyzer import Assessment
from .assess import assessed, plan_around
from .executor import Execution
from .knowledge import Knowledge, LearnedClass, Response
from .planner import Guarantee, Planned
from .room import Room, Stop
from .strategy import EarlierPlan, Leg, legs


@dataclass(frozen=True)
class Situation:
    """What the response knows so far: the mission, the hazard and what the stages found."""

    number: int
    goal: m.Formula
    recommendation: Recommendation
    todo: tuple[Leg, ...] = ()  # the strategy's legs (none: plan for the goal)
    execution: Execution | None = None  # the execution a hazard halted (None: a new goal)
    earlier: EarlierPlan | None = None
    reached: int = 0  # the last index of the earlier plan the agent has been on
    assessment: Assessment | None = None
    pred_v: frozenset[str] = frozenset()

    @property
    def target(self) -> m.Formula:
        return self.todo[0].target if self.todo else self.goal

    @property
    def purpose(self) -> str:
        return f"recovery:{self.todo[0].purpose}" if self.todo else "mission"

    def legs_with(self, planned: Planned) -> list[Leg]:
        if not self.todo:
            return [Leg("goal", self.goal, planned.plan)]
        return [Leg(self.todo[0].purpose, self.todo[0].target, planned.plan), *self.todo[1:]]


Outcome = Situation | Planned | Stop


def respond(room: Room, k: Knowledge, s: Situation) -> tuple[Knowledge, list[Leg] | Stop]:
    """Step 2: a hazard halted ``s.execution``; the legs to go on with, or why not."""
    for stage in (assess, within_visible, pred_v, unlock, replan):
        k, out = stage(room, k, s)
        if isinstance(out, Stop):
            return k, out
        if isinstance(out, Planned):
            return k, s.legs_with(out)
        s = out
    raise AssertionError("replan always ends the response")


def improve(room: Room, k: Knowledge, s: Situation) -> tuple[Knowledge, Planned | Stop]:
    """Steps (a)-(d) for a new goal the visible actions cannot reach."""
    for stage in (pred_v, unlock, replan):
        k, out = stage(room, k, s)
        if not isinstance(out, Situation):
            return k, out
        s = out
    raise AssertionError("replan always ends the improvement")


# ================================================================ assess


def assess(room: Room, k: Knowledge, s: Situation) -> tuple[Knowledge, Outcome]:
    """Identify the hazard (learning its schema, with --hazards learn), record it, escalate;
    then the strategy's legs from where it left the agent."""
    k, a = assessed(room, k, s.number, s.execution)
    strategy = room.options.strategy
    todo = legs(strategy, s.goal, s.earlier, s.reached, k.hazards_to_avoid(), room.semantics, room.fluents,
                k.belief)
    return k, replace(s, assessment=a, todo=tuple(todo), recommendation=a.recommendation)


# ================================================================ within the visible actions


def within_visible(room: Room, k: Knowledge, s: Situation) -> tuple[Knowledge, Outcome]:
    """First look for a plan within the current visible actions that copes (robust first
    when M = Robust; robust only once escalated; none once escalated to unlocking)."""
    a = s.assessment
    if a.response < Response.UNLOCK:
        strict = a.response >= Response.ROBUST
        planned = room.checked(room.planner.plan(k, k.belief, s.target, a.recommendation.mode, fallback=not strict))
        if isinstance(planned, Stop):
            return k, planned
        if planned.found and (planned.guarantee is not Guarantee.BEST_EFFORT or not room.mechanisms.unlocking):
            emit_plan(room, s.number, s.purpose, planned, note="within the visible actions")
            return k, planned
    if not room.mechanisms.unlocking:  # nothing to unlock: no robust way left, any way on rather than none
        planned = room.checked(room.planner.plan(k, k.belief, s.target, a.recommendation.mode))
        if isinstance(planned, Stop) or not planned.found:
            planned = room.checked(room.planner.plan(k, k.belief, s.target, a.recommendation.mode, hide=False))
        if isinstance(planned, Stop):
            return k, planned
        if planned.found:
            emit_plan(room, s.number, s.purpose, planned, note="within the visible actions")
            return k, planned
        return k, Stop("no plan with the visible actions after the hazard")
    rec = a.recommendation
    room.trace.emit("analysis", mission=s.number, hazard=a.schema, hazard_class=a.hazard_class, fresh=a.fresh,
                    handle=list(a.handle), when=rec.when.value, duration=rec.duration.value, mode=rec.mode.value,
                    response=a.response.name.lower(), visibility=sorted(a.learned.visibility) if a.learned else None)
    return k, s


# ================================================================ (a) Pred_v(h)


def pred_v(room: Room, k: Knowledge, s: Situation) -> tuple[Knowledge, Outcome]:
    """(a) Pred_v(h): the learned class's, or from a fewest-hidden plan for every mission so far."""
    a, rec = s.assessment, s.recommendation
    if a is not None and a.learned is not None and a.learned.visibility - k.visible and a.response < Response.UNLOCK:
        return k, replace(s, pred_v=a.learned.visibility)  # the class is known: no fresh analysis
    # (the class's Pred_v(h) already visible and no plan within it: a fresh analysis)
    found = room.checked(room.planner.fewest_hidden(k, k.belief, s.target, rec.mode))
    if not isinstance(found, Stop) and not found.found and found.forbidden:  # the only way takes a trigger there
        found = room.checked(room.planner.fewest_hidden(k, k.belief, s.target, rec.mode, hide=False))
    if not isinstance(found, Stop) and not found.found and room.learning:
        # a hazard nobody declared leaves what the visible actions' sensors cannot see
        # unknown (the robot's fine position): sense with every capability, then look again
        k, sensed = sense_more(room, k, s.number)
        if isinstance(sensed, Stop):
            return k, sensed
        if sensed:
            found = room.checked(room.planner.fewest_hidden(k, k.belief, s.target, rec.mode))
    if isinstance(found, Stop):
        return k, found
    if not found.found:
        # with every hidden action no plan: no unlock set helps, the analysis's "pathological"
        return k, Stop("external support needed: no plan even with every hidden action: the agent cannot "
                       "obtain any unlock set that helps from here")
    needed, scope = for_all_missions(room, k, hidden_visibility(k, found), rec)
    if isinstance(needed, Stop):
        return k, needed
    emit_plan(room, s.number, "fewest-hidden", found,
              note=f"not executed: it names Pred_v(h) = {', '.join(sorted(needed)) or 'nothing'} ({scope})")
    if a is not None and a.identified is not None:
        k = plan_around(room, k, a.handle, f"of the class '{a.hazard_class}' of {a.schema}")
        k = k.learn_class(LearnedClass(a.hazard_class, frozenset(a.handle), rec, frozenset(needed)))
        remember(room, k, s.number)
    return k, replace(s, pred_v=needed)


def hidden_visibility(k: Knowledge, planned: Planned) -> frozenset[str]:
    """The visibility predicates of the hidden actions a plan uses."""
    return frozenset(k.authored.role(step.action).visibility for step in planned.plan.steps
                     if k.authored.role(step.action).partition is Partition.HIDDEN)


def for_all_missions(room: Room, k: Knowledge, pred: frozenset[str], rec: Recommendation):
    """Pred_v(h) that serves every mission so far, falling back to the current mission.

    The earlier missions are planned again from where they started, with what is known
    now; the visibility their fewest-hidden plans need is added.  If one of them has no
    plan even so, the current mission's Pred_v(h) stands alone."""
    earlier = k.missions_seen[:-1]
    if not earlier:
        return pred, "the current mission"
    union = set(pred)
    learned = frozenset(a for a in k.belief if a.predicate not in room.fluents)
    for start, goal in earlier:
        state = frozenset(a for a in start if a.predicate in room.fluents) | learned
        found = room.checked(room.planner.fewest_hidden(k, state, goal, rec.mode))
        if isinstance(found, Stop):
            return found, ""
        if not found.found:
            return pred, "the current mission: not every earlier mission can be served"
        union |= hidden_visibility(k, found)
    return frozenset(union), f"all {len(earlier) + 1} missions so far"


# ================================================================ (b), (c), (d) unlock


def unlock(room: Room, k: Knowledge, s: Situation) -> tuple[Knowledge, Outcome]:
    """Make Pred_v(h) visible: (c) now with empowering actions, or (b) later, after a reset;
    (d) for the current goal only when D = Current."""
    rec = s.recommendation
    needed = s.pred_v - k.visible
    k = k.with_internal_goals(k.internal_goals | needed)
    if not needed:
        return k, s
    if rec.when is Timing.LATER:
        return later(room, k, s.number, needed, rec)
    before = k.visible
    planned = room.checked(room.planner.empower(k, k.belief, needed))
    if isinstance(planned, Stop):
        return k, planned
    if not planned.found:
        return k, Stop(f"external support needed: no empowering plan achieves {sorted(needed)}")
    k, ex = run_empowering(room, k, s.number, planned)
    if not ex.completed:
        if ex.observation is not None:  # traced and learned from like any hazard
            k, _ = assessed(room, k, s.number, ex)
        return k, Stop("a hazard struck while empowering")
    if rec.duration is Duration.CURRENT:  # everything the empowering made visible
        k = k.with_switch_off(k.switch_off | needed | (k.visible - before))
    return k, s


def later(room: Room, k: Knowledge, number: int, needed: frozenset[str], rec: Recommendation):
    """(b) W = Later: reset now; a concurrent task plans to achieve Pred_v(h)."""
    k = reset(room, k, number)
    room.later.submit(room.planner.empower, k, k.belief, needed, what=",".join(sorted(needed)))
    if rec.duration is Duration.CURRENT:
        k = k.with_switch_off(k.switch_off | needed)
    return k, Stop("reset", reset=True)


# ================================================================ replan


def replan(room: Room, k: Knowledge, s: Situation) -> tuple[Knowledge, Planned | Stop]:
    """Plan again, with what the agent can now do and knows now."""
    a = s.assessment
    strict = a is not None and a.response >= Response.ROBUST
    planned = room.checked(room.planner.plan(k, k.belief, s.target, s.recommendation.mode, fallback=not strict))
    if not isinstance(planned, Stop) and not planned.found and strict:  # no robust way: any way on, rather than none
        planned = room.checked(room.planner.plan(k, k.belief, s.target, s.recommendation.mode))
    if not isinstance(planned, Stop) and not planned.found and planned.forbidden:  # never remove the only way on
        planned = room.checked(room.planner.plan(k, k.belief, s.target, s.recommendation.mode, hide=False))
    if isinstance(planned, Stop):
        return k, planned
    if not planned.found:
        return k, Stop("external support needed: no plan after making hidden actions visible")
    emit_plan(room, s.number, s.purpose, planned)
    return k, planned


def sense_more(room: Room, k: Knowledge, number: int) -> tuple[Knowledge, bool | Stop]:
    """Make every hidden action visible with the empowering actions, for the sensors that
    come with them (--hazards learn: what a learned hazard's effect does not say)."""
    authored = room.authored
    empowerable = {v for r in authored.roles for v in authored.made_visible_by(r.action)}
    needed = frozenset(v for v in authored.visibility_predicates if v not in k.visible and v in empowerable)
    if not needed:
        return k, False
    planned = room.checked(room.planner.empower(k, k.belief, needed))
    if isinstance(planned, Stop):
        return k, planned
    if not planned.found:
        return k, False
    k, ex = run_empowering(room, k, number, planned, "to sense what the learned hazard left unknown")
    if not ex.completed:
        if ex.observation is not None:
            k, _ = assessed(room, k, number, ex)
        return k, False
    return room.sensed(k), True
