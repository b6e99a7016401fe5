"""Single-valued predicates: fluents with one value at a time (the robot's cell, its heading).

A scenario's waypoints and mission starts are states of the game; one that lists two
values of such a predicate is a state no game can be in, and the scenario reader
refuses it.  The rule that proves a predicate single-valued lives here, alone.
"""

from __future__ import annotations

from typing import Iterable

from ..pddl import model as m
from .declarations import AuthoredDomain


def single_valued(authored: AuthoredDomain, initial: Iterable[m.Atom]) -> frozenset[str]:
    """The predicates that hold for at most one object at a time in every reachable state.

    A predicate with arguments is single-valued (a fluent with one value, such as the
    robot's cell ``at`` or its heading ``facing``) when the initial state (of a scenario:
    the true one, the problem's initial state and the world facts) holds exactly one atom
    of it, some action or hazard adds one (it is a fluent, not a fixed fact), and every
    action and hazard of the domain adds at most one atom of it and, when it adds one,
    deletes an atom of it that it requires: a positive conjunct of its precondition (a
    hazard's source) or of the ``when`` condition the add sits under.  By induction no state the actions and hazards reach holds two, so a
    waypoint or start listing two is a state no game can be in.  An add under ``forall``
    or a non-deterministic effect makes the predicate not single-valued.  The rule is
    sufficient, not necessary: a predicate it does not prove is simply not checked.
    """
    counts: dict[str, int] = {}
    for a in set(initial):
        counts[a.predicate] = counts.get(a.predicate, 0) + 1
    arity = {p.name: p.arity for p in authored.domain.predicates}
    alive = {p for p, n in counts.items() if n == 1 and arity.get(p, 0) > 0}
    schemas = [(a.precondition, a.effect) for a in authored.domain.actions]
    schemas += [(h.source, h.effect) for h in authored.hazards]
    added: set[str] = set()
    for pre, effect in schemas:
        if not alive:
            break
        adds, deletes, loose = _changes(pre, effect)
        added.update(adds)
        for p in list(alive):
            if p in loose or len(adds.get(p, [])) > 1:
                alive.discard(p)
            elif p in adds:
                (context,) = adds[p]
                # a delete that fires whenever the add does, of an atom the add's context requires
                if not any(atom in context and where <= context for atom, where in deletes.get(p, [])):
                    alive.discard(p)
    return frozenset(alive & added)


def _changes(pre: m.Formula, effect: m.Effect):
    """Every add and delete of a schema, with the conjuncts of the context it fires in, and
    the predicates changed under forall or a non-deterministic effect."""
    adds: dict[str, list[frozenset]] = {}
    deletes: dict[str, list[tuple[m.Atom, frozenset]]] = {}
    loose: set[str] = set()

    def walk(e: m.Effect, context: frozenset) -> None:
        for part in m.effect_parts(e):
            if isinstance(part, m.Add):
                adds.setdefault(part.atom.predicate, []).append(context)
            elif isinstance(part, m.Delete):
                deletes.setdefault(part.atom.predicate, []).append((part.atom, context))
            elif isinstance(part, m.When):
                walk(part.effect, context | frozenset(m.conjuncts(part.condition)))
            elif isinstance(part, (m.ForallEffect, m.OneOf, m.Probabilistic)):
                loose.update(a.predicate for a in m.atoms_of(part))

    walk(effect, frozenset(m.conjuncts(pre)))
    return adds, deletes, loose
