"""FOND domains as afplan domains: a non-deterministic action's other outcomes are hazards.

A FOND action ``a`` with a ``oneof`` (or PPDDL ``probabilistic``) effect becomes
the deterministic action ``a`` with its *intended* outcome (the first listed, or
the one ``--intended a=K`` names), and one hazard per other outcome::

    ;@ (:hazard a-outcome-2 :parameters (<a's parameters>) :triggers ((a ?p1 ...))
    ;@    :source <a's precondition> :effect <outcome 2> :class a :probability 1/n)

The trigger is bound to ``a``'s arguments (``HazardSchema.trigger_args``), so the
hazard strikes exactly when ``a`` is executed with them, instead of the intended
outcome, in the state before it: the FOND semantics.  Outcomes are equally likely
unless the file says otherwise (``probabilistic``; what its probabilities leave
over is the empty outcome).  An effect is expanded into its outcomes by
distributing ``and`` over ``oneof`` (nested ``oneof`` flattened); outcomes that
are the same effect are one outcome with their probabilities summed.
"""

from __future__ import annotations

from dataclasses import replace
from fractions import Fraction
from itertools import product

from ..errors import InputError, Loc
from ..pddl import model as m
from ..pddl.writer import write_effect
from .hazards import HazardSchema
from .requirements import requirements

MAX_OUTCOMES = 256  # per action: beyond it the expansion is refused, not silently cut
Outcome = tuple[Fraction, tuple[m.Effect, ...]]  # probability, the effect's parts


def is_nondeterministic(domain: m.Domain) -> bool:
    return any(_nondeterministic(a.effect) for a in domain.actions)


def _nondeterministic(e: m.Effect) -> bool:
    if isinstance(e, (m.OneOf, m.Probabilistic)):
        return True
    if isinstance(e, m.AndEffect):
        return any(_nondeterministic(p) for p in e.parts)
    if isinstance(e, (m.When, m.ForallEffect)):
        return _nondeterministic(e.effect)
    return False


def outcomes(e: m.Effect, action: str) -> list[Outcome]:
    """The deterministic outcomes of ``e`` with their probabilities, in the order written."""
    if isinstance(e, m.OneOf):
        if not e.outcomes:
            raise InputError(f"action '{action}': a 'oneof' with no outcomes", e.loc)
        share = Fraction(1, len(e.outcomes))
        return _merged([(p * share, parts) for o in e.outcomes for p, parts in outcomes(o, action)], action, e.loc)
    if isinstance(e, m.Probabilistic):
        listed = [(Fraction(str(p)) * q, parts) for p, o in e.outcomes for q, parts in outcomes(o, action)]
        rest = 1 - sum(Fraction(str(p)) for p, _ in e.outcomes)
        if rest < 0 or any(p <= 0 for p, _ in e.outcomes):
            raise InputError(f"action '{action}': the probabilities of a 'probabilistic' effect must be "
                             f"positive and sum to at most 1", e.loc)
        return _merged(listed + ([(rest, ())] if rest > 0 else []), action, e.loc)
    if isinstance(e, m.AndEffect):
        combined: list[Outcome] = [(Fraction(1), ())]
        for part in e.parts:
            combined = [(p * q, a + b) for (p, a), (q, b) in product(combined, outcomes(part, action))]
            if len(combined) > MAX_OUTCOMES:
                raise InputError(f"action '{action}' has more than {MAX_OUTCOMES} outcomes", e.loc)
        return _merged(combined, action, e.loc)
    if isinstance(e, (m.When, m.ForallEffect)) and _nondeterministic(e.effect):
        raise InputError(f"action '{action}': a non-deterministic effect inside a conditional or "
                         f"universal effect is not supported", e.loc)
    return [(Fraction(1), (e,))]


def _merged(items: list[Outcome], action: str, loc: Loc | None) -> list[Outcome]:
    """Outcomes that are the same effect become one, their probabilities summed."""
    out: dict[frozenset[str], Outcome] = {}
    for p, parts in items:
        key = frozenset(write_effect(x) for x in parts)
        if key in out:
            out[key] = (out[key][0] + p, out[key][1])
        else:
            out[key] = (p, parts)
    if len(out) > MAX_OUTCOMES:
        raise InputError(f"action '{action}' has more than {MAX_OUTCOMES} outcomes", loc)
    return list(out.values())


def _contradiction(parts: tuple[m.Effect, ...]) -> m.Atom | None:
    adds = {p.atom for p in parts if isinstance(p, m.Add)}
    return next((p.atom for p in parts if isinstance(p, m.Delete) and p.atom in adds), None)


def determinise(domain: m.Domain, intended: dict[str, int] | None = None,
                intended_loc: Loc | None = None) -> tuple[m.Domain, tuple[HazardSchema, ...]]:
    """The afplan domain of a FOND domain, intended outcomes as actions, and the hazards the
    others are (``declarations.determinised`` gives the authored domain both make).

    ``intended`` maps an action to the number (from 1) of its intended outcome."""
    intended = dict(intended or {})
    actions: list[m.Action] = []
    hazards: list[HazardSchema] = []
    for a in domain.actions:
        if not _nondeterministic(a.effect):
            actions.append(a)
            continue
        found = outcomes(a.effect, a.name)
        for k, (_, parts) in enumerate(found, 1):
            atom = _contradiction(parts)
            if atom is not None:
                raise InputError(f"action '{a.name}': outcome {k} both adds and deletes {atom}", a.effect.loc)
        chosen = intended.pop(a.name, 1)
        if not 1 <= chosen <= len(found):
            raise InputError(f"--intended {a.name}={chosen}: action '{a.name}' has {len(found)} "
                             f"outcome(s), numbered from 1", intended_loc or a.loc)
        actions.append(replace(a, effect=_effect(found[chosen - 1][1])))
        hazards += [_hazard(a, k, p, parts) for k, (p, parts) in enumerate(found, 1) if k != chosen]
    if intended:
        name = sorted(intended)[0]
        raise InputError(f"--intended {name}={intended[name]}: the domain has no non-deterministic "
                         f"action '{name}'", intended_loc)
    declared = tuple(r for r in domain.requirements if r not in (":non-deterministic", ":probabilistic-effects"))
    domain = replace(domain, actions=tuple(actions))
    domain = replace(domain, requirements=requirements(domain, declared))  # negative preconditions, say
    return domain, tuple(hazards)


def _effect(parts: tuple[m.Effect, ...]) -> m.Effect:
    return parts[0] if len(parts) == 1 else m.AndEffect(parts)


def _hazard(a: m.Action, k: int, p: Fraction, parts: tuple[m.Effect, ...]) -> HazardSchema:
    world = tuple(x for x in parts if not isinstance(x, m.Increase))  # a hazard's cost is not the agent's
    return HazardSchema(f"{a.name}-outcome-{k}", a.parameters, a.precondition, _effect(world),
                        (a.name,), a.name, a.loc, ((a.name, tuple(q.name for q in a.parameters)),),
                        float(p))


def parse_intended(values: tuple[str, ...]) -> dict[str, int]:
    """``--intended ACTION=K`` options as a map (K from 1)."""
    out: dict[str, int] = {}
    for v in values:
        name, sep, number = v.partition("=")
        if not sep or not name or not number.isdigit():
            raise InputError(f"--intended takes ACTION=K (K the outcome's number, from 1), not '{v}'")
        out[name.lower()] = int(number)
    return out
