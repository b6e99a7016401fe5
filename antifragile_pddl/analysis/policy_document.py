"""A policy of the deep analysis as a document (``afplan classify --policy``) and as a graph.

The document (JSON; docs/analysis.md, "Deep resilience", gives the format) lists every
state the policy reaches from the mission's initial states, numbered from 0 in the
order found: its fluent atoms (sorted, visibility predicates included), whether it
satisfies the goal, the ground action the policy takes there (None at goal states),
the ids of that step's outcomes (the action's own successor first) and what causes
each (None for the action's own successor, else the ground hazard).

``policy_graph`` is the same policy as a networkx MultiDiGraph, for GraphML
(``--graph FILE.graphml``) and for the PNG the render layer draws.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ..pddl.writer import write_formula
from .deep import Policy
from .policy_search import SearchedPolicy
from .system import ActionChoice, MissionSpec, System

if TYPE_CHECKING:
    import networkx as nx

FORMAT = "afplan-policy"
VERSION = 1


def policy_document(system: System, mission: MissionSpec, choice: ActionChoice, policy: Policy) -> dict[str, Any]:
    """The policy as the JSON object ``--policy`` writes."""
    g, task = policy.graph, policy.graph.task
    order = policy.states()
    new = {old: i for i, old in enumerate(order)}
    states = []
    for old in order:
        k = policy.step.get(old)
        outcomes = list(g.outcomes(k)) if k is not None else []
        states.append({
            "id": new[old],
            "atoms": task.show(g.states[old]),
            "goal": bool(g.goal[old]),
            "action": str(task.actions[g.step_action[k]]) if k is not None else None,
            "outcomes": [new[g.outcome_target[j]] for j in outcomes],
            "causes": [None if g.outcome_hazard[j] < 0 else str(task.hazards[g.outcome_hazard[j]])
                       for j in outcomes],
        })
    return _document(system, mission, choice, policy.kind, policy.size, [new[i] for i in policy.initial], states)


def searched_document(system: System, mission: MissionSpec, choice: ActionChoice,
                      searched: SearchedPolicy) -> dict[str, Any]:
    """A policy ``policy_search`` found, as the same JSON object.  A merged policy is a
    *partial-state* policy (``"partial": true``): each entry is a relevant part, the atoms
    no later step can read left out, and a state takes the action of the entry with the
    most atoms among those whose atoms all hold in it (its relevant part)."""
    task = system.ground
    goal = task.condition(mission.goal)
    order = searched.states()
    new = {old: i for i, old in enumerate(order)}
    states = []
    for old in order:
        a, outs = searched.policy.get(old, (None, ()))
        causes = (searched.causes or {}).get(old, ())
        states.append({"id": new[old], "atoms": task.show(old), "goal": goal.holds(old),
                       "action": str(task.actions[a]) if a is not None else None,
                       "outcomes": [new[t] for t in outs],
                       "causes": [None if h < 0 else str(task.hazards[h]) for h in causes]})
    doc = _document(system, mission, choice, searched.kind, len(searched.policy),
                    [new[i] for i in searched.initial], states)
    if searched.project is not None:
        doc["partial"] = True
    return doc


def _document(system: System, mission: MissionSpec, choice: ActionChoice, kind: str, size: int,
              initial: list[int], states: list[dict[str, Any]]) -> dict[str, Any]:
    return {
        "format": FORMAT,
        "version": VERSION,
        "domain": system.authored.domain.name,
        "problem": system.problem.name,
        "source": system.source,
        "mission": mission.name,
        "goal": write_formula(mission.goal),
        "hazards": sorted(mission.hazards),
        "actions": choice.label,
        "kind": kind,
        "size": size,
        "initial": initial,
        "states": states,
    }


def policy_graph(doc: dict[str, Any]) -> "nx.MultiDiGraph":
    """A policy document as a MultiDiGraph: one node per state (``label`` its atoms,
    ``action``, the flags ``initial`` and ``goal``), one edge per outcome of its step
    (``kind`` "action" for the action's own successor, "hazard" otherwise; ``label``
    the action or the ground hazard)."""
    import networkx as nx

    out = nx.MultiDiGraph(kind=doc["kind"], domain=doc["domain"], problem=doc["problem"], mission=doc["mission"])
    initial = set(doc["initial"])
    for s in doc["states"]:
        out.add_node(s["id"], label=" ".join(s["atoms"]), action=s["action"] or "", goal=s["goal"],
                     initial=s["id"] in initial)
    for s in doc["states"]:
        for t, cause in zip(s["outcomes"], s["causes"]):
            out.add_edge(s["id"], t, kind="action" if cause is None else "hazard", label=cause or s["action"])
    return out


def policy_graphml(doc: dict[str, Any]) -> str:
    import networkx as nx

    return "\n".join(nx.generate_graphml(policy_graph(doc))) + "\n"
