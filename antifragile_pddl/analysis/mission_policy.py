"""The policy an agent can act by in one mission, from the deep analysis (``deep.py``).

``mission_policy`` explores the mission's outcome graph from one start, on the action set
and hazards given, and asks the deep analysis for its verdicts (``analyze_mission``; past
the state limit, the policy search from the start, as ``analyze_depth`` does).  It hands
back, best first:

- the strong policy, else the strong-cyclic one (the analysis's own, looked up through a
  state's relevant part on a merged graph, or the searched one past the limit);
- else, where the analysis proves the start k-resilient for some k >= 1, a *k-resilient
  policy* for the largest such k: in a state of R_j (j <= k the highest level holding it)
  the step of a route inside R_j -- its own successor one step nearer the goal inside
  R_j, each of its hazard outcomes in R_{j-1} -- so that up to k hazards leave a route;
- else nothing, saying why: no plan at all, or no strong-cyclic policy and not even
  1-resilient (proven), or left open by the state limit (``fits`` False).

Only the route of a level is computed here (the analysis gives R_inf's routes, not a finite
level's): the levels themselves are ``deep.resilience_levels``.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

from .deep import Policy, analyze_mission, initial_states, resilience_levels
from .encoding import Condition
from .ground import GroundTask
from .outcome_graph import OutcomeGraph, explore_outcomes
from .policy_search import SearchedPolicy, search_policy

STATE_LIMIT = 200_000


@dataclass(frozen=True)
class MissionPolicy:
    """A policy: ``action(state)`` is the ground action it takes in an encoded state, None
    at a goal state or off the policy (``on`` tells which)."""

    kind: str  # "strong", "strong-cyclic" or "k-resilient"
    k: int | None  # for a k-resilient policy
    states: int  # states of the outcome graph explored
    size: int  # states where the policy acts
    complete: bool  # the graph was explored within the state limit
    goal: Condition = field(repr=False)
    graph: OutcomeGraph | None = field(default=None, repr=False)
    policy: Policy | None = field(default=None, repr=False)
    searched: SearchedPolicy | None = field(default=None, repr=False)
    routes: tuple[tuple[bytearray, list[int]], ...] = field(default=(), repr=False)

    @property
    def label(self) -> str:
        return f"{self.k}-resilient policy" if self.kind == "k-resilient" else f"{self.kind} policy"

    def action(self, state: int) -> int | None:
        if self.goal.holds(state):
            return None
        if self.searched is not None:
            return self.searched.action(state)
        g = self.graph
        u = g.ids.get(g.relevance.project(state) if g.relevance is not None else state)
        if u is None:
            return None
        if self.policy is not None:
            k = self.policy.step.get(u)
            return None if k is None else g.step_action[k]
        for inside, toward in reversed(self.routes):  # the highest level holding the state
            if inside[u] and toward[u] >= 0:
                return g.step_action[toward[u]]
        return None

    def on(self, state: int) -> bool:
        """Is ``state`` a goal state or one where the policy acts?"""
        return self.goal.holds(state) or self.action(state) is not None


@dataclass(frozen=True)
class NoPolicy:
    reason: str
    fits: bool  # False: the state limit left it open
    states: int


def mission_policy(task: GroundTask, actions: frozenset[str], start: int, hazards: frozenset[str],
                   goal: Condition, name: str = "mission", limit: int = STATE_LIMIT) -> MissionPolicy | NoPolicy:
    """The best policy the deep analysis gives from ``start`` (see the module docstring)."""
    g = explore_outcomes(task, actions, [start], hazards, goal, limit, merge=True)
    found = analyze_mission(name, g, None)
    policy = found.merged_policy or found.policy
    if policy is not None:
        return MissionPolicy(policy.kind, None, len(g), policy.size, g.complete, goal, policy.graph, policy)
    if found.strong_cyclic is None:  # the limit cut the graph: search from the start
        searched = search_policy(task, actions, initial_states(g), hazards, goal, limit)
        if searched.policy and searched.strong_cyclic:
            return MissionPolicy("strong-cyclic", None, len(g), len(searched.policy), False, goal,
                                 searched=searched)
    levels = found.levels
    k = next((j for j in range(len(levels) - 1, 0, -1) if levels[j]), 0)
    if k >= 1:
        routes = level_routes(g, k)
        size = sum(1 for u in range(len(g)) if any(t[u] >= 0 for _, t in routes))
        return MissionPolicy("k-resilient", k, len(g), size, g.complete, goal, g, routes=routes)
    if found.strong_cyclic is None or not levels or None in levels[:2]:
        return NoPolicy(f"none proven within the state limit ({limit} states)", False, len(g))
    if levels[0] is False:
        return NoPolicy("no plan", True, len(g))
    return NoPolicy("no strong-cyclic policy, and not 1-resilient: some hazard on every plan leaves no plan",
                    True, len(g))


def level_routes(g: OutcomeGraph, k: int) -> tuple[tuple[bytearray, list[int]], ...]:
    """For j = 0 .. k: R_j, and for each of its states the step of a route inside it whose
    hazard outcomes lie in R_{j-1} (-1 at goal states and outside)."""
    sets = resilience_levels(g, g.goal, k).sets
    out = []
    for j in range(min(k, len(sets) - 1) + 1):
        before = sets[j - 1] if j > 0 else None
        out.append((sets[j], _routes(g, before)))
    return tuple(out)


def _routes(g: OutcomeGraph, before: bytearray | None) -> list[int]:
    """Breadth first from the goal states along the steps' own successors, through steps
    whose hazard outcomes all lie in ``before`` (None: any step): the first step found."""
    offsets, into = g.reverse_own
    src, off, tgt = g.step_source, g.outcome_offsets, g.outcome_target
    toward = [-1] * len(g)
    reached = bytearray(g.goal)
    queue = deque(i for i in range(len(g)) if g.goal[i])
    while queue:
        v = queue.popleft()
        for r in range(offsets[v], offsets[v + 1]):
            k = into[r]
            u = src[k]
            if reached[u] or (before is not None and not all(before[tgt[j]] for j in range(off[k] + 1, off[k + 1]))):
                continue
            reached[u], toward[u] = 1, k
            queue.append(u)
    return toward
