"""``(either a b)`` types taken out of the text written for planners.

afplan's model keeps either types (``Semantics`` matches an object of type t when t
is a member or below one), so every stage working on the model -- the analysis's
grounding, the agent, the validator -- reads them as written.  Fast Downward's
translator refuses them on action parameters and quantified variables (and
unified-planning's reader and the ``pddl`` package need not read them at all), so
the writer takes them out of the text it writes, keeping every name:

- members below another member are dropped (``(either crate heavy-crate)`` is
  ``crate``), so the remaining members are disjoint; one left is a plain type;
- an action parameter gets the closest type above its members (often ``object``)
  and a static guard ``(either-a-b ?x)`` joins the precondition; the problem's
  initial state holds the guard of every object of type a or b.  The action
  keeps its name, so plans come back in the author's names with nothing to map,
  each ground action stays one operator (copies per alternative would grow as
  m^k with k such parameters), and Fast Downward folds the static guards away;
- a quantified variable (``exists``, ``forall``, a ``forall`` effect, in the
  domain or the goal) is expanded over the members: ``(exists (?x - (either a
  b)) f)`` is ``(or (exists (?x - a) f) (exists (?x - b) f))``, ``forall`` and
  ``forall`` effects a conjunction -- exact, since the members are disjoint, and
  needing nothing the problem must declare;
- a predicate or function parameter gets the closest common type.
"""

from __future__ import annotations

from dataclasses import replace
from itertools import product

from . import model as m


def has_either(domain: m.Domain) -> bool:
    params = [p for a in domain.actions for p in a.parameters]
    params += [p for d in (*domain.predicates, *domain.functions) for p in d.parameters]
    return any(len(p.alternatives) > 1 for p in params) or any(
        len(p.alternatives) > 1 for a in domain.actions for n in _quantifiers(a) for p in n.parameters)


def planner_domain(domain: m.Domain) -> m.Domain:
    """``domain`` with no either type left (module docstring)."""
    if not has_either(domain):
        return domain
    e = _Either(domain)
    actions = tuple(replace(a, parameters=e.params(a.parameters),
                            precondition=m.conjoin(e.formula(a.precondition), *e.guards(a.parameters)),
                            effect=e.effect(a.effect)) for a in domain.actions)
    predicates = tuple(replace(p, parameters=e.params(p.parameters)) for p in domain.predicates)
    functions = tuple(replace(f, parameters=e.params(f.parameters)) for f in domain.functions)
    guards = tuple(m.PredicateDecl(g, (m.Typed("?x", e.closest(t)),)) for t, g in e.guard_names.items())
    reqs = domain.requirements
    if e.disjunctive and not {":disjunctive-preconditions", ":adl"} & set(reqs):
        reqs = reqs + (":disjunctive-preconditions",)
    return replace(domain, requirements=reqs, predicates=predicates + guards, functions=functions,
                   actions=actions)


def planner_problem(problem: m.Problem, domain: m.Domain) -> m.Problem:
    """``problem`` for ``planner_domain(domain)``: the guards' facts, the goal's either expanded."""
    if not has_either(domain) and not any(len(p.alternatives) > 1 for n in _quantifiers(problem.goal)
                                          for p in n.parameters):
        return problem
    e = _Either(domain)
    return replace(problem, init=problem.init + e.facts((*domain.constants, *problem.objects)),
                   goal=e.formula(problem.goal))


def _quantifiers(node):
    """The quantifiers and forall effects in an action (or a formula)."""
    stack: list = [node.precondition, node.effect] if isinstance(node, m.Action) else [node]
    while stack:
        n = stack.pop()
        if isinstance(n, (m.Exists, m.Forall, m.ForallEffect)):
            yield n
        if isinstance(n, (m.And, m.Or, m.AndEffect)):
            stack.extend(n.parts)
        elif isinstance(n, m.Not):
            stack.append(n.arg)
        elif isinstance(n, m.Imply):
            stack.extend((n.antecedent, n.consequent))
        elif isinstance(n, (m.Exists, m.Forall)):
            stack.append(n.body)
        elif isinstance(n, m.When):
            stack.extend((n.condition, n.effect))
        elif isinstance(n, m.ForallEffect):
            stack.append(n.effect)
        elif isinstance(n, m.OneOf):
            stack.extend(n.outcomes)
        elif isinstance(n, m.Probabilistic):
            stack.extend(o for _, o in n.outcomes)


class _Either:
    """The type tree of one domain, and the rewriting of either types over it."""

    def __init__(self, domain: m.Domain):
        self.parents = {t.name: t.type for t in domain.types}
        self.disjunctive = False
        taken = {p.name for p in domain.predicates}
        self.guard_names: dict[str, str] = {}
        for a in domain.actions:
            for p in a.parameters:
                ms = self.members(p.type)
                if len(ms) > 1 and p.type not in self.guard_names:
                    name, k = "either-" + "-".join(ms), 1
                    while (name if k == 1 else f"{name}-{k}") in taken:
                        k += 1
                    self.guard_names[p.type] = name if k == 1 else f"{name}-{k}"
                    taken.add(self.guard_names[p.type])

    def chain(self, t: str) -> list[str]:
        out = [t]
        while out[-1] != "object" and self.parents.get(out[-1], "object") not in out:
            out.append(self.parents.get(out[-1], "object"))
        return out

    def members(self, type_: str) -> tuple[str, ...]:
        """The members of an either type, without those below another member."""
        alts = m.type_alternatives(type_)
        return tuple(t for t in alts if not any(a != t and a in self.chain(t) for a in alts))

    def closest(self, type_: str) -> str:
        ms = self.members(type_)
        others = [set(self.chain(t)) for t in ms[1:]]
        return next(t for t in self.chain(ms[0]) if all(t in o for o in others))

    def params(self, params: tuple[m.Typed, ...]) -> tuple[m.Typed, ...]:
        return tuple(replace(p, type=self.closest(p.type)) if len(p.alternatives) > 1 else p for p in params)

    def guards(self, params: tuple[m.Typed, ...]) -> tuple[m.Atom, ...]:
        return tuple(m.Atom(self.guard_names[p.type], (p.name,)) for p in params if p.type in self.guard_names)

    def facts(self, objects: tuple[m.Typed, ...]) -> tuple[m.Atom, ...]:
        out: list[m.Atom] = []
        for t, g in self.guard_names.items():
            ms = set(self.members(t))
            out += [m.Atom(g, (o.name,)) for o in objects if ms & set(self.chain(o.type))]
        return tuple(out)

    def expansions(self, params: tuple[m.Typed, ...]) -> list[tuple[m.Typed, ...]]:
        """One parameter list per combination of members (the members are disjoint)."""
        choices = [[replace(p, type=t) for t in self.members(p.type)] for p in params]
        return [tuple(c) for c in product(*choices)]

    def formula(self, f: m.Formula) -> m.Formula:
        if isinstance(f, m.Not):
            return replace(f, arg=self.formula(f.arg))
        if isinstance(f, m.And):
            return replace(f, parts=tuple(q for p in f.parts for q in m.conjuncts(self.formula(p))))
        if isinstance(f, m.Or):
            return replace(f, parts=tuple(self.formula(p) for p in f.parts))
        if isinstance(f, m.Imply):
            return replace(f, antecedent=self.formula(f.antecedent), consequent=self.formula(f.consequent))
        if isinstance(f, (m.Exists, m.Forall)):
            body = self.formula(f.body)
            cases = [replace(f, parameters=ps, body=body) for ps in self.expansions(f.parameters)]
            if len(cases) == 1:
                return cases[0]
            if isinstance(f, m.Exists):
                self.disjunctive = True
                return m.Or(tuple(cases), f.loc)
            return m.And(tuple(cases), f.loc)
        return f

    def effect(self, e: m.Effect) -> m.Effect:
        if isinstance(e, m.AndEffect):  # flat: the pddl package reads no (and (and ...)) effect
            return replace(e, parts=tuple(q for p in e.parts for q in m.effect_parts(self.effect(p))))
        if isinstance(e, m.When):
            return replace(e, condition=self.formula(e.condition), effect=self.effect(e.effect))
        if isinstance(e, m.ForallEffect):
            inner = self.effect(e.effect)
            cases = [replace(e, parameters=ps, effect=inner) for ps in self.expansions(e.parameters)]
            return cases[0] if len(cases) == 1 else m.AndEffect(tuple(cases), e.loc)
        if isinstance(e, m.OneOf):
            return replace(e, outcomes=tuple(self.effect(o) for o in e.outcomes))
        if isinstance(e, m.Probabilistic):
            return replace(e, outcomes=tuple((p, self.effect(o)) for p, o in e.outcomes))
        return e
