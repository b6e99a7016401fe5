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
        n_atoms = len(task.atoms)
        # an operator's keys: its atoms by their predicate's atoms (most first), then by number
        weight = [n_atoms * -per_predicate[p] + i for i, (p, _) in enumerate(task.atoms)]
        place = enc.place
        n_groups = len(enc.groups)
        # the place of an atom among a state's true atoms (true_atoms' order): packed fields first
        rank = [g if g >= 0 else n_groups + v for g, v in place]
        by_weight, by_rank = weight.__getitem__, rank.__getitem__

        self.encoding = enc
        # every operator with the atom it is filed under (None: unkeyed), in the order given
        self.operators: list[tuple[int | None, tuple]] = []
        self._groups = [(g.shift, (1 << g.width) - 1, g.atoms) for g in enc.groups]
        self._base = enc.base
        self._plain = enc.plain
        self._by_atom: dict[int, list[tuple]] = {}
        self._unkeyed: list[tuple] = []
        by_atom = self._by_atom
        filed_bits = 0
        for n, (idx, cond, eff) in enumerate(operators):
            if cond.never:
                continue
            atoms = cond.atoms
            if not atoms:
                order = (1 << 30, 0, 0, n)
                filed = None
            else:
                if len(atoms) == 1:
                    first = atoms[0]
                    order = (rank[first], 0, 0, n)
                else:
                    keys = sorted(set(atoms), key=by_weight)
                    first = keys[0]
                    order = (rank[first], 0, 0, n) if len(keys) == 1 else (rank[first], 1, rank[keys[1]], n)
                # filed under the first packed field it fixes (exactly one value is true), else its first key
                least = min(atoms, key=by_rank)
                if rank[least] < n_groups:
                    filed = least
                else:
                    filed = first
                    filed_bits |= 1 << (place[first][1] - enc.base)
            keep = None if eff.conditional else ~eff.clear
            entry = (cond.mask, cond.value, cond.neg, cond.rest, eff.add, keep, eff, idx, order)
            if filed is None:
                self._unkeyed.append(entry)
            else:
                lst = by_atom.get(filed)
                if lst is None:
                    by_atom[filed] = [entry]
                else:
                    lst.append(entry)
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
