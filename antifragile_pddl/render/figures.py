"""The paper's figures for the robot case study, drawn from run traces (PNG).

- Fig. 3a: the originally planned path of the first goal sequence.
- Fig. 3b: hazard mode: the spill, the hazard point (1), and the three ways back
  -- to a known state on the earlier plan (red), out of the spill first (yellow),
  straight to the goal (direct).
- Fig. 4: the second goal sequence: the plan that avoids the known spill, the new
  spill met on the way and handled with the small actions (red curve 4), and the
  path through that spill once it is known, when cheaper (blue line 5).

The paper's image slots are empty; these are drawn from what the agent did.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .robot_grid import OFFSETS, SURFACES, coords
from ..authoring.scenario import Scenario

Events = list[dict[str, Any]]
STRATEGY_COLOURS = {"rejoin": "#d62728", "leave-first": "#e6b800", "direct": "#2ca02c"}
STRATEGY_LABELS = {"rejoin": "back to the earlier plan (red)", "leave-first": "out of the spill first (yellow)",
                   "direct": "straight to the goal"}
SURFACE_COLOURS = {"oil": "#151515", "ice": "#6baed6", "sand": "#e0c068"}
SHELF_COLOUR = "#b9a48a"


def _parse_atom(text: str) -> tuple[str, list[str]]:
    words = text.strip("()").split()
    return words[0], words[1:]


def position(atoms: list[str]) -> tuple[float, float] | None:
    """The robot's position in cell units from a state's atom strings."""
    at = off = None
    for a in atoms:
        pred, args = _parse_atom(a)
        if pred == "at":
            at = args[0]
        elif pred == "fine-pos":
            off = args[0]
    if at is None:
        return None
    x, y = coords(at)
    ox, oy = OFFSETS.get(off or "mid", (0, 0))
    return x + ox / 3, y + oy / 3


def planned_path(start: tuple[float, float], actions: list[str]) -> list[tuple[float, float]]:
    """Where a plan of MOVE / small-move steps would take the robot."""
    pts = [start]
    for act in actions:
        name, args = _parse_atom(act)
        if name == "move":
            pts.append(tuple(float(v) for v in coords(args[1])))
        elif name == "small-move":
            x, y = coords(args[1])
            ox, oy = OFFSETS[args[3]]
            pts.append((x + ox / 3, y + oy / 3))
    return pts


def mission_steps(events: Events, mission: int) -> list[dict[str, Any]]:
    return [e for e in events if e["type"] == "step" and e["mission"] == mission]


def executed_path(events: Events, mission: int, after: int | None = None) -> list[tuple[float, float]]:
    """The robot's true positions during a mission (from the step after event index ``after``)."""
    start = next(e for e in events if e["type"] == "mission" and e["number"] == mission)
    pts = [position(start["start"])] if after is None else []
    for i, e in enumerate(events):
        if e["type"] == "step" and e["mission"] == mission and (after is None or i > after):
            pts.append(position(e["state"]))
    return [p for p in pts if p is not None]


def _first(events: Events, type_: str, **match) -> tuple[int, dict[str, Any]] | None:
    for i, e in enumerate(events):
        if e["type"] == type_ and all(e.get(k) == v for k, v in match.items()):
            return i, e
    return None


class _Axes:
    def __init__(self, scenario: Scenario, title: str):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        self.plt = plt
        cells = [o.name for o in scenario.problem.objects if o.type == "cell"]
        xs = [coords(c)[0] for c in cells]
        ys = [coords(c)[1] for c in cells]
        self.w, self.h = max(xs) + 1, max(ys) + 1
        self.fig, self.ax = plt.subplots(figsize=(1.3 * self.w + 1.2, 1.3 * self.h + 1.6))
        free = {a.args[0] for a in scenario.problem.init if a.predicate == "free"}
        shelf_label = "shelves (blocked)"
        for c in cells:
            x, y = coords(c)
            blocked = c not in free
            self.ax.add_patch(plt.Rectangle((x - 0.5, y - 0.5), 1, 1,
                                            facecolor=SHELF_COLOUR if blocked else "white",
                                            hatch="//" if blocked else None, edgecolor="#bbbbbb",
                                            linewidth=1, zorder=0, label=shelf_label if blocked else None))
            if blocked:
                shelf_label = None
            for k in (-1 / 6, 1 / 6):  # the finer grid, faintly
                self.ax.plot([x + k, x + k], [y - 0.5, y + 0.5], color="#eeeeee", linewidth=0.5, zorder=0.5)
                self.ax.plot([x - 0.5, x + 0.5], [y + k, y + k], color="#eeeeee", linewidth=0.5, zorder=0.5)
            self.ax.text(x - 0.45, y - 0.45, c, fontsize=6, color="#999999", zorder=1)
        self.ax.set_xlim(-0.6, self.w - 0.4)
        self.ax.set_ylim(-0.6, self.h - 0.4)
        self.ax.set_aspect("equal")
        self.ax.set_xticks([])
        self.ax.set_yticks([])
        self.ax.set_title(title, fontsize=10)

    def surface(self, cells: set[str], kind: str, label: str, alpha: float = 0.55, edge: str | None = None):
        for i, c in enumerate(sorted(cells)):
            x, y = coords(c)
            self.ax.add_patch(self.plt.Rectangle((x - 0.5, y - 0.5), 1, 1, facecolor=SURFACE_COLOURS[kind],
                                                 alpha=alpha, edgecolor=edge or "none", linewidth=2,
                                                 zorder=1, label=label if i == 0 else None))

    def path(self, pts, colour: str, label: str, width: float = 2.5, style: str = "-", z: float = 3,
             shift: tuple[float, float] = (0.0, 0.0)):
        """A polyline through ``pts``; ``shift`` keeps paths that share cells apart."""
        if len(pts) < 2:
            return
        self.ax.plot([p[0] + shift[0] for p in pts], [p[1] + shift[1] for p in pts], style, color=colour,
                     linewidth=width, label=label, zorder=z, solid_capstyle="round")

    def slip(self, source, landed, label: str):
        self.ax.annotate("", landed, xytext=source, zorder=7,
                         arrowprops=dict(arrowstyle="-|>", linestyle="--", color="black", linewidth=1.6))
        self.ax.plot([], [], "--", color="black", label=label)

    def mark(self, p, text: str, colour: str = "black", marker: str = "o", size: float = 9):
        self.ax.plot([p[0]], [p[1]], marker, color=colour, markersize=size, zorder=5)
        self.ax.annotate(text, p, xytext=(6, 6), textcoords="offset points", fontsize=9, weight="bold",
                         color=colour, zorder=6)

    def save(self, path: Path) -> Path:
        self.ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.01), ncol=2, fontsize=8, frameon=False)
        self.fig.tight_layout()
        self.fig.savefig(path, dpi=130)
        self.plt.close(self.fig)
        return path


def _surfaces(scenario: Scenario) -> dict[str, set[str]]:
    out: dict[str, set[str]] = {s: set() for s in SURFACES}
    for a in scenario.world_facts:
        if a.predicate in out:
            out[a.predicate].add(a.args[0])
    return out


def _spill_at(cells: set[str], start: str) -> set[str]:
    """The connected patch of ``cells`` containing ``start``."""
    patch, todo = set(), [start]
    while todo:
        c = todo.pop()
        if c in patch or c not in cells:
            continue
        patch.add(c)
        x, y = coords(c)
        todo += [f"c{x + dx}_{y + dy}" for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))]
    return patch


def fig3a(scenario: Scenario, events: Events, out: Path) -> Path:
    ax = _Axes(scenario, "Fig. 3a  Originally planned path (first goal sequence)")
    mission = next(e for e in events if e["type"] == "mission" and e["number"] == 1)
    plan = next(e for e in events if e["type"] == "plan" and e["mission"] == 1 and e["purpose"] == "mission")
    start = position(mission["start"])
    pts = planned_path(start, plan["actions"])
    ax.path(pts, "#1f77b4", "planned path (MOVE, TURN)")
    ax.mark(start, "S")
    ax.mark(pts[-1], "G1", marker="*", size=14)
    return ax.save(out)


def fig3b(scenario: Scenario, runs: dict[str, Events], out: Path) -> Path:
    ax = _Axes(scenario, "Fig. 3b  Hazard mode triggered by the oil spill")
    events = next(iter(runs.values()))
    found = _first(events, "hazard", mission=1)
    surfaces = _surfaces(scenario)
    if found is None:
        return ax.save(out)
    h_index, hazard = found
    source = position(hazard["source"])
    src_cell = next(_parse_atom(a)[1][0] for a in hazard["source"] if a.startswith("(at "))
    ax.surface(_spill_at(surfaces["oil"], src_cell), "oil", "oil spill (unknown when planned)")
    before = executed_path(events, 1)[: hazard["step"] + 2]
    ax.path(before, "#555555", "followed plan", width=2)
    landed = position(hazard["actual"])
    ax.slip(source, landed, "thrown off the path by the slip")
    ax.mark(source, "(1)", colour="black", marker="X", size=11)
    for strategy, ev in runs.items():
        hz = _first(ev, "hazard", mission=1)
        if hz is None:
            continue
        ax.path([landed] + executed_path(ev, 1, after=hz[0]), STRATEGY_COLOURS[strategy],
                STRATEGY_LABELS[strategy], width=2.2, z=4 if strategy == "rejoin" else 3)
    goal = executed_path(events, 1)[-1]
    ax.mark(goal, "G1", marker="*", size=14)
    return ax.save(out)


def fig4(scenario: Scenario, events: Events, out: Path) -> Path:
    ax = _Axes(scenario, "Fig. 4  Second goal sequence")
    surfaces = _surfaces(scenario)
    known_before = set()
    first = _first(events, "hazard", mission=1)
    if first is not None:
        src = next(_parse_atom(a)[1][0] for a in first[1]["source"] if a.startswith("(at "))
        known_before = _spill_at(surfaces["oil"], src)
        ax.surface(known_before, "oil", "known oil spill (from the first sequence)")
    second = _first(events, "hazard", mission=2)
    if second is not None:
        src = next(_parse_atom(a)[1][0] for a in second[1]["source"] if a.startswith("(at "))
        new = _spill_at(surfaces["oil"], src) - known_before
        ax.surface(new, "oil", "new oil spill, unknown at plan time", alpha=0.35, edge="#d62728")
    m2 = next(e for e in events if e["type"] == "mission" and e["number"] == 2)
    plan2 = next(e for e in events if e["type"] == "plan" and e["mission"] == 2 and e["purpose"] == "mission")
    start2 = position(m2["start"])
    up = (0.0, 0.07)  # the second sequence's first run, drawn a little above the repeat
    ax.path(planned_path(start2, plan2["actions"]), "#555555", "plan avoiding the known spill",
            width=1.6, style=":", shift=up)
    if second is not None:
        h_index, hz = second
        path2 = executed_path(events, 2)
        ax.path(path2[: hz["step"] + 2], "#555555", "followed plan", width=2, shift=up)
        source, landed = position(hz["source"]), position(hz["actual"])
        ax.slip(source, landed, "thrown off by the new spill")
        ax.path([landed] + executed_path(events, 2, after=h_index), "#d62728",
                "(4) handled at once with the small actions", width=2.4, z=4, shift=up)
        ax.mark(source, "(4)", colour="#d62728", marker="X", size=10)
    m3 = _first(events, "mission", number=3)
    if m3 is not None and second is not None:
        path3 = executed_path(events, 3)
        down = (0.0, -0.07)
        ax.path(path3, "#1f77b4", "(5) next time: through the known spill, cheaper", width=2.4, z=5,
                shift=down)
        inside = [p for p in path3 if f"c{round(p[0])}_{round(p[1])}" in new]
        if inside:
            p = inside[len(inside) // 2]
            ax.mark((p[0], p[1] - 0.07), "(5)", colour="#1f77b4", marker="o", size=6)
    ax.mark(start2, "G1")
    ax.mark(executed_path(events, 2)[-1], "G2", marker="*", size=14)
    return ax.save(out)


def draw_figures(scenario: Scenario, events: Events, outdir: str | Path,
                 strategy_runs: dict[str, Events] | None = None) -> list[Path]:
    """Draw the three figures into ``outdir``; return the files written."""
    d = Path(outdir)
    d.mkdir(parents=True, exist_ok=True)
    runs = strategy_runs or {"rejoin": events}
    return [fig3a(scenario, events, d / "fig3a-planned-path.png"),
            fig3b(scenario, runs, d / "fig3b-hazard-mode.png"),
            fig4(scenario, events, d / "fig4-second-sequence.png")]
