"""Write the PDDL model as plain PDDL text that Fast Downward, unified-planning and
the ``pddl`` package all read.

Output is deterministic: the order of the model is kept, so a task written from
a file that was read unchanged gives a planner the same task, tie-breaking
included.  ``(either a b)`` types are taken out of the text (``either.py``): the
domain and problem written are those planners read, names and plans unchanged.
"""

from __future__ import annotations

from . import model as m
from .either import planner_domain, planner_problem


def write_typed(items: tuple[m.Typed, ...], typed: bool) -> str:
    """``?a ?b - t ?c - u``: consecutive names of one type share their ``- t``.

    A last run of type ``object`` is written untyped, which means the same: the
    ``pddl`` package (0.5.1) refuses ``- object`` unless ``object`` is declared.
    """
    if not typed:
        return " ".join(i.name for i in items)
    out: list[str] = []
    run: list[str] = []
    for k, it in enumerate(items):
        run.append(it.name)
        if k + 1 == len(items) and it.type == "object":
            out.append(" ".join(run))
        elif k + 1 == len(items) or items[k + 1].type != it.type:
            out.append(" ".join(run) + f" - {it.type}")
            run = []
    return " ".join(out)


def _distinct(params: tuple[m.Typed, ...]) -> tuple[m.Typed, ...]:
    """Predicate parameters with distinct names.

    Their names mean nothing, and real files repeat them (logistics declares
    ``(in ?obj ?obj)``), which unified-planning reads as a predicate of arity 1.
    """
    if len({p.name for p in params}) == len(params):
        return params
    taken = {p.name for p in params}
    out: list[m.Typed] = []
    for p in params:
        name, k = p.name, 1
        while any(q.name == name for q in out) or (name != p.name and name in taken):
            k += 1
            name = f"{p.name}{k}"
        out.append(p if name == p.name else m.Typed(name, p.type, p.loc))
    return tuple(out)


class _Writer:
    def __init__(self, typed: bool):
        self.typed = typed

    def term(self, t: m.FunctionTerm) -> str:
        return f"({' '.join((t.name,) + t.args)})"

    def formula(self, f: m.Formula) -> str:
        if isinstance(f, m.Atom):
            return str(f)
        if isinstance(f, m.Not):
            return f"(not {self.formula(f.arg)})"
        if isinstance(f, m.And):
            return "(and " + " ".join(self.formula(p) for p in f.parts) + ")" if f.parts else "(and)"
        if isinstance(f, m.Or):
            return "(or " + " ".join(self.formula(p) for p in f.parts) + ")"
        if isinstance(f, m.Imply):
            return f"(imply {self.formula(f.antecedent)} {self.formula(f.consequent)})"
        if isinstance(f, (m.Exists, m.Forall)):
            q = "exists" if isinstance(f, m.Exists) else "forall"
            return f"({q} ({write_typed(f.parameters, self.typed)}) {self.formula(f.body)})"
        raise TypeError(f"not a formula: {f!r}")

    def effect(self, e: m.Effect) -> str:
        if isinstance(e, m.Add):
            return str(e.atom)
        if isinstance(e, m.Delete):
            return f"(not {e.atom})"
        if isinstance(e, m.AndEffect):
            return "(and " + " ".join(self.effect(p) for p in e.parts) + ")" if e.parts else "(and)"
        if isinstance(e, m.When):
            return f"(when {self.formula(e.condition)} {self.effect(e.effect)})"
        if isinstance(e, m.ForallEffect):
            return f"(forall ({write_typed(e.parameters, self.typed)}) {self.effect(e.effect)})"
        if isinstance(e, m.Increase):
            amount = self.term(e.amount) if isinstance(e.amount, m.FunctionTerm) else str(e.amount)
            return f"(increase {self.term(e.function)} {amount})"
        if isinstance(e, m.OneOf):
            return "(oneof " + " ".join(self.effect(o) for o in e.outcomes) + ")"
        if isinstance(e, m.Probabilistic):
            return "(probabilistic " + " ".join(f"{p} {self.effect(o)}" for p, o in e.outcomes) + ")"
        raise TypeError(f"not an effect: {e!r}")


def write_formula(f: m.Formula) -> str:
    """A formula as PDDL text, e.g. ``(and (at c1) (not (oil c1)))``."""
    return _Writer(True).formula(f)


def write_effect(e: m.Effect) -> str:
    """An effect as PDDL text, e.g. ``(and (not (at c1)) (at c2))``."""
    return _Writer(True).effect(e)


def write_domain(d: m.Domain) -> str:
    typed = bool(d.types) or ":typing" in d.requirements
    d = planner_domain(d)
    w = _Writer(typed)
    out = [f"(define (domain {d.name})"]
    if d.requirements:
        out.append(f"  (:requirements {' '.join(d.requirements)})")
    if d.types:
        types = write_typed(d.types, True)
        if types.endswith(" - object"):  # the last run below object needs no parent, as usual
            types = types[: -len(" - object")]
        out.append(f"  (:types {types})")
    if d.constants:
        out.append(f"  (:constants {write_typed(d.constants, typed)})")
    out.append("  (:predicates")
    for p in d.predicates:
        args = write_typed(_distinct(p.parameters), typed)
        out.append(f"    ({p.name}{' ' + args if args else ''})")
    out.append("  )")
    if d.functions:
        fs = " ".join(
            f"({f.name}{' ' + write_typed(_distinct(f.parameters), typed) if f.parameters else ''}) - {f.type}"
            for f in d.functions)
        out.append(f"  (:functions {fs})")
    for a in d.actions:
        out.append(f"  (:action {a.name}")
        out.append(f"    :parameters ({write_typed(a.parameters, typed)})")
        # Always written, as "(and)" when empty: the PDDL rules let it be left out,
        # but the ``pddl`` package 0.5.1 fails on an action without it (a TypeError).
        out.append(f"    :precondition {w.formula(a.precondition)}")
        # Fast Downward's translator crashes on a bare (increase ...) effect: give it a conjunction.
        effect = m.AndEffect((a.effect,)) if isinstance(a.effect, m.Increase) else a.effect
        out.append(f"    :effect {w.effect(effect)})")
    out.append(")")
    return "\n".join(out) + "\n"


def write_problem(p: m.Problem, domain: m.Domain) -> str:
    typed = bool(domain.types) or ":typing" in domain.requirements
    p = planner_problem(p, domain)
    w = _Writer(typed)
    # The name of the domain it is written for: a problem read with --allow-domain-mismatch
    # names another, which Fast Downward refuses.
    out = [f"(define (problem {p.name})", f"  (:domain {domain.name})"]
    if p.requirements:
        out.append(f"  (:requirements {' '.join(p.requirements)})")
    if p.objects:
        out.append(f"  (:objects {write_typed(p.objects, typed)})")
    out.append("  (:init")
    out.extend(f"    {a}" for a in p.init)
    out.extend(f"    (= {w.term(t)} {v})" for t, v in p.numeric_init)
    out.append("  )")
    out.append(f"  (:goal {w.formula(p.goal)})")
    if p.metric:
        out.append(f"  (:metric {p.metric.direction} {w.term(p.metric.expression)})")
    out.append(")")
    return "\n".join(out) + "\n"
