"""What the agent can observe: the observation model, in its one home.

The Monitor senses the world at the level of detail of the actions it can use: every
atom a visible action mentions, in its precondition or its effect, as a pattern -- the
predicate with the action's constants kept and its variables as wildcards (``=`` is not
sensed).  With only MOVE and TURN visible the robot senses its cell, its heading and
whether it is centred (MOVE asks for ``(fine-pos mid)``), not where in the cell it is.
Unlocking a hidden action -- its visibility predicate set, by an empowering action or by
a hazard -- adds the atoms that action mentions: the sensors come with the action.  An
empowering action adds none: it is never one of the visible actions, so what only an
empowering action mentions the agent predicts but never senses.  A scenario's
``[environment] camera`` adds, after a deviation the Monitor noticed, the atoms of the
camera's predicates around the agent (with ``camera_near``, along a whole patch); it does
not look otherwise, so it sees nothing of a hazard that changes only what the agent does
not sense.  The visibility predicates are the agent's own: it always knows which of its
actions it can use, whatever it senses.
"""

from __future__ import annotations

from typing import Iterable

from ..pddl import model as m
from .declarations import AuthoredDomain, Partition

Pattern = tuple[str, tuple[str | None, ...]]  # predicate, then a constant or None per argument


def sensed_patterns(authored: AuthoredDomain, actions: Iterable[str]) -> frozenset[Pattern]:
    """The patterns the Monitor senses with ``actions`` visible: the atoms they mention."""
    out: set[Pattern] = set()
    for name in actions:
        a = authored.domain.action(name)
        for atom in (*m.atoms_of(a.precondition), *m.atoms_of(a.effect)):
            if atom.predicate != "=":
                out.add((atom.predicate, tuple(None if x.startswith("?") else x for x in atom.args)))
    return frozenset(out)


def observable_predicates(authored: AuthoredDomain, actions: Iterable[str]) -> frozenset[str]:
    """The predicates the Monitor senses (some or all atoms of) with ``actions`` visible."""
    return frozenset(pred for pred, _ in sensed_patterns(authored, actions))


def unlocking(authored: AuthoredDomain, predicate: str) -> tuple[str, ...]:
    """The hidden actions whose unlocking would let the agent sense ``predicate``, in the
    domain's order."""
    return tuple(a for a in authored.actions_in(Partition.HIDDEN)
                 if predicate in observable_predicates(authored, (a,)))
