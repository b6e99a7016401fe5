"""Knowledge (K of MAPE-K): what the agent knows, as an immutable value.

It holds the action partition and which visibility predicates are true, the
agent's belief of the current state (fluents it observes or predicts, and the
static facts it has learned, such as where oil is), the history of hazards as
(expected, actual) pairs with step, action and mission, the internal goals
(visibility predicates worth achieving), the learned hazard classes, and the
hazards it plans around.  Components get it passed in and return a new one;
nothing is shared or mutated, so the Manager's concurrent task can read a
snapshot safely.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from ..authoring.declarations import AuthoredDomain, HazardSchema, Partition
from ..pddl import model as m
from ..pddl.semantics import State
from ..planning.plan import Step
from ..authoring.policy import Recommendation


@dataclass(frozen=True)
class HazardRecord:
    """One hazard as the Monitor saw it: expected state e, actual state c."""

    expected: State
    actual: State
    step: int  # index of the plan step whose outcome was not the expected one
    action: Step | None
    mission: int
    hazard: str | None = None  # the hazard schema the Analyzer identified
    hazard_class: str | None = None


@dataclass(frozen=True)
class LearnedClass:
    """A hazard class the agent has handled: how, and with which capabilities."""

    name: str
    schemas: frozenset[str]  # the hazard schemas it covers (seen and generalised)
    recommendation: Recommendation
    visibility: frozenset[str]  # Pred_v(h): the visibility predicates that handle it


@dataclass(frozen=True)
class Knowledge:
    authored: AuthoredDomain
    problem: m.Problem  # objects and the facts the agent was given
    belief: State  # the agent's view of the current state
    visible: frozenset[str]  # visibility predicates that hold: Act_v
    history: tuple[HazardRecord, ...] = ()
    internal_goals: frozenset[str] = frozenset()
    classes: tuple[LearnedClass, ...] = ()
    avoid: frozenset[str] = frozenset()  # hazard schemas the agent knows of and plans around
    missions_seen: tuple[tuple[State, m.Formula], ...] = field(default=(), compare=False)

    @classmethod
    def initial(cls, authored: AuthoredDomain, problem: m.Problem, belief: State,
                visible: frozenset[str] | None = None) -> "Knowledge":
        return cls(authored, problem, belief,
                   authored.initially_visible() if visible is None else visible)

    # ---------------------------------------------------------------- queries

    def visible_actions(self) -> tuple[str, ...]:
        return tuple(r.action for r in self.authored.roles
                     if r.partition is not Partition.EMPOWERING and r.visibility in self.visible)

    def hazards_to_avoid(self) -> tuple[HazardSchema, ...]:
        return tuple(h for h in self.authored.hazards if h.name in self.avoid)

    def learned_class(self, schema: str) -> LearnedClass | None:
        for c in self.classes:
            if schema in c.schemas:
                return c
        return None

    # ---------------------------------------------------------------- updates

    def with_belief(self, belief: State) -> "Knowledge":
        return replace(self, belief=belief)

    def learn_facts(self, facts: frozenset[m.Atom]) -> "Knowledge":
        return replace(self, belief=self.belief | facts)

    def with_visibility(self, predicate: str, on: bool) -> "Knowledge":
        vis = self.visible | {predicate} if on else self.visible - {predicate}
        return replace(self, visible=frozenset(vis))

    def record(self, hazard: HazardRecord) -> "Knowledge":
        return replace(self, history=self.history + (hazard,))

    def identify_last(self, schema: str | None, hazard_class: str | None) -> "Knowledge":
        if not self.history:
            return self
        last = replace(self.history[-1], hazard=schema, hazard_class=hazard_class)
        return replace(self, history=self.history[:-1] + (last,))

    def with_internal_goals(self, goals: frozenset[str]) -> "Knowledge":
        return replace(self, internal_goals=frozenset(goals))

    def plan_around(self, schema: str) -> "Knowledge":
        return replace(self, avoid=self.avoid | {schema})

    def learn_class(self, learned: LearnedClass) -> "Knowledge":
        others = tuple(c for c in self.classes if c.name != learned.name)
        return replace(self, classes=others + (learned,), avoid=self.avoid | learned.schemas)

    def saw_mission(self, start: State, goal: m.Formula) -> "Knowledge":
        return replace(self, missions_seen=self.missions_seen + ((start, goal),))
