"""A matplotlib (Agg) drawing of a grid, with the primitives the grid figures use."""

from __future__ import annotations

from pathlib import Path

from .layout import Grid

BLOCKED_COLOUR = "#b9a48a"
WAY_STYLES = ("-", "--", ":", "-.")
HAZARD_COLOURS = ("#151515", "#6baed6", "#e0c068", "#9467bd", "#8c564b")


def pyplot():
    import matplotlib

    matplotlib.use("Agg")  # files only: no display is needed, nor wanted
    import matplotlib.pyplot as plt

    return plt


class Canvas:
    def __init__(self, grid: Grid, title: str):
        self.plt = pyplot()
        self.grid = grid
        self._labels: set[str] = set()
        w, h = grid.width, grid.height
        self.fig, self.ax = self.plt.subplots(figsize=(max(4.5, 1.3 * w + 1.2), 1.3 * h + 2.0))
        self._cells()
        if grid.kind == "layout":
            self._ways()
        self.ax.set_xlim(-0.6, w - 0.4)
        self.ax.set_ylim(-0.6, h - 0.4)
        self.ax.set_aspect("equal")
        self.ax.set_xticks([])
        self.ax.set_yticks([])
        self.ax.set_title(title, fontsize=10)

    def _cells(self) -> None:
        label = "blocked (the problem says so)"
        layout = self.grid.kind == "layout"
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
            # A laid-out map has names for places, not coordinates: make them readable.
            self.ax.text(x - 0.45, y - 0.45, name, fontsize=8 if layout else 6,
                         color="#555555" if layout else "#999999", zorder=1)

    def _fine(self, x: int, y: int) -> None:
        """The sub-cells, faintly: the fine grid the small actions work on."""
        for k in (-1 / 6, 1 / 6):
            self.ax.plot([x + k, x + k], [y - 0.5, y + 0.5], color="#eeeeee", linewidth=0.5, zorder=0.5)
            self.ax.plot([x - 0.5, x + 0.5], [y + k, y + k], color="#eeeeee", linewidth=0.5, zorder=0.5)

    def _ways(self) -> None:
        relations = sorted({r for r, _, _ in self.grid.ways})
        for r, style in zip(relations, WAY_STYLES * 3):
            first = True
            for rel, a, b in self.grid.ways:
                if rel != r:
                    continue
                (xa, ya), (xb, yb) = self.grid.cells[a], self.grid.cells[b]
                self.ax.plot([xa, xb], [ya, yb], style, color="#aaaaaa", linewidth=1.2, zorder=0.8,
                             label=f"({r} a b)" if first else None)
                first = False

    def cells(self, names: set[str], colour: str, label: str, alpha: float = 0.55,
              edge: str | None = None) -> None:
        for i, c in enumerate(sorted(names)):
            x, y = self.grid.cells[c]
            self.ax.add_patch(self.plt.Rectangle((x - 0.5, y - 0.5), 1, 1, facecolor=colour, alpha=alpha,
                                                 edgecolor=edge or "none", linewidth=2, zorder=1,
                                                 label=label if i == 0 else None))

    def path(self, pts, colour: str, label: str, width: float = 2.5, style: str = "-", z: float = 3,
             shift: tuple[float, float] = (0.0, 0.0)) -> None:
        """A polyline through ``pts``; ``shift`` keeps paths that share cells apart."""
        if len(pts) < 2:
            return
        self.ax.plot([p[0] + shift[0] for p in pts], [p[1] + shift[1] for p in pts], style, color=colour,
                     linewidth=width, label=label, zorder=z, solid_capstyle="round", marker="o",
                     markersize=2.5)

    def slip(self, source, landed, label: str) -> None:
        self.ax.annotate("", landed, xytext=source, zorder=7,
                         arrowprops=dict(arrowstyle="-|>", linestyle="--", color="black", linewidth=1.6))
        if label not in self._labels:  # one legend entry however many slips
            self._labels.add(label)
            self.ax.plot([], [], "--", color="black", label=label)

    def mark(self, p, text: str, colour: str = "black", marker: str = "o", size: float = 9) -> None:
        self.ax.plot([p[0]], [p[1]], marker, color=colour, markersize=size, zorder=5)
        self.ax.annotate(text, p, xytext=(6, 6), textcoords="offset points", fontsize=9, weight="bold",
                         color=colour, zorder=6)

    def save(self, path: Path) -> Path:
        self.ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.01), ncol=2, fontsize=8, frameon=False)
        self.fig.tight_layout()
        self.fig.savefig(path, dpi=130)
        self.plt.close(self.fig)
        return path
