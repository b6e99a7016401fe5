"""Hazards nobody declared: lifted hazard schemas learned from the deviations the agent observes.

A ``HazardModel`` is a value: ``observe(t)`` (a deviation, ``Transition``) and
``observe_quiet(before, step)`` (a step that went as expected) return a new model, and
``schemas(bound)`` reads it as ordinary ``HazardSchema`` values (``to_declarations``: as
``;@ (:hazard ...)`` text that ``read_authored`` reads back).  Everything is recomputed
from the observations, so every new one refines every schema.

**What is learned from one strike** (the state before, the step, the state observed):

- *Effect*: adds = observed - before, deletes = before - observed.  A hazard bound to a
  trigger strikes *instead of* it, in the state before it (``HazardSchema``), so this is
  the one effect whose consequence is exactly the state observed (observed - expected
  would keep the action's own effect out and leave the agent where it started).  Only a
  change is seen: an effect literal already true (false) before cannot be learned.
- *Parameters*: the step's arguments, named as the action names its parameters (a
  repeated argument, one parameter), are the *trigger parameters*: the trigger is the
  action with them (``trigger_args``).  Every other object of the effect is a fresh
  parameter ``?x1 ...``, numbered by the effect's structure; every other object that
  shares an atom of ``before`` with two or more objects of the effect is a *linking*
  parameter ``?y1 ...`` (the direction ``?d`` in ``(adj ?c ?n ?d)`` that relates the two
  cells of a slide; one round, so the language stays near the effect).  Types:
  the action's parameter types, else the type the predicate declares where the object
  first occurs.  Domain constants are lifted like any object.
- *Literals*: every atom of ``before`` all of whose arguments are parameters, and, for the
  predicates the domain's own actions test negatively (the language bias; no other
  negated atom is ever learned), every such atom false in ``before``, negated.  The
  believed static facts are atoms like any other: ``(oil ?c)`` is learned if it was believed.

Strikes of one trigger (action and argument pattern) whose effects are equal up to renaming
the non-trigger parameters form a *group*; a *class* is every group with the same effect up
to renaming all parameters, named by its predicates and a digest of that shape.  The
*negatives* of a group are the quiet observations of its trigger.  A strike of another
group is not one: when several hazards can strike the environment draws one, so another
hazard's strike says nothing of this one's source.

**The two bounds**, over the literals above (each schema's trigger parameters bound to the
step's arguments, as ``trigger_args`` says; the trigger's own precondition is implied by its
being executed, and left to it):

- *sound* (where it surely strikes): the literals true in the before-state of every strike
  of the schema (SAM's preconditions: the intersection, the most specific conjunction); a
  later strike is matched to the schema through its effect (up to the effect's symmetries)
  and, for each linking parameter, the object that keeps most literals.
- *complete* (where it may strike): the sound literals some negative *forces*: ``l`` is kept
  when a negative has a grounding of the parameters under which ``l`` is the only sound
  literal false (without ``l`` the hazard would have struck there).  These are exactly the
  literals common to every conjunction of sound literals that fails at every negative: the
  most specific conjunction the observations guarantee.  With no negative, or none that
  forces anything, the source is ``(and)``: the trigger alone.

**Guarantees.** Assume (D) determinism: a hazard strikes whenever its trigger is executed
where its source holds, and visibly (a strike never looks like the step going as expected);
and (C) each true hazard's source, written over the parameters of a schema its strikes
formed, is a conjunction ``T`` of literals of the language above.  Then for a schema whose
strikes come from one true hazard: ``T`` held at each of its strikes, so ``T`` is within
sound and the sound source implies the true one (it strikes wherever the sound source
holds); a literal forced at a negative, where ``T`` must be false, is the only candidate for
``T``'s false literal there, so complete is within ``T``: the complete source holds wherever
the true one does, and its effect, its free parameters unconstrained, has every
consequence the true one can have.  As literal sets, complete is within ``T`` within sound.
Two true hazards of one group (oil-slip and ice-slip) make its source a disjunction: under
(D) a strike joins a schema only if the joined sound source still fails at every negative,
else it starts a new schema of the group (sequential covering, in the order observed), so
no sound source holds at a negative.  Only triggers seen to strike have schemas.

**Nondeterminism.** (D) is refuted for a group when one of its strikes' own literals (its
most specific source) hold at a negative: the same situation, lifted, went quietly once
(the same before-state and action is the special case).  Such a group is learned as one
schema, its sound source the intersection of all its strikes; a negative may then be
chance, so it rules nothing out and the complete source is ``(and)``.  ``probability`` is
estimated from counts whenever a situation where the sound source holds ended otherwise
(quiet, or with a rival: another group's strike that its effect cannot produce): its
strikes over its strikes and those situations.  It is None when none did (the scenario's
hazard probability applies).  Until a group is refuted, a FOND outcome seen once may force
literals that the next observations would show to be chance.  Inconsistent observations
never raise.  A deviation whose observed state is the expected one is a quiet observation,
unless it cost more than expected.

**Cost.** A deviation may be a cost violation (the step cost more than the agent's model
says, ``Transition.extra_cost``: executed - expected): the learned effect then also has
``(increase (total-cost) d)``, d the extra cost, beside whatever state change there was (a
*drag* changes nothing else: its change is the trigger's own).  The cost is part of the
group and of the class shape (strikes with other costs are other groups, and rivals of
each other), so the same situation seen quiet once and costlier once refutes (D) as any two
outcomes do.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field, replace
from functools import cached_property
from itertools import permutations, product
from typing import Iterator, Literal

from ..authoring.hazards import HazardSchema
from ..authoring.declarations_writer import write_hazards
from ..pddl import model as m
from ..pddl.semantics import Semantics, State
from ..planning.plans import Step

Bound = Literal["complete", "sound"]
BOUNDS: tuple[Bound, ...] = ("complete", "sound")
Lit = tuple[bool, m.Atom]  # True: the atom holds; False: it does not (in a source); added/deleted (in an effect)
MAX_RENAMINGS = 720  # effect renamings tried between tied parameters
MAX_GROUNDINGS = 20000  # groundings examined at one negative when looking for forced literals
MAX_NEGATED = 5000  # negated atoms of one predicate a strike may add to the language


@dataclass(frozen=True)
class Transition:
    """One deviation the Monitor reports: the belief before, the step, e and the state observed."""

    before: State
    action: Step
    expected: State
    observed: State
    extra_cost: float = 0.0  # executed - expected cost, when the step cost more than expected

    @property
    def change(self) -> frozenset[Lit]:
        return frozenset([(True, a) for a in self.observed - self.before]
                         + [(False, a) for a in self.before - self.observed])


@dataclass(frozen=True)
class Learned:
    """A learned schema with the strikes it was learned from: (observation number, the
    objects its parameters took there)."""

    schema: HazardSchema
    members: tuple[tuple[int, tuple[tuple[str, str], ...]], ...]
    deterministic: bool


@dataclass(frozen=True)
class _Strike:
    """One strike, lifted."""

    group: tuple  # (action, trigger terms, the effect with its fresh parameters canonical)
    shape: tuple  # the effect with every parameter canonical: the class
    terms: tuple[str, ...]
    params: tuple[m.Typed, ...]  # trigger, fresh, then linking parameters
    effect: frozenset[Lit]
    literals: frozenset[Lit]
    binding: tuple[tuple[str, str], ...]
    cost: float = 0.0  # what it adds to the step's cost


@dataclass(frozen=True)
class _Observation:
    before: State
    step: Step
    strike: _Strike | None  # None: the step went as expected
    change: frozenset[Lit] = frozenset()  # a strike's effect, ground
    cost: float = 0.0  # a strike's extra cost


class _Task:
    """The vocabulary of one problem; shared, by identity, by the models grown from one."""

    def __init__(self, domain: m.Domain, problem: m.Problem):
        self.domain, self.problem = domain, problem
        self.semantics = Semantics(domain, problem)
        self.predicates = {p.name: p for p in domain.predicates}
        self.negatable = frozenset(a.predicate for act in domain.actions
                                   for a in _negated(act.precondition, False)) - {"="}


@dataclass(frozen=True)
class HazardModel:
    task: _Task = field(compare=False, repr=False)
    observations: tuple[_Observation, ...] = ()

    @classmethod
    def empty(cls, domain: m.Domain, problem: m.Problem) -> "HazardModel":
        return cls(_Task(domain, problem))

    @property
    def domain(self) -> m.Domain:
        return self.task.domain

    @property
    def strikes(self) -> int:
        return sum(o.strike is not None for o in self.observations)

    def observe(self, t: Transition) -> "HazardModel":
        """The model refined by one deviation."""
        cost = _cost(t.extra_cost)
        if t.observed == t.expected and not cost:
            return self.observe_quiet(t.before, t.action)
        strike = _lift(self.task, t.before, t.action, t.change, cost)
        return replace(self, observations=self.observations + (
            _Observation(t.before, t.action, strike, t.change, cost),))

    def observe_quiet(self, before: State, action: Step) -> "HazardModel":
        """The model refined by a step that went as expected."""
        return replace(self, observations=self.observations + (_Observation(before, action, None),))

    def learned(self, bound: Bound = "complete") -> tuple[Learned, ...]:
        if bound not in BOUNDS:
            raise ValueError(f"bound is 'complete' or 'sound', not {bound!r}")
        return self._learning[bound]

    def schemas(self, bound: Bound = "complete") -> tuple[HazardSchema, ...]:
        return tuple(x.schema for x in self.learned(bound))

    @cached_property
    def _learning(self) -> dict[str, tuple[Learned, ...]]:
        return _learn(self.task, self.observations)


def to_declarations(model: HazardModel, bound: Bound = "complete") -> str:
    """The learned schemas as ``;@ (:hazard ...)`` lines ('' when nothing was learned)."""
    schemas = model.schemas(bound)
    if not schemas:
        return ""
    header = (f"hazards learned from {model.strikes} strike(s) and "
              f"{len(model.observations) - model.strikes} quiet step(s); bound: {bound}")
    return write_hazards(schemas, header)


# ---------------------------------------------------------------- lifting one strike


def _lift(task: _Task, before: State, step: Step, change: frozenset[Lit], cost: float = 0.0) -> _Strike:
    action = next((a for a in task.domain.actions if a.name == step.action), None)
    declared = action.parameters if action and len(action.parameters) == len(step.args) else \
        tuple(m.Typed(f"?a{i}") for i in range(1, len(step.args) + 1))
    roles: dict[str, list[str]] = {}  # object -> its parameters, the first its own
    types: dict[str, str] = {}
    for p, arg in zip(declared, step.args):
        if arg not in roles:
            roles[arg], types[p.name] = [p.name], p.type
    terms = tuple(roles[a][0] for a in step.args)
    trigger = set(types)
    fresh = list(dict.fromkeys(x for _, a in sorted(change, key=_key) for x in a.args if x not in roles))
    temp = {o: f"#{k}" for k, o in enumerate(fresh)}
    _, order = _canonical(_rename(change, {**{o: r[0] for o, r in roles.items()}, **temp}), set(temp.values()))
    taken = set(types)
    for o in sorted(fresh, key=lambda o: order[temp[o]]):
        roles[o] = [_fresh("?x", order[temp[o]], taken)]
    effect = _rename(change, {o: r[0] for o, r in roles.items()})
    for pos, a in sorted(effect, key=_key):
        for i, x in enumerate(a.args):
            types.setdefault(x, _declared_type(task, a.predicate, i))
    changed = {x for _, a in change for x in a.args}
    linked: dict[str, str] = {}  # object -> its linking parameter
    for a in sorted(before, key=lambda a: (a.predicate, a.args)):
        if len(changed.intersection(a.args)) >= 2:
            for i, x in enumerate(a.args):
                if x not in changed and x not in linked:  # a trigger's argument too: the role may differ
                    name = linked[x] = _fresh("?y", len(linked) + 1, taken)
                    roles.setdefault(x, []).append(name)
                    types[name] = _declared_type(task, a.predicate, i)
    literals = {(True, m.Atom(a.predicate, combo)) for a in before if all(x in roles for x in a.args)
                for combo in product(*(roles[x] for x in a.args))}
    binding = tuple((n, o) for o, names in roles.items() for n in names)
    literals |= _negated_literals(task, before, binding)
    fresh_names = [roles[o][0] for o in sorted(fresh, key=lambda o: order[temp[o]])]
    params = tuple(m.Typed(n, types[n]) for n in (*dict.fromkeys(terms), *fresh_names, *linked.values()))
    group_form, _ = _canonical(effect, _vars(effect) - trigger)
    shape, _ = _canonical(effect, _vars(effect))
    if cost:  # the cost is part of the effect's shape (a class without one keeps its name)
        shape += ((True, "total-cost", (f"{cost:g}",)),)
    return _Strike((step.action, terms, group_form, cost), shape, terms, params, effect, frozenset(literals),
                   binding, cost)


def _negated_literals(task: _Task, before: State, binding) -> set[Lit]:
    out: set[Lit] = set()
    sem = task.semantics
    for pred in sorted(task.negatable):
        decl = task.predicates.get(pred)
        if decl is None:
            continue
        pools = [[(n, o) for n, o in binding if sem.is_of_type(o, p.type)] for p in decl.parameters]
        if _size(pools) > MAX_NEGATED:
            continue
        for combo in product(*pools):
            if m.Atom(pred, tuple(o for _, o in combo)) not in before:
                out.add((False, m.Atom(pred, tuple(n for n, _ in combo))))
    return out


def _canonical(lits, rename: set[str]) -> tuple[tuple, dict[str, int]]:
    """``lits`` with the variables of ``rename`` numbered in the order that makes the sorted
    literals least: one form for all literal sets equal up to renaming them."""
    def signature(v):
        return sorted((pos, a.predicate, i, tuple("*" if x in rename else x for x in a.args))
                      for pos, a in lits for i, x in enumerate(a.args) if x == v)
    ordered = sorted(rename, key=lambda v: (signature(v), v))  # a set: its tied names by name, not hash order
    ties: list[list[str]] = []
    for v in ordered:
        if ties and signature(ties[-1][0]) == signature(v):
            ties[-1].append(v)
        else:
            ties.append([v])
    best: tuple | None = None
    for k, order in enumerate(product(*(permutations(t) for t in ties))):
        if k >= MAX_RENAMINGS:
            break
        number = {v: i for i, v in enumerate((v for t in order for v in t), 1)}
        form = tuple(sorted(((pos, a.predicate, tuple(f"#{number[x]}" if x in number else x for x in a.args))
                             for pos, a in lits), key=str))
        if best is None or form < best[0]:
            best = (form, number)
    return best if best is not None else ((), {})


# ---------------------------------------------------------------- learning the schemas


def _learn(task: _Task, observations: tuple[_Observation, ...]) -> dict[str, tuple[Learned, ...]]:
    groups: dict[tuple, list[int]] = {}
    for i, o in enumerate(observations):
        if o.strike is not None:
            groups.setdefault(o.strike.group, []).append(i)
    out: dict[str, list[Learned]] = {b: [] for b in BOUNDS}
    names: set[str] = set()
    search = _GroundingSearch(task)
    for key, members in groups.items():
        first = observations[members[0]].strike
        quiet = _situations(observations, key, first, quiet=True)
        deterministic = not any(search.holds(x.literals, x.params, fixed, before)
                                for x in (observations[i].strike for i in members)
                                for before, fixed, _ in _fixed(quiet, x.terms))
        rivals = _situations(observations, key, first, quiet=False)
        cls = _class_name(first.shape)
        for base, sound, grounded in _clusters(search, observations, members, quiet, deterministic):
            name = _unique(f"{cls}-{key[0]}", names)
            negatives = list(_fixed(quiet, base.terms))
            trials = sum(n for before, fixed, n in (*negatives, *_fixed(rivals, base.terms))
                         if search.holds(sound, base.params, fixed, before))
            probability = len(grounded) / (len(grounded) + trials) if trials else None
            complete = search.forced(sound, base.params, negatives) if deterministic else set()
            for bound, source in (("sound", sound), ("complete", complete)):
                schema = _schema(name, cls, key[0], base, observations[grounded[0][0]].before, source, probability)
                kept = {p.name for p in schema.parameters}
                members_of = tuple((i, tuple((p, o) for p, o in g.items() if p in kept)) for i, g in grounded)
                out[bound].append(Learned(schema, members_of, deterministic))
    return {b: tuple(v) for b, v in out.items()}


def _situations(observations, key, first: _Strike, quiet: bool) -> dict[tuple[State, Step], int]:
    """The observations of the group's trigger that ended otherwise, each situation counted:
    the quiet ones (the negatives), or the strikes of other groups whose change the group's
    effect cannot produce under any grounding (its rivals: a strike it can produce may be its
    own, under another grounding)."""
    out: dict[tuple[State, Step], int] = {}
    for o in observations:
        if o.step.action != key[0] or (o.strike is None) != quiet or (o.strike is not None and o.strike.group == key):
            continue
        if o.strike is not None and o.cost == first.cost and _produces(first, o.step, o.before, o.change):
            continue
        out[(o.before, o.step)] = out.get((o.before, o.step), 0) + 1
    return out


def _produces(first: _Strike, step: Step, before: State, change: frozenset[Lit]) -> bool:
    """Can ``first``'s effect, its trigger parameters bound to ``step``'s arguments, change
    ``before`` just so?  Each literal either makes a change or, already so, none."""
    fixed: dict[str, str] = {}
    if len(step.args) != len(first.terms) or any(fixed.setdefault(t, a) != a for t, a in zip(first.terms, step.args)):
        return False
    after = (before - {a for pos, a in change if not pos}) | {a for pos, a in change if pos}
    lits = sorted(first.effect, key=lambda l: (not l[0],) + _key(l)[1:])  # the adds bind most

    def match(i, b):
        if i == len(lits):
            ground = _rename(first.effect, b)
            return (before - {a for pos, a in ground if not pos}) | {a for pos, a in ground if pos} == after
        pos, atom = lits[i]
        options = [a for p, a in change if p == pos and a.predicate == atom.predicate]
        options += [a for a in before if a.predicate == atom.predicate] if pos else [None]
        for target in options:
            nb = dict(b)
            if target is None:  # a delete that changes nothing: some object makes its atom false
                nb.update({x: "#none" for x in atom.args if x.startswith("?") and x not in nb})
                if match(i + 1, nb):
                    return True
            elif len(target.args) == len(atom.args) and all(nb.setdefault(x, v) == v if x.startswith("?") else x == v
                                                            for x, v in zip(atom.args, target.args)):
                if match(i + 1, nb):
                    return True
        return False

    return match(0, fixed)


def _fixed(negatives, terms) -> Iterator[tuple[State, dict[str, str], int]]:
    """Each negative's before-state, the trigger parameters its step's arguments bind, its count."""
    for (before, step), n in negatives.items():
        fixed: dict[str, str] = {}
        if len(step.args) == len(terms) and all(fixed.setdefault(t, a) == a for t, a in zip(terms, step.args)):
            yield before, fixed, n


def _clusters(search, observations, members, negatives, deterministic) -> list[list]:
    """The schemas of one group: [base strike, sound literals, [(observation, grounding)]] each.

    A strike joins the first schema it can: any, when the group is not deterministic; else
    one whose sound source, joined with it, still fails at every negative."""
    clusters: list[list] = []
    for i in members:
        x, before = observations[i].strike, observations[i].before
        for c in clusters:
            base, sound, grounded = c
            kept, g = _merge(search, sound, base, x, before)
            if not deterministic or not any(search.holds(kept, base.params, fixed, b)
                                            for b, fixed, _ in _fixed(negatives, base.terms)):
                c[1] = kept
                grounded.append((i, g))
                break
        else:
            clusters.append([x, x.literals, [(i, dict(x.binding))]])
    return clusters


def _automorphisms(first: _Strike) -> list[dict[str, str]]:
    """Renamings of the fresh parameters that leave the effect as it is (the identity first)."""
    fresh = sorted(_vars(first.effect) - set(first.terms))
    out = []
    for k, perm in enumerate(permutations(fresh)):
        if k >= MAX_RENAMINGS:
            break
        r = dict(zip(fresh, perm))
        if _rename(first.effect, r) == first.effect:
            out.append(r)
    return out or [{}]


def _grounding(first: _Strike, x: _Strike, r: dict[str, str]) -> dict[str, str]:
    """The objects of ``x`` for the trigger and fresh parameters of ``first`` (renamed by ``r``)."""
    mine = dict(x.binding)
    g = {t: a for t, a in zip(first.terms, (mine[t] for t in x.terms))}
    for v in _vars(first.effect) - set(first.terms):
        g[v] = mine[r.get(v, v)]
    return g


def _merge(search, sound, first, x, before) -> tuple[frozenset[Lit], dict[str, str]]:
    """The sound literals that also hold at strike ``x``, under the grounding that keeps most:
    its objects for the trigger and fresh parameters (up to the effect's symmetries), and for
    each linking parameter in turn the object that makes most literals true."""
    best: tuple[frozenset[Lit], dict[str, str]] | None = None
    for r in _automorphisms(first):
        g = _grounding(first, x, r)
        for p in first.params:
            if p.name in g:
                continue
            scored = [(sum(_true(l, {**g, p.name: o}, before) for l in sound if _bound(l, {**g, p.name: o})), o)
                      for o in search.pool(p.type)]
            top = max(scored, key=lambda s: s[0], default=(0, None))
            if top[0] > 0:
                g[p.name] = top[1]
        kept = frozenset(l for l in sound if _bound(l, g) and _true(l, g, before))
        if best is None or len(kept) > len(best[0]):
            best = (kept, g)
    return best


def _schema(name, cls, action, first: _Strike, before: State, source: frozenset[Lit], probability) -> HazardSchema:
    used = _vars(source) | _vars(first.effect) | set(first.terms)
    params = tuple(p for p in first.params if p.name in used)
    lits = _join_order(source, first, before)
    parts = tuple(m.Add(a) if pos else m.Delete(a)
                  for pos, a in sorted(first.effect, key=lambda l: (l[0],) + _key(l)[1:]))
    if first.cost:
        parts += (m.Increase(m.FunctionTerm("total-cost"), first.cost),)
    return HazardSchema(name, params, m.And(tuple(a if pos else m.Not(a) for pos, a in lits)),
                        m.AndEffect(parts), (action,), cls, None, ((action, first.terms),), probability)


def _join_order(source: frozenset[Lit], first: _Strike, before: State) -> list[Lit]:
    """The literals in the order a join binds them well (``Semantics.satisfying`` matches the
    atoms as written): from the trigger parameters, the atom with fewest parameters unbound
    next, of the rarer predicate (in the strike's state); negated literals last."""
    sizes: dict[str, int] = {}
    for a in before:
        sizes[a.predicate] = sizes.get(a.predicate, 0) + 1
    bound, left, out = set(first.terms), sorted((l for l in source if l[0]), key=_key), []
    while left:
        nxt = min(left, key=lambda l: (len(_vars([l]) - bound), sizes.get(l[1].predicate, 0)))
        left.remove(nxt)
        out.append(nxt)
        bound |= _vars([nxt])
    return out + sorted((l for l in source if not l[0]), key=_key)


# ---------------------------------------------------------------- groundings at a state


class _GroundingSearch:
    """Groundings of literal sets in states, with at most a given number of literals false."""

    def __init__(self, task: _Task):
        self.sem = task.semantics
        self.indexes: dict[State, dict[str, list[tuple[str, ...]]]] = {}
        self.fact_sets: dict[State, set[tuple[str, tuple[str, ...]]]] = {}
        self.plans: dict[tuple, tuple] = {}

    def pool(self, type_: str) -> list[str]:
        return self.sem.objects_of.get(type_, [])

    def holds(self, lits, params, fixed, state) -> bool:
        return next(self.groundings(lits, params, fixed, state, 0), None) is not None

    def forced(self, lits, params, situations) -> set[Lit]:
        out: set[Lit] = set()
        for state, fixed, _ in situations:
            for k, (_, misses) in enumerate(self.groundings(lits, params, fixed, state, 1)):
                if k >= MAX_GROUNDINGS:
                    break
                out.update(misses)
        return out

    def groundings(self, lits, params, fixed, state, budget) -> Iterator[tuple[dict[str, str], tuple[Lit, ...]]]:
        """Every grounding of ``params`` extending ``fixed`` under which at most ``budget`` of
        ``lits`` are false, with the false ones; parameters are bound one by one, the most
        constrained first, and a branch is cut as soon as too many are false."""
        order, at = self.plan(lits, params, frozenset(fixed))
        facts = self.facts(state)
        index = self.index(state)

        def misses(ls, b, had):
            out = had
            for pos, pred, args, lit in ls:
                if ((pred, tuple(b.get(x, x) for x in args)) in facts) != pos:
                    out = out + (lit,)
                    if len(out) > budget:
                        return None
            return out

        def extend(i, b, had):
            if i == len(order):
                yield b, had
                return
            p = order[i]
            for o in self.candidates(p, at[i + 1], b, index) if len(had) == budget else self.pool(p.type):
                nb = {**b, p.name: o}
                found = misses(at[i + 1], nb, had)
                if found is not None:
                    yield from extend(i + 1, nb, found)

        start = misses(at[0], fixed, ())
        if start is not None:
            yield from extend(0, dict(fixed), start)

    def plan(self, lits, params, fixed: frozenset[str]):
        """The order to bind the free parameters in, and the literals each one completes."""
        key = (lits, params, fixed)
        found = self.plans.get(key)
        if found is not None:
            return found
        lits = sorted(lits, key=_key)
        free = [p for p in params if p.name not in fixed and any(p.name in l[1].args for l in lits)]
        placed, order = set(fixed), []
        while free:
            nxt = max(free, key=lambda p: sum(p.name in l[1].args and set(l[1].args) - {p.name} <= placed
                                              for l in lits))
            order.append(nxt)
            free.remove(nxt)
            placed.add(nxt.name)
        depth = {p.name: i + 1 for i, p in enumerate(order)}
        at: list[list] = [[] for _ in range(len(order) + 1)]
        for l in lits:
            at[max((depth.get(x, 0) for x in l[1].args), default=0)].append((l[0], l[1].predicate, l[1].args, l))
        self.plans[key] = (order, at)
        return order, at

    def candidates(self, p: m.Typed, lits: list, b: dict[str, str], index) -> list[str]:
        """The objects for ``p`` that make the first positive literal completed by it true."""
        lit = next((l for l in lits if l[0]), None)
        if lit is None:
            return self.pool(p.type)
        out = set()
        for args in index.get(lit[1], ()):
            if len(args) != len(lit[2]):
                continue
            value = None
            for x, v in zip(lit[2], args):
                if x == p.name:
                    if value not in (None, v):
                        break
                    value = v
                elif b.get(x, x) != v:
                    break
            else:
                if value is not None and self.sem.is_of_type(value, p.type):
                    out.add(value)
        return sorted(out)

    def facts(self, state: State) -> set[tuple[str, tuple[str, ...]]]:
        found = self.fact_sets.get(state)
        if found is None:
            found = self.fact_sets[state] = {(a.predicate, a.args) for a in state}
        return found

    def index(self, state: State) -> dict[str, list[tuple[str, ...]]]:
        found = self.indexes.get(state)
        if found is None:
            found = self.indexes[state] = {}
            for a in state:
                found.setdefault(a.predicate, []).append(a.args)
        return found


# ---------------------------------------------------------------- small helpers


def _cost(extra: float) -> float:
    """An extra cost as a learned effect states it: 0 for none, an int when it is one."""
    d = round(float(extra), 6)
    if d <= 0:
        return 0
    return int(d) if d == int(d) else d


def _key(l: Lit) -> tuple:
    return (not l[0], l[1].predicate, l[1].args)


def _rename(lits, names: dict[str, str]) -> frozenset[Lit]:
    return frozenset((pos, a.ground(names)) for pos, a in lits)


def _vars(lits) -> set[str]:
    return {x for _, a in lits for x in a.args if x.startswith("?")}


def _bound(l: Lit, b: dict[str, str]) -> bool:
    return all(x in b for x in l[1].args if x.startswith("?"))


def _true(l: Lit, b: dict[str, str], state: State) -> bool:
    return (l[1].ground(b) in state) == l[0]


def _size(pools) -> int:
    n = 1
    for p in pools:
        n *= len(p)
    return n


def _fresh(prefix: str, k: int, taken: set[str]) -> str:
    name = f"{prefix}{k}"
    while name in taken:
        name += "_"
    taken.add(name)
    return name


def _unique(name: str, taken: set[str]) -> str:
    out, k = name, 1
    while out in taken:
        k += 1
        out = f"{name}-{k}"
    taken.add(out)
    return out


def _declared_type(task: _Task, predicate: str, i: int) -> str:
    decl = task.predicates.get(predicate)
    return decl.parameters[i].type if decl is not None and i < decl.arity else "object"


def _class_name(shape: tuple) -> str:
    preds = sorted({pred for _, pred, _ in shape})
    digest = hashlib.sha1(repr(shape).encode()).hexdigest()[:4]
    return f"{'-'.join(preds) or 'nothing'}-{digest}"


def _negated(f: m.Formula, negative: bool) -> Iterator[m.Atom]:
    """The atoms a formula tests negatively (under an odd number of negations)."""
    if isinstance(f, m.Atom):
        if negative:
            yield f
    elif isinstance(f, m.Not):
        yield from _negated(f.arg, not negative)
    elif isinstance(f, (m.And, m.Or)):
        for p in f.parts:
            yield from _negated(p, negative)
    elif isinstance(f, m.Imply):
        yield from _negated(f.antecedent, not negative)
        yield from _negated(f.consequent, negative)
    elif isinstance(f, (m.Exists, m.Forall)):
        yield from _negated(f.body, negative)
