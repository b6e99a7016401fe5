"""Where a problem's objects sit on a plane -- when they sit on a grid at all.

The figures find the grid in the *problem* (and the domain's actions), never in
predicate names, so a domain nobody here wrote is drawn the same way:

1. **Coordinates in names.**  At least four objects of one type are named with
   two integers -- ``c3_4``, ``x3y4``, ``cell-3-4``, ``loc-x0-y1`` -- and cover at
   least half of their bounding box.  Each sits at its coordinates (x east, y north).
2. **A movement relation.**  Otherwise, a static predicate R(?a ?b ...) in the
   precondition of an action that deletes P(?a) and adds P(?b) for a fluent P
   (the agent goes from a to b along R).  R's objects are laid out with networkx's
   Kamada-Kawai layout and snapped to distinct cells; the R facts are the ways
   drawn between them (the warehouse's roads, aisle and door).

Neither: no grid, and only the timeline is drawn.

- The agent's position is that fluent P (``at``): the movement actions say so.
- Blocked cells, only on coordinate grids, come from a static unary predicate a
  movement action requires of its destination: positive, ``(free ?to)``, blocks
  the cells without it; negative, ``(not (blocked ?to))``, the cells with it.
- The fine grid (the robot's 3x3 sub-cells) is drawn only when a fluent unary
  predicate ranges over exactly the sub-cell names of ``robot_grid.OFFSETS``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from ..authoring.robot_grid import OFFSETS
from ..pddl import model as m

_COORDS = re.compile(r"^[a-z_-]*?(\d+)[^\d]+(\d+)$", re.IGNORECASE)


@dataclass(frozen=True)
class Grid:
    cells: dict[str, tuple[int, int]]  # object name -> (x, y)
    kind: str  # "coordinates" or "layout"
    position: tuple[str, int] | None  # the predicate placing the agent, and the argument holding the cell
    blocked: frozenset[str] = frozenset()
    ways: tuple[tuple[str, str, str], ...] = ()  # (relation, a, b), drawn on layout grids
    fine: str | None = None  # the fine-position predicate, if the domain has one

    @property
    def width(self) -> int:
        return max(x for x, _ in self.cells.values()) + 1

    @property
    def height(self) -> int:
        return max(y for _, y in self.cells.values()) + 1


def changed_predicates(domain: m.Domain) -> set[str]:
    """Predicates some action adds or deletes (the rest are static)."""
    out: set[str] = set()
    for a in domain.actions:
        out |= {x.atom.predicate for x in m.literals(a.effect)}
    return out


def _pre_literals(f: m.Formula) -> list[tuple[m.Atom, bool]]:
    """The precondition's top-level literals, each with its sign."""
    out = []
    for c in m.conjuncts(f):
        if isinstance(c, m.Atom):
            out.append((c, True))
        elif isinstance(c, m.Not) and isinstance(c.arg, m.Atom):
            out.append((c.arg, False))
    return out


@dataclass(frozen=True)
class Move:
    """An action that moves P's argument ``index`` from ``src`` to ``dst``."""
    action: m.Action
    predicate: str
    index: int
    src: str
    dst: str


def moves(domain: m.Domain) -> list[Move]:
    out = []
    for a in domain.actions:
        lits = list(m.literals(a.effect))
        for d in (x.atom for x in lits if isinstance(x, m.Delete)):
            for ad in (x.atom for x in lits if isinstance(x, m.Add)):
                if ad.predicate != d.predicate or len(ad.args) != len(d.args):
                    continue
                diff = [i for i, (p, q) in enumerate(zip(d.args, ad.args)) if p != q]
                if len(diff) == 1:
                    out.append(Move(a, d.predicate, diff[0], d.args[diff[0]], ad.args[diff[0]]))
    return out


def find_grid(problem: m.Problem, domain: m.Domain) -> Grid | None:
    """The problem's grid (see the module's docstring), or None."""
    static = {p.name for p in domain.predicates} - changed_predicates(domain)
    cells = coordinate_cells(problem)
    if cells:
        cell_type = next(o.type for o in problem.objects if o.name in cells)
        # Moving along a relation between cells is walking the grid (not swapping keys, say).
        mv = [x for x in moves(domain) if _type_of(x.action, x.src) == cell_type and _relations(x, static)]
        return Grid(cells, "coordinates", _position(mv), blocked_cells(problem, mv, static, set(cells)),
                    fine=fine_predicate(problem, domain))
    mv = moves(domain)
    ways = movement_ways(problem, mv, static)
    if not ways:
        return None
    mv = [x for x in mv if any(w[0] in _relations(x, static) for w in ways)]
    return Grid(snap(ways), "layout", _position(mv), ways=ways, fine=fine_predicate(problem, domain))


def _type_of(action: m.Action, var: str) -> str | None:
    return next((p.type for p in action.parameters if p.name == var), None)


def _position(mv: list[Move]) -> tuple[str, int] | None:
    return (mv[0].predicate, mv[0].index) if mv else None


def _relations(move: Move, static: set[str]) -> set[str]:
    """The static relations a move's precondition names between its source and destination."""
    return {a.predicate for a, positive in _pre_literals(move.action.precondition)
            if positive and a.predicate in static and move.src in a.args and move.dst in a.args}


def coordinate_cells(problem: m.Problem) -> dict[str, tuple[int, int]]:
    """Objects named with two coordinates, of the type with most such names ({} if too few)."""
    by_type: dict[str, dict[str, tuple[int, int]]] = {}
    for o in problem.objects:
        hit = _COORDS.match(o.name)
        if hit:
            by_type.setdefault(o.type or "object", {})[o.name] = (int(hit.group(1)), int(hit.group(2)))
    if not by_type:
        return {}
    cells = max(by_type.values(), key=len)
    xs, ys = {x for x, _ in cells.values()}, {y for _, y in cells.values()}
    box = (max(xs) - min(xs) + 1) * (max(ys) - min(ys) + 1)
    # Sparse or one-line coordinate names are labels (p1-2), not a map.
    if len(cells) < 4 or len(xs) < 2 or len(ys) < 2 or 2 * len(cells) < box:
        return {}
    x0, y0 = min(xs), min(ys)
    return {n: (x - x0, y - y0) for n, (x, y) in cells.items()}


def blocked_cells(problem: m.Problem, mv: list[Move], static: set[str], cells: set[str]) -> frozenset[str]:
    blocked: set[str] = set()
    for move in mv:
        for atom, positive in _pre_literals(move.action.precondition):
            if atom.predicate not in static or atom.args != (move.dst,):
                continue
            holds = {a.args[0] for a in problem.init if a.predicate == atom.predicate and a.args}
            blocked |= (cells - holds) if positive else (cells & holds)
    return frozenset(blocked)


def movement_ways(problem: m.Problem, mv: list[Move], static: set[str]) -> tuple[tuple[str, str, str], ...]:
    """The facts of the static relations the movement actions go along."""
    relations: set[tuple[str, int, int]] = set()
    for move in mv:
        for atom, _ in _pre_literals(move.action.precondition):
            if atom.predicate in _relations(move, static):
                relations.add((atom.predicate, atom.args.index(move.src), atom.args.index(move.dst)))
    ways = {(r, a.args[i], a.args[j]) for r, i, j in relations for a in problem.init
            if a.predicate == r and a.args[i] != a.args[j]}
    return tuple(sorted(ways))


def snap(ways: tuple[tuple[str, str, str], ...]) -> dict[str, tuple[int, int]]:
    """A layout of the ways' graph on distinct integer cells (nearest free cell, in name order)."""
    import networkx as nx

    g = nx.Graph()
    g.add_edges_from((a, b) for _, a, b in ways)
    pos = nx.kamada_kawai_layout(g) if len(g) > 2 else {n: (i, 0) for i, n in enumerate(sorted(g))}
    side = max(2, math.ceil(math.sqrt(len(g))) + 1)
    xs, ys = [p[0] for p in pos.values()], [p[1] for p in pos.values()]
    span = lambda v: (max(v) - min(v)) or 1.0  # noqa: E731
    taken: dict[tuple[int, int], str] = {}
    for n in sorted(g):
        fx = (pos[n][0] - min(xs)) / span(xs) * (side - 1)
        fy = (pos[n][1] - min(ys)) / span(ys) * (side - 1)
        free = [(x, y) for x in range(side + 1) for y in range(side + 1) if (x, y) not in taken]
        taken[min(free, key=lambda c: ((c[0] - fx) ** 2 + (c[1] - fy) ** 2, c))] = n
    return {n: c for c, n in taken.items()}


def fine_predicate(problem: m.Problem, domain: m.Domain) -> str | None:
    """A fluent unary predicate over exactly the robot's sub-cell names, if any."""
    typed = {o.name: o.type for o in (*domain.constants, *problem.objects)}
    changed = changed_predicates(domain)
    for p in domain.predicates:
        if p.name in changed and p.arity == 1:
            values = {n for n, t in typed.items() if t == p.parameters[0].type}
            if values and values == set(OFFSETS):
                return p.name
    return None
