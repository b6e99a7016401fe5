"""Successors of a block of states at once: ``IndexedSuccessors``' answers, computed with numpy.

A state (``encoding.py``: packed fields, then single bits) is held as ``W`` 64-bit
words, one numpy column per word, so a block of states is ``W`` arrays.  Every
operator is a row of tables: the words of its precondition's (tested, value) --
it holds in s when ``s & tested == value``, ``tested`` being the fields and bits it
fixes and the bits that must be off -- and of its effect's (keep, add), so applying
it to a state is ``(s & keep) | add``.  Its index files it as ``IndexedSuccessors`` does:
under a packed field's value (the robot's cell), else under a single bit it
requires, else nowhere.  For a block, the (state, operator) candidates are read
from those files (a state's field value picks a row of operators; its filed bits
others), tested all at once, and the applicable ones sorted by (state, the
operator's place in ``IndexedSuccessors``' order): the same answers in the same
order, state by state.

What the tables cannot say is left to Python, pair by pair: a precondition's
remainder (``Condition.rest``: a disjunction, a negated packed atom) and a
conditional effect are evaluated on the state as an int.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

from .successor_index import IndexedSuccessors

WORD = 64
_ALL = (1 << WORD) - 1


class Words:
    """Conversions between states as ints and states as ``n`` columns of 64-bit words."""

    def __init__(self, n_bits: int):
        if sys.byteorder != "little":  # pragma: no cover - the bit matrix reads words as little-endian bytes
            raise RuntimeError("packed state words need a little-endian machine")
        self.n = max(1, -(-n_bits // WORD))

    def split(self, x: int) -> list[int]:
        return [(x >> (WORD * w)) & _ALL for w in range(self.n)]

    def columns(self, xs: list[int]) -> list[np.ndarray]:
        if self.n == 1:
            return [np.array(xs, dtype=np.uint64)]
        return [np.array([(x >> (WORD * w)) & _ALL for x in xs], dtype=np.uint64) for w in range(self.n)]

    def ints(self, cols: list[np.ndarray]) -> list[int]:
        out = cols[0].tolist()
        for w in range(1, self.n):
            shift = WORD * w
            out = [a | (b << shift) for a, b in zip(out, cols[w].tolist())]
        return out

    def one(self, cols: list[np.ndarray], k: int) -> int:
        x = 0
        for w in range(self.n):
            x |= int(cols[w][k]) << (WORD * w)
        return x


@dataclass
class Block:
    """Successors of a block of states: pair k is operator ``op[k]`` (its place in the
    order) applied to state ``src[k]`` (its row in the block), leading to ``target``'s row k."""

    src: np.ndarray  # int64
    op: np.ndarray  # int64: the operator's rank
    target: list[np.ndarray]  # one uint64 column per word


class PackedSuccessors:
    """``IndexedSuccessors`` over blocks of states (see the module doc)."""

    def __init__(self, indexed: IndexedSuccessors, words: Words):
        self.words = words
        W = words.n
        # by IndexedSuccessors' order; a condition asking for bits outside its mask never holds
        ops = sorted((fe for fe in indexed.operators if not fe[1][1] & ~fe[1][0]), key=lambda fe: fe[1][8])
        self.n_ops = len(ops)
        self.index = np.array([e[7] for _, e in ops], dtype=np.int64)  # the ground operator of each rank
        self.entries = [e for _, e in ops]

        def table(values: list[int]) -> list[np.ndarray]:
            return words.columns(values) if values else [np.zeros(0, dtype=np.uint64) for _ in range(W)]

        full = (1 << (WORD * W)) - 1
        # s & mask == value and not s & neg, as one test: value lies within mask, neg outside it
        self.tested = table([e[0] | e[2] for e in self.entries])
        self.value = table([e[1] for e in self.entries])
        self.add = table([e[4] if e[5] is not None else 0 for e in self.entries])
        self.keep = table([e[5] & full if e[5] is not None else full for e in self.entries])
        self.python_test = np.array([e[3] is not None for e in self.entries], dtype=bool)
        self.python_effect = np.array([e[5] is None for e in self.entries], dtype=bool)
        self.any_python_test = bool(self.python_test.any())
        self.any_python_effect = bool(self.python_effect.any())

        enc = indexed.encoding
        per_group: dict[int, dict[int, list[int]]] = {}
        per_bit: dict[int, list[int]] = {}
        unkeyed: list[int] = []
        for r, (filed, _) in enumerate(ops):
            if filed is None:
                unkeyed.append(r)
                continue
            g, v = enc.place[filed]
            if g >= 0:
                per_group.setdefault(g, {}).setdefault(v, []).append(r)
            else:
                per_bit.setdefault(v, []).append(r)
        # a group's files: per field value, its operators (compressed rows over the 2^width values)
        self.groups = []
        for g, files in sorted(per_group.items()):
            grp = enc.groups[g]
            count = np.zeros(1 << grp.width, dtype=np.int64)
            for v, rs in files.items():
                count[v] = len(rs)
            start = np.zeros(len(count), dtype=np.int64)
            start[1:] = np.cumsum(count)[:-1]
            flat = np.array([r for v in range(len(count)) for r in files.get(v, ())], dtype=np.int64)
            self.groups.append((grp.shift, grp.width, count, start, flat))
        self.bits = np.array(sorted(per_bit), dtype=np.int64)
        self.bit_count = np.array([len(per_bit[b]) for b in self.bits.tolist()], dtype=np.int64)
        self.bit_start = np.zeros(len(self.bits), dtype=np.int64)
        if len(self.bits):
            self.bit_start[1:] = np.cumsum(self.bit_count)[:-1]
        self.bit_flat = np.array([r for b in self.bits.tolist() for r in per_bit[b]], dtype=np.int64)
        self.unkeyed = np.array(unkeyed, dtype=np.int64)
        self.candidates = 0  # (state, operator) pairs looked at so far
        # one packed field's files alone give the candidates by state, each state's by rank
        self.sorted = len(self.groups) == 1 and not len(self.bits) and not len(self.unkeyed)

    # ------------------------------------------------------------ a block

    def __call__(self, S: list[np.ndarray]) -> Block:
        """The successors of the states of ``S`` (columns of words), sorted by (state, rank)."""
        if not self.n_ops:
            return Block(np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64),
                         [np.zeros(0, dtype=np.uint64) for _ in range(self.words.n)])
        src, op = self._candidates(S)
        self.candidates += len(src)
        W = self.words.n
        X = [S[w][src] for w in range(W)]
        ok = (X[0] & self.tested[0][op]) == self.value[0][op]
        for w in range(1, W):
            ok &= (X[w] & self.tested[w][op]) == self.value[w][op]
        if self.any_python_test:
            for k in np.flatnonzero(ok & self.python_test[op]).tolist():
                rest = self.entries[op[k]][3]
                ok[k] = rest(self.words.one(X, k))
        keep = np.flatnonzero(ok)
        src, op = src[keep], op[keep]
        X = [x[keep] for x in X]
        T = [(X[w] & self.keep[w][op]) | self.add[w][op] for w in range(W)]
        if self.any_python_effect:
            for k in np.flatnonzero(self.python_effect[op]).tolist():
                t = self.words.split(self.entries[op[k]][6].apply(self.words.one(X, k)))
                for w in range(W):
                    T[w][k] = t[w]
        if self.sorted:
            return Block(src, op, T)
        order = np.argsort(src * self.n_ops + op, kind="stable")
        return Block(src[order], op[order], [t[order] for t in T])

    def _candidates(self, S: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        n = len(S[0])
        rows = np.arange(n, dtype=np.int64)
        srcs, ops = [], []
        for shift, width, count, start, flat in self.groups:
            w, b = divmod(shift, WORD)
            x = S[w] >> np.uint64(b)
            if b + width > WORD:
                x = x | (S[w + 1] << np.uint64(WORD - b))
            v = (x & np.uint64((1 << width) - 1)).astype(np.int64)
            _expand(rows, count[v], start[v], flat, srcs, ops)
        if len(self.bits):
            raw = np.stack(S, axis=1).view(np.uint8)
            bitm = np.unpackbits(raw, axis=1, bitorder="little")[:, self.bits]
            r, c = np.nonzero(bitm)
            _expand(r.astype(np.int64), self.bit_count[c], self.bit_start[c], self.bit_flat, srcs, ops)
        if len(self.unkeyed):
            srcs.append(np.repeat(rows, len(self.unkeyed)))
            ops.append(np.tile(self.unkeyed, n))
        if not srcs:
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
        if len(srcs) == 1:
            return srcs[0], ops[0]
        return np.concatenate(srcs), np.concatenate(ops)


def _expand(owner: np.ndarray, count: np.ndarray, start: np.ndarray, flat: np.ndarray,
            srcs: list, ops: list) -> None:
    """Row ``owner[k]`` gets the ``count[k]`` operators ``flat[start[k]:start[k] + count[k]]``."""
    total = int(count.sum())
    if not total:
        return
    ends = np.cumsum(count)
    pos = np.arange(total, dtype=np.int64) + np.repeat(start - (ends - count), count)
    srcs.append(np.repeat(owner, count))
    ops.append(flat[pos])


def unique_first(cols: list[np.ndarray]) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
    """The distinct rows of ``cols``, where each first occurs, and the distinct row of each row."""
    if len(cols) == 1:
        u, first, inverse = np.unique(cols[0], return_index=True, return_inverse=True)
        return [u], first, inverse.reshape(-1)
    order = np.lexsort(cols)  # stable: equal rows keep their order, so the first of a run is the first
    new = np.zeros(len(order), dtype=bool)
    if len(order):
        new[0] = True
        for c in cols:
            sc = c[order]
            new[1:] |= sc[1:] != sc[:-1]
    group = np.cumsum(new) - 1
    inverse = np.empty(len(order), dtype=np.int64)
    inverse[order] = group
    starts = order[new]
    return [c[starts] for c in cols], starts, inverse


class StateIndex:
    """The ids of the states stored so far, looked up a block at a time.

    A few sorted runs of keys (a one-word state itself; a hash of the words of a wider
    one, checked against the stored words, and ``ids`` asked where two states share a
    hash), each at most half the size of the one before: a block's states make a run,
    merged with the last while that is not twice as large, so storing N states moves
    O(N log N) keys and a lookup searches O(log N) runs."""

    def __init__(self, words: Words):
        self.words = words
        self.runs: list[tuple[np.ndarray, np.ndarray]] = []  # (sorted keys, their ids)

    def key(self, cols: list[np.ndarray]) -> np.ndarray:
        if len(cols) == 1:
            return cols[0]
        h = np.zeros(len(cols[0]), dtype=np.uint64)
        for c in cols:  # splitmix64's finaliser over the words
            h ^= c
            h ^= h >> np.uint64(30)
            h *= np.uint64(0xBF58476D1CE4E5B9)
            h ^= h >> np.uint64(27)
            h *= np.uint64(0x94D049BB133111EB)
            h ^= h >> np.uint64(31)
        return h

    def add(self, cols: list[np.ndarray], first_id: int) -> None:
        """States ``cols`` (distinct, new) have ids ``first_id``, ``first_id + 1``, .."""
        k = self.key(cols)
        order = np.argsort(k, kind="stable")
        self.runs.append((k[order], (order + first_id).astype(np.int32)))
        while len(self.runs) > 1 and len(self.runs[-2][0]) <= 2 * len(self.runs[-1][0]):
            (k1, v1), (k2, v2) = self.runs[-2], self.runs.pop()
            k, v = np.concatenate((k1, k2)), np.concatenate((v1, v2))
            order = np.argsort(k, kind="stable")  # two sorted runs: merged in linear time
            k, v = k[order], v[order]
            self.runs[-1] = (k, v)

    def lookup(self, cols: list[np.ndarray], stored: list[np.ndarray], ids: dict[int, int]) -> np.ndarray:
        """The id of each state of ``cols`` (-1: not stored); ``stored``: every stored state's words."""
        k = self.key(cols)
        out = np.full(len(k), -1, dtype=np.int64)
        unsure = np.zeros(len(k), dtype=bool)
        for keys, vals in self.runs:
            at = np.minimum(np.searchsorted(keys, k), len(keys) - 1)
            hit = np.flatnonzero(keys[at] == k)
            if len(cols) == 1:
                out[hit] = vals[at[hit]]
                continue
            same = np.ones(len(hit), dtype=bool)
            for c, sc in zip(cols, stored):
                same &= sc[vals[at[hit]]] == c[hit]
            out[hit[same]] = vals[at[hit[same]]]
            unsure[hit[~same]] = True  # its hash is another state's (the first of a run of equal keys)
        for j in np.flatnonzero(unsure & (out < 0)).tolist():
            out[j] = ids.get(self.words.one(cols, j), -1)
        return out


# ---------------------------------------------------------------- exploring by blocks


class BlockExpander:
    """A block of consecutive states of ``graph._Builder`` expanded at once: the same rows
    and the same numbering as its ``expand``, state by state."""

    PAIRS = 1 << 19  # (state, operator) candidates a block may look at
    MOST = 1 << 16  # states in a block

    def __init__(self, b):
        self.b = b
        task = b.task
        self.words = Words(task.encoding.base + len(task.encoding.plain))
        self.acts = PackedSuccessors(b.succ, self.words)
        self.hz = PackedSuccessors(b.hazard_gen, self.words)
        self.cols = [np.zeros(max(1024, 2 * len(b.states)), dtype=np.uint64) for _ in range(self.words.n)]
        self.n_stored = 0
        self.index = StateIndex(self.words)
        schemas = [b.act_schema[a] for a in self.acts.index.tolist()]
        names = sorted(set(schemas))
        self.act_sid = np.array([names.index(x) for x in schemas], dtype=np.int64)
        self.n_schemas = max(1, len(names))
        hazards = [task.hazards[h] for h in self.hz.index.tolist()]
        self.hz_always = np.array([h.counts_at(None) for h in hazards], dtype=bool)
        self.hz_trig = np.array([[h.counts_at(x) for x in names] for h in hazards],
                                dtype=bool).reshape(len(hazards), len(names))
        hz_names = sorted({h.schema for h in hazards})
        self.hz_sid = np.array([hz_names.index(h.schema) for h in hazards], dtype=np.int64)
        self.n_hz_schemas = max(1, len(hz_names))
        bound = b.bound
        checked = [h in bound and task.hazards[h].triggers is not None for h in self.hz.index.tolist()]
        self.hz_bound = np.array(checked, dtype=bool)
        lists = [sorted(bound[h]) if c else [] for h, c in zip(self.hz.index.tolist(), checked)]
        self.bound_count = np.array([len(x) for x in lists], dtype=np.int64)
        self.bound_start = np.zeros(len(lists), dtype=np.int64)
        if lists:
            self.bound_start[1:] = np.cumsum(self.bound_count)[:-1]
        self.bound_flat = np.array([a for x in lists for a in x], dtype=np.int64)
        self.n_actions = max(1, len(task.actions))
        self.expanded = 0

    @property
    def size(self) -> int:
        """States in the next block: about ``PAIRS`` candidates, by those looked at so far."""
        if not self.expanded:
            return 256
        per_state = (self.acts.candidates + self.hz.candidates) / self.expanded
        return int(min(self.MOST, max(64, self.PAIRS / max(1.0, per_state))))

    def _store(self) -> None:
        """The words of every state numbered so far (those numbered one at a time added)."""
        states = self.b.states
        if self.n_stored < len(states):
            self._append(self.words.columns(states[self.n_stored:]))

    def _append(self, new: list[np.ndarray]) -> None:
        k = len(new[0])
        self.index.add(new, self.n_stored)
        need = self.n_stored + k
        if need > len(self.cols[0]):
            cap = max(need, 2 * len(self.cols[0]))
            for w, c in enumerate(self.cols):
                grown = np.zeros(cap, dtype=np.uint64)
                grown[:self.n_stored] = c[:self.n_stored]
                self.cols[w] = grown
        for w, c in enumerate(self.cols):
            c[self.n_stored:need] = new[w]
        self.n_stored = need

    def expand(self, i: int, limit: int | None) -> tuple[int, np.ndarray]:
        """Expand states ``i``, ``i + 1``, .. (as many as fit a block, all of them known), as
        ``_Builder.expand`` would one at a time, stopping before a state the loop of
        ``graph.explore`` would not expand (more than ``limit`` states known).  Returns the
        number of states expanded and, for each new state in id order, the row in the
        block of the source that found it."""
        b = self.b
        self._store()
        n = min(self.size, len(b.states) - i)
        self.expanded += n
        S = [c[i:i + n] for c in self.cols]
        A = self.acts(S)
        a_src, a_op = A.src, A.op
        if self.hz.n_ops:
            h_src, h_op, h_t = self._counting(A, self.hz(S), n)
        else:
            h_src = h_op = np.zeros(0, dtype=np.int64)
            h_t = [np.zeros(0, dtype=np.uint64) for _ in S]
        na = len(a_src)
        # every target in the order the states are found: by source, actions before hazards
        if len(h_src):
            order = np.argsort(np.concatenate((2 * a_src, 2 * h_src + 1)), kind="stable")
            seq_src = np.concatenate((a_src, h_src))[order]
            seq = [np.concatenate((x, y))[order] for x, y in zip(A.target, h_t)]
        else:
            order, seq_src, seq = None, a_src, A.target
        uniq, first, inverse = unique_first(seq)
        tid = self.index.lookup(uniq, [c[:self.n_stored] for c in self.cols], b.ids)
        fresh = np.flatnonzero(tid < 0)
        fresh = fresh[np.argsort(first[fresh], kind="stable")]  # in the order found
        finder = seq_src[first[fresh]]  # the source that finds each new state
        done = n
        if limit is not None and len(b.states) + len(fresh) > limit:
            # explore's loop expands a state only while at most ``limit`` states are known
            room = limit - len(b.states)
            done = min(n, int(finder[room]) + 1) if room >= 0 else 0
        keep = int(np.searchsorted(finder, done, side="left"))
        fresh = fresh[:keep]
        base = len(b.states)
        tid[fresh] = np.arange(base, base + keep, dtype=np.int64)
        new_cols = [u[fresh] for u in uniq]
        new_states = self.words.ints(new_cols)
        b.states.extend(new_states)
        b.ids.update(zip(new_states, range(base, base + keep)))
        self._append(new_cols)
        seq_tid = tid[inverse]
        if order is None:
            a_tid, h_tid = seq_tid, np.zeros(0, dtype=np.int64)
        else:
            pos = np.empty(len(order), dtype=np.int64)
            pos[order] = np.arange(len(order), dtype=np.int64)
            a_tid, h_tid = seq_tid[pos[:na]], seq_tid[pos[na:]]
        if done < n:
            a_in, h_in = a_src < done, h_src < done
            a_src, a_op, a_tid = a_src[a_in], a_op[a_in], a_tid[a_in]
            h_src, h_op, h_tid = h_src[h_in], h_op[h_in], h_tid[h_in]
        if len(h_src):
            h_src, h_op, h_tid = self._first_per_schema(h_src, h_op, h_tid)
        _rows(b.e_off, b.e_act, b.e_tgt, a_src, self.acts.index[a_op], a_tid, done)
        _rows(b.h_off, b.h_idx, b.h_tgt, h_src, self.hz.index[h_op], h_tid, done)
        return done, finder[:keep]

    def _counting(self, A: Block, H: Block, n: int):
        """The hazard pairs ``_Builder.expand`` records before deduplication: an unrestricted
        one, or a triggered one some of whose triggers is applicable there (and, bound to
        its triggers' arguments, one of the ground actions it strikes on)."""
        src, op = H.src, H.op
        ok = self.hz_always[op].copy()
        rest = np.flatnonzero(~ok)
        if len(rest):
            present = np.zeros((n, self.n_schemas), dtype=bool)
            present[A.src, self.act_sid[A.op]] = True
            ok[rest] = (present[src[rest]] & self.hz_trig[op[rest]]).any(axis=1)
        check = np.flatnonzero(ok & self.hz_bound[op])
        if len(check):
            applicable = np.sort(A.src * self.n_actions + self.acts.index[A.op])
            count = self.bound_count[op[check]]
            total = int(count.sum())
            hit = np.zeros(len(check), dtype=bool)
            if total and len(applicable):
                ends = np.cumsum(count)
                owner = np.repeat(np.arange(len(check), dtype=np.int64), count)
                at = np.arange(total, dtype=np.int64) + np.repeat(self.bound_start[op[check]] - (ends - count), count)
                keys = src[check][owner] * self.n_actions + self.bound_flat[at]
                where = np.minimum(np.searchsorted(applicable, keys), len(applicable) - 1)
                hit = np.bincount(owner[applicable[where] == keys], minlength=len(check)) > 0
            ok[check] = hit
        keep = np.flatnonzero(ok)
        return src[keep], op[keep], [t[keep] for t in H.target]

    def _first_per_schema(self, src: np.ndarray, op: np.ndarray, tid: np.ndarray):
        """A source's hazard row keeps the first transition of each (schema, consequence)."""
        key = src * self.n_hz_schemas + self.hz_sid[op]
        order = np.lexsort((tid, key))  # stable: the row's order within equal keys
        k, t = key[order], tid[order]
        first = np.ones(len(order), dtype=bool)
        first[1:] = (k[1:] != k[:-1]) | (t[1:] != t[:-1])
        kept = np.sort(order[first])
        return src[kept], op[kept], tid[kept]


def _rows(off, idx, tgt, src: np.ndarray, index: np.ndarray, tid: np.ndarray, n: int) -> None:
    """Append the rows of ``n`` sources (entries sorted by source) to compressed rows (array('i'))."""
    counts = np.bincount(src, minlength=n)[:n]
    ends = (np.cumsum(counts) + len(tgt)).astype(np.int32)
    off.frombytes(ends.tobytes())
    idx.frombytes(index.astype(np.int32).tobytes())
    tgt.frombytes(tid.astype(np.int32).tobytes())
