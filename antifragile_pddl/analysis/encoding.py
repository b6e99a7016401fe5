"""The integer encoding of states: packed fields for exactly-one groups, single bits for the rest.

Many predicates hold for exactly one object at a time -- the robot's cell, its
heading, its offset in the cell.  Such a predicate is stored as a field holding
the index of the true atom (12 bits for 3,000 cells) instead of one bit per atom,
so a state of the robot case study on a 54x54 grid is a 30-bit int, not a
3,000-bit one: every operation on it, and every mask a ground action keeps, stays
a machine word.

A predicate is packed only when that is *proven* to preserve the semantics
(``exactly_one_groups``): every start state has exactly one of its atoms, and
every ground action and hazard that changes one of them requires one of them in
its precondition and replaces that one with at most one other (or only deletes
atoms it knows to be false); no conditional effect touches it.  Everything else
is one bit per atom.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterable, Sequence

Tree = object  # True | False | ("L", atom, positive) | ("A", parts) | ("O", parts)
RawEffect = list  # of (condition tree, added atoms, deleted atoms)


@dataclass(frozen=True)
class Condition:
    """A ground formula: the fields and bits it fixes, bits that must be off, and a remainder."""

    mask: int = 0
    value: int = 0
    neg: int = 0
    rest: Callable[[int], bool] | None = None
    never: bool = False
    atoms: tuple[int, ...] = ()  # the atoms of its positive literals (what operators are indexed by)

    def holds(self, state: int) -> bool:
        return (not self.never and state & self.mask == self.value and not state & self.neg
                and (self.rest is None or self.rest(state)))


@dataclass(frozen=True)
class GroundEffect:
    """What an effect writes: ``clear`` (deleted bits, rewritten fields), then ``add``."""

    add: int = 0
    clear: int = 0
    conditional: tuple[tuple[Condition, int, int], ...] = ()  # (condition, add, clear), single bits

    def apply(self, state: int) -> int:
        add, clear = self.add, self.clear
        for cond, a, c in self.conditional:
            if cond.holds(state):
                add |= a
                clear |= c
        return (state & ~clear) | add


@dataclass(frozen=True)
class Group:
    predicate: str
    atoms: tuple[int, ...]  # the atom of each field value
    shift: int
    width: int

    @property
    def mask(self) -> int:
        return ((1 << self.width) - 1) << self.shift


@dataclass(frozen=True)
class Encoding:
    groups: tuple[Group, ...]
    place: tuple[tuple[int, int], ...]  # per atom: (group index, value), or (-1, bit)
    plain: tuple[int, ...]  # the atom of each single bit, from bit ``base`` up
    base: int

    def encode(self, atoms: Iterable[int]) -> int:
        """The state in which exactly ``atoms`` hold (each packed group needs exactly one)."""
        s = 0
        seen = [0] * len(self.groups)
        for a in atoms:
            g, v = self.place[a]
            if g < 0:
                s |= 1 << v
            else:
                seen[g] += 1
                s |= v << self.groups[g].shift
        if any(n != 1 for n in seen):
            bad = next(self.groups[i].predicate for i, n in enumerate(seen) if n != 1)
            raise ValueError(f"a state must have exactly one '{bad}' atom")
        return s

    def true_atoms(self, s: int) -> list[int]:
        out = [g.atoms[(s >> g.shift) & ((1 << g.width) - 1)] for g in self.groups]
        x = s >> self.base
        plain = self.plain
        while x:
            low = x & -x
            out.append(plain[low.bit_length() - 1])
            x ^= low
        return out

    # ------------------------------------------------------------ conditions and effects

    def condition(self, t: Tree) -> Condition:
        if t is True:
            return Condition()
        if t is False:
            return Condition(never=True)
        parts = t[1] if t[0] == "A" else (t,)
        mask = value = neg = 0
        atoms: list[int] = []
        fixed: dict[int, int] = {}  # group -> required value
        rest: list[Tree] = []
        negated_fields: list[tuple[int, int]] = []
        for p in parts:
            if p[0] != "L":
                rest.append(p)
                continue
            g, v = self.place[p[1]]
            if g < 0:
                if p[2]:
                    mask |= 1 << v
                    value |= 1 << v
                    atoms.append(p[1])
                else:
                    neg |= 1 << v
            elif p[2]:
                if fixed.get(g, v) != v:
                    return Condition(never=True)
                fixed[g] = v
                atoms.append(p[1])
            else:
                negated_fields.append((g, v))
        if mask & neg:
            return Condition(never=True)
        for g, v in fixed.items():
            mask |= self.groups[g].mask
            value |= v << self.groups[g].shift
        for g, v in negated_fields:
            if g in fixed:
                if fixed[g] == v:
                    return Condition(never=True)
                continue  # another value is required: the negation holds
            rest.append(("L", self.groups[g].atoms[v], False))
        evaluator = self._evaluator(("A", tuple(rest))) if rest else None
        return Condition(mask, value, neg, evaluator, False, tuple(atoms))

    def effect(self, parts: RawEffect) -> GroundEffect:
        add = clear = 0
        conditional = []
        for cond, adds, dels in parts:
            if cond is False:
                continue
            a, c = self._writes(adds, dels)
            if cond is True:
                add |= a
                clear |= c
            else:
                conditional.append((self.condition(cond), a, c))
        return GroundEffect(add, clear, tuple(conditional))

    def _writes(self, adds: Iterable[int], dels: Iterable[int]) -> tuple[int, int]:
        add = clear = 0
        for a in dels:
            g, v = self.place[a]
            if g < 0:
                clear |= 1 << v
            # a packed group only deletes the atom it replaces, or atoms known to be false
        for a in adds:
            g, v = self.place[a]
            if g < 0:
                add |= 1 << v
            else:
                clear |= self.groups[g].mask
                add |= v << self.groups[g].shift
        return add, clear

    def _evaluator(self, t: Tree) -> Callable[[int], bool]:
        if t[0] == "L":
            g, v = self.place[t[1]]
            if g < 0:
                mask, want = 1 << v, (1 << v) if t[2] else 0
            else:
                mask, want = self.groups[g].mask, v << self.groups[g].shift
                if not t[2]:
                    return lambda s: s & mask != want
            return lambda s: s & mask == want
        subs = [self._evaluator(p) for p in t[1]]
        if t[0] == "A":
            return lambda s: all(f(s) for f in subs)
        return lambda s: any(f(s) for f in subs)


def exactly_one_groups(atoms: Sequence[tuple[str, tuple[str, ...]]], items: Iterable[tuple[Tree, RawEffect]],
                       starts: Sequence[set[int]]) -> list[tuple[str, tuple[int, ...]]]:
    """The predicates whose atoms are proven to hold exactly one at a time (see the module doc)."""
    by_pred: dict[str, list[int]] = {}
    for i, (p, _) in enumerate(atoms):
        by_pred.setdefault(p, []).append(i)
    member: list[str | None] = [None] * len(atoms)
    alive: set[str] = set()
    for p, ids in by_pred.items():
        if len(ids) >= 2 and all(len(s.intersection(ids)) == 1 for s in starts):
            alive.add(p)
            for i in ids:
                member[i] = p
    for pre, parts in items:
        if not alive:
            break
        (_, adds, dels), conditional = parts[0], parts[1:]
        for _, cadds, cdels in conditional:
            for a in (*cadds, *cdels):
                alive.discard(member[a])
        if not adds and not dels:
            continue
        lits = pre[1] if isinstance(pre, tuple) and pre[0] == "A" else (pre,)
        required = [x[1] for x in lits if isinstance(x, tuple) and x[0] == "L" and x[2]]
        for p in {member[a] for a in (*adds, *dels)} & alive:
            A = {a for a in adds if member[a] == p}
            P = {a for a in required if member[a] == p}
            if len(P) > 1:
                continue  # never applicable
            if len(A) > 1 or len(P) != 1:
                alive.discard(p)
                continue
            (x,) = P
            D = [a for a in dels if member[a] == p]
            if (A and not (x in A or x in D)) or (not A and x in D):
                alive.discard(p)
    return [(p, tuple(by_pred[p])) for p in by_pred if p in alive]


def make_encoding(n_atoms: int, groups: list[tuple[str, tuple[int, ...]]]) -> Encoding:
    place: list[tuple[int, int]] = [(-1, -1)] * n_atoms
    out = []
    shift = 0
    for gi, (p, ids) in enumerate(groups):
        width = max(1, (len(ids) - 1).bit_length())
        out.append(Group(p, ids, shift, width))
        for v, a in enumerate(ids):
            place[a] = (gi, v)
        shift += width
    plain = [a for a in range(n_atoms) if place[a][0] < 0]
    for i, a in enumerate(plain):
        place[a] = (-1, shift + i)
    return Encoding(tuple(out), tuple(place), tuple(plain), shift)
