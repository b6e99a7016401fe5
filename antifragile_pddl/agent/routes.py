"""Resilient routes: plans that stay recoverable through any number of chance outcomes.

In a FOND domain read as an afplan domain (``authoring/fond.py``) an action's other
outcomes are hazards with a ``probability``: part of the agent's action model, known
before they strike.  A plan is then worth following only if wherever an outcome
throws the agent, a plan of the same kind is left: every state a plan reaches
through any number of hazards keeps a route.  Those states are R_inf of the deep
analysis (``analysis/deep.py``); a route inside it moves by its actions' own
successors, and each of its steps has every hazard outcome inside R_inf.  After a
chance outcome the agent replans -- and the new route is a lookup in the same graph.

Outside R_inf (no such route: the instance is not strong-cyclic with progress by the
intended outcomes, or the state limit cut the graph) the Planner plans as it does
for any domain.
"""

from __future__ import annotations

from dataclasses import replace

from ..analysis.deep import resilient_routes
from ..analysis.outcome_graph import explore_outcomes
from ..analysis.system import from_problem
from ..authoring.declarations import AuthoredDomain
from ..authoring.hazards import HazardSchema
from ..pddl import model as m
from ..pddl.semantics import State
from ..planning.plans import Plan, Step

STATE_LIMIT = 200_000  # states of one graph; past it the route is left to the planner


def chance_hazards(authored: AuthoredDomain) -> tuple[HazardSchema, ...]:
    """The hazards that are an action's chance outcomes (FOND): the agent knows them."""
    return tuple(h for h in authored.hazards if h.probability is not None)


class ResilientRoutes:
    """Routes in R_inf, one outcome graph per goal and visible set, kept for the game."""

    def __init__(self, authored: AuthoredDomain, problem: m.Problem):
        self.authored, self.problem = authored, problem
        self.chance = frozenset(h.name for h in chance_hazards(authored))
        self._graphs: dict[tuple, tuple] = {}

    def __bool__(self) -> bool:
        return bool(self.chance)

    def route(self, state: State, goal: m.Formula, visible: frozenset[str],
              known: frozenset[str] = frozenset()) -> Plan | None:
        """A route from ``state`` to ``goal`` inside R_inf, or None.  ``known``: the other
        hazards the agent knows of, counted as the chance ones are."""
        hazards = self.chance | known
        key = (goal, visible, hazards)
        atoms = state | {m.Atom(v) for v in visible}  # the visibility of the system explored: ``visible``
        entry = self._graphs.get(key)
        u = None if entry is None else entry[2].ids.get(entry[0].ground.encode(atoms))
        if u is None:
            entry = self._graphs[key] = self._explore(state, goal, visible, hazards)
            u = entry[2].ids.get(entry[0].ground.encode(atoms))
        system, _, g, toward = entry
        if u is None or (toward[u] < 0 and not g.goal[u]):
            return None
        steps, task = [], system.ground
        while not g.goal[u]:
            k = toward[u]
            a = task.actions[g.step_action[k]]
            steps.append(Step(a.schema, a.args))
            u = g.outcome_target[g.outcome_offsets[k]]  # the action's own successor
        return Plan(tuple(steps))

    def _explore(self, state: State, goal: m.Formula, visible: frozenset[str], hazards: frozenset[str]):
        world, _ = self.authored.split_visibility(state)
        problem = replace(self.problem, init=tuple(sorted(world, key=str)), goal=goal)
        system = replace(from_problem(self.authored, problem, "(the agent's belief)"), initial_visibility=visible)
        system = replace(system, missions=(replace(system.missions[0], hazards=hazards),))
        choice = system.visible_only()
        start = system.start_state(system.missions[0], choice)
        task = system.ground
        g = explore_outcomes(task, choice.actions, [start], hazards, task.condition(goal), STATE_LIMIT)
        toward = resilient_routes(g, g.goal)  # sound past the limit: the frontier has no route
        return system, choice, g, toward
