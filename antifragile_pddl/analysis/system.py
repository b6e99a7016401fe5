"""The system under analysis: missions T_G, hazards H, and the action set under consideration.

Missions come from a scenario file, or without one the problem's initial state and
goal form the single mission.  Conventions (docs/analysis.md gives the reasons):

- A mission's goal is a formula: its goal states are every state satisfying it.
- A mission's ``start`` (a waypoint or facts) overrides the *problem's initial state*
  predicate by predicate, as the scenario schema says; it does not depend on where
  the previous mission ended.
- A mission k > 1 without ``start`` starts in *every* state where mission k-1 can
  end: every goal state of mission k-1 the system can be in when the mission is
  achieved, following plans from its start states and recovering from the hazards
  that strike on the way (so the set depends on the action set).  Each such state
  is a mission (c, g) of T_G.
- Hazards: with a scenario that lists ``[[hazard]]`` entries, a schema counts in the
  missions from its ``active_from`` on; with a scenario that lists none, or without a
  scenario, every declared schema counts in every mission.
- HazardKnowledge: ``known`` analyses the state the agent knows (the problem's ``:init``),
  ``all`` the true world (the scenario's ``[world] facts`` added).
- Act_v follows the visibility predicates of the current state (SPEC section 2):
  a visible or hidden action is applicable only where its visibility predicate
  holds, and an action whose visibility some hazard can set (an opportunistic
  gain) is in every action set, usable wherever the hazard has made it visible.
- Reset is not an action of plans: it abandons a mission (the paper's Manager
  resets when it gives up on the current goal), so a plan that needs it is no plan.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, replace
from functools import cached_property

from ..authoring.compiler import ActionSet, CompiledTask, compile_task
from ..authoring.declarations import AuthoredDomain, Partition
from ..authoring.hazards import HazardSchema
from ..errors import Loc
from ..pddl import model as m
from ..authoring.scenario import Scenario, override
from .ground import GroundTask, ground


class HazardKnowledge(enum.Enum):
    KNOWN = "known"  # the agent's knowledge: the problem's initial state
    ALL = "all"  # the true world: the scenario's world facts added


@dataclass(frozen=True)
class MissionSpec:
    """One mission: its goal, its start state (None: where the previous one ended), its hazards."""

    name: str
    goal: m.Formula
    start: frozenset[m.Atom] | None
    hazards: frozenset[str]  # the hazard schemas that count in this mission
    loc: Loc | None = None


@dataclass(frozen=True)
class ActionChoice:
    """The action set under consideration: visible actions plus the unlocked hidden ones.

    ``actions`` holds the gated actions that can be usable -- those visible at the
    start, the unlocked hidden actions and those some hazard can make visible --
    and every empowering action that makes an unlocked action visible; a gated
    action applies only in states where its visibility predicate holds.
    ``visibility`` is the visibility predicates true at the start of every
    mission (those of the initially visible and the unlocked actions: an
    unlocked action is treated as visible).
    """

    unlocked: frozenset[str]
    actions: frozenset[str]
    visibility: frozenset[str]
    everything: bool = False

    @property
    def label(self) -> str:
        if self.everything:
            return "all actions"
        if not self.unlocked:
            return "visible actions"
        return "visible actions + " + ", ".join(sorted(self.unlocked))


@dataclass(frozen=True)
class System:
    """An authored domain, a problem and the missions and hazards to analyse."""

    authored: AuthoredDomain
    problem: m.Problem
    base: frozenset[m.Atom]  # the initial state under the chosen knowledge
    missions: tuple[MissionSpec, ...]
    knowledge: HazardKnowledge
    source: str  # the scenario or problem file
    initial_visibility: frozenset[str] | None = None  # the scenario's [agent] visible; None: the visible actions'

    @property
    def hazards(self) -> tuple[HazardSchema, ...]:
        """The hazard schemas that count in some mission."""
        used = set().union(*(ms.hazards for ms in self.missions))
        return tuple(h for h in self.authored.hazards if h.name in used)

    @cached_property
    def task(self) -> CompiledTask:
        """The task with every action behind its visibility predicate (all of them true)."""
        return compile_task(self.authored, self.problem, ActionSet.COSTS,
                            visible=frozenset(self.authored.visibility_predicates),
                            init=self.base, goal=m.TRUE)

    @cached_property
    def ground(self) -> GroundTask:
        starts = [ms.start for ms in self.missions if ms.start is not None]
        return ground(self.task.domain, self.task.problem, self.hazards, starts,
                      extra_fluents=self.authored.visibility_predicates)

    # ------------------------------------------------------------ action sets

    @cached_property
    def visible_at_start(self) -> frozenset[str]:
        """The visibility predicates true at the start when nothing is unlocked."""
        if self.initial_visibility is not None:
            return self.initial_visibility
        return self.authored.initially_visible()

    @cached_property
    def gained_by_hazards(self) -> frozenset[str]:
        """The visibility predicates some hazard counting here can set (opportunistic gains)."""
        return frozenset(p for h in self.hazards for p in _added(h.effect) if self.authored.is_visibility(p))

    def choice(self, unlocked: frozenset[str] | set[str] = frozenset()) -> ActionChoice:
        unlocked = frozenset(unlocked)
        roles = self.authored.roles
        vis = self.visible_at_start | {r.visibility for r in roles if r.action in unlocked and r.visibility}
        usable = vis | self.gained_by_hazards
        gated = {r.action for r in roles if r.visibility and (r.visibility in usable or r.action in unlocked)}
        return ActionChoice(unlocked, frozenset(gated | set(self.empowering_for(unlocked))), frozenset(vis))

    def obtaining(self, unlocked: frozenset[str]) -> ActionChoice:
        """The actions of ``choice(unlocked)`` with the visibility of the visible-only set at the
        start: what the agent has while it sets out to make ``unlocked`` visible itself."""
        return replace(self.choice(unlocked), visibility=self.visible_at_start)

    def visible_only(self) -> ActionChoice:
        return self.choice()

    def everything(self) -> ActionChoice:
        hidden = frozenset(self.authored.actions_in(Partition.HIDDEN))
        return ActionChoice(hidden, frozenset(r.action for r in self.authored.roles),
                            frozenset(self.authored.visibility_predicates), everything=True)

    def unlockable(self) -> tuple[str, ...]:
        """The hidden actions that can become visible: by an empowering action or a hazard."""
        roles = {r.action: r for r in self.authored.roles}
        made = {t for r in self.authored.roles for t in r.makes_visible}
        by_hazard = {p for h in self.authored.hazards for p in _added(h.effect)}
        return tuple(a for a in self.authored.actions_in(Partition.HIDDEN)
                     if a in made or roles[a].visibility in by_hazard)

    def empowering_for(self, unlocked: frozenset[str]) -> tuple[str, ...]:
        return tuple(sorted(r.action for r in self.authored.roles if r.partition is Partition.EMPOWERING
                            and set(r.makes_visible) & unlocked))

    def support_cost(self, unlocked: frozenset[str]) -> int:
        """What supporting ``unlocked`` costs: its hidden actions and the empowering actions they need."""
        roles = {r.action: r for r in self.authored.roles}
        return (sum(roles[a].support_cost for a in unlocked)
                + sum(roles[e].support_cost for e in self.empowering_for(unlocked)))

    def start_state(self, mission: MissionSpec, choice: ActionChoice) -> int | None:
        """The encoded start state of a mission with an explicit start, under ``choice``."""
        if mission.start is None:
            return None
        g = self.ground
        return g.encode(mission.start | {m.Atom(v) for v in choice.visibility})

    def mission_loc(self, i: int) -> Loc | None:
        ms = self.missions[i]
        return ms.loc or Loc(self.source)


def _added(e: m.Effect) -> set[str]:
    """The predicates an effect can add."""
    return {x.atom.predicate for x in m.literals(e) if isinstance(x, m.Add)}


# ---------------------------------------------------------------- building systems


def from_problem(authored: AuthoredDomain, problem: m.Problem, source: str,
                 knowledge: HazardKnowledge = HazardKnowledge.KNOWN) -> System:
    """The problem's initial state and goal as the single mission, every hazard counting.

    A problem has no world facts beyond its ``:init``, so ``knowledge`` changes no
    state; it is recorded for the report."""
    base = frozenset(problem.init)
    mission = MissionSpec(problem.name, problem.goal, base, frozenset(h.name for h in authored.hazards),
                          problem.goal.loc or problem.loc or Loc(source))
    return System(authored, problem, base, (mission,), knowledge, source)


def from_scenario(scenario: Scenario, knowledge: HazardKnowledge = HazardKnowledge.ALL) -> System:
    base = scenario.true_state() if knowledge is HazardKnowledge.ALL else scenario.known_state()
    declared = [h.name for h in scenario.authored.hazards]
    missions = []
    for k, ms in enumerate(scenario.missions, 1):
        if scenario.hazards:
            active = frozenset(h.schema for h in scenario.hazards if h.active_from <= k)
        else:
            active = frozenset(declared)
        if ms.start is None:
            start = base if k == 1 else None
        else:
            facts = scenario.waypoint(ms.start).facts if isinstance(ms.start, str) else ms.start
            start = override(base, facts)
        missions.append(MissionSpec(ms.name, ms.goal, start, active, ms.loc))
    return System(scenario.authored, scenario.problem, base, tuple(missions), knowledge, scenario.path,
                  scenario.visible)
