"""PDDL requirement flags: which a domain uses, and which its compiled form must declare."""

from __future__ import annotations

from ..errors import Loc
from ..pddl import model as m


def requirements(domain: m.Domain, declared: tuple[str, ...] = ()) -> tuple[str, ...]:
    """The requirements a domain uses, after those it declares (declared order kept)."""
    used = set(requirements_used(domain))
    covered = set(declared)
    if ":adl" in covered:
        covered |= {":strips", ":typing", ":negative-preconditions", ":disjunctive-preconditions",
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
    used: dict[str, Loc | None] = {}

    def need(flag: str, loc: Loc | None) -> None:
        used.setdefault(flag, loc)

    for t in (*domain.types, *domain.constants, *(q for pr in domain.predicates for q in pr.parameters)):
        if t.type != "object" or domain.types:
            need(":typing", t.loc)

    def visit_formula(f: m.Formula, positive: bool = True) -> None:
        if isinstance(f, m.Atom):
            if f.predicate == "=":
                need(":equality", f.loc)
            if not positive:
                need(":negative-preconditions", f.loc)
        elif isinstance(f, m.Not):
            visit_formula(f.arg, not positive)
        elif isinstance(f, (m.And, m.Or)):
            if isinstance(f, m.Or):
                need(":disjunctive-preconditions", f.loc)
            for p in f.parts:
                visit_formula(p, positive)
        elif isinstance(f, m.Imply):
            need(":disjunctive-preconditions", f.loc)
            visit_formula(f.antecedent, not positive)
            visit_formula(f.consequent, positive)
        elif isinstance(f, (m.Exists, m.Forall)):
            need(":existential-preconditions" if isinstance(f, m.Exists) == positive
                 else ":universal-preconditions", f.loc)
            visit_formula(f.body, positive)

    def visit_effect(e: m.Effect) -> None:
        if isinstance(e, m.AndEffect):
            for p in e.parts:
                visit_effect(p)
        elif isinstance(e, m.When):
            need(":conditional-effects", e.loc)
            visit_formula(e.condition)
            visit_effect(e.effect)
        elif isinstance(e, m.ForallEffect):
            need(":conditional-effects", e.loc)
            visit_effect(e.effect)
        elif isinstance(e, m.Increase):
            need(":action-costs", e.loc)
        elif isinstance(e, m.OneOf):
            need(":non-deterministic", e.loc)
            for o in e.outcomes:
                visit_effect(o)
        elif isinstance(e, m.Probabilistic):
            need(":probabilistic-effects", e.loc)
            for _, o in e.outcomes:
                visit_effect(o)
        elif isinstance(e, (m.Add, m.Delete)):
            need(":strips", e.loc)

    for a in domain.actions:
        visit_formula(a.precondition)
        visit_effect(a.effect)
    for f in domain.functions:
        need(":action-costs", f.loc)
    return {r: used[r] for r in REQUIREMENT_ORDER if r in used}
