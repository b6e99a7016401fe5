"""Where a problem's places sit on a plane -- a grid of cells or a graph of places.

The figures find the places in the *problem* (and the domain's actions), never in
predicate names, so a domain nobody here wrote is drawn the same way:

1. **A grid: coordinates in names.**  At least four objects of one type are named
   with two integers -- ``c3_4``, ``x3y4``, ``cell-3-4``, ``loc-x0-y1`` -- and cover
   at least half of their bounding box.  Each is a square cell at its coordinates
   (x east, y north).
2. **A graph: a movement relation.**  Otherwise, a static predicate R(?a ?b ...) in
   the precondition of an action that deletes P(?a) and adds P(?b) for a fluent P
   (the agent goes from a to b along R).  The places are the objects of a's type,
   the R facts the ways between them (the warehouse's roads, aisle and door),
   drawn as straight lines; each connected part laid out by networkx's spring
   layout (seeded: the same figure every run), side by side.  A
   relation that only counts (each object one step from the next, never back:
   battery levels ``(next b3 b2)``) is no map and is left out.

Neither: no places, and only the timeline is drawn.

- The agent's position is that fluent P (``at``): the movement actions say so.
- Blocked cells, only on grids, come from a static unary predicate a movement
  action requires of its destination: positive, ``(free ?to)``, blocks the cells
  without it; negative, ``(not (blocked ?to))``, the cells with it.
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
EDGE = 1.8  # a graph's median way, in the units a grid's cell is 1 of
SEED = 1  # the spring layout's: the same graph gives the same picture


@dataclass(frozen=True)
class Grid:
    cells: dict[str, tuple[float, float]]  # place name -> (x, y): a cell's centre, or a graph node
    kind: str  # "coordinates" (a grid of cells) or "graph" (places joined by ways)
    position: tuple[str, int] | None  # the predicate placing the agent, and the argument holding the place
    blocked: frozenset[str] = frozenset()
    ways: tuple[tuple[str, str, str], ...] = ()  # (relation, a, b), drawn on graphs
    fine: str | None = None  # the fine-position predicate, if the domain has one

    @property
    def width(self) -> float:
        return max(x for x, _ in self.cells.values()) + 1

    @property
    def height(self) -> float:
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
    """The problem's grid or graph of places (see the module's docstring), or None."""
    static = {p.name for p in domain.predicates} - changed_predicates(domain)
    cells = coordinate_cells(problem)
    if cells:
        cell_type = next(o.type for o in problem.objects if o.name in cells)
        # Moving along a relation between cells is walking the grid (not swapping keys, say).
        mv = [x for x in moves(domain) if _type_of(x.action, x.src) == cell_type and _relations(x, static)]
        return Grid(cells, "coordinates", _position(mv), blocked_cells(problem, mv, static, set(cells)),
                    fine=fine_predicate(problem, domain))
    found = places_graph(problem, domain, static)
    if found is None:
        return None
    mv, ways, places = found
    return Grid(graph_positions(places, ways), "graph", _position(mv), ways=ways,
                fine=fine_predicate(problem, domain))


def places_graph(problem: m.Problem, domain: m.Domain, static: set[str]):
    """The moves along static relations that make a map, their ways and the places
    (the objects of the moving argument's type, and any the ways name); None without one.
    Moves of one fluent (``at``) go together; of several such fluents, the one with most ways."""
    by_fluent: dict[tuple[str, int], list[Move]] = {}
    for x in moves(domain):
        if _relations(x, static):
            by_fluent.setdefault((x.predicate, x.index), []).append(x)
    best = None
    for key in sorted(by_fluent):
        mv = by_fluent[key]
        ways = movement_ways(problem, mv, static)
        if ways and not counts_only(ways) and (best is None or len(ways) > len(best[1])):
            best = (mv, ways)
    if best is None:
        return None
    mv, ways = best
    types = {_type_of(x.action, x.src) for x in mv} - {None}
    places = {o.name for o in (*domain.constants, *problem.objects) if o.type in types}
    return mv, ways, sorted(places | {p for _, a, b in ways for p in (a, b)})


def counts_only(ways: tuple[tuple[str, str, str], ...]) -> bool:
    """Do the ways only count -- one chain, each object one step from the next, never back?"""
    pairs = {(a, b) for _, a, b in ways}
    out_deg: dict[str, int] = {}
    in_deg: dict[str, int] = {}
    for a, b in pairs:
        if (b, a) in pairs:
            return False
        out_deg[a] = out_deg.get(a, 0) + 1
        in_deg[b] = in_deg.get(b, 0) + 1
    return max(out_deg.values()) <= 1 and max(in_deg.values()) <= 1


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


def graph_positions(places: list[str], ways: tuple[tuple[str, str, str], ...]) -> dict[str, tuple[float, float]]:
    """Each place's point: every connected part of the ways' graph laid out by networkx's
    spring layout (seeded: the same graph gives the same picture), scaled to a median way of
    ``EDGE``, the parts side by side, largest first."""
    import networkx as nx

    g = nx.Graph()
    g.add_nodes_from(sorted(places))
    g.add_edges_from(sorted({tuple(sorted((a, b))) for _, a, b in ways}))
    parts = sorted((sorted(c) for c in nx.connected_components(g)), key=lambda c: (-len(c), c))
    out: dict[str, tuple[float, float]] = {}
    left = 0.0
    for part in parts:
        pos = _part_positions(g.subgraph(part), nx)
        x0 = min(x for x, _ in pos.values())
        y0 = (min(y for _, y in pos.values()) + max(y for _, y in pos.values())) / 2
        for n, (x, y) in pos.items():
            out[n] = (round(left + x - x0, 3), round(y - y0, 3))
        left = max(x for x, _ in out.values()) + EDGE
    return out


def _part_positions(g, nx) -> dict[str, tuple[float, float]]:
    """A connected part's spring layout: of a few seeded starts (the places round a circle in
    depth-first order from the first name, which keeps a ring a ring; the spectral layout;
    networkx's own), the one whose ways cross least, scaled (see ``graph_positions``)."""
    nodes = sorted(g)
    if len(nodes) <= 2:
        return {n: (EDGE * i, 0.0) for i, n in enumerate(nodes)}
    order = list(nx.dfs_preorder_nodes(g, nodes[0], sort_neighbors=sorted))
    starts = [{n: (math.cos(2 * math.pi * i / len(order)), math.sin(2 * math.pi * i / len(order)))
               for i, n in enumerate(order)}]
    if g.number_of_edges() <= 200:  # beyond that, counting crossings costs more than it is worth
        starts += [nx.spectral_layout(g), None]
    best = None
    for start in starts:
        pos = nx.spring_layout(g, pos=start, seed=SEED, iterations=300)
        pos = {n: (float(pos[n][0]), float(pos[n][1])) for n in nodes}
        score = crossings(pos, sorted(g.edges))
        if best is None or score < best[0]:
            best = (score, pos)
    pos = level(best[1])
    lengths = sorted(math.dist(pos[a], pos[b]) for a, b in g.edges)
    scale = EDGE / (lengths[len(lengths) // 2] or 1.0)
    closest = min(math.dist(pos[a], pos[b]) for i, a in enumerate(nodes) for b in nodes[i + 1:]) * scale
    scale *= max(1.0, 1.1 / closest) if closest else 1.0  # no two places on top of each other
    return {n: (x * scale, y * scale) for n, (x, y) in pos.items()}


def level(pos: dict[str, tuple[float, float]]) -> dict[str, tuple[float, float]]:
    """The layout turned so that its long axis lies across the page (a chain of places drawn
    as a row, not a diagonal), the first place by name on the left."""
    n = len(pos)
    cx, cy = sum(x for x, _ in pos.values()) / n, sum(y for _, y in pos.values()) / n
    sxx = sum((x - cx) ** 2 for x, _ in pos.values())
    syy = sum((y - cy) ** 2 for _, y in pos.values())
    sxy = sum((x - cx) * (y - cy) for x, y in pos.values())
    angle = 0.5 * math.atan2(2 * sxy, sxx - syy)  # the principal axis
    c, s = math.cos(-angle), math.sin(-angle)
    out = {k: ((x - cx) * c - (y - cy) * s, (x - cx) * s + (y - cy) * c) for k, (x, y) in pos.items()}
    first = min(out)
    if out[first][0] > 0:
        out = {k: (-x, y) for k, (x, y) in out.items()}
    return out


def crossings(pos: dict[str, tuple[float, float]], edges: list[tuple[str, str]]) -> int:
    """How many pairs of ways (with no place in common) cross on the picture."""
    def turn(a, b, c) -> bool:
        return (c[1] - a[1]) * (b[0] - a[0]) > (b[1] - a[1]) * (c[0] - a[0])

    n = 0
    for i, (a, b) in enumerate(edges):
        for c, d in edges[i + 1:]:
            if len({a, b, c, d}) == 4:
                p, q, r, t = pos[a], pos[b], pos[c], pos[d]
                n += turn(p, r, t) != turn(q, r, t) and turn(p, q, r) != turn(p, q, t)
    return n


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
