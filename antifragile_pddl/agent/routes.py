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

The graphs are kept for the games of one memo (``GRAPHS_KEPT``, the oldest dropped first),
each under what it was explored for: the goal, the visible set, the hazards counted and
the static facts of the belief it was grounded on (a spill inferred since is another
graph).  A game (``GameRoutes``) looks first in the graph it last used for the same
question, then among the memo's: a complete one answers for every state in it (a state's
route depends only on the states reachable from it), one the state limit cut only for the
state it was explored from (elsewhere its frontier may hide a route that a graph explored
from there finds; the game explores that graph itself) -- so a game's routes are what they
would be in a fresh process, whatever the process played before.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..analysis.deep import resilient_routes
from ..analysis.outcome_graph import OutcomeGraph, explore_outcomes
from ..analysis.system import System, from_problem
from ..authoring.declarations import AuthoredDomain
from ..authoring.hazards import HazardSchema
from ..pddl import model as m
from ..pddl.semantics import State
from ..planning.plans import Plan, Step

STATE_LIMIT = 200_000  # states of one graph; past it the route is left to the planner
GRAPHS_KEPT = 8  # outcome graphs kept per game memo (one the limit cut holds 200,000 states)


def chance_hazards(authored: AuthoredDomain) -> tuple[HazardSchema, ...]:
    """The hazards that are an action's chance outcomes (FOND): the agent knows them."""
    return tuple(h for h in authored.hazards if h.probability is not None)


@dataclass(frozen=True)
class _Explored:
    """An outcome graph with its routes, and what it was explored for."""

    key: tuple  # (goal, visible set, hazards counted, static facts of the belief)
    start: frozenset[m.Atom]  # the state it was explored from (with the visibility atoms)
    system: System
    graph: OutcomeGraph
    toward: list[int]  # per state, the step of its route (-1: none, or a goal state)

    def id_of(self, atoms: frozenset[m.Atom]) -> int | None:
        """The graph's state for ``atoms`` (None: not in it)."""
        return self.graph.ids.get(self.system.ground.encode(atoms))

    def answers(self, atoms: frozenset[m.Atom]) -> int | None:
        """The graph's state for ``atoms``, where the graph may answer for it (the module says
        where), else None."""
        if atoms == self.start:
            return self.id_of(atoms)
        task = self.system.ground
        if not self.graph.complete or any((a.predicate, a.args) not in task.index and a not in task.static
                                          for a in atoms):
            return None  # cut; or an atom the graph's grounding does not hold: not its state
        return self.id_of(atoms)


class ResilientRoutes:
    """The outcome graphs of the games of one memo, and routes in their R_inf (``GameRoutes``:
    one game's)."""

    def __init__(self, authored: AuthoredDomain, problem: m.Problem):
        self.authored, self.problem = authored, problem
        self.chance = frozenset(h.name for h in chance_hazards(authored))
        self.fluents = authored.fluent_predicates
        self._graphs: list[_Explored] = []  # the oldest first

    def __bool__(self) -> bool:
        return bool(self.chance)

    def for_game(self) -> GameRoutes:
        return GameRoutes(self)

    def kept(self, key: tuple, atoms: frozenset[m.Atom]) -> tuple[_Explored, int] | None:
        """A kept graph that answers for ``atoms`` (the module says which), and its state there."""
        return next(((e, u) for e in reversed(self._graphs) if e.key == key
                     for u in (e.answers(atoms),) if u is not None), None)

    def explore(self, key: tuple, world: frozenset[m.Atom], atoms: frozenset[m.Atom], goal: m.Formula,
                visible: frozenset[str], hazards: frozenset[str]) -> _Explored:
        problem = replace(self.problem, init=tuple(sorted(world, key=str)), goal=goal)
        system = replace(from_problem(self.authored, problem, "(the agent's belief)"), initial_visibility=visible)
        system = replace(system, missions=(replace(system.missions[0], hazards=hazards),))
        choice = system.visible_only()
        start = system.start_state(system.missions[0], choice)
        task = system.ground
        g = explore_outcomes(task, choice.actions, [start], hazards, task.condition(goal), STATE_LIMIT)
        toward = resilient_routes(g, g.goal)  # sound past the limit: the frontier has no route
        entry = _Explored(key, atoms, system, g, toward)
        if len(self._graphs) >= GRAPHS_KEPT:
            del self._graphs[0]
        self._graphs.append(entry)
        return entry


class GameRoutes:
    """One game's resilient routes: the graph it last used for each question, then the memo's."""

    def __init__(self, shared: ResilientRoutes):
        self.shared = shared
        self.last: dict[tuple, _Explored] = {}

    def __bool__(self) -> bool:
        return bool(self.shared)

    def route(self, state: State, goal: m.Formula, visible: frozenset[str],
              known: frozenset[str] = frozenset()) -> Plan | None:
        """A route from ``state`` to ``goal`` inside R_inf, or None.  ``known``: the other
        hazards the agent knows of, counted as the chance ones are."""
        shared = self.shared
        hazards = shared.chance | known
        world, _ = shared.authored.split_visibility(state)
        key = (goal, visible, hazards, frozenset(a for a in world if a.predicate not in shared.fluents))
        atoms = state | {m.Atom(v) for v in visible}  # the visibility of the system explored: ``visible``
        entry = self.last.get(key)
        u = None if entry is None else entry.id_of(atoms)
        if u is None:
            found = shared.kept(key, atoms)
            if found is None:
                entry = shared.explore(key, world, atoms, goal, visible, hazards)
                found = entry, entry.id_of(atoms)
            entry, u = found
            self.last[key] = entry
        g, toward = entry.graph, entry.toward
        if u is None or (toward[u] < 0 and not g.goal[u]):
            return None
        steps, task = [], entry.system.ground
        while not g.goal[u]:
            k = toward[u]
            a = task.actions[g.step_action[k]]
            steps.append(Step(a.schema, a.args))
            u = g.outcome_target[g.outcome_offsets[k]]  # the action's own successor
        return Plan(tuple(steps))
