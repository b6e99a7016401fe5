"""Graph drawing for generated worlds, over any nodes and neighbour function: distances,
connectedness, shortest paths, a node far from others, removal that keeps the rest
connected, a patch grown from a node.  The robot's grids (``worlds.py``, nodes ``(x, y)``,
4-neighbours) and the worlds of any domain (``world_sampler.py``, objects along a
relation) are drawn with these; each takes its ``random.Random`` and sorts what it draws
from, so that the same seed draws the same in every process.
"""

from __future__ import annotations

import random
from collections import deque
from typing import Callable, Hashable, Iterable, TypeVar

N = TypeVar("N", bound=Hashable)
Neighbours = Callable[[N], Iterable[N]]



def distances(nodes: set[N], start: N, neighbours: Neighbours) -> dict[N, int]:
    dist = {start: 0}
    todo = deque([start])
    while todo:
        c = todo.popleft()
        for n in neighbours(c):
            if n in nodes and n not in dist:
                dist[n] = dist[c] + 1
                todo.append(n)
    return dist


def connected(nodes: set[N], neighbours: Neighbours) -> bool:
    return not nodes or len(distances(nodes, min(nodes), neighbours)) == len(nodes)


def remove_keeping_connected(order: list[N], nodes: set[N], target: int, keep: int,
                             neighbours: Neighbours) -> set[N]:
    """Up to ``target`` nodes taken out of ``nodes`` (in place), tried in ``order``, each only
    if the rest stays connected, never fewer than ``keep`` left; the nodes taken out."""
    removed: set[N] = set()
    for c in order:
        if len(removed) >= target or len(nodes) <= keep:
            break
        nodes.discard(c)
        if connected(nodes, neighbours):
            removed.add(c)
        else:
            nodes.add(c)
    return removed


def far_node(nodes: set[N], chosen: list[N], rng: random.Random, neighbours: Neighbours) -> N:
    """A node far from every node in ``chosen``: one of the three farthest, by chance."""
    nearest: dict[N, int] = {}
    for c in chosen:
        for x, d in distances(nodes, c, neighbours).items():
            nearest[x] = min(d, nearest.get(x, d))
    candidates = sorted((c for c in nodes if c not in chosen), key=lambda c: (-nearest.get(c, 0), c))
    return rng.choice(candidates[:3]) if candidates else chosen[-1]


def shortest_path(nodes: set[N], a: N, b: N, neighbours: Neighbours) -> list[N]:
    """A shortest path from ``a`` to ``b`` through ``nodes`` (both included)."""
    parent: dict[N, N | None] = {a: None}
    todo = deque([a])
    while todo:
        c = todo.popleft()
        if c == b:
            break
        for n in neighbours(c):
            if n in nodes and n not in parent:
                parent[n] = c
                todo.append(n)
    out, c = [], b
    while c is not None:
        out.append(c)
        c = parent.get(c)
    return out[::-1]


def grow_patch(start: N, nodes: set[N], taken: set[N], size: int, rng: random.Random,
               neighbours: Neighbours) -> tuple[N, ...]:
    """``start`` and up to ``size - 1`` more nodes next to the patch, none in ``taken``
    (which gets them all), drawn one at a time; sorted."""
    patch = [start]
    taken.add(start)
    for _ in range(size - 1):
        grow = sorted({n for c in patch for n in neighbours(c) if n in nodes and n not in taken})
        if not grow:
            break
        nxt = rng.choice(grow)
        patch.append(nxt)
        taken.add(nxt)
    return tuple(sorted(patch))
