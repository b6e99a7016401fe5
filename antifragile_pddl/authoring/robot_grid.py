"""The robot case study's world: grids of cells with a finer grid of offsets inside.

Writes problems for ``domains/robot/domain.pddl`` from a map drawn in text, and
reads positions back out of states (for the figures).  Cells are named
``c<x>_<y>`` (x to the east, y to the north); offsets are the 3x3 sub-cells of
a cell, ``mid`` and the compass points around it.

Regenerate the shipped problems with ``python -m antifragile_pddl.authoring.robot_grid``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from ..pddl import model as m

DIRS = ("north", "east", "south", "west")
DELTA = {"north": (0, 1), "east": (1, 0), "south": (0, -1), "west": (-1, 0)}
OFFSETS = {"mid": (0, 0), "n": (0, 1), "ne": (1, 1), "e": (1, 0), "se": (1, -1),
           "s": (0, -1), "sw": (-1, -1), "w": (-1, 0), "nw": (-1, 1)}
_BY_COORD = {v: k for k, v in OFFSETS.items()}
_CELL = re.compile(r"^c(\d+)_(\d+)$")
SURFACES = ("oil", "ice", "sand")


def cell(x: int, y: int) -> str:
    return f"c{x}_{y}"


def coords(name: str) -> tuple[int, int]:
    match = _CELL.match(name)
    if not match:
        raise ValueError(f"not a grid cell name: {name}")
    return int(match.group(1)), int(match.group(2))


@dataclass(frozen=True)
class GridMap:
    """A map: ``#`` blocked, ``.`` free; letters o/i/a mark oil/ice/sand (free cells)."""

    width: int
    height: int
    blocked: frozenset[tuple[int, int]]
    surfaces: dict[str, frozenset[tuple[int, int]]]

    @classmethod
    def parse(cls, text: str) -> "GridMap":
        rows = [r.split() for r in text.strip().splitlines()]
        height, width = len(rows), len(rows[0])
        blocked, surf = set(), {s: set() for s in SURFACES}
        for j, row in enumerate(rows):
            y = height - 1 - j  # the first row drawn is the northmost
            for x, ch in enumerate(row):
                if ch == "#":
                    blocked.add((x, y))
                elif ch in "oia":
                    surf[SURFACES["oia".index(ch)]].add((x, y))
        return cls(width, height, frozenset(blocked), {k: frozenset(v) for k, v in surf.items()})

    def cells(self) -> list[tuple[int, int]]:
        return [(x, y) for y in range(self.height) for x in range(self.width)]

    def free(self, c: tuple[int, int]) -> bool:
        return c not in self.blocked and 0 <= c[0] < self.width and 0 <= c[1] < self.height


def static_atoms(grid: GridMap) -> list[m.Atom]:
    """The facts every robot problem on ``grid`` needs: geometry of cells and offsets."""
    out: list[m.Atom] = []
    for d, nd in zip(DIRS, DIRS[1:] + DIRS[:1]):  # right turns, then left turns
        out.append(m.Atom("rotate", (d, nd)))
        out.append(m.Atom("rotate", (nd, d)))
    for d, (dx, dy) in DELTA.items():
        for o, (ox, oy) in OFFSETS.items():
            tx, ty = ox + dx, oy + dy
            if -1 <= tx <= 1 and -1 <= ty <= 1:
                out.append(m.Atom("step", (o, _BY_COORD[(tx, ty)], d)))
            else:  # leaves the cell: enter the neighbour on the opposite edge
                wx, wy = (-ox if dx else ox), (-oy if dy else oy)
                out.append(m.Atom("cross", (o, _BY_COORD[(wx, wy)], d)))
        out.append(m.Atom("landing", (d, _BY_COORD[(-dx, -dy)])))
    for c in grid.cells():
        if grid.free(c):
            out.append(m.Atom("free", (cell(*c),)))
    for (x, y) in grid.cells():
        for d, (dx, dy) in DELTA.items():
            if 0 <= x + dx < grid.width and 0 <= y + dy < grid.height:
                out.append(m.Atom("adj", (cell(x, y), cell(x + dx, y + dy), d)))
    return out


def problem(name: str, grid: GridMap, start: tuple[int, int], heading: str,
            goal: m.Formula, known_surfaces: bool = False) -> m.Problem:
    """A robot problem: the robot centred at ``start``; surfaces only when ``known_surfaces``."""
    objects = tuple(m.Typed(cell(*c), "cell") for c in grid.cells()) + tuple(
        m.Typed(d, "dir") for d in DIRS)
    init = [m.Atom("at", (cell(*start),)), m.Atom("facing", (heading,)), m.Atom("fine-pos", ("mid",))]
    init += static_atoms(grid)
    if known_surfaces:
        init += surface_atoms(grid)
    return m.Problem(name, "robot", (), objects, tuple(init), ((m.FunctionTerm("total-cost"), 0),),
                     goal, m.Metric("minimize", m.FunctionTerm("total-cost")))


def surface_atoms(grid: GridMap) -> list[m.Atom]:
    return [m.Atom(s, (cell(*c),)) for s in SURFACES for c in sorted(grid.surfaces[s])]


def position(state) -> tuple[float, float] | None:
    """The robot's position in cell units (centre of cell (x, y) is (x, y)), from a state."""
    at = next((a.args[0] for a in state if a.predicate == "at"), None)
    if at is None:
        return None
    x, y = coords(at)
    off = next((a.args[0] for a in state if a.predicate == "fine-pos"), "mid")
    ox, oy = OFFSETS.get(off, (0, 0))
    return x + ox / 3, y + oy / 3


# ---------------------------------------------------------------- the shipped problems

# The case study's warehouse: a block of shelves in the middle, a way round it to
# the north (rows 4-5) and the south (rows 0-1), and the two side aisles.
WAREHOUSE = """
. . . . .
. . . . .
. # # # .
. # # # .
. . . . .
. . . . .
"""


def main() -> None:
    from ..pddl.reader import read_domain
    from ..pddl.writer import write_problem

    root = Path(__file__).resolve().parent.parent
    domain = read_domain(root / "domains/robot/domain.pddl")
    out = root / "problems/robot"
    out.mkdir(parents=True, exist_ok=True)
    grid = GridMap.parse(WAREHOUSE)
    at = lambda x, y: m.Atom("at", (cell(x, y),))  # noqa: E731
    files = {
        "warehouse.pddl": problem("warehouse", grid, (0, 1), "east", at(4, 0)),
    }
    for fname, prob in files.items():
        (out / fname).write_text("; Generated by python -m antifragile_pddl.authoring.robot_grid\n"
                                 + write_problem(prob, domain))
        print(f"wrote {out / fname}")


if __name__ == "__main__":
    main()
