"""The PDDL model: frozen dataclasses for domains, problems, formulas and effects.

Names are lower case (PDDL is case-insensitive).  Variables keep their ``?``.
Every node may carry the location it was read from; locations never take part
in equality, so a model re-read from written text equals the original.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Iterator, Union

from ..errors import Loc


def _loc() -> Loc | None:
    return field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Typed:
    """A typed name: a parameter, a constant or an object."""

    name: str
    type: str = "object"
    loc: Loc | None = _loc()

    @property
    def alternatives(self) -> tuple[str, ...]:
        """The types this name may have: one, or the members of an ``either`` type."""
        return type_alternatives(self.type)


def either_type(members: tuple[str, ...] | list[str]) -> str:
    """The type ``(either a b)`` as the model spells it (written back as it reads)."""
    return f"(either {' '.join(members)})"


def type_alternatives(type_: str) -> tuple[str, ...]:
    """``('a', 'b')`` for ``(either a b)``, ``(t,)`` for a plain type name ``t``."""
    if type_.startswith("(either "):
        return tuple(type_[len("(either "):-1].split())
    return (type_,)


# ---------------------------------------------------------------- formulas


@dataclass(frozen=True)
class Atom:
    predicate: str
    args: tuple[str, ...] = ()
    loc: Loc | None = _loc()

    def __str__(self) -> str:
        return f"({' '.join((self.predicate,) + self.args)})"

    def ground(self, binding: dict[str, str]) -> "Atom":
        return Atom(self.predicate, tuple(binding.get(a, a) for a in self.args))


@dataclass(frozen=True)
class Not:
    arg: "Formula"
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class And:
    parts: tuple["Formula", ...] = ()
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Or:
    parts: tuple["Formula", ...]
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Imply:
    antecedent: "Formula"
    consequent: "Formula"
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Exists:
    parameters: tuple[Typed, ...]
    body: "Formula"
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Forall:
    parameters: tuple[Typed, ...]
    body: "Formula"
    loc: Loc | None = _loc()


Formula = Union[Atom, Not, And, Or, Imply, Exists, Forall]
TRUE = And(())


# ---------------------------------------------------------------- effects


@dataclass(frozen=True)
class FunctionTerm:
    """A numeric fluent application such as ``(total-cost)`` or ``(road-length ?a ?b)``."""

    name: str
    args: tuple[str, ...] = ()
    loc: Loc | None = _loc()


Number = Union[int, float]


@dataclass(frozen=True)
class Add:
    atom: Atom
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Delete:
    atom: Atom
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class AndEffect:
    parts: tuple["Effect", ...] = ()
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class When:
    condition: Formula
    effect: "Effect"
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class ForallEffect:
    parameters: tuple[Typed, ...]
    effect: "Effect"
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Increase:
    """``(increase (total-cost) amount)``: the only numeric effect afplan plans with."""

    function: FunctionTerm
    amount: Union[Number, FunctionTerm]
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class OneOf:
    """A FOND non-deterministic choice between outcomes (read and written; afplan does
    not plan with it: a FOND planner bridge is future work)."""

    outcomes: tuple["Effect", ...]
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Probabilistic:
    """A PPDDL probabilistic effect: (probability, outcome) pairs."""

    outcomes: tuple[tuple[Number, "Effect"], ...]
    loc: Loc | None = _loc()


Effect = Union[Add, Delete, AndEffect, When, ForallEffect, Increase, OneOf, Probabilistic]
NO_EFFECT = AndEffect(())


# ---------------------------------------------------------------- domain and problem


@dataclass(frozen=True)
class PredicateDecl:
    name: str
    parameters: tuple[Typed, ...] = ()
    loc: Loc | None = _loc()

    @property
    def arity(self) -> int:
        return len(self.parameters)


@dataclass(frozen=True)
class FunctionDecl:
    name: str
    parameters: tuple[Typed, ...] = ()
    type: str = "number"
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Action:
    name: str
    parameters: tuple[Typed, ...] = ()
    precondition: Formula = TRUE
    effect: Effect = NO_EFFECT
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Domain:
    name: str
    requirements: tuple[str, ...] = ()
    types: tuple[Typed, ...] = ()  # each type with its parent type
    constants: tuple[Typed, ...] = ()
    predicates: tuple[PredicateDecl, ...] = ()
    functions: tuple[FunctionDecl, ...] = ()
    actions: tuple[Action, ...] = ()
    loc: Loc | None = _loc()

    def action(self, name: str) -> Action:
        for a in self.actions:
            if a.name == name:
                return a
        raise KeyError(name)

    def predicate(self, name: str) -> PredicateDecl | None:
        for p in self.predicates:
            if p.name == name:
                return p
        return None

    def with_actions(self, actions: tuple[Action, ...]) -> "Domain":
        return replace(self, actions=actions)


@dataclass(frozen=True)
class Metric:
    direction: str  # "minimize" or "maximize"
    expression: FunctionTerm
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Problem:
    name: str
    domain: str
    requirements: tuple[str, ...] = ()
    objects: tuple[Typed, ...] = ()
    init: tuple[Atom, ...] = ()
    numeric_init: tuple[tuple[FunctionTerm, Number], ...] = ()
    goal: Formula = TRUE
    metric: Metric | None = None
    loc: Loc | None = _loc()
    domain_loc: Loc | None = _loc()  # where the problem names its domain: (:domain NAME)


# ---------------------------------------------------------------- traversal


def atoms_of(node: Formula | Effect) -> Iterator[Atom]:
    """Every atom a formula or effect mentions, in order."""
    if isinstance(node, Atom):
        yield node
    elif isinstance(node, (Add, Delete)):
        yield node.atom
    elif isinstance(node, Not):
        yield from atoms_of(node.arg)
    elif isinstance(node, (And, Or)):
        for p in node.parts:
            yield from atoms_of(p)
    elif isinstance(node, AndEffect):
        for p in node.parts:
            yield from atoms_of(p)
    elif isinstance(node, Imply):
        yield from atoms_of(node.antecedent)
        yield from atoms_of(node.consequent)
    elif isinstance(node, (Exists, Forall)):
        yield from atoms_of(node.body)
    elif isinstance(node, When):
        yield from atoms_of(node.condition)
        yield from atoms_of(node.effect)
    elif isinstance(node, ForallEffect):
        yield from atoms_of(node.effect)
    elif isinstance(node, OneOf):
        for o in node.outcomes:
            yield from atoms_of(o)
    elif isinstance(node, Probabilistic):
        for _, o in node.outcomes:
            yield from atoms_of(o)


def conjuncts(formula: Formula) -> tuple[Formula, ...]:
    """The parts of a conjunction (a single formula is its own only part)."""
    if isinstance(formula, And):
        return tuple(q for p in formula.parts for q in conjuncts(p))
    return (formula,)


def conjoin(*formulas: Formula) -> Formula:
    parts = tuple(q for f in formulas for q in conjuncts(f))
    return parts[0] if len(parts) == 1 else And(parts)


def effect_parts(effect: Effect) -> tuple[Effect, ...]:
    if isinstance(effect, AndEffect):
        return tuple(q for p in effect.parts for q in effect_parts(p))
    return (effect,)


def literals(effect: Effect) -> Iterator[Add | Delete]:
    """The adds and deletes of a deterministic effect, through ``and``, ``when`` and ``forall``
    (their atoms as written, variables unbound)."""
    for part in effect_parts(effect):
        if isinstance(part, (Add, Delete)):
            yield part
        elif isinstance(part, (When, ForallEffect)):
            yield from literals(part.effect)


def changed_atoms(effect: Effect) -> Iterator[Atom]:
    """The atoms an effect may add or delete -- through ``and``, ``when`` and ``forall``, and
    every outcome of ``oneof`` and ``probabilistic`` -- as written (variables unbound).  The
    one definition of what an effect changes: a ``when`` condition's atoms are read, not
    changed."""
    for part in effect_parts(effect):
        if isinstance(part, (Add, Delete)):
            yield part.atom
        elif isinstance(part, (When, ForallEffect)):
            yield from changed_atoms(part.effect)
        elif isinstance(part, OneOf):
            for outcome in part.outcomes:
                yield from changed_atoms(outcome)
        elif isinstance(part, Probabilistic):
            for _, outcome in part.outcomes:
                yield from changed_atoms(outcome)


def combine_effects(*effects: Effect) -> Effect:
    parts = tuple(q for e in effects for q in effect_parts(e))
    return parts[0] if len(parts) == 1 else AndEffect(parts)
