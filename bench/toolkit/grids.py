"""Robot grids for the benchmarks, drawn by the experiments' world generator.

One generator (``antifragile_pddl.experiments.worlds.build``): a seeded ``width`` x
``height`` map, about 15 % of it shelves with the free cells kept connected, a dock and a
goal far apart by path, and oil spills of one to three cells begun on the route between
them; the problem written by ``authoring.robot_grid.problem`` for ``domains/robot``.
"""

from __future__ import annotations

from antifragile_pddl.authoring import robot_grid as rg
from antifragile_pddl.experiments.spec import WorldParams
from antifragile_pddl.experiments.worlds import World, build
from antifragile_pddl.pddl import model as m

Cell = tuple[int, int]
OILY = 0.05  # about this share of the cells oily, in spills of two cells on average


def size(name: str) -> tuple[int, int]:
    """"WxH" -> (W, H)."""
    w, _, h = name.partition("x")
    if not (w.isdigit() and h.isdigit()):
        raise ValueError(f"not a grid size (WxH): {name}")
    return int(w), int(h)


def world(name: str, seed: int, oily: float = OILY) -> World:
    """The grid ``name`` ("WxH") of ``seed``: one mission, dock to goal, oil spills only."""
    w, h = size(name)
    spills = max(1, round(oily * w * h / 2)) if oily else 0
    return build(WorldParams(width=w, height=h, oil=spills, ice=0, sand=0, missions=1), seed)


def oil(w: World) -> frozenset[Cell]:
    return w.grid.surfaces["oil"]


def route(w: World) -> list[Cell]:
    """A shortest 4-neighbour path of free cells from the dock to the goal, both included."""
    import networkx as nx  # here: 14 MiB a process that only analyses a grid would carry in its peak RSS

    free = nx.grid_2d_graph(w.grid.width, w.grid.height)
    free.remove_nodes_from(w.grid.blocked)
    return nx.shortest_path(free, w.dock, w.goals[0])


def heading(a: Cell, b: Cell) -> str:
    """The direction of the step from ``a`` to the neighbouring ``b``."""
    return next(d for d, (dx, dy) in rg.DELTA.items() if (a[0] + dx, a[1] + dy) == b)


def problem(name: str, w: World, known_surfaces: bool = False) -> m.Problem:
    """The robot problem of ``w``: centred at the dock, facing its heading, the goal (at goal)."""
    goal = m.Atom("at", (rg.cell(*w.goals[0]),))
    return rg.problem(name, w.grid, w.dock, w.dock_facing, goal, known_surfaces=known_surfaces)
