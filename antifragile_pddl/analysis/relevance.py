"""Merging states that differ only in atoms no future step can read (an exact quotient).

On triangle-tireworld the spare tyres the car has left behind can never be used again
(the roads go one way), yet each pattern of spares used so far is another state: the
nondeterministic state graph multiplies past any limit while its shape stays that of
one road map.  ``Relevance`` maps a state s to its *relevant part* alpha(s): s with the
single-bit atoms cleared that no step from any state reachable from s can read.

**What can be read.**  R(s) is the delete relaxation's closure from s with every
single-bit atom assumed true (so it depends on the packed fields of s only: the
vehicle's cell, say): the packed atoms (field values) reachable when every step whose
packed requirements are reached fires and adds its packed values.  The steps are the
ground actions of the action set and the ground hazards that count (a hazard's source
is its precondition).  Read(s) is every single-bit atom a literal of such a step
mentions (its precondition or source, the conditions of its conditional effects), plus
the goal's; a condition with a remainder that is not a conjunction of literals reads
every bit.  Packed fields are always kept.

**Why the quotient is exact** (a bisimulation).  A step applicable in s has its packed
requirements among s's fields, hence in R(s), so it is among the steps above and every
bit it reads is kept; a step that is not among them requires a packed value outside R(s),
false in s.  So s and s' with alpha(s) = alpha(s') (hence the same fields, the same R and
Read, and the same kept bits) have the same applicable actions, hazard sources and goal
value, and each step leads them to states t, t' that agree on every bit except bits of
neither Read(s) nor written by the step.  Every state u reachable from s has its fields
in R(s), so R(u) is a subset of R(s) and Read(u) of Read(s): alpha(t) = alpha(t').  Hence
every verdict of the deep analysis (R_k, strong-cyclic, strong) is the same on the graph
of relevant parts as on the states themselves, and a policy of the quotient, applied to a
state through its relevant part, is a policy of the original graph.
"""

from __future__ import annotations

from typing import Iterable

from .encoding import Condition, GroundEffect
from .ground import GroundTask


class Relevance:
    """alpha: a state's relevant part (``project``), for one action set, hazard set and goal."""

    def __init__(self, task: GroundTask, actions: frozenset[str], hazards: frozenset[str], goal: Condition):
        enc = task.encoding
        self.task, self.actions, self.hazards, self.goal = task, actions, hazards, goal
        self.fields = (1 << enc.base) - 1
        self.plain = ((1 << len(enc.plain)) - 1) << enc.base
        self._groups = enc.groups
        self._place = enc.place
        steps: list[tuple[Condition, GroundEffect]] = [(a.pre, a.effect) for a in task.actions if a.schema in actions]
        steps += [(h.source, h.effect) for h in task.hazards if h.schema in hazards]
        self._base_reads = self._reads(goal)
        # per step: the packed values it requires, the bits it reads, the packed values it writes
        needs: list[tuple[int, ...]] = []
        self._step_reads: list[int] = []
        self._step_adds: list[tuple[int, ...]] = []
        code = self._code
        for cond, eff in steps:
            if cond.never:
                continue
            needs.append(tuple(code(a) for a in cond.atoms if enc.place[a][0] >= 0))
            reads = self._reads(cond)
            for c, _, _ in eff.conditional:
                reads |= self._reads(c)
            self._step_reads.append(reads)
            self._step_adds.append(tuple(self._packed_writes(eff)))
        self._needs = needs
        self._waiting: dict[int, list[int]] = {}
        self._free: list[int] = []
        for i, need in enumerate(needs):
            if need:
                for v in set(need):
                    self._waiting.setdefault(v, []).append(i)
            else:
                self._free.append(i)
        self._keep: dict[int, int] = {}
        self.merged = False  # some state was mapped to another one

    def _code(self, atom: int) -> int:
        """A packed atom as (group << 20) | value."""
        g, v = self._place[atom]
        return (g << 20) | v

    def _reads(self, cond: Condition) -> int:
        if cond.rest is not None:
            return self.plain
        return (cond.mask | cond.neg) & self.plain

    def _packed_writes(self, eff: GroundEffect) -> Iterable[int]:
        for gi, g in enumerate(self._groups):
            if eff.clear & g.mask == g.mask:
                yield (gi << 20) | ((eff.add & g.mask) >> g.shift)

    def keep(self, fields: int) -> int:
        """The bits kept in a state whose packed fields are ``fields``."""
        known = self._keep.get(fields)
        if known is not None:
            return known
        reached = {(gi << 20) | ((fields & g.mask) >> g.shift) for gi, g in enumerate(self._groups)}
        missing = [len(set(n)) for n in self._needs]
        reads = self._base_reads
        queue = list(reached)
        fire = list(self._free)
        while fire or queue:
            while fire:
                i = fire.pop()
                reads |= self._step_reads[i]
                for v in self._step_adds[i]:
                    if v not in reached:
                        reached.add(v)
                        queue.append(v)
            if queue:
                v = queue.pop()
                for i in self._waiting.get(v, ()):
                    missing[i] -= 1
                    if missing[i] == 0:
                        fire.append(i)
        known = self._keep[fields] = self.fields | reads
        return known

    def project(self, s: int) -> int:
        """alpha(s): s with the bits no step from it can read cleared."""
        keep = self._keep.get(s & self.fields)
        if keep is None:
            keep = self.keep(s & self.fields)
        t = s & keep
        if t != s:
            self.merged = True
        return t
