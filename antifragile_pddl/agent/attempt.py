"""One attempt at a mission: step 1 (a new goal), then execute and respond to hazards.

The attempt plans for the goal (improving first when the visible actions cannot reach
it), prepares the recoveries from the known sources its plan passes (contingencies),
and runs its legs with the Executor; a hazard goes through the response pipeline
(``response.respond``), which returns the legs to go on with or a ``Stop``.  Whatever
ends it, the ``Attempt`` keeps what it cost and what it learned.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

from ..authoring.policy import Mode
from ..pddl import model as m
from ..planning.plans import Plan
from .acting import emit_plan
from .assess import assessed
from .knowledge import Knowledge, Response
from .planner import Guarantee, Planned, hazard_bound
from .response import Situation, improve, respond
from .room import Room, Stop
from .strategy import EarlierPlan, Leg, legs


@dataclass(frozen=True)
class Attempt:
    """One attempt at a mission: what it cost and learned, and the Stop that ended it (None: achieved)."""

    knowledge: Knowledge
    steps: int = 0
    cost: float = 0.0
    hazards: int = 0
    stop: Stop | None = None


@dataclass
class _Tally:
    steps: int = 0
    cost: float = 0.0
    hazards: int = 0

    def ended(self, k: Knowledge, stop: Stop | None = None) -> Attempt:
        return Attempt(k, self.steps, self.cost, self.hazards, stop)


def attempt(room: Room, k: Knowledge, number: int, goal: m.Formula) -> Attempt:
    """Plan for ``goal``, then execute, responding to every hazard, until it holds or a Stop."""
    k, first = plan_new_goal(room, k, number, goal)
    if isinstance(first, Stop):
        return Attempt(k, stop=first)
    earlier = EarlierPlan(first.plan, tuple(room.planner.path(k.belief, first.plan)))
    prepare_contingencies(room, k, number, goal, earlier)
    todo, tally = [Leg("goal", goal, first.plan)], _Tally()
    reached, on_earlier = 0, True  # the last index of the earlier plan the agent has been on
    while todo:
        leg, before = todo[0], k.belief
        ex = room.executor.run(leg.plan, k, number, leg.target if leg.purpose != "continue" else None)
        k = ex.knowledge
        tally.steps += room.executor.agent_steps(leg.plan.steps[:ex.steps])
        tally.cost += room.planner.cost(before, Plan(leg.plan.steps[:ex.steps]))
        reached += ex.steps if on_earlier else 0
        if ex.observation is None:
            if not ex.completed:
                return tally.ended(k, Stop("the plan ran to its end but the agent does not see the goal hold"))
            k, todo = next_leg(room, k, number, goal, todo)
            if isinstance(todo, Stop):
                return tally.ended(k, todo)
            on_earlier = bool(todo) and todo[0].purpose == "continue"
            if on_earlier:
                reached = len(earlier.plan) - len(todo[0].plan)
            continue
        tally.hazards += 1
        stop = _no_response(room, tally.hazards)
        if stop is not None:
            k, _ = assessed(room, k, number, ex)  # traced as every hazard is
            return tally.ended(k, _why_no_way(room, k, goal, stop))
        s = Situation(number, goal, room.options.recommendation, execution=ex, earlier=earlier, reached=reached)
        k, todo = respond(room, k, s)
        if isinstance(todo, Stop):
            return tally.ended(k, todo)
        on_earlier = False
    if not room.env.achieved(goal):
        return tally.ended(k, Stop("the plan ran to its end but the goal does not hold in the world"))
    room.trace.emit("goal_achieved", mission=number, steps=tally.steps, cost=tally.cost, hazards=tally.hazards)
    return tally.ended(goal_achieved(room, k))


def _no_response(room: Room, hazards: int) -> Stop | None:
    """Why the agent does not respond to its ``hazards``-th hazard of the attempt, if it does not."""
    if not room.mechanisms.replans:
        return Stop("a deviation from its only plan (plan-once never replans)")
    if hazards > room.options.max_hazards:
        return Stop(f"{hazards} hazards in one mission (max_hazards = {room.options.max_hazards}): "
                    "external support needed")
    return None


def _why_no_way(room: Room, k: Knowledge, goal: m.Formula, stop: Stop) -> Stop:
    """Past max_hazards: say whether a plan avoiding every known source exists even with every
    hidden action (when none does, the hazards strike again and again: the analysis's "no
    robust unlock set"; hazards that strike every time leave no way on)."""
    if not room.mechanisms.replans or not room.mechanisms.robust:
        return stop
    found = room.checked(room.planner.fewest_hidden(k, k.belief, goal, Mode.ROBUST))
    if isinstance(found, Stop) or found.guarantee is Guarantee.ROBUST:
        return stop
    return replace(stop, reason=f"{stop.reason}: no plan avoids the known hazard sources, even with every "
                                "hidden action")


def plan_new_goal(room: Room, k: Knowledge, number: int, goal: m.Formula) -> tuple[Knowledge, Planned | Stop]:
    """Step 1: plan with the visible actions; without a plan -- or with only one a known hazard
    makes fragile (best effort) -- improve as in 2(a)-(d) first, avoiding the known sources,
    and fall back on the best-effort plan only when no improvement is found."""
    planned = room.checked(room.planner.plan(k, k.belief, goal, mode(room, k)))
    if isinstance(planned, Stop):
        return k, planned
    if planned.found and (planned.guarantee is not Guarantee.BEST_EFFORT or not room.mechanisms.unlocking):
        emit_plan(room, number, "mission", planned)
        return k, planned
    if not room.mechanisms.unlocking:
        return k, Stop("no plan with the visible actions")
    rec = room.options.recommendation
    if planned.found:  # the visible plans cross known sources fatally: unlock what avoids them
        rec = replace(rec, mode=Mode.ROBUST)
    improved, out = improve(room, k, Situation(number, goal, rec))
    if isinstance(out, Stop) and planned.found and not out.planner and not out.reset:
        emit_plan(room, number, "mission", planned, note=f"best effort: {out.reason}")
        return k, planned
    return improved, out


def mode(room: Room, k: Knowledge) -> Mode | None:
    """The mode of plans for a new goal or leg: robust once some class is handled robustly or
    escalated to robust; else the handled classes' (resilient), else the recommendation's
    when it says robust, else none (the Planner's order: resilient, then robust)."""
    if any(r >= Response.ROBUST for _, r in k.escalation):
        return Mode.ROBUST
    if k.classes:
        return Mode.ROBUST if any(c.recommendation.mode is Mode.ROBUST for c in k.classes) else Mode.RESILIENT
    return Mode.ROBUST if room.options.recommendation.mode is Mode.ROBUST else None


def next_leg(room: Room, k: Knowledge, number: int, goal: m.Formula,
             todo: list[Leg]) -> tuple[Knowledge, list[Leg] | Stop]:
    """After a leg ran to its end: the next one, planned (or checked, if it is the rest of the earlier plan)."""
    rest = todo[1:]
    if not rest:
        return k, rest
    k, leg = planned_leg(room, k, number, rest[0], goal)
    return (k, leg) if isinstance(leg, Stop) else (k, [leg, *rest[1:]])


def planned_leg(room: Room, k: Knowledge, number: int, leg: Leg, goal: m.Formula) -> tuple[Knowledge, Leg | Stop]:
    if leg.purpose == "continue":
        if room.executor.check(leg.plan, k, None) is None:
            room.trace.emit("plan", mission=number, purpose="continue", actions=[str(s) for s in leg.plan.steps],
                            visible=list(k.visible_actions()), mode="earlier plan",
                            cost=room.planner.cost(k.belief, leg.plan), hidden_steps=0, engine="",
                            note="the rest of the earlier plan", planner_s=0.0, route="earlier-plan",
                            **({"hazard_bound": hazard_bound(k)} if room.learning else {}))
            return k, leg
        leg = Leg("goal", goal)  # the world moved on (new capabilities, new knowledge): plan afresh
    planned = room.checked(room.planner.plan(k, k.belief, leg.target, mode(room, k)))
    if isinstance(planned, Stop):
        return k, planned
    if not planned.found:
        return k, Stop(f"no plan for the {leg.purpose} leg")
    emit_plan(room, number, f"recovery:{leg.purpose}", planned)
    return k, Leg(leg.purpose, leg.target, planned.plan)


def prepare_contingencies(room: Room, k: Knowledge, number: int, goal: m.Formula, earlier: EarlierPlan) -> None:
    """Where the plan passes a known hazard source, plan the recovery now, so that reacting
    is a lookup: the replan after a known source strikes again (robust, no fallback, to the
    strategy's first target from where the hazard leaves the agent)."""
    hazards = k.hazards_to_avoid()
    if not room.mechanisms.contingencies or not hazards:
        return
    start, prepared = time.perf_counter(), 0
    for i, s in enumerate(earlier.states):
        nxt = earlier.plan.steps[i] if i < len(earlier.plan.steps) else None
        for t in room.planner.consequences(k, s, nxt):
            todo = legs(room.options.strategy, goal, earlier, i, hazards, room.semantics, room.fluents, t)
            room.planner.plan(k.with_belief(t), t, todo[0].target, Mode.ROBUST, fallback=False)
            prepared += 1
    if prepared:
        room.trace_faults()
        room.trace.emit("contingencies", mission=number, prepared=prepared,
                        planner_s=round(time.perf_counter() - start, 4))


def goal_achieved(room: Room, k: Knowledge) -> Knowledge:
    """(d) D = Current: what was unlocked for this goal is switched off now that it holds."""
    for pred in sorted(k.switch_off):
        if pred in k.visible:
            k = room.executor.set_visibility(k, pred, False, "manager", "D=current: the goal is achieved")
    return k.with_switch_off(frozenset())
