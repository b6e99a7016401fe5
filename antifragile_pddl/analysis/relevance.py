"""Merging states that differ only in atoms no future step can read (an exact quotient).

On triangle-tireworld the spare tyres the car has left behind can never be used again
(the roads go one way), yet each pattern of spares used so far is another state: the
nondeterministic state graph multiplies past any limit while its shape stays that of
one road map.  ``Relevance`` maps a state s to its *relevant part* alpha(s): s with the
single-bit atoms cleared that no step from any state reachable from s can read.

**What can be read.**  The steps are the ground actions of the action set and the ground
hazards that count (a hazard's source is its precondition).  For a packed field (an
exactly-one group: the vehicle's cell, say) and its value v in s, Reach_g(v) is the
delete relaxation's closure of the field's values from v, a step firing once its
requirements on this field are reached (every other atom assumed true): the values the
field can take from s on.  The *live* steps of s are those whose requirements on each
field lie in that field's Reach; Read(s) is every single-bit atom a literal of a live
step mentions (its precondition or source, the conditions of its conditional effects),
plus the goal's.  A condition with a remainder that is not a conjunction of literals
reads every bit.  Packed fields are always kept.  (With one field this is exactly the
relaxed closure from s with every single-bit atom assumed true; with several it is an
over-approximation, cheap per state: an AND of per-field sets of steps.)

**Why the quotient is exact** (a bisimulation).  Every state u reachable from s has each
field's value in Reach_g(v) (a step changing a field is live on it from a reached value),
so Reach_g of u's value is a subset, u's live steps are among s's and Read(u) is a subset
of Read(s).  A step applicable in u is live (its field requirements hold in u).  So s and
s' with alpha(s) = alpha(s') -- the same fields, hence the same live steps and Read, and
the same bits of Read -- have the same applicable actions, hazard sources and goal value
(a step that is not live requires a field value outside Reach, false in both), and each
step leads them to states t, t' that agree on the fields and on every bit of Read(s)
(bits outside it are neither read nor, if the step does not write them, changed alike):
alpha(t) = alpha(t'), since Read(t) is a subset of Read(s).  Hence every verdict of the
deep analysis (R_k, strong-cyclic, strong) is the same on the graph of relevant parts as
on the states themselves, and a policy of the quotient, applied to a state through its
relevant part, is a policy of the original graph.
"""

from __future__ import annotations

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
        steps: list[tuple[Condition, GroundEffect]] = [(a.pre, a.effect) for a in task.actions if a.schema in actions]
        steps += [(h.source, h.effect) for h in task.hazards if h.schema in hazards]
        steps = [(c, e) for c, e in steps if not c.never]
        self._base_reads = self._reads(goal)
        n = len(self._groups)
        # per field: the steps requiring each value (a bit set over steps, and the value each
        # writes), the steps with no requirement on it and the values they write
        self._by_value: list[dict[int, list[int | None]]] = [{} for _ in range(n)]
        self._mask_of: list[dict[int, int]] = [{} for _ in range(n)]
        self._free: list[int] = [0] * n
        self._free_writes: list[set[int]] = [set() for _ in range(n)]
        readers: dict[int, int] = {}  # single bit -> the steps reading it (a bit set over steps)
        everything = 0  # the steps reading every bit
        for i, (cond, eff) in enumerate(steps):
            need: dict[int, int] = {}
            for a in cond.atoms:
                g, v = enc.place[a]
                if g >= 0:
                    need[g] = v  # one value per field (two would make the condition never hold)
            for g, grp in enumerate(self._groups):
                w = (eff.add & grp.mask) >> grp.shift if eff.clear & grp.mask == grp.mask else None
                if g in need:
                    self._by_value[g].setdefault(need[g], []).append(w)
                    self._mask_of[g][need[g]] = self._mask_of[g].get(need[g], 0) | (1 << i)
                else:
                    self._free[g] |= 1 << i
                    if w is not None:
                        self._free_writes[g].add(w)
            reads = self._reads(cond)
            for c, _, _ in eff.conditional:
                reads |= self._reads(c)
            if reads == self.plain:
                everything |= 1 << i
            else:
                x = reads
                while x:
                    low = x & -x
                    readers[low] = readers.get(low, 0) | (1 << i)
                    x ^= low
        self._readers = sorted(readers.items())
        self._wide = _ReadersTable(self._readers, len(steps), enc.base + len(enc.plain)) \
            if len(self._readers) > _WIDE else None
        self._everything = everything
        self._all_steps = (1 << len(steps)) - 1
        self._live: list[dict[int, int]] = [{} for _ in range(n)]  # per field: value -> the steps live from it
        self._free_live: list[int] = [0] * n  # per field: the steps live from a value no step requires or writes
        self._keep: dict[int, int] = {}
        self.merged = False  # some state was mapped to another one

    def _reads(self, cond: Condition) -> int:
        if cond.rest is not None:
            return self.plain
        return (cond.mask | cond.neg) & self.plain

    def _live_from(self, g: int, v: int) -> int:
        """The steps whose requirement on field ``g`` is reachable from its value ``v``."""
        if not self._live[g]:
            self._close_field(g)
        return self._live[g].get(v, self._free_live[g])

    def _close_field(self, g: int) -> None:
        """Every value's live steps at once: reachability in the field's transition graph
        (value u -> w for a step requiring u and writing w), by its strongly connected
        components in reverse topological order (Tarjan's, iterative)."""
        by_value, mask_of = self._by_value[g], self._mask_of[g]
        succ = {u: sorted({w for w in ws if w is not None}) for u, ws in by_value.items()}
        nodes = sorted(set(succ) | {w for ws in succ.values() for w in ws} | self._free_writes[g])
        index: dict[int, int] = {}
        low: dict[int, int] = {}
        on_stack: set[int] = set()
        stack: list[int] = []
        below: dict[int, int] = {}  # value -> the steps requiring a value reachable from it
        for root in nodes:
            if root in index:
                continue
            work = [(root, iter(succ.get(root, ())))]
            index[root] = low[root] = len(index)
            stack.append(root)
            on_stack.add(root)
            while work:
                u, it = work[-1]
                w = next(it, None)
                if w is not None:
                    if w not in index:
                        index[w] = low[w] = len(index)
                        stack.append(w)
                        on_stack.add(w)
                        work.append((w, iter(succ.get(w, ()))))
                    elif w in on_stack:
                        low[u] = min(low[u], index[w])
                    continue
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[u])
                if low[u] == index[u]:  # u roots a component: every later one it reaches is done
                    comp = []
                    while True:
                        x = stack.pop()
                        on_stack.discard(x)
                        comp.append(x)
                        if x == u:
                            break
                    members = set(comp)
                    mask = 0
                    for x in comp:
                        mask |= mask_of.get(x, 0)
                        for y in succ.get(x, ()):
                            if y not in members:
                                mask |= below[y]
                    for x in comp:
                        below[x] = mask
        free = self._free[g]
        for w in self._free_writes[g]:
            free |= below[w]
        self._free_live[g] = free
        self._live[g] = {u: below[u] | free for u in nodes} or {-1: free}

    def keep(self, fields: int) -> int:
        """The bits kept in a state whose packed fields are ``fields``."""
        known = self._keep.get(fields)
        if known is not None:
            return known
        live = self._all_steps
        for g, grp in enumerate(self._groups):
            live &= self._live_from(g, (fields & grp.mask) >> grp.shift)
        reads = self.plain if live & self._everything else self._reads_of(live)
        known = self._keep[fields] = self.fields | reads
        return known

    @property
    def trivial(self) -> bool:
        """No state loses a bit: every bit is read from every value of every field (then
        ``project`` is the identity; a field's steps live from every value, as on a road
        map one can drive around, is the common case)."""
        found = self.__dict__.get("_trivial")
        if found is None:
            live = self._all_steps
            for g, grp in enumerate(self._groups):
                for v in range(len(grp.atoms)):
                    live &= self._live_from(g, v)
            found = bool(live & self._everything) or self._reads_of(live) == self.plain
            self.__dict__["_trivial"] = found
        return found

    def _reads_of(self, live: int) -> int:
        """The goal's bits and every bit some step of ``live`` (a bit set over steps) reads."""
        if self._wide is not None:
            return self._base_reads | self._wide.reads(live)
        reads = self._base_reads
        for bit, readers in self._readers:
            if live & readers:
                reads |= bit
        return reads

    def project(self, s: int) -> int:
        """alpha(s): s with the bits no step from it can read cleared."""
        keep = self._keep.get(s & self.fields)
        if keep is None:
            keep = self.keep(s & self.fields)
        t = s & keep
        if t != s:
            self.merged = True
        return t


_WIDE = 256  # more bits read than this: the readers as a table, looked up with numpy


class _ReadersTable:
    """Which bits the steps of a set read, for many bits (triangle-tireworld of size 30 has
    thousands of spares): one row per (bit, step reading it); a set of live steps selects
    rows at once instead of a Python loop over every bit (6 of 10 s there)."""

    def __init__(self, readers: list[tuple[int, int]], n_steps: int, width: int):
        import numpy as np

        bits, steps = [], []
        for bit, who in readers:
            b = bit.bit_length() - 1
            while who:
                low = who & -who
                bits.append(b)
                steps.append(low.bit_length() - 1)
                who ^= low
        self._np = np
        self._bit = np.array(bits, dtype=np.int64)
        self._step = np.array(steps, dtype=np.int64)
        self._n_steps, self._width = n_steps, width

    def reads(self, live: int) -> int:
        np = self._np
        raw = np.frombuffer(live.to_bytes((self._n_steps + 7) // 8, "little"), dtype=np.uint8)
        alive = np.unpackbits(raw, bitorder="little")[: self._n_steps].astype(bool)
        mask = np.zeros(self._width, dtype=np.uint8)
        mask[self._bit[alive[self._step]]] = 1
        return int.from_bytes(np.packbits(mask, bitorder="little").tobytes(), "little")
