"""What a map figure shows (``Sketch``: pure data, what the tests look at) and its drawing
with matplotlib's Agg backend: a grid of cells, or a graph of places as nodes and ways.

Nothing is clipped: the legend sits under the map (long entries wrapped), the title is
wrapped, and the file is saved with the tight bounding box of everything drawn.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass, field
from pathlib import Path

from .layout import Grid

BLOCKED_COLOUR = "#b9a48a"
WAY_STYLES = ("-", "--", ":", "-.")
HAZARD_COLOURS = ("#151515", "#6baed6", "#e0c068", "#9467bd", "#8c564b")
UNKNOWN_EDGE = "#d62728"
NODE = 0.34  # a place's radius on a graph (a grid's cell is 1 wide)
MAX_INCHES = 16.0  # the longer side of a map at most
Point = tuple[float, float]


def pyplot():
    import matplotlib

    matplotlib.use("Agg")  # files only: no display is needed, nor wanted
    import matplotlib.pyplot as plt

    return plt


@dataclass(frozen=True)
class Shade:
    """A hazard source at a place: solid when the agent knew it by then, faint and edged red
    when not; hatched where the agent took the place for a source the true world has not."""
    place: str
    hazard: str
    known: bool
    colour: str
    label: str
    mistaken: bool = False


@dataclass(frozen=True)
class Line:
    points: tuple[Point, ...]
    colour: str
    label: str
    width: float = 2.5
    style: str = "-"
    z: float = 3
    shift: Point = (0.0, 0.0)  # keeps paths that share places apart


@dataclass(frozen=True)
class Mark:
    point: Point
    text: str
    colour: str = "black"
    marker: str = "o"
    size: float = 9


@dataclass(frozen=True)
class Slip:
    """A hazard that moved the agent: an arrow from where it struck to where the agent landed."""
    source: Point
    landed: Point
    label: str


@dataclass
class Sketch:
    title: str
    grid: Grid
    shades: list[Shade] = field(default_factory=list)
    lines: list[Line] = field(default_factory=list)
    marks: list[Mark] = field(default_factory=list)
    slips: list[Slip] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # beside the map: hazard sources no place ties down

    def path(self, pts, colour: str, label: str, **kw) -> None:
        if len(pts) >= 2:
            self.lines.append(Line(tuple(pts), colour, label, **kw))

    def mark(self, p, text: str, **kw) -> None:
        if p is not None:
            self.marks.append(Mark(p, text, **kw))


def _look(sh: Shade) -> dict:
    """A source's fill and edge: strong when known, faint and edged red when not (the edge
    stays strong), hatched in the hazard's colour where the agent believed one wrongly."""
    from matplotlib.colors import to_rgba

    if sh.mistaken:
        return dict(facecolor="none", edgecolor=to_rgba(sh.colour, 0.8), hatch="xx", linestyle=":")
    return dict(facecolor=to_rgba(sh.colour, 0.6 if sh.known else 0.25),
                edgecolor="none" if sh.known else UNKNOWN_EDGE, linestyle="-" if sh.known else "--")


def wrap(text: str, width: int) -> str:
    return "\n".join(textwrap.wrap(text, width)) or text


class Canvas:
    """Draws a Sketch into a PNG."""

    def __init__(self, sketch: Sketch):
        self.plt = pyplot()
        self.sketch, self.grid = sketch, sketch.grid
        self.graph = self.grid.kind == "graph"
        (x0, x1), (y0, y1) = self._extent()
        w, h = 1.3 * (x1 - x0) + 1.0, 1.3 * (y1 - y0) + 1.0
        k = min(1.0, MAX_INCHES / max(w, h))  # a long row of places: smaller, not wider than a page
        self.fig, self.ax = self.plt.subplots(figsize=(max(5.0, k * w), max(3.5, k * h)))
        self.ax.set_xlim(x0, x1)
        self.ax.set_ylim(y0, y1)
        self.ax.set_aspect("equal")
        self.ax.set_xticks([])
        self.ax.set_yticks([])
        self.ax.set_title(wrap(sketch.title, int(11 * self.fig.get_figwidth())), fontsize=10)
        self._labels: set[str] = set()
        self._stacked: dict[tuple[float, float], int] = {}

    def _extent(self) -> tuple[tuple[float, float], tuple[float, float]]:
        xs = [x for x, _ in self.grid.cells.values()]
        ys = [y for _, y in self.grid.cells.values()]
        pad = 0.9 if self.graph else 0.6
        return (min(xs) - pad, max(xs) + pad), (min(ys) - pad, max(ys) + pad)

    def draw(self, out: Path) -> Path:
        s = self.sketch
        for sh in s.shades:  # the legend's entries in the sketch's order (hazards, then known first)
            if self._once(sh.label):
                self.ax.add_patch(self.plt.Rectangle((0, 0), 0, 0, linewidth=1.6, label=sh.label, **_look(sh)))
        if self.graph:
            self._ways()
            self._nodes(s.shades)
        else:
            self._cells()
            self._shade_cells(s.shades)
        for ln in s.lines:
            self._line(ln)
        for sl in s.slips:
            self._slip(sl)
        for mk in s.marks:
            self._mark(mk)
        for note in s.notes:  # an entry with no handle: text in the legend
            self.ax.plot([], [], " ", label=note)
        return self._save(out)

    # ---- the map

    def _cells(self) -> None:
        label = "blocked (the problem says so)"
        for name, (x, y) in sorted(self.grid.cells.items()):
            blocked = name in self.grid.blocked
            self.ax.add_patch(self.plt.Rectangle(
                (x - 0.5, y - 0.5), 1, 1, facecolor=BLOCKED_COLOUR if blocked else "white",
                hatch="//" if blocked else None, edgecolor="#bbbbbb", linewidth=1, zorder=0,
                label=label if blocked else None))
            if blocked:
                label = None
            if self.grid.fine and not blocked:
                self._fine(x, y)
            self.ax.text(x - 0.45, y - 0.45, name, fontsize=6, color="#999999", zorder=1)

    def _fine(self, x: float, y: float) -> None:
        """The sub-cells, faintly: the fine grid the small actions work on."""
        for k in (-1 / 6, 1 / 6):
            self.ax.plot([x + k, x + k], [y - 0.5, y + 0.5], color="#eeeeee", linewidth=0.5, zorder=0.5)
            self.ax.plot([x - 0.5, x + 0.5], [y + k, y + k], color="#eeeeee", linewidth=0.5, zorder=0.5)

    def _shade_cells(self, shades: list[Shade]) -> None:
        """Each hazard at a cell in a strip of its own, so that two hazards at one cell both show."""
        at: dict[str, list[Shade]] = {}
        for sh in shades:
            at.setdefault(sh.place, []).append(sh)
        for place, here in sorted(at.items()):
            x, y = self.grid.cells[place]
            w = 1 / len(here)
            for k, sh in enumerate(here):
                self.ax.add_patch(self.plt.Rectangle(
                    (x - 0.5 + k * w, y - 0.5), w, 1, linewidth=1.6, zorder=1, **_look(sh)))

    def _ways(self) -> None:
        """The ways as straight lines between places, one style per relation; a one-way way an arrow."""
        pairs = {(r, a, b) for r, a, b in self.grid.ways}
        for r, style in zip(sorted({r for r, _, _ in pairs}), WAY_STYLES * 3):
            label = f"({r} a b)"
            for rel, a, b in sorted(pairs):
                if rel != r or ((rel, b, a) in pairs and b < a):
                    continue  # a two-way way is drawn once
                (xa, ya), (xb, yb) = self.grid.cells[a], self.grid.cells[b]
                if (rel, b, a) in pairs:
                    self.ax.plot([xa, xb], [ya, yb], style, color="#aaaaaa", linewidth=1.4, zorder=0.8,
                                 label=self._once(label))
                else:  # from circle to circle: the head must not hide under the place
                    d = max(((xb - xa) ** 2 + (yb - ya) ** 2) ** 0.5, 1e-9)
                    ux, uy = (xb - xa) / d * NODE, (yb - ya) / d * NODE
                    self.ax.annotate("", (xb - ux, yb - uy), xytext=(xa + ux, ya + uy), zorder=2,
                                     arrowprops=dict(arrowstyle="-|>", linestyle=style, color="#aaaaaa",
                                                     linewidth=1.4, shrinkA=0, shrinkB=0))
                    self.ax.plot([], [], style, color="#aaaaaa", label=self._once(f"({r} a b), one way: arrow"))

    def _nodes(self, shades: list[Shade]) -> None:
        """Each place a circle with its name under it; its hazards as rings, one per hazard."""
        at: dict[str, list[Shade]] = {}
        for sh in shades:
            at.setdefault(sh.place, []).append(sh)
        for name, (x, y) in sorted(self.grid.cells.items()):
            here = at.get(name, [])
            for k, sh in reversed(list(enumerate(here))):
                self.ax.add_patch(self.plt.Circle(
                    (x, y), NODE + 0.12 * (k + 1), linewidth=2, zorder=1, **_look(sh)))
            self.ax.add_patch(self.plt.Circle((x, y), NODE, facecolor="white", edgecolor="#777777",
                                              linewidth=1.2, zorder=1.5))
            self.ax.text(x, y - NODE - 0.12 * len(here) - 0.08, name, fontsize=8, color="#333333",
                         ha="center", va="top", zorder=6,
                         bbox=dict(facecolor="white", edgecolor="none", alpha=0.75, pad=0.5))

    # ---- what happened

    def _line(self, ln: Line) -> None:
        self.ax.plot([p[0] + ln.shift[0] for p in ln.points], [p[1] + ln.shift[1] for p in ln.points],
                     ln.style, color=ln.colour, linewidth=ln.width, label=self._once(ln.label), zorder=ln.z,
                     solid_capstyle="round", marker="o", markersize=2.5)

    def _slip(self, sl: Slip) -> None:
        # bent on a graph, so that a throw along a way (or across a place) is not taken for the way
        self.ax.annotate("", sl.landed, xytext=sl.source, zorder=7, arrowprops=dict(
            arrowstyle="-|>", linestyle="--", color="black", linewidth=1.6,
            connectionstyle=f"arc3,rad={0.3 if self.graph else 0.0}"))
        self.ax.plot([], [], "--", color="black", label=self._once(sl.label))

    def _mark(self, mk: Mark) -> None:
        key = (round(mk.point[0], 2), round(mk.point[1], 2))
        n = self._stacked.get(key, 0)  # labels at one point stacked, not printed over each other
        self._stacked[key] = n + 1
        z = 8.5 if mk.marker == "X" else 8  # a hazard's cross over the start or goal it struck at
        self.ax.plot([mk.point[0]], [mk.point[1]], mk.marker, color=mk.colour, markersize=mk.size, zorder=z,
                     markeredgecolor="white" if mk.marker == "X" else mk.colour, markeredgewidth=0.8)
        self.ax.annotate(mk.text, mk.point, xytext=(7, 5 + 11 * n), textcoords="offset points", fontsize=9,
                         weight="bold", color=mk.colour, zorder=9,
                         bbox=dict(facecolor="white", edgecolor="none", alpha=0.7, pad=0.3))

    def _once(self, label: str) -> str | None:
        """A legend entry the first time only."""
        if label in self._labels:
            return None
        self._labels.add(label)
        return label

    def _save(self, path: Path) -> Path:
        handles, labels = self.ax.get_legend_handles_labels()
        width = self.fig.get_figwidth()
        cols = 1 if width < 6.5 else 2
        chars = int(width * 15 / cols) - 8
        self.ax.legend(handles, [wrap(lb, chars) for lb in labels], loc="upper center",
                       bbox_to_anchor=(0.5, -0.01), ncol=cols, fontsize=8, frameon=False)
        self.fig.savefig(path, dpi=130, bbox_inches="tight", pad_inches=0.15)
        self.plt.close(self.fig)
        return path


def render(sketch: Sketch, out: Path) -> Path:
    """Draw ``sketch`` into the PNG file ``out``."""
    return Canvas(sketch).draw(out)
