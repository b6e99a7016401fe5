"""Assess: the first stage of the hazard response.

The Analyzer identifies the deviation (with --hazards learn, after the learner has
generalised it), the hazard is recorded in the history once, with what it was, the
belief after it is the consequence, its schema is planned around from now on, and the
class's response is escalated when it struck again at a source the agent knew.
"""

from __future__ import annotations

from dataclasses import replace

from .acting import remember
from .analyzer import Assessment
from .executor import Execution
from .knowledge import HazardRecord, Knowledge, Response
from .learning import learn_and_assess
from .room import Room
from .trace import atoms


def assessed(room: Room, k: Knowledge, number: int, ex: Execution) -> tuple[Knowledge, Assessment]:
    """The Analyzer's assessment of the deviation ``ex`` stopped at, recorded in the Knowledge."""
    if room.learning:
        k, a = learn_and_assess(room, k, number, ex)
    else:
        a = assessment(room, k, ex)
    return record(room, k, number, ex, a), a


def assessment(room: Room, k: Knowledge, ex: Execution) -> Assessment:
    if room.mechanisms.identifies:
        a = room.analyzers.of(k.authored).assess(k, ex.observation, room.fluents)
        if a.response > Response.ROBUST and not room.mechanisms.unlocking:  # nothing to unlock: robust stays
            a = replace(a, response=Response.ROBUST)
        return a
    o = ex.observation
    return Assessment(None, None, (), room.options.recommendation, True, None, o.actual)


def record(room: Room, k: Knowledge, number: int, ex: Execution, a: Assessment) -> Knowledge:
    """What the hazard was, where, and how hard to push back from now on: the history's
    record, the belief after it, the hazard planned around, the escalation."""
    o, step = ex.observation, ex.steps - 1
    hazard_class = k.authored.hazard(a.schema).hazard_class if a.schema else None
    rec = HazardRecord(o.expected, o.actual, step, o.action, number, a.schema, hazard_class,
                       a.identified.source_facts if a.identified else frozenset(), cost=o.cost)
    k = k.record(rec).with_belief(a.belief)
    strike = room.env.last_strike
    room.trace.emit("hazard", mission=number, step=step, action=str(o.action),
                    expected=atoms(o.expected, room.fluents), actual=atoms(room.env.state, room.fluents),
                    observed=atoms(o.atoms, room.fluents), hazard=a.schema, hazard_class=hazard_class,
                    class_known=bool(a.schema and k.learned_class(a.schema)), recurring=a.recurring,
                    source=atoms(o.before, room.fluents), camera=atoms(o.camera),
                    inferred=atoms(a.identified.inferred) if a.identified else [],
                    **({"injected": True} if strike is not None and strike.injected else {}),
                    **({"cost_violation": {"expected": o.cost[0], "executed": o.cost[1]}}
                       if o.cost is not None else {}))
    if a.schema:
        k = plan_around(room, k, (a.schema,), f"{a.schema} struck")
    if a.hazard_class and a.response > k.response(a.hazard_class):
        room.trace.emit("escalation", mission=number, step=step, hazard=a.schema, hazard_class=a.hazard_class,
                        **{"from": k.response(a.hazard_class).name.lower()}, to=a.response.name.lower(),
                        reason=f"{a.schema} struck again at a known source")
        k = k.escalate(a.hazard_class, a.response)
    remember(room, k, number)
    return k


def plan_around(room: Room, k: Knowledge, schemas, reason: str) -> Knowledge:
    """The hazards ``schemas`` met (or of a met class): from now on, in their area, their
    triggers are not used where they strike (domain knowledge, the paper's "MOVE and TURN
    cannot be used in the oil spill": ``Planner.forbidden``)."""
    for name in sorted(set(schemas) - k.avoid):
        k = k.plan_around(name)
    return k
