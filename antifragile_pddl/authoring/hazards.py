"""The hazard model: one home for every rule about where and when a hazard strikes.

A hazard schema is an action of the environment (README, "Authoring a domain"): a
source condition, an effect, optional triggers, a class and a probability.  This module
owns what follows from it, and every part of afplan asks it rather than restating a rule:

- **the trigger convention** (SPEC section 1, ``counts_at``): a hazard with triggers counts
  at a state only before one of its triggers; an unrestricted one at every state;
- **when it strikes** (``strikes``): a triggered hazard instead of its trigger, in the
  state before the step; an unrestricted one after any step, in the state the step led to;
- **its binding to a trigger** (``bound_by``, ``fits``): a trigger written with arguments,
  ``(drive ?from ?to)``, binds the hazard's parameters to the executed step's, so that it
  strikes only in that grounding;
- **its groundings and consequences at a state** (``groundings``, ``consequences``);
- **the steps it forbids** (``source_before``, ``ground_trigger_sources``): where a known
  hazard would strike on a step, robust planning forbids the step -- and only there;
- **its sources** (``source_at``, ``ground_sources``) and **its area** (``in_area``): the
  states where it can strike on something the agent can do there;
- **what it changes** (``changed_predicates``, through ``m.changed_atoms``).

The compiler (robust tasks), the analyses (ground hazards), the environment (the game),
the agent's Analyzer, Planner and Manager, and the hazard learner all call these methods.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field, replace
from functools import cached_property

from ..errors import Loc
from ..pddl import model as m
from ..pddl.semantics import Semantics

State = frozenset[m.Atom]
GroundSources = tuple[tuple[tuple[m.Atom, bool], ...], ...]


class Strikes(enum.Enum):
    """When a hazard strikes, relative to the agent's step."""

    INSTEAD = "instead of its trigger"  # in the state before the step; the step's effect does not happen
    AFTER = "after a step"  # in the state the step led to


@dataclass(frozen=True)
class HazardSchema:
    """An environment action: where it can strike (source) and what it does (effect).

    ``triggers`` is None for a hazard that can strike in any state satisfying the
    source; otherwise it strikes only when the agent executes one of those actions.
    ``trigger_args`` holds the triggers written with arguments and their terms.
    ``probability``, when given, is the chance it strikes when it can (each such hazard
    its own share of one draw); otherwise the scenario's hazard probability applies.
    """

    name: str
    parameters: tuple[m.Typed, ...]
    source: m.Formula
    effect: m.Effect
    triggers: tuple[str, ...] | None = None
    hazard_class: str | None = None
    loc: Loc | None = field(default=None, compare=False)
    trigger_args: tuple[tuple[str, tuple[str, ...]], ...] = ()
    probability: float | None = None

    # ---------------------------------------------------------------- the trigger convention

    def counts_at(self, next_action: str | None) -> bool:
        """Does this hazard count at a state whose next action is ``next_action`` (None: the
        path ends there, or the agent waits)?  A hazard with triggers counts only before one
        of them; an unrestricted one counts at every state, the goal state included."""
        return self.triggers is None or next_action in self.triggers

    def counts_before_any(self, actions) -> bool:
        """Does it count at a state some of whose possible next ``actions`` it concerns?"""
        return self.counts_at(None) or any(self.counts_at(a) for a in actions)

    @property
    def strikes(self) -> Strikes:
        return Strikes.AFTER if self.triggers is None else Strikes.INSTEAD

    @property
    def is_chance_outcome(self) -> bool:
        """A chance outcome of its trigger (a FOND action's other outcome): the step may
        work next time, so the agent never forbids it where this hazard strikes."""
        return self.probability is not None

    # ---------------------------------------------------------------- binding to a trigger

    @cached_property
    def bound_triggers(self) -> dict[str, tuple[str, ...]]:
        """The triggers written with arguments, with their terms."""
        return dict(self.trigger_args)

    def bound_by(self, action: str, args: tuple[str, ...]) -> dict[str, str] | None:
        """The hazard's parameters fixed by executing ``action`` with ``args``: {} for an
        unbound trigger (any grounding whose source holds may strike), None when this step
        cannot trigger it (not a trigger, or arguments that contradict a bound trigger's
        constants or repeated variables)."""
        if self.triggers is None or not self.counts_at(action):
            return None
        terms = self.bound_triggers.get(action)
        if terms is None:
            return {}
        binding: dict[str, str] = {}
        for term, arg in zip(terms, args):
            if not term.startswith("?"):
                if term != arg:
                    return None
            elif binding.setdefault(term, arg) != arg:
                return None
        return binding

    @staticmethod
    def fits(binding: dict[str, str], fixed: dict[str, str]) -> bool:
        """Does a grounding agree with the parameters a step fixed (``bound_by``)?"""
        return all(binding.get(k) == v for k, v in fixed.items())

    def ground_triggers(self, args: tuple[str, ...]) -> frozenset[tuple[str, tuple[str, ...]]] | None:
        """The ground trigger steps the grounding ``args`` of this hazard strikes on, for the
        bound triggers (None: no trigger is bound)."""
        if not self.trigger_args:
            return None
        value = {p.name: a for p, a in zip(self.parameters, args)}
        return frozenset((action, tuple(value.get(t, t) for t in terms)) for action, terms in self.trigger_args)

    @property
    def fully_bound(self) -> bool:
        """Is every trigger bound, each of its terms a parameter or a constant?"""
        names = {p.name for p in self.parameters}
        return set(self.bound_triggers) == set(self.triggers or ()) and not any(
            t.startswith("?") and t not in names for terms in self.bound_triggers.values() for t in terms)

    # ---------------------------------------------------------------- at a state

    def groundings(self, semantics: Semantics, state: State, action: str | None = None,
                   args: tuple[str, ...] = ()) -> list[dict[str, str]]:
        """The groundings under which it counts at ``state`` when the next step is ``action``
        with ``args`` (None: the path ends or waits there): its source holds, and a bound
        trigger's parameters are the step's arguments."""
        return list(self._groundings(semantics, state, action, args))

    def can_strike(self, semantics: Semantics, state: State, action: str | None = None,
                   args: tuple[str, ...] = ()) -> bool:
        """Does it count at ``state`` before ``action`` with ``args`` under some grounding?"""
        return next(self._groundings(semantics, state, action, args), None) is not None

    def _groundings(self, semantics: Semantics, state: State, action: str | None, args: tuple[str, ...]):
        if not self.counts_at(action):
            return
        fixed = {} if action is None or self.triggers is None else self.bound_by(action, args)
        if fixed is None:
            return
        rest = tuple(p for p in self.parameters if p.name not in fixed)  # the step binds the others
        for b in semantics.satisfying(rest, self.source, state, fixed):
            yield {**fixed, **b}

    def consequences(self, semantics: Semantics, state: State, action: str | None = None,
                     args: tuple[str, ...] | None = None) -> list[State]:
        """The states this hazard can leave from ``state``: one per grounding whose source holds
        (before ``action`` with ``args``; without ``args`` every grounding, bound or not)."""
        if args is None:
            bindings = semantics.satisfying(self.parameters, self.source, state) if self.counts_at(action) else ()
        else:
            bindings = self.groundings(semantics, state, action, args)
        return [semantics.apply_effect(self.effect, state, b).state for b in bindings]

    def in_area(self, semantics: Semantics, state: State) -> bool:
        """Is ``state`` in this hazard's area: can it strike on something done from here?

        An unrestricted hazard's area is its source.  A triggered hazard's area is where
        some step of one of its triggers, applicable here, would be struck: for an unbound
        trigger, where the source holds; for a bound one, where a ground step of it is
        applicable and its grounding's source holds (the rover next to a soft spot, not
        everywhere while some spot is soft)."""
        holds = semantics.satisfying(self.parameters, self.source, state)
        if self.triggers is None or any(t not in self.bound_triggers for t in self.triggers):
            return next(holds, None) is not None
        for b in holds:
            for action, terms in self.trigger_args:
                if semantics.applicable(action, tuple(b.get(t, t) for t in terms), state):
                    return True
        return False

    def area_formula(self, domain: m.Domain) -> m.Formula:
        """``in_area`` as a closed formula (a goal's "out of the area" is its negation)."""
        if self.triggers is None or not self.trigger_args:
            return self.source_at()
        parts = []
        for name in self.triggers:
            action = domain.action(name)
            if name not in self.bound_triggers:
                parts.append(self.source_at())
                continue
            taken = frozenset(p.name for p in action.parameters)
            body = m.conjoin(action.precondition, self.source_before(action, taken))
            parts.append(m.Exists(action.parameters, body) if action.parameters else body)
        parts = list(dict.fromkeys(parts))
        return parts[0] if len(parts) == 1 else m.Or(tuple(parts))

    # ---------------------------------------------------------------- what it changes

    @cached_property
    def changed_predicates(self) -> frozenset[str]:
        """The predicates its effect adds or deletes (``m.changed_atoms``)."""
        return frozenset(a.predicate for a in m.changed_atoms(self.effect))

    # ---------------------------------------------------------------- formulas

    def source_at(self, taken: frozenset[str] = frozenset()) -> m.Formula:
        """The condition "the current state is a source of this hazard" (parameters quantified;
        those named like a variable in ``taken``, an action's parameters, renamed)."""
        return _quantified(self.source, self.parameters, taken, {})

    def source_before(self, action: m.Action, taken: frozenset[str]) -> m.Formula:
        """"``action`` is taken where this hazard strikes on it": for a trigger bound to its
        arguments, the source with those parameters replaced by the action's (constants and
        repeated variables as equalities), the rest quantified; else ``source_at``."""
        terms = self.bound_triggers.get(action.name)
        if terms is None:
            return self.source_at(taken)
        mapping: dict[str, str] = {}
        equal: list[m.Formula] = []
        for term, p in zip(terms, action.parameters):
            if not term.startswith("?"):
                equal.append(m.Atom("=", (p.name, term)))
            elif term in mapping:
                equal.append(m.Atom("=", (p.name, mapping[term])))
            else:
                mapping[term] = p.name
        rest = tuple(q for q in self.parameters if q.name not in mapping)
        return m.conjoin(*equal, _quantified(self.source, rest, taken, mapping))

    # ---------------------------------------------------------------- ground sources

    def ground_sources(self, semantics: Semantics, state: State, fluents: frozenset[str]) -> GroundSources | None:
        """Where it may strike, in the ground: one conjunction of fluent literals per way its
        source can hold, the static facts (predicates not in ``fluents``) evaluated in
        ``state``.  The same condition as ``source_at``, for a translated task; None when
        the source is not a conjunction of literals."""
        split = self._split_source(fluents)
        if split is None:
            return None
        body, fluent, params = split
        out = {tuple((a.ground(b), holds) for a, holds in fluent) for b in semantics.satisfying(params, body, state)}
        return tuple(sorted(out, key=repr))

    def ground_trigger_sources(self, semantics: Semantics, state: State, fluents: frozenset[str]):
        """``ground_sources`` of a hazard bound to its trigger's arguments: each ground trigger
        step ``(action, args)``, with the conjunctions of fluent literals in which taking it
        strikes (sorted); None when the source is not a conjunction of literals or a trigger
        is not bound (``fully_bound``)."""
        split = self._split_source(fluents) if self.fully_bound else None
        if split is None:
            return None
        body, fluent, params = split
        out: dict[tuple[str, tuple[str, ...]], set] = {}
        for b in semantics.satisfying(params, body, state):
            partial = tuple((a.ground(b), holds) for a, holds in fluent)
            for action, terms in self.trigger_args:
                out.setdefault((action, tuple(b.get(t, t) for t in terms)), set()).add(partial)
        return tuple((step, tuple(sorted(ps, key=repr))) for step, ps in sorted(out.items()))

    def _split_source(self, fluents: frozenset[str]):
        """A conjunctive source as (its static part, its fluent literals, the parameters they
        or a bound trigger name); None otherwise.  A parameter only the effect names (where a
        learned slide ends) does not say where the hazard strikes: it is not enumerated."""
        static, fluent = [], []
        for p in m.conjuncts(self.source):
            atom = p.arg if isinstance(p, m.Not) else p
            if not isinstance(atom, m.Atom):
                return None
            (fluent if atom.predicate in fluents else static).append((atom, not isinstance(p, m.Not)))
        named = {x for a, _ in (*static, *fluent) for x in a.args} | {t for _, ts in self.trigger_args for t in ts}
        params = tuple(p for p in self.parameters if p.name in named)
        return m.conjoin(*(a if holds else m.Not(a) for a, holds in static)), fluent, params


def _quantified(source: m.Formula, params: tuple[m.Typed, ...], taken: frozenset[str],
                mapping: dict[str, str]) -> m.Formula:
    """``source`` renamed by ``mapping``, with ``params`` quantified, each renamed away from
    ``taken`` and from the names ``mapping`` already gives."""
    if not params and not mapping:
        return source
    mapping = dict(mapping)
    fresh = []
    for p in params:
        name, k = p.name, 1
        while name in taken or name in mapping.values():
            k += 1
            name = f"{p.name}-{k}"
        mapping[p.name] = name
        fresh.append(replace(p, name=name))
    body = _renamed(source, mapping)
    return m.Exists(tuple(fresh), body) if fresh else body


def _renamed(f: m.Formula, mapping: dict[str, str]) -> m.Formula:
    if isinstance(f, m.Atom):
        return replace(f, args=tuple(mapping.get(a, a) for a in f.args))
    if isinstance(f, m.Not):
        return replace(f, arg=_renamed(f.arg, mapping))
    if isinstance(f, (m.And, m.Or)):
        return replace(f, parts=tuple(_renamed(p, mapping) for p in f.parts))
    if isinstance(f, m.Imply):
        return replace(f, antecedent=_renamed(f.antecedent, mapping), consequent=_renamed(f.consequent, mapping))
    inner = {k: v for k, v in mapping.items() if k not in {p.name for p in f.parameters}}
    return replace(f, body=_renamed(f.body, inner))


def forbidding(action: m.Action, hazards: tuple[HazardSchema, ...]) -> m.Action:
    """``action`` with the steps the known ``hazards`` would strike on forbidden: robust
    planning's precondition guards (a triggered hazard's source, bound to the step)."""
    taken = frozenset(p.name for p in action.parameters)
    guards = [m.Not(h.source_before(action, taken)) for h in hazards if h.counts_at(action.name)]
    return replace(action, precondition=m.conjoin(action.precondition, *guards)) if guards else action


def avoiding_goal(goal: m.Formula, hazards: tuple[HazardSchema, ...]) -> m.Formula:
    """``goal`` that does not end in a source of an unrestricted hazard (it counts at the goal state)."""
    guards = [m.Not(h.source_at()) for h in hazards if h.counts_at(None)]
    return m.conjoin(goal, *guards) if guards else goal
