"""Recovery strategies after a hazard: where to go next, as a list of legs.

The paper's three ways back (Fig. 3b): to a known state on the earlier plan
(rejoin, the red path); out of the hazard's area as early as possible and then
to that state (leave-first, yellow); or straight to the goal (direct).  A leg
is a target to plan for, or the rest of the earlier plan to run as it was.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..authoring.hazards import HazardSchema
from ..pddl import model as m
from ..pddl.semantics import Semantics, State
from ..planning.plans import Plan
from ..authoring.policy import Strategy


@dataclass(frozen=True)
class Leg:
    purpose: str  # "goal", "rejoin", "leave" or "continue"
    target: m.Formula | None = None  # what to plan for ...
    plan: Plan | None = None  # ... or the steps to run as they are (the earlier plan's rest)


@dataclass(frozen=True)
class EarlierPlan:
    """The mission's first plan, kept to rejoin it: its steps and the states they visit."""

    plan: Plan
    states: tuple[State, ...]


def in_hazard_area(semantics: Semantics, hazards: tuple[HazardSchema, ...], state: State) -> bool:
    """Is ``state`` in the area of a known triggered hazard (``HazardSchema.in_area``)?"""
    return any(h.in_area(semantics, state) for h in hazards if h.triggers is not None)


def legs(strategy: Strategy, goal: m.Formula, earlier: EarlierPlan | None, reached: int,
         hazards: tuple[HazardSchema, ...], semantics: Semantics, fluents: set[str],
         state: State) -> list[Leg]:
    """The legs of ``strategy`` from ``state``; ``reached`` is the last earlier-plan index passed."""
    if strategy is Strategy.DIRECT or earlier is None:
        return [Leg("goal", goal)]
    # The earlier plan's states, seen with what the agent knows now (where the oil is).
    known = State(a for a in state if a.predicate not in fluents)
    j = next((i for i in range(reached + 1, len(earlier.states))
              if not in_hazard_area(semantics, hazards, _fluents(earlier.states[i], fluents) | known)), None)
    if j is None or j == len(earlier.states) - 1:
        out = [Leg("goal", goal)]
    else:
        target = m.conjoin(*(a for a in sorted(earlier.states[j], key=str) if a.predicate in fluents))
        rest = Plan(earlier.plan.steps[j:])
        out = [Leg("rejoin", target), Leg("continue", plan=rest)]
    if strategy is Strategy.LEAVE_FIRST and in_hazard_area(semantics, hazards, state):
        out.insert(0, Leg("leave", leave_target(semantics, hazards)))
    return out


def leave_target(semantics: Semantics, hazards: tuple[HazardSchema, ...]) -> m.Formula:
    """Anywhere outside the areas of the known hazards with triggers."""
    return m.conjoin(*(m.Not(h.area_formula(semantics.domain)) for h in hazards if h.triggers is not None))


def _fluents(state: State, fluents: set[str]) -> State:
    return State(a for a in state if a.predicate in fluents)
