"""Successors for the deep analysis: ``successors.SuccessorGenerator``'s answers, in its order, faster.

``SuccessorGenerator`` keys each operator by the two atoms of its precondition whose
predicates have the most atoms and, in a state, looks every second key up among all
the atoms true there: on triangle-tireworld, where ``spare-in`` has more atoms than
``vehicle-at``, that is a lookup per pair of spares left.  Here an operator is filed
under one atom it requires -- a packed field's value when it has one (exactly one is
true in a state: the vehicle's cell), else its first key -- so a state looks at its
field values and its true single-bit atoms that file operators, and checks the
operators filed there.  The applicable ones are returned in ``SuccessorGenerator``'s
order (by where its keys stand among the true atoms: a fixed rank per atom, packed
fields first), so the graphs built are the same state by state.
"""

from __future__ import annotations

from typing import Iterable

from .encoding import Condition, GroundEffect
from .ground import GroundTask


class IndexedSuccessors:
    def __init__(self, task: GroundTask, operators: Iterable[tuple[int, Condition, GroundEffect]]):
        enc = task.encoding
        per_predicate: dict[str, int] = {}
        for p, _ in task.atoms:
            per_predicate[p] = per_predicate.get(p, 0) + 1
        weight = [per_predicate[p] for p, _ in task.atoms]
        place = enc.place
        n_groups = len(enc.groups)

        def rank(a: int) -> int:  # the place of atom a among a state's true atoms (true_atoms' order)
            g, v = place[a]
            return g if g >= 0 else n_groups + v

        self.encoding = enc
        # every operator with the atom it is filed under (None: unkeyed), in the order given
        self.operators: list[tuple[int | None, tuple]] = []
        self._groups = [(g.shift, (1 << g.width) - 1, g.atoms) for g in enc.groups]
        self._base = enc.base
        self._plain = enc.plain
        self._by_atom: dict[int, list[tuple]] = {}
        self._unkeyed: list[tuple] = []
        filed_bits = 0
        for n, (idx, cond, eff) in enumerate(operators):
            if cond.never:
                continue
            keys = sorted(set(cond.atoms), key=lambda i: (-weight[i], i))
            if not keys:
                order = (1 << 30, 0, 0, n)
            elif len(keys) == 1:
                order = (rank(keys[0]), 0, 0, n)
            else:
                order = (rank(keys[0]), 1, rank(keys[1]), n)
            keep = None if eff.conditional else ~eff.clear
            entry = (cond.mask, cond.value, cond.neg, cond.rest, eff.add, keep, eff, idx, order)
            packed = [a for a in cond.atoms if place[a][0] >= 0]
            if packed:
                filed = min(packed, key=rank)
                self._by_atom.setdefault(filed, []).append(entry)
            elif keys:
                filed = keys[0]
                self._by_atom.setdefault(filed, []).append(entry)
                filed_bits |= 1 << (place[filed][1] - enc.base)
            else:
                filed = None
                self._unkeyed.append(entry)
            self.operators.append((filed, entry))
        self._filed_bits = filed_bits  # the single-bit atoms operators are filed under (bits above ``base``)

    def __call__(self, s: int, true: list[int] | None = None) -> list[tuple[int, int]]:
        """``(operator index, next state)`` for every operator applicable in ``s``."""
        found = []
        get = self._by_atom.get
        lists = [get(atoms[(s >> shift) & width]) for shift, width, atoms in self._groups]
        x = (s >> self._base) & self._filed_bits
        plain = self._plain
        while x:
            low = x & -x
            lists.append(get(plain[low.bit_length() - 1]))
            x ^= low
        lists.append(self._unkeyed)
        for entries in lists:
            if entries:
                for mask, value, neg, rest, add, keep, eff, idx, order in entries:
                    if s & mask == value and not s & neg and (rest is None or rest(s)):
                        found.append((order, idx, (s & keep) | add if keep is not None else eff.apply(s)))
        if len(found) > 1:
            found.sort()
        return [(idx, t) for _, idx, t in found]
