"""Monitor (M of MAPE-K): observes the world and detects hazards.

It observes at the level of detail of the predicates in use: the atoms the
visible actions can mention.  With only MOVE and TURN visible the robot's
Monitor sees its cell, its heading and whether it is centred (MOVE asks for
``(fine-pos mid)``), not where in the cell it is; once the small actions are
visible it sees the fine position too.  Sensing is part of what supporting an
action costs.

Before each action it compares what it observes with what the plan expected
and with the action's precondition; a difference is a hazard, recorded as the
pair (e, c) of expected and actual state.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

from ..authoring.declarations import AuthoredDomain
from ..pddl import model as m
from ..pddl.semantics import Semantics, State
from ..planning.plan import Step

Pattern = tuple[str, tuple[str | None, ...]]  # predicate, then a constant or None per argument


@dataclass(frozen=True)
class Observation:
    atoms: State  # the observed atoms
    patterns: frozenset[Pattern]  # what could be observed

    def covers(self, atom: m.Atom) -> bool:
        return _matches(atom, self.patterns)


def _matches(atom: m.Atom, patterns: frozenset[Pattern]) -> bool:
    for pred, args in patterns:
        if pred == atom.predicate and len(args) == len(atom.args) and all(
                p is None or p == a for p, a in zip(args, atom.args)):
            return True
    return False


class Monitor:
    def __init__(self, authored: AuthoredDomain, semantics: Semantics):
        self.authored = authored
        self.semantics = semantics
        self._patterns = lru_cache(maxsize=64)(self._compute_patterns)

    def _compute_patterns(self, actions: tuple[str, ...]) -> frozenset[Pattern]:
        out: set[Pattern] = set()
        for name in actions:
            a = self.authored.domain.action(name)
            for atom in (*m.atoms_of(a.precondition), *m.atoms_of(a.effect)):
                if atom.predicate != "=":
                    out.add((atom.predicate, tuple(None if x.startswith("?") else x for x in atom.args)))
        return frozenset(out)

    def patterns(self, visible_actions: tuple[str, ...]) -> frozenset[Pattern]:
        return self._patterns(tuple(sorted(visible_actions)))

    def observe(self, world: State, visible_actions: tuple[str, ...]) -> Observation:
        patterns = self.patterns(visible_actions)
        return Observation(State(a for a in world if _matches(a, patterns)), patterns)

    @staticmethod
    def merge(expected: State, observation: Observation) -> State:
        """The belief after observing: observed atoms replace what was predicted of them."""
        return State(a for a in expected if not observation.covers(a)) | observation.atoms

    def consistent(self, expected: State, observation: Observation, next_step: Step | None) -> bool:
        """Is the world as the plan expected, and can the next action be taken?"""
        predicted = State(a for a in expected if observation.covers(a))
        if predicted != observation.atoms:
            return False
        if next_step is None:
            return True
        belief = self.merge(expected, observation)
        action = self.semantics.actions.get(next_step.action)
        binding = self.semantics.binding(action, next_step.args) if action else None
        return binding is not None and self.semantics.holds(action.precondition, belief, binding)
