"""The meaning of a PDDL task: formulas evaluated in states, actions applied to them.

This interpreter works on the lifted model, one ground step at a time, so it
needs no grounding and scales with the length of a plan, not the size of the
task.  It is afplan's independent plan validator, the environment's physics
and the Monitor's check of preconditions.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product
from typing import Iterator

from ..errors import InputError
from . import model as m

State = frozenset  # of model.Atom
INDEXES_KEPT = 4  # states whose atoms a Semantics keeps indexed by predicate


class _Pools(dict):
    """The objects of each type; ``get`` also answers an ``(either a b)`` type, with the
    objects of a and of b (in the problem's order), so every caller of
    ``objects_of.get(p.type)`` handles either-typed parameters."""

    def __init__(self, order: dict[str, int]):
        super().__init__()
        self._order = order

    def get(self, key, default=None):
        if key in self:
            return self[key]
        if isinstance(key, str) and key.startswith("(either "):
            members = {o for t in m.type_alternatives(key) for o in dict.get(self, t, ())}
            self[key] = sorted(members, key=self._order.__getitem__)
            return self[key]
        return default


@dataclass(frozen=True)
class Outcome:
    state: State
    cost: float


class Semantics:
    """Formulas and effects over the objects of one problem."""

    def __init__(self, domain: m.Domain, problem: m.Problem):
        self.domain = domain
        self.actions = {a.name: a for a in domain.actions}
        parents = {t.name: t.type for t in domain.types}
        everything = (*domain.constants, *problem.objects)
        self.objects_of: dict[str, list[str]] = _Pools({o.name: i for i, o in enumerate(everything)})
        for o in everything:
            t: str | None = o.type
            seen = set()
            while t is not None and t not in seen:
                seen.add(t)
                self.objects_of.setdefault(t, []).append(o.name)
                t = parents.get(t) if t != "object" else None
            if "object" not in seen:
                self.objects_of.setdefault("object", []).append(o.name)
        self.object_type = {o.name: o.type for o in (*domain.constants, *problem.objects)}
        self.numeric = {(t.name, t.args): v for t, v in problem.numeric_init}
        self.types_of = self._ancestors(parents)
        self._of_type: dict[tuple[str, str], bool] = {}
        self._indexes: list[tuple[State, dict[str, list[tuple[str, ...]]]]] = []  # the latest first

    def _ancestors(self, parents: dict[str, str]) -> dict[str, set[str]]:
        out: dict[str, set[str]] = {}
        for name in {"object", *parents}:
            chain, t = {"object"}, name
            while t is not None and t not in chain:
                chain.add(t)
                t = parents.get(t)
            out[name] = chain
        return out

    def is_of_type(self, obj: str, type_: str) -> bool:
        """Is ``obj`` of ``type_`` (of one of its members, for an either type)?"""
        key = (obj, type_)
        known = self._of_type.get(key)
        if known is None:
            types = self.types_of.get(self.object_type.get(obj, "object"), {"object"})
            known = self._of_type[key] = any(t in types for t in m.type_alternatives(type_))
        return known

    def bindings(self, params: tuple[m.Typed, ...]) -> Iterator[dict[str, str]]:
        pools = [self.objects_of.get(p.type, []) for p in params]
        for values in product(*pools):
            yield {p.name: v for p, v in zip(params, values)}

    # ---------------------------------------------------------------- formulas

    def holds(self, f: m.Formula, state: State, binding: dict[str, str]) -> bool:
        if isinstance(f, m.Atom):
            if f.predicate == "=":
                a, b = (binding.get(x, x) for x in f.args)
                return a == b
            if binding and any(x in binding for x in f.args):
                return f.ground(binding) in state
            return f in state  # nothing to bind: the atom itself
        if isinstance(f, m.And):
            for p in f.parts:
                if not self.holds(p, state, binding):
                    return False
            return True
        if isinstance(f, m.Not):
            return not self.holds(f.arg, state, binding)
        if isinstance(f, m.Or):
            return any(self.holds(p, state, binding) for p in f.parts)
        if isinstance(f, m.Imply):
            return not self.holds(f.antecedent, state, binding) or self.holds(f.consequent, state, binding)
        if isinstance(f, m.Exists):
            return next(self.satisfying(f.parameters, f.body, state, binding), None) is not None
        if isinstance(f, m.Forall):
            return all(self.holds(f.body, state, {**binding, **b}) for b in self.bindings(f.parameters))
        raise TypeError(f"not a formula: {f!r}")

    def satisfying(self, params: tuple[m.Typed, ...], body: m.Formula, state: State,
                   binding: dict[str, str] | None = None) -> Iterator[dict[str, str]]:
        """Every binding of ``params`` (extending ``binding``) under which ``body`` holds.

        A join: the positive atoms of the body's conjunction are matched against
        the state's atoms one after another, so only bindings the state supports
        are tried (a hazard with six parameters has 300,000 groundings on the
        robot grid, of which a handful match); an atom whose arguments are all
        bound by then is looked up.  Once they hold, the other conjuncts are checked.
        """
        binding = {k: v for k, v in (binding or {}).items() if all(k != p.name for p in params)}  # shadowing
        index = self._index(state)
        wanted = {p.name: p.type for p in params}
        parts = m.conjuncts(body)
        atoms = [c for c in parts if isinstance(c, m.Atom) and c.predicate != "="]
        others = [c for c in parts if not isinstance(c, m.Atom) or c.predicate == "="]

        def extend(i: int, b: dict[str, str]) -> Iterator[dict[str, str]]:
            if i == len(atoms):
                rest = tuple(p for p in params if p.name not in b)
                for extra in self.bindings(rest):
                    full = {**b, **extra}
                    if all(self.holds(c, state, full) for c in others):
                        yield {p.name: full[p.name] for p in params}
                return
            atom = atoms[i]
            if not any(x in wanted and x not in b for x in atom.args):  # nothing left to bind
                if atom.ground(b) in state:
                    yield from extend(i + 1, b)
                return
            for args in index.get(atom.predicate, ()):
                if len(args) != len(atom.args):
                    continue
                nb = b
                for x, v in zip(atom.args, args):
                    bound = nb.get(x, None if x in wanted else x)
                    if bound is None:
                        if not self.is_of_type(v, wanted[x]):
                            break
                        nb = {**nb, x: v}
                    elif bound != v:
                        break
                else:
                    yield from extend(i + 1, nb)

        yield from extend(0, binding)

    def _index(self, state: State) -> dict[str, list[tuple[str, ...]]]:
        """The arguments of ``state``'s atoms by predicate (kept for the last few states)."""
        for kept, index in self._indexes:
            if kept is state:
                return index
        index = {}
        for a in state:
            index.setdefault(a.predicate, []).append(a.args)
        for args in index.values():  # a state iterates in hash order: ``satisfying`` yields in this one
            args.sort()
        self._indexes = [(state, index), *self._indexes[:INDEXES_KEPT - 1]]
        return index

    def unsatisfied(self, f: m.Formula, state: State, binding: dict[str, str]) -> list[m.Formula]:
        """The conjuncts of ``f`` that do not hold (for messages)."""
        return [c for c in m.conjuncts(f) if not self.holds(c, state, binding)]

    # ---------------------------------------------------------------- effects

    def apply_effect(self, e: m.Effect, state: State, binding: dict[str, str]) -> Outcome:
        """The state after ``e``: deletes first, then adds (so an add wins), conditions in the old state."""
        adds: set[m.Atom] = set()
        dels: set[m.Atom] = set()
        cost = [0.0]
        self._collect(e, state, binding, adds, dels, cost)
        return Outcome(State((state - dels) | adds), cost[0])

    def _collect(self, e, state, binding, adds, dels, cost) -> None:
        if isinstance(e, m.Add):
            adds.add(e.atom.ground(binding))
        elif isinstance(e, m.Delete):
            dels.add(e.atom.ground(binding))
        elif isinstance(e, m.AndEffect):
            for p in e.parts:
                self._collect(p, state, binding, adds, dels, cost)
        elif isinstance(e, m.When):
            if self.holds(e.condition, state, binding):
                self._collect(e.effect, state, binding, adds, dels, cost)
        elif isinstance(e, m.ForallEffect):
            for b in self.bindings(e.parameters):
                self._collect(e.effect, state, {**binding, **b}, adds, dels, cost)
        elif isinstance(e, m.Increase):
            if e.function.name == "total-cost":
                cost[0] += self.value(e.amount, binding)
        elif isinstance(e, (m.OneOf, m.Probabilistic)):
            raise InputError("a non-deterministic effect cannot be applied as a plan step (afplan "
                             "plans deterministic domains only; a FOND planner bridge is future work)", e.loc)
        else:
            raise TypeError(f"not an effect: {e!r}")

    def value(self, amount: m.Number | m.FunctionTerm, binding: dict[str, str]) -> float:
        if isinstance(amount, m.FunctionTerm):
            key = (amount.name, tuple(binding.get(a, a) for a in amount.args))
            if key not in self.numeric:
                raise InputError(f"the problem gives no value for ({' '.join((key[0],) + key[1])})",
                                 amount.loc)
            return self.numeric[key]
        return amount

    # ---------------------------------------------------------------- actions

    def binding(self, action: m.Action, args: tuple[str, ...]) -> dict[str, str] | None:
        """Parameters bound to ``args``, or None when an argument has the wrong type."""
        if len(args) != len(action.parameters):
            return None
        for p, a in zip(action.parameters, args):
            if a not in self.object_type or not self.is_of_type(a, p.type):
                return None
        return {p.name: a for p, a in zip(action.parameters, args)}

    def applicable(self, name: str, args: tuple[str, ...], state: State) -> bool:
        action = self.actions.get(name)
        if action is None:
            return False
        b = self.binding(action, args)
        return b is not None and self.holds(action.precondition, state, b)

    def apply(self, name: str, args: tuple[str, ...], state: State) -> Outcome:
        """Apply a ground action; the caller checks applicability first."""
        action = self.actions[name]
        b = {p.name: a for p, a in zip(action.parameters, args)}
        return self.apply_effect(action.effect, state, b)
