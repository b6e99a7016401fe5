"""Monitor (M of MAPE-K): observes the world and detects hazards.

It observes at the level of detail of the predicates in use: the atoms the
visible actions can mention.  With only MOVE and TURN visible the robot's
Monitor sees its cell, its heading and whether it is centred (MOVE asks for
``(fine-pos mid)``), not where in the cell it is; once the small actions are
visible it sees the fine position too.  Sensing is part of what supporting an
action costs.

After each action it compares what it observes with what the plan expected
and with the next action's precondition; a difference is a hazard, handed to
the Manager as one Observation: the state before, the action, the expected
state e, the observed atoms (hence the actual state c) and what the camera, if
the scenario gives the agent one, recognises around it.

It also compares what the step cost with what the agent's model says it costs:
an executed cost above the expected one by more than the tolerance (the
scenario's ``[agent] cost_tolerance``: executed > expected * (1 + tolerance))
is a deviation too, a *cost violation*, even when the world is as expected; the
Observation then carries ``cost = (expected, executed)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Callable

from ..authoring.declarations import AuthoredDomain
from ..authoring.observation import Pattern, sensed_patterns
from ..pddl import model as m
from ..pddl.semantics import Semantics, State
from ..planning.plans import Step

Camera = Callable[[set[str]], State]  # places -> the camera predicates' atoms seen around them


@dataclass(frozen=True)
class Observation:
    """What the Monitor saw: the sensed atoms and, after a step, the step's context."""

    atoms: State  # the observed atoms
    patterns: frozenset[Pattern]  # what could be observed
    before: State = frozenset()  # the belief just before the step
    action: Step | None = None  # the step taken
    expected: State = frozenset()  # e: the state the plan predicted
    deviation: bool = False  # the world is not as expected, or the next step cannot be taken
    camera: State = frozenset()  # what the camera recognised around the agent after a deviation
    cost: tuple[float, float] | None = None  # (expected, executed): a cost violation

    def covers(self, atom: m.Atom) -> bool:
        return Sensed.of(self.patterns).covers(atom)

    @property
    def actual(self) -> State:
        """c: the expected state with what was observed in place of what was predicted of it."""
        return merge(self.expected, self)


def merge(expected: State, observation: Observation) -> State:
    """The belief after observing: observed atoms replace what was predicted of them."""
    return (expected - covered(expected, observation.patterns)) | observation.atoms


class Sensed(frozenset):
    """The patterns a Monitor senses with one visible set, indexed by predicate once (the
    Monitor keeps one per visible set: no cache outlives it)."""

    @classmethod
    def of(cls, patterns) -> "Sensed":
        return patterns if isinstance(patterns, Sensed) else cls(patterns)

    @cached_property
    def by_predicate(self) -> dict[str, tuple[tuple[str | None, ...], ...]]:
        out: dict[str, list] = {}
        for pred, args in self:
            out.setdefault(pred, []).append(args)
        return {pred: tuple(sorted(args, key=lambda a: tuple(x is not None for x in a)))
                for pred, args in out.items()}

    @cached_property
    def _known(self) -> tuple[set[m.Atom], set[m.Atom]]:
        return set(), set()  # the atoms asked about so far, and those among them the patterns cover

    def covers(self, atom: m.Atom) -> bool:
        return any(len(args) == len(atom.args) and all(p is None or p == a for p, a in zip(args, atom.args))
                   for args in self.by_predicate.get(atom.predicate, ()))

    def covered(self, state: State) -> State:
        """The atoms of ``state`` these patterns cover.  A game meets the same atoms at every
        step: each atom is matched against the patterns once, and a state's covered atoms are
        a set intersection (54,914 matches took 0.13 s of a first case-study episode's 0.43)."""
        seen, yes = self._known
        for a in state - seen if isinstance(state, frozenset) else set(state) - seen:
            seen.add(a)
            if self.covers(a):
                yes.add(a)
        return State(yes.intersection(state))


def covered(state: State, patterns: frozenset[Pattern]) -> State:
    """The atoms of ``state`` the patterns cover."""
    return Sensed.of(patterns).covered(state)


class Monitor:
    def __init__(self, authored: AuthoredDomain, semantics: Semantics, fluents: frozenset[str] = frozenset(),
                 camera: Camera | None = None, cost_tolerance: float = 0.25):
        self.authored = authored
        self.cost_tolerance = cost_tolerance
        self.semantics = semantics
        self.fluents = fluents
        self.camera = camera
        self._patterns = lru_cache(maxsize=64)(self._compute_patterns)

    def _compute_patterns(self, actions: tuple[str, ...]) -> Sensed:
        return Sensed(sensed_patterns(self.authored, actions))

    def patterns(self, visible_actions: tuple[str, ...]) -> frozenset[Pattern]:
        return self._patterns(tuple(sorted(visible_actions)))

    def observe(self, world: State, visible_actions: tuple[str, ...]) -> Observation:
        """What the sensors of the visible actions show of ``world``."""
        patterns = self.patterns(visible_actions)
        return Observation(covered(world, patterns), patterns)

    def newly_sensed(self, before_actions: tuple[str, ...], o: Observation) -> bool:
        """Is the deviation ``o`` only in what the sensors of ``before_actions`` could not see
        (new sensors, switched on by the step, see what the belief could not hold)?"""
        old = self.patterns(before_actions)
        return covered(o.expected, old) == covered(o.atoms, old) and bool(o.atoms - covered(o.atoms, old))

    def after_step(self, world: State, visible_actions: tuple[str, ...], before: State, step: Step,
                   expected: State, next_step: Step | None,
                   cost: tuple[float, float] | None = None) -> Observation:
        """Observe after ``step``: a deviation when the world is not as expected, the next
        step cannot be taken, or the step cost more than expected (``cost``: the expected
        and the executed cost); the camera looks around the agent only then."""
        seen = self.observe(world, visible_actions)
        o = Observation(seen.atoms, seen.patterns, before, step, expected)
        violated = cost if cost is not None and self.cost_violated(*cost) else None
        if violated is None and self.consistent(expected, o, next_step):
            return o
        camera = frozenset()
        if self.camera is not None:
            places = {x for a in (*before, *o.actual) if a.predicate in self.fluents for x in a.args}
            camera = self.camera(places)
        return Observation(o.atoms, o.patterns, before, step, expected, True, camera, violated)

    def cost_violated(self, expected: float, executed: float) -> bool:
        """Did a step cost more than expected, beyond the tolerance?"""
        return executed > expected * (1 + self.cost_tolerance) + 1e-9

    def consistent(self, expected: State, observation: Observation, next_step: Step | None) -> bool:
        """Is the world as the plan expected, and can the next action be taken?"""
        predicted = covered(expected, observation.patterns)
        if predicted != observation.atoms:
            return False
        if next_step is None:
            return True
        belief = merge(expected, observation)
        action = self.semantics.actions.get(next_step.action)
        binding = self.semantics.binding(action, next_step.args) if action else None
        return binding is not None and self.semantics.holds(action.precondition, belief, binding)
