"""PDDL requirement flags: which a domain uses, and which its compiled form must declare."""

from __future__ import annotations

from ..errors import Loc
from ..pddl import model as m


def requirements(domain: m.Domain, declared: tuple[str, ...] = ()) -> tuple[str, ...]:
    """The requirements a domain uses, after those it declares (declared order kept)."""
    used = set(requirements_used(domain))
    covered = set(declared)
    if ":adl" in covered:
        # :adl covers :typing too, but the ``pddl`` package (0.5.1) refuses types under :adl
        # alone ("typing requirement is not specified"): :typing is written out when used.
        covered |= {":strips", ":negative-preconditions", ":disjunctive-preconditions",
                    ":equality", ":existential-preconditions", ":universal-preconditions",
                    ":conditional-effects"}
    if ":quantified-preconditions" in covered:
        covered |= {":existential-preconditions", ":universal-preconditions"}
    extra = [r for r in REQUIREMENT_ORDER if r in used and r not in covered]
    out = list(declared) + extra
    return tuple(out) if out else (":strips",)


REQUIREMENT_ORDER = (":strips", ":typing", ":negative-preconditions", ":disjunctive-preconditions",
                     ":equality", ":existential-preconditions", ":universal-preconditions",
                     ":conditional-effects", ":action-costs", ":non-deterministic", ":probabilistic-effects")


def requirements_used(domain: m.Domain) -> dict[str, Loc | None]:
    """Every requirement flag the domain's constructs need, with where it is first needed."""
    need = _Needs()
    for t in (*domain.types, *domain.constants, *(q for pr in domain.predicates for q in pr.parameters)):
        if t.type != "object" or domain.types:
            need(":typing", t.loc)
    for a in domain.actions:
        need.formula(a.precondition)
        need.effect(a.effect)
    for f in domain.functions:
        need(":action-costs", f.loc)
    return {r: need.used[r] for r in REQUIREMENT_ORDER if r in need.used}


class _Needs:
    """The flags found so far, each with the place that first needs it."""

    def __init__(self) -> None:
        self.used: dict[str, Loc | None] = {}

    def __call__(self, flag: str, loc: Loc | None) -> None:
        self.used.setdefault(flag, loc)

    def formula(self, f: m.Formula, positive: bool = True) -> None:
        if isinstance(f, m.Atom):
            if f.predicate == "=":
                self(":equality", f.loc)
            if not positive:
                self(":negative-preconditions", f.loc)
        elif isinstance(f, m.Not):
            self.formula(f.arg, not positive)
        elif isinstance(f, (m.And, m.Or)):
            if isinstance(f, m.Or):
                self(":disjunctive-preconditions", f.loc)
            for p in f.parts:
                self.formula(p, positive)
        elif isinstance(f, m.Imply):
            self(":disjunctive-preconditions", f.loc)
            self.formula(f.antecedent, not positive)
            self.formula(f.consequent, positive)
        elif isinstance(f, (m.Exists, m.Forall)):
            # The flag of the quantifier as written (the ``pddl`` package asks for it), and
            # the one of its meaning: (not (exists ...)) is a universal condition.
            written = ":existential-preconditions" if isinstance(f, m.Exists) else ":universal-preconditions"
            self(written, f.loc)
            self(":existential-preconditions" if isinstance(f, m.Exists) == positive
                 else ":universal-preconditions", f.loc)
            self.formula(f.body, positive)

    def effect(self, e: m.Effect) -> None:
        if isinstance(e, m.AndEffect):
            for p in e.parts:
                self.effect(p)
        elif isinstance(e, m.When):
            self(":conditional-effects", e.loc)
            self.formula(e.condition)
            self.effect(e.effect)
        elif isinstance(e, m.ForallEffect):
            self(":conditional-effects", e.loc)
            self.effect(e.effect)
        elif isinstance(e, m.Increase):
            self(":action-costs", e.loc)
        elif isinstance(e, m.OneOf):
            self(":non-deterministic", e.loc)
            for o in e.outcomes:
                self.effect(o)
        elif isinstance(e, m.Probabilistic):
            self(":probabilistic-effects", e.loc)
            for _, o in e.outcomes:
                self.effect(o)
        elif isinstance(e, (m.Add, m.Delete)):
            self(":strips", e.loc)
