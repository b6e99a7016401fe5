"""Ground a compiled task and its hazard schemas into integer-encoded actions and hazards.

Fluent atoms are those of predicates some action or hazard changes (plus every
visibility predicate, and predicates on which the start states disagree); all
other atoms are static and are evaluated away while grounding, so a ground
action keeps only its fluent precondition.  Parameters are bound by joining the
static atoms of a precondition (or hazard source) against the static facts, the
most selective atom first, so a move on a 40x40 grid grounds to the few thousand
moves between adjacent cells, not to all pairs.

States are Python ints (``encoding.py``: packed fields for predicates that hold
for exactly one object, single bits for the rest).  Formulas that are not
conjunctions of literals (``or``, ``imply``, quantifiers, negated conjunctions)
keep a compiled remainder; conditional and universal effects are kept as
conditional parts.  The semantics are the interpreter's (``pddl/semantics.py``):
deletes first, then adds, effect conditions evaluated in the old state.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from itertools import product
from typing import Iterable, Iterator

from ..authoring.hazards import HazardSchema
from ..errors import InputError
from ..pddl import model as m
from ..pddl.semantics import Semantics
from .encoding import Condition, Encoding, GroundEffect, RawEffect, Tree, exactly_one_groups, make_encoding

AtomKey = tuple[str, tuple[str, ...]]


@dataclass(frozen=True)
class GroundAction:
    schema: str
    args: tuple[str, ...]
    pre: Condition
    effect: GroundEffect

    def __str__(self) -> str:
        return f"({' '.join((self.schema,) + self.args)})"


@dataclass(frozen=True)
class GroundHazard:
    """A grounding of a hazard schema: in a state where ``source`` holds, it leads to ``effect``."""

    schema: str
    args: tuple[str, ...]
    source: Condition
    effect: GroundEffect
    triggers: frozenset[str] | None  # None: unrestricted
    hazard_class: str | None = None
    declared: HazardSchema | None = field(default=None, compare=False, repr=False)
    bound: frozenset[tuple[str, tuple[str, ...]]] | None = None  # the ground triggers it is bound to

    def __str__(self) -> str:
        return f"{self.schema}({' '.join(self.args)})"

    def counts_at(self, next_action: str | None) -> bool:
        """The hazard-trigger convention: the declared schema's (``HazardSchema.counts_at``)."""
        assert self.declared is not None
        return self.declared.counts_at(next_action)

    def counts_before_any(self, actions) -> bool:
        assert self.declared is not None
        return self.declared.counts_before_any(actions)

    def strikes_on(self, action: "GroundAction | None") -> bool:
        """Does it count before the ground ``action`` (None: the path ends there)?  The
        schema's convention, and for a trigger bound to its arguments
        (``HazardSchema.trigger_args``) only that grounding of the trigger."""
        name = action.schema if action is not None else None
        if not self.counts_at(name):
            return False
        if action is None or self.bound is None or name not in self.bound_schemas:
            return True
        return (action.schema, action.args) in self.bound

    @cached_property
    def bound_schemas(self) -> frozenset[str]:
        assert self.declared is not None
        return frozenset(a for a, _ in self.declared.trigger_args)


@dataclass(frozen=True)
class GroundTask:
    """Every ground action and hazard of a task, over one encoding of its fluent atoms."""

    atoms: tuple[AtomKey, ...]  # the fluent atoms, by number
    index: dict[AtomKey, int]
    encoding: Encoding
    static: frozenset[m.Atom]
    actions: tuple[GroundAction, ...]
    hazards: tuple[GroundHazard, ...]
    action_index: dict[tuple[str, tuple[str, ...]], int]
    grounder: "Grounder"

    def encode(self, atoms: Iterable[m.Atom]) -> int:
        """The state of a set of atoms (static atoms and atoms no state can hold are ignored)."""
        ids = (self.index.get((a.predicate, a.args)) for a in atoms)
        return self.encoding.encode(i for i in ids if i is not None)

    def fluents(self, state: int) -> tuple[m.Atom, ...]:
        """The fluent atoms true in ``state``."""
        return tuple(m.Atom(*self.atoms[i]) for i in self.encoding.true_atoms(state))

    def full_state(self, state: int) -> frozenset[m.Atom]:
        """The state as the interpreter sees it: fluent and static atoms."""
        return frozenset(self.fluents(state)) | self.static

    def condition(self, formula: m.Formula) -> Condition:
        """A closed formula (a goal) as a condition on states."""
        return self.encoding.condition(self.grounder.tree(formula, {}))

    def show(self, state: int) -> list[str]:
        return sorted(str(a) for a in self.fluents(state))

    @cached_property
    def bound_actions(self) -> dict[int, frozenset[int]]:
        """For each ground hazard bound to its triggers' arguments, the ground actions (by
        index) it strikes on (``GroundHazard.strikes_on``)."""
        return {h: frozenset(self.action_index[t] for t in hz.bound if t in self.action_index)
                for h, hz in enumerate(self.hazards) if hz.bound is not None}


def ground(domain: m.Domain, problem: m.Problem, hazards: tuple[HazardSchema, ...],
           starts: Iterable[frozenset[m.Atom]], extra_fluents: Iterable[str] = ()) -> GroundTask:
    """Ground every action of ``domain`` and every hazard schema over ``problem``'s objects.

    ``starts`` are the explicit start states (full atom sets): their atoms are
    numbered, a predicate on whose atoms they disagree is fluent, and they decide
    which predicates may be packed.  ``extra_fluents`` names predicates to keep
    fluent even if nothing changes them.
    """
    starts = [frozenset(s) for s in starts] or [frozenset(problem.init)]
    changed = _fluent_predicates(domain, hazards, starts, extra_fluents)
    g = Grounder(domain, problem, changed, starts[0])
    # numbered in a hash-independent order: a state's atoms iterate in hash order
    start_ids = [{g.bit(k) for k in sorted((a.predicate, a.args) for a in s if a.predicate in changed)}
                 for s in starts]
    raw_actions = [(act.name, args, pre, eff) for act in domain.actions
                   for args, pre, eff in _raw(g, act.parameters, act.precondition, act.effect)]
    raw_hazards = [(h, args, src, eff) for h in hazards for args, src, eff in _raw(g, h.parameters, h.source, h.effect)]
    g.frozen = True
    items = [(pre, eff) for _, _, pre, eff in raw_actions] + [(src, eff) for _, _, src, eff in raw_hazards]
    enc = make_encoding(len(g.atoms), exactly_one_groups(g.atoms, items, start_ids))
    actions, action_index = [], {}
    for name, args, pre, eff in raw_actions:
        cond = enc.condition(pre)
        if not cond.never:
            action_index[(name, args)] = len(actions)
            actions.append(GroundAction(name, args, cond, enc.effect(eff)))
    ground_hazards = [GroundHazard(h.name, args, cond, enc.effect(eff),
                                   frozenset(h.triggers) if h.triggers is not None else None, h.hazard_class, h,
                                   h.ground_triggers(args))
                      for h, args, src, eff in raw_hazards for cond in (enc.condition(src),) if not cond.never]
    static = frozenset(a for a in starts[0] if a.predicate not in changed)
    return GroundTask(tuple(g.atoms), g.index, enc, static, tuple(actions), tuple(ground_hazards),
                      action_index, g)


def _fluent_predicates(domain: m.Domain, hazards: tuple[HazardSchema, ...], starts: list[frozenset[m.Atom]],
                       extra: Iterable[str]) -> set[str]:
    """The predicates some action or hazard changes, those named, and those the starts disagree on."""
    changed = {a.predicate for act in domain.actions for a in m.changed_atoms(act.effect)}
    changed |= {p for h in hazards for p in h.changed_predicates}
    changed |= set(extra)
    for s in starts[1:]:
        changed |= {a.predicate for a in s ^ starts[0]}
    return changed


def _raw(g: "Grounder", params: tuple[m.Typed, ...], condition: m.Formula,
         effect: m.Effect) -> Iterator[tuple[tuple[str, ...], Tree, RawEffect]]:
    """(arguments, condition tree, effect parts) of every grounding not statically false."""
    for b in g.bindings(params, condition):
        tree = g.tree(condition, b)
        if tree is not False:
            yield tuple(b[p.name] for p in params), tree, g.effect(effect, b)


class Grounder:
    """Grounds formulas and effects against one problem's static facts; numbers fluent atoms."""

    def __init__(self, domain: m.Domain, problem: m.Problem, fluent: set[str], base: frozenset[m.Atom]):
        self.sem = Semantics(domain, problem)
        self.fluent = fluent
        self.static_true = {(a.predicate, a.args) for a in base if a.predicate not in fluent}
        self.facts: dict[str, list[tuple[str, ...]]] = {}
        for p, args in sorted(self.static_true):  # the joins bind (and number atoms) in this order
            self.facts.setdefault(p, []).append(args)
        self._indexes: dict[tuple[str, tuple[int, ...]], dict[tuple[str, ...], list[tuple[str, ...]]]] = {}
        self.atoms: list[tuple[str, tuple[str, ...]]] = []
        self.index: dict[tuple[str, tuple[str, ...]], int] = {}
        # Grounding numbers every atom an effect or a start state mentions; after it an
        # atom without a number is false in every state the task can reach.
        self.frozen = False
        self._cache: dict[tuple[int, bool | None], object] = {}
        self._keep: list[object] = []

    def bit(self, key: tuple[str, tuple[str, ...]]) -> int | None:
        """The bit of a fluent atom; once grounding is done, None for an atom no state can hold."""
        b = self.index.get(key)
        if b is None and not self.frozen:
            b = self.index[key] = len(self.atoms)
            self.atoms.append(key)
        return b

    # ------------------------------------------------------------ parameter bindings

    def bindings(self, params: tuple[m.Typed, ...], formula: m.Formula) -> Iterator[dict[str, str]]:
        """Bindings of ``params`` consistent with the static atoms and equalities among the
        conjuncts of ``formula`` (each disjunct of a top-level ``or`` joined on its own).

        A superset of the bindings under which ``formula`` can hold; the caller grounds
        the whole formula for each and drops those that are statically false.
        """
        names = [p.name for p in params]
        seen: set[tuple[str, ...]] = set()
        for conj in _alternatives(m.conjuncts(formula)):
            for b in self._join(params, conj):
                key = tuple(b[n] for n in names)
                if key not in seen:
                    seen.add(key)
                    yield b

    def _join(self, params: tuple[m.Typed, ...], conj: list[m.Formula]) -> Iterator[dict[str, str]]:
        joins = tuple(c for c in conj if isinstance(c, m.Atom) and c.predicate != "="
                      and c.predicate not in self.fluent)
        equal = [c.args for c in conj if isinstance(c, m.Atom) and c.predicate == "="]
        return _Join(self, params, equal).rec(joins, {})

    def _index(self, pred: str, positions: tuple[int, ...]) -> dict[tuple[str, ...], list[tuple[str, ...]]]:
        idx = self._indexes.get((pred, positions))
        if idx is None:
            idx = {}
            for args in self.facts.get(pred, ()):
                idx.setdefault(tuple(args[j] for j in positions), []).append(args)
            self._indexes[(pred, positions)] = idx
        return idx

    # ------------------------------------------------------------ formulas
    #
    # Each formula and effect of the domain is compiled once into a function of the
    # binding (grounding calls them for every binding of every schema).

    def tree(self, f: m.Formula, b: dict[str, str], positive: bool = True) -> Tree:
        """``f`` (or its negation) under ``b`` as a tree with literals at the leaves."""
        return self._compiled(f, positive)(b)

    def _compiled(self, f: m.Formula, positive: bool):
        key = (id(f), positive)
        fn = self._cache.get(key)
        if fn is None:
            fn = self._cache[key] = self._compile(f, positive)
            self._keep.append(f)  # ids stay valid while the formula lives
        return fn

    def _compile(self, f: m.Formula, positive: bool):
        if isinstance(f, m.Atom):
            pred, args = f.predicate, f.args
            if pred == "=":
                x, y = args
                return lambda b: (b.get(x, x) == b.get(y, y)) == positive
            if pred not in self.fluent:
                static = self.static_true
                if positive:
                    return lambda b: (pred, tuple(map(b.get, args, args))) in static
                return lambda b: (pred, tuple(map(b.get, args, args))) not in static
            bit = self.bit

            def fluent(b: dict[str, str]) -> Tree:
                i = bit((pred, tuple(map(b.get, args, args))))
                return ("L", i, positive) if i is not None else not positive
            return fluent
        if isinstance(f, m.Not):
            return self._compiled(f.arg, not positive)
        if isinstance(f, (m.And, m.Or)):
            return _combiner(isinstance(f, m.And) == positive, [self._compiled(p, positive) for p in f.parts])
        if isinstance(f, m.Imply):
            # a -> c is (not a) or c; its negation is a and (not c)
            return _combiner(not positive, [self._compiled(f.antecedent, not positive),
                                            self._compiled(f.consequent, positive)])
        if isinstance(f, (m.Exists, m.Forall)):
            conj = isinstance(f, m.Forall) == positive
            body = self._compiled(f.body, positive)
            params = f.parameters
            sem = self.sem
            return lambda b: _combine(conj, (body({**b, **qb}) for qb in sem.bindings(params)))
        raise TypeError(f"not a formula: {f!r}")

    # ------------------------------------------------------------ effects

    def effect(self, e: m.Effect, b: dict[str, str]) -> RawEffect:
        """``(condition, added atoms, deleted atoms)`` parts, the unconditional ones merged."""
        fn = self._cache.get((id(e), None))
        if fn is None:
            fn = self._cache[(id(e), None)] = self._compile_effect(e)
            self._keep.append(e)
        parts: list[tuple[Tree, tuple[int, ...], tuple[int, ...]]] = []
        fn(b, True, parts)
        adds = tuple(a for c, x, _ in parts if c is True for a in x)
        dels = tuple(d for c, _, y in parts if c is True for d in y)
        return [(True, adds, dels)] + [p for p in parts if p[0] is not True]

    def _compile_effect(self, e: m.Effect):
        if isinstance(e, (m.Add, m.Delete)):
            pred, args, bit, add = e.atom.predicate, e.atom.args, self.bit, isinstance(e, m.Add)

            def literal(b, cond, out):
                atom = bit((pred, tuple(map(b.get, args, args))))
                out.append((cond, (atom,), ()) if add else (cond, (), (atom,)))
            return literal
        if isinstance(e, m.AndEffect):
            subs = [self._compile_effect(p) for p in e.parts]

            def conj(b, cond, out):
                for sub in subs:
                    sub(b, cond, out)
            return conj
        if isinstance(e, m.When):
            test, inner = self._compiled(e.condition, True), self._compile_effect(e.effect)

            def when(b, cond, out):
                c = _combine(True, iter((cond, test(b))))
                if c is not False:
                    inner(b, c, out)
            return when
        if isinstance(e, m.ForallEffect):
            inner, params, sem = self._compile_effect(e.effect), e.parameters, self.sem

            def forall(b, cond, out):
                for qb in sem.bindings(params):
                    inner({**b, **qb}, cond, out)
            return forall
        if isinstance(e, m.Increase):
            return lambda b, cond, out: None  # costs label plans; they do not change the state
        if isinstance(e, (m.OneOf, m.Probabilistic)):
            raise InputError("a non-deterministic effect (oneof, probabilistic) cannot be analysed as a "
                             "deterministic action: afplan does not read FOND domains as hazard scenarios yet", e.loc)
        raise TypeError(f"not an effect: {e!r}")


class _Join:
    """One join of a conjunction's static atoms against the static facts (``Grounder.bindings``)."""

    def __init__(self, grounder: Grounder, params: tuple[m.Typed, ...], equal: list[tuple[str, ...]]):
        self.grounder = grounder
        self.pools = {p.name: grounder.sem.objects_of.get(p.type, []) for p in params}
        self.pool_sets = {k: set(v) for k, v in self.pools.items()}
        self.equal = equal
        self.names = [p.name for p in params]

    def rec(self, remaining: tuple[m.Atom, ...], b: dict[str, str]) -> Iterator[dict[str, str]]:
        """Join next the atom with the fewest facts matching what is bound so far."""
        if not remaining:
            yield from self.finish(b)
            return
        options = [(self.candidates(a, b), k) for k, a in enumerate(remaining)]
        facts, k = min(options, key=lambda o: len(o[0]))
        atom, rest = remaining[k], remaining[:k] + remaining[k + 1:]
        for fact in facts:
            nb = self.extend(atom, fact, b)
            if nb is not None:
                yield from self.rec(rest, nb)

    def candidates(self, atom: m.Atom, b: dict[str, str]) -> list[tuple[str, ...]]:
        positions = tuple(j for j, x in enumerate(atom.args) if x in b or not x.startswith("?"))
        key = tuple(b.get(atom.args[j], atom.args[j]) for j in positions)
        return self.grounder._index(atom.predicate, positions).get(key, [])

    def extend(self, atom: m.Atom, fact: tuple[str, ...], b: dict[str, str]) -> dict[str, str] | None:
        """``b`` with ``atom``'s variables bound to ``fact``, or None when they do not fit."""
        nb = dict(b)
        for x, v in zip(atom.args, fact):
            if not x.startswith("?"):
                continue
            if x in nb:
                if nb[x] != v:
                    return None
            elif v not in self.pool_sets.get(x, ()):
                return None
            else:
                nb[x] = v
        return nb

    def finish(self, b: dict[str, str]) -> Iterator[dict[str, str]]:
        """Bind what the equalities determine, then the rest from the type pools."""
        b = self.propagate(dict(b))
        if b is None:
            return
        pools, pool_sets = self.pools, self.pool_sets
        for x, y in self.equal:
            if x in pool_sets and y in pool_sets and x not in b and y not in b:
                for v in pools[x]:  # both free: one value for the two
                    if v in pool_sets[y]:
                        yield from self.finish({**b, x: v, y: v})
                return
        free = [n for n in self.names if n not in b]
        for values in product(*(pools[n] for n in free)):
            yield {**b, **dict(zip(free, values))}

    def propagate(self, b: dict[str, str]) -> dict[str, str] | None:
        """``b`` closed under the equalities with one side bound, or None when one fails."""
        pool_sets = self.pool_sets
        changed = True
        while changed:
            changed = False
            for x, y in self.equal:
                vx = b.get(x, None if x.startswith("?") else x)
                vy = b.get(y, None if y.startswith("?") else y)
                if vx is not None and vy is not None:
                    if vx != vy:
                        return None
                elif vx is not None and y in pool_sets:
                    if vx not in pool_sets[y]:
                        return None
                    b[y], changed = vx, True
                elif vy is not None and x in pool_sets:
                    if vy not in pool_sets[x]:
                        return None
                    b[x], changed = vy, True
        return b


def _combiner(conj: bool, subs: list):
    """A function of the binding: the conjunction (disjunction) of ``subs``, constants folded."""
    unit, zero, tag = (True, False, "A") if conj else (False, True, "O")

    def combined(b: dict[str, str]) -> Tree:
        out = []
        for sub in subs:
            t = sub(b)
            if t is zero:
                return zero
            if t is unit:
                continue
            if t[0] == tag:
                out.extend(t[1])
            else:
                out.append(t)
        if not out:
            return unit
        return out[0] if len(out) == 1 else (tag, tuple(out))
    return combined


def _alternatives(conj: tuple[m.Formula, ...], cap: int = 64) -> list[list[m.Formula]]:
    """The conjunct lists of the disjuncts of the top-level ``or``s (all of them, up to ``cap``;
    past it the ``or``s are left out of the join, which only weakens it)."""
    alts: list[list[m.Formula]] = [[]]
    for c in conj:
        if isinstance(c, m.Or):
            options = [list(m.conjuncts(d)) for d in c.parts]
            if len(alts) * len(options) > cap:
                continue
            alts = [a + o for a in alts for o in options]
        else:
            alts = [a + [c] for a in alts]
    return alts


def _combine(conj: bool, parts: Iterator[Tree]) -> Tree:
    """A conjunction (or disjunction) of trees, with constants folded away."""
    unit, zero, tag = (True, False, "A") if conj else (False, True, "O")
    out = []
    for p in parts:
        if p is zero:
            return zero
        if p is unit:
            continue
        if isinstance(p, tuple) and p[0] == tag:
            out.extend(p[1])
        else:
            out.append(p)
    if not out:
        return unit
    return out[0] if len(out) == 1 else (tag, tuple(out))
