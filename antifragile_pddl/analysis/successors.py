"""Successor generators: which ground operators apply in a state, and where each leads.

``action_generator`` and ``hazard_generator`` are what the analyses use; they build
``successor_index.IndexedSuccessors``.  ``SuccessorGenerator`` is the reference it agrees
with, state by state and in order (tests/analysis): operators indexed by the two atoms of
their precondition whose predicates have the most atoms (the least often true ones, such
as the robot's cell and its offset in it), so a state only looks at the operators keyed by
pairs of atoms true in it, and checks each with two mask tests.  Where a predicate with
many atoms is often true (triangle-tireworld's spares), that is a lookup per pair of them;
the indexed generator files an operator under one atom it requires instead.
"""

from __future__ import annotations

from typing import Iterable

from .encoding import Condition, GroundEffect
from .ground import GroundTask
from .successor_index import IndexedSuccessors


class SuccessorGenerator:
    def __init__(self, task: GroundTask, operators: Iterable[tuple[int, Condition, GroundEffect]]):
        per_predicate: dict[str, int] = {}
        for p, _ in task.atoms:
            per_predicate[p] = per_predicate.get(p, 0) + 1
        weight = [per_predicate[p] for p, _ in task.atoms]
        self.task = task
        self.by_key: dict[int, tuple[list[tuple], dict[int, list[tuple]]]] = {}
        self.unkeyed: list[tuple] = []
        for idx, cond, eff in operators:
            if cond.never:
                continue
            keep = None if eff.conditional else ~eff.clear
            entry = (cond.mask, cond.value, cond.neg, cond.rest, eff.add, keep, eff, idx)
            keys = sorted(set(cond.atoms), key=lambda i: (-weight[i], i))
            if not keys:
                self.unkeyed.append(entry)
                continue
            flat, sub = self.by_key.setdefault(keys[0], ([], {}))
            if len(keys) == 1:
                flat.append(entry)
            else:
                sub.setdefault(keys[1], []).append(entry)

    def __call__(self, s: int, true: list[int] | None = None) -> list[tuple[int, int]]:
        """``(operator index, next state)`` for every operator applicable in ``s``
        (``true``: the atoms true in ``s``, when the caller has them)."""
        out = []
        get = self.by_key.get
        if true is None:
            true = self.task.encoding.true_atoms(s)
        groups = []
        for b in true:
            node = get(b)
            if node is not None:
                flat, sub = node
                if flat:
                    groups.append(flat)
                if sub:
                    groups += [g for g in map(sub.get, true) if g is not None]
        if self.unkeyed:
            groups.append(self.unkeyed)
        for entries in groups:
            for mask, value, neg, rest, add, keep, eff, idx in entries:
                if s & mask == value and not s & neg and (rest is None or rest(s)):
                    out.append((idx, (s & keep) | add if keep is not None else eff.apply(s)))
        return out


def action_generator(task: GroundTask, schemas: frozenset[str]):
    """Successors by the ground actions of the named action schemas (``IndexedSuccessors``:
    this class's answers in its order, each operator filed under one atom it requires)."""
    return IndexedSuccessors(task, ((i, a.pre, a.effect) for i, a in enumerate(task.actions)
                                    if a.schema in schemas))


def hazard_generator(task: GroundTask, schemas: frozenset[str]):
    """Hazard transitions (source state to consequence) of the named hazard schemas."""
    return IndexedSuccessors(task, ((i, h.source, h.effect) for i, h in enumerate(task.hazards)
                                    if h.schema in schemas))
