"""The envelope of a game: one task whose grounding holds every replan the agent can ask for.

The agent replans many times in a game, and each replan differs from the
last only in its initial state, its goal, which actions are enabled (the
visible set, the empowering actions) and which hazard sources to avoid.  The
envelope is the ``costs`` compilation (every action gated by its visibility
predicate, the empowering actions, hidden steps penalised), grounded once, with
pseudo-actions (named ``afplan-...``; a replan never enables them) that keep
in the grounding what a translator would otherwise fold away or drop:

- ``afplan-see-V`` makes visibility predicate V true: the envelope starts
  with every visibility predicate false, so none is a constant, and each can
  be true or false in a replan's initial state;
- ``afplan-hazard-N`` does what hazard N does (its source without the facts
  only hazard sources mention, which no action reads): a fact only a hazard
  makes true is reachable, and a predicate only a hazard changes is fluent;
- ``afplan-done`` reaches the envelope's goal, ``(afplan-done)``, so the task
  is solvable and no variable is pruned as irrelevant to one particular goal.

Hazards with the same effect share one pseudo-action.
"""

from __future__ import annotations

from dataclasses import replace

from ..pddl import model as m
from .compiler import ActionSet, CompiledTask, compile_task
from .declarations import AuthoredDomain
from .hazards import HazardSchema

PSEUDO = "afplan-"
DONE = m.Atom("afplan-done")


def envelope(authored: AuthoredDomain, problem: m.Problem) -> CompiledTask:
    """The ``costs`` task over every action, with the pseudo-actions above."""
    base = compile_task(authored, problem, ActionSet.COSTS, visible=frozenset(), project=False)
    domain = base.domain
    vis = [p.name for p in domain.predicates if p.name in set(authored.visibility_predicates)]
    pseudo = [m.Action(f"{PSEUDO}see-{v}", (), m.TRUE, m.Add(m.Atom(v))) for v in vis]
    pseudo += _hazard_actions(authored, problem)
    pseudo.append(m.Action(f"{PSEUDO}done", (), m.TRUE, m.Add(DONE)))
    out_domain = replace(domain, predicates=domain.predicates + (m.PredicateDecl(DONE.predicate),),
                         actions=domain.actions + tuple(pseudo))
    out_problem = replace(base.problem, goal=DONE)
    return replace(base, domain=out_domain, problem=out_problem)


def _hazard_actions(authored: AuthoredDomain, problem: m.Problem) -> list[m.Action]:
    known = {a.predicate for a in problem.init} | {
        x.predicate for act in authored.domain.actions for x in m.atoms_of(act.precondition)}
    out, seen = [], set()
    for h in authored.hazards:
        key = (tuple(p.type for p in h.parameters), repr(h.effect))
        if key in seen:
            continue
        seen.add(key)
        out.append(m.Action(f"{PSEUDO}hazard-{h.name}", h.parameters, _readable_source(h, known), h.effect))
    return out


def _readable_source(h: HazardSchema, known: set[str]) -> m.Formula:
    """The source of ``h`` without the literals of facts no action nor the problem names."""
    parts = h.source.parts if isinstance(h.source, m.And) else (h.source,)
    kept = [p for p in parts if all(a.predicate in known or a.predicate == "=" for a in m.atoms_of(p))]
    return m.conjoin(*kept)
