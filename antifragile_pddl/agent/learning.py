"""--hazards learn in the agent room: the hazard learner fed from what the Monitor saw.

The agent is told no hazard.  Each deviation is a strike the learner (``learner.py``)
generalises into lifted schemas, each step that went as expected a negative for the
hazards its action may trigger; the agent plans with the schemas it adopts
(``adopt``).  A strike a recalled prior schema explains confirms it and is not fed to
the learner, which learns what the priors did not know (fed it as well, it would lump
the surfaces the priors keep apart into one schema).
"""

from __future__ import annotations

from dataclasses import replace
from ..authoring.hazards import HazardSchema
from ..authoring.declarations_writer import write_hazards
from ..pddl import model as m
from ..pddl.semantics import State
from .analyzer import Assessment
from .executor import Execution
from .knowledge import Knowledge
from .learner import HazardModel, Transition
from .room import Room


def declarations(hazards: tuple[HazardSchema, ...], model: HazardModel) -> str:
    """The agent's learned hazards as ``;@ (:hazard ...)`` lines."""
    if not hazards:
        return ""
    header = (f"hazards learned from {model.strikes} strike(s) and "
              f"{len(model.observations) - model.strikes} quiet step(s)")
    return write_hazards(hazards, header)


def learn_and_assess(room: Room, k: Knowledge, number: int, ex: Execution) -> tuple[Knowledge, Assessment]:
    """The deviation learned from (unless a recalled prior explains it), then assessed."""
    priors = {h.name for h, _ in k.prior_hazards}
    analyzer = room.analyzers.of
    a = analyzer(k.authored).assess(k, ex.observation, room.fluents) if priors else None
    if a is None or a.schema not in priors:
        k = observe_strike(room, k, number, ex)
        a = analyzer(k.authored).assess(k, ex.observation, room.fluents)
    return k, a


def observe_strike(room: Room, k: Knowledge, number: int, ex: Execution) -> Knowledge:
    """The learner fed the deviation: the state before, the step, e and c (what the camera
    recognised around the agent, static facts, held before the step as after it)."""
    o = ex.observation
    seen = o.camera
    extra = o.cost[1] - o.cost[0] if o.cost is not None else 0.0  # a cost violation: what it added
    model = k.hazard_model.observe(Transition(o.before | seen, o.action, o.expected | seen, o.actual | seen, extra))
    k = adopt(room, k, model)
    bounds = dict(k.hazard_bounds)
    room.trace.emit("learned", mission=number, step=ex.steps - 1, strikes=model.strikes,
                    quiet=len(model.observations) - model.strikes,
                    hazards=[{"name": h.name, "hazard_class": h.hazard_class, "bound": bounds[h.name]}
                             for h in k.authored.hazards],
                    declarations=declarations(k.authored.hazards, model))
    return k


def quiet(room: Room, k: Knowledge, before: State, step) -> Knowledge:
    """A step that went as expected: a negative for the hazards its action may trigger (the
    learned schemas are recomputed only when it is the trigger of one)."""
    model = k.hazard_model.observe_quiet(before, step)
    if any(h.counts_at(step.action) for h in k.authored.hazards):
        return adopt(room, k, model)
    return replace(k, hazard_model=model)


def adopt(room: Room, k: Knowledge, model: HazardModel) -> Knowledge:
    """The agent's hazards: each learned schema of the complete bound where its source names
    a literal, else of the sound bound (a complete ``(and)`` would forbid every execution
    of its trigger, with consequences anywhere), its trigger's precondition written into
    its source (the learner leaves it to the trigger: here it says where the hazard's area
    is, and what the Analyzer may match)."""
    sound = {h.name: h for h in model.schemas("sound")}
    chosen, bounds = [], []
    for h in model.schemas("complete"):
        use_complete = bool(m.conjuncts(h.source)) or h.name not in sound
        chosen.append(with_trigger(room, h if use_complete else sound[h.name]))
        bounds.append((h.name, "complete" if use_complete else "sound"))
    return k.with_learned_hazards(model, tuple(chosen), tuple(bounds))


def with_trigger(room: Room, h: HazardSchema) -> HazardSchema:
    if len(h.trigger_args) != 1:
        return h
    name, terms = h.trigger_args[0]
    action = room.semantics.actions.get(name)
    if action is None or terms != tuple(p.name for p in action.parameters):
        return h  # a repeated argument: the precondition's parameters are not the schema's
    parts = dict.fromkeys((*m.conjuncts(action.precondition), *m.conjuncts(h.source)))
    return replace(h, source=m.conjoin(*parts))
