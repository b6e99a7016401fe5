"""Acting in the agent room: running and tracing the plans the stages decide on.

The plan events every stage emits, empowering plans run with the Executor, reset to a
waypoint, and writing what the agent learned to its memory.
"""

from __future__ import annotations

from dataclasses import replace

from .executor import Execution
from .knowledge import Knowledge
from .planner import Planned
from .room import Room
from .trace import atoms


def remember(room: Room, k: Knowledge, number: int) -> None:
    """Write what the agent has learned and the memory does not hold yet."""
    if room.memory is None or not room.mechanisms.learns:
        return
    new = room.memory.remember(k, room.start_visible, number)
    if new:
        room.trace.emit("remembered", mission=number, facts=[{"kind": f.kind, "key": f.key} for f in new])


def reset(room: Room, k: Knowledge, number: int) -> Knowledge:
    k, waypoint = room.executor.reset(k, None)
    room.trace.emit("reset", mission=number, waypoint=waypoint, state=atoms(room.env.state, room.fluents))
    return k


def run_empowering(room: Room, k: Knowledge, number: int, planned: Planned,
                   note: str = "") -> tuple[Knowledge, Execution]:
    """Trace and execute an empowering plan; the internal goals it achieved are dropped.
    When its last step is done and the only deviation is in what the new sensors see (a
    learned hazard's effect guessed the fine position), that is a better belief, not a hazard."""
    emit_plan(room, number, "empower", planned, note=note)
    ex = room.executor.run(planned.plan, k, number, None)
    o = ex.observation
    if o is not None and ex.steps == len(planned.plan) and room.monitor.newly_sensed(k.visible_actions(), o):
        ex = replace(ex, knowledge=ex.knowledge.with_belief(o.actual), completed=True, observation=None)
    done = ex.knowledge
    return done.with_internal_goals(done.internal_goals - done.visible), ex


def emit_plan(room: Room, number: int, purpose: str, planned: Planned, note: str = "") -> None:
    room.trace.emit("plan", mission=number, purpose=purpose, actions=[str(x) for x in planned.plan.steps],
                    visible=list(planned.visible_actions),
                    mode=planned.guarantee.value if planned.guarantee else None,
                    cost=planned.plan.cost, hidden_steps=planned.hidden_steps, engine=planned.engine,
                    note=note, planner_s=round(planned.planner_s, 4), route=planned.route,
                    **({"forbidden": {h: list(t) for h, t in planned.forbidden}} if planned.forbidden else {}),
                    **({"hazard_bound": planned.hazard_bound} if room.learning else {}))
