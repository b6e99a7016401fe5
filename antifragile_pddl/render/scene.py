"""What a trace says happened, in the terms the figures draw: points, paths, hazard cells.

Everything comes from the trace's events and the static problem and scenario:
nothing is re-run.  A planned path is the plan's actions applied (by the
domain's own semantics) to the state the agent was in when it planned.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from .layout import Grid, changed_predicates
from ..authoring.robot_grid import OFFSETS
from ..authoring.declarations import AuthoredDomain
from ..pddl import model as m
from ..agent.trace import atom_of
from ..pddl.semantics import Semantics

Events = list[dict[str, Any]]
Point = tuple[float, float]
_ATOM = re.compile(r"\(([^()]+)\)")


def formula_atoms(text: str) -> list[m.Atom]:
    """The atoms written in a formula's text (the positive and negative ones alike)."""
    return [atom_of(f"({x})") for x in _ATOM.findall(text) if x.split()[0] not in ("and", "not", "or")]


@dataclass
class Scene:
    events: Events
    authored: AuthoredDomain
    problem: m.Problem
    world_facts: tuple[m.Atom, ...]
    grid: Grid

    def __post_init__(self):
        self.semantics = Semantics(self.authored.domain, self.problem)
        # The trace's states hold the fluents only; the static facts come from the problem.
        fluents = changed_predicates(self.authored.domain) | {
            x.predicate for h in self.authored.hazards for x in m.atoms_of(h.effect)}
        self.static = frozenset(a for a in self.problem.init if a.predicate not in fluents)

    # ---- points

    def position(self, atoms: list[str] | list[m.Atom]) -> Point | None:
        """The agent's point in cell units (a cell's centre is its (x, y)); None off the grid."""
        parsed = [atom_of(a) if isinstance(a, str) else a for a in atoms]
        cell = self.cell_of(parsed)
        if cell is None:
            return None
        x, y = self.grid.cells[cell]
        off = next((a.args[0] for a in parsed if a.predicate == self.grid.fine), None)
        ox, oy = OFFSETS.get(off, (0, 0)) if self.grid.fine else (0, 0)
        return x + ox / 3, y + oy / 3

    def cell_of(self, atoms: list[str] | list[m.Atom]) -> str | None:
        """The grid cell the agent is in, by the grid's position predicate."""
        if self.grid.position is None:
            return None
        pred, i = self.grid.position
        parsed = (atom_of(a) if isinstance(a, str) else a for a in atoms)
        return next((a.args[i] for a in parsed if a.predicate == pred and len(a.args) > i
                     and a.args[i] in self.grid.cells), None)

    def goal_point(self, mission: int) -> Point | None:
        """Where the mission's goal puts the agent -- wherever the agent ended up."""
        start = self.mission_event(mission)
        return self.position(formula_atoms(start["goal"])) if start else None

    # ---- events

    def mission_event(self, number: int) -> dict[str, Any] | None:
        return next((e for e in self.events if e["type"] == "mission" and e["number"] == number), None)

    def first(self, type_: str, **match) -> tuple[int, dict[str, Any]] | None:
        for i, e in enumerate(self.events):
            if e["type"] == type_ and all(e.get(k) == v for k, v in match.items()):
                return i, e
        return None

    def state_before(self, index: int) -> list[str]:
        """The fluents just before event ``index``: the last step's (or mission's start) state."""
        for e in reversed(self.events[:index]):
            if e["type"] == "step":
                return e["state"]
            if e["type"] in ("mission", "reset"):
                return e.get("start", e.get("state", []))
        return []

    # ---- paths

    def executed(self, mission: int, after: int | None = None, until: int | None = None) -> list[Point]:
        """The agent's true points in a mission (only those after event ``after``, up to ``until``)."""
        pts: list[Point | None] = []
        for i, e in enumerate(self.events):
            if until is not None and i > until:
                break
            if e["type"] == "mission" and e["number"] == mission and after is None:
                pts.append(self.position(e["start"]))
            elif e["type"] == "step" and e["mission"] == mission and (after is None or i > after):
                pts.append(self.position(e["state"]))
        return [p for p in pts if p is not None]

    def planned(self, plan_index: int) -> list[Point]:
        """Where the plan of event ``plan_index`` would take the agent from where it planned."""
        state = self.static | frozenset(atom_of(a) for a in self.state_before(plan_index))
        pts = [self.position(list(state))]
        for text in self.events[plan_index]["actions"]:
            a = atom_of(text)
            if not self.semantics.applicable(a.predicate, a.args, state):
                break  # the plan relied on what the agent believed; stop where that parted
            state = self.semantics.apply(a.predicate, a.args, state).state
            pts.append(self.position(list(state)))
        return [p for p in pts if p is not None]

    # ---- hazards

    def hazard_cells(self, schema: str) -> tuple[set[str], set[str]]:
        """The cells that make ``schema``'s source: (known in the problem, true but unknown)."""
        preds = self.hazard_predicates(schema)
        cells = self.grid.cells
        known = {a.args[0] for a in self.problem.init if a.predicate in preds and a.args[0] in cells}
        true = {a.args[0] for a in self.world_facts if a.predicate in preds and a.args[0] in cells}
        return known, true - known

    def hazard_predicates(self, schema: str) -> set[str]:
        """Unary predicates the hazard's source asks of the agent's own cell (oil, wet, windy)."""
        if self.grid.position is None:
            return set()
        try:
            h = self.authored.hazard(schema)
        except KeyError:
            return set()
        pred, i = self.grid.position
        source = [a for a in m.atoms_of(h.source)]
        here = {a.args[i] for a in source if a.predicate == pred and len(a.args) > i}
        return {a.predicate for a in source if len(a.args) == 1 and a.args[0] in here and a.predicate != pred}
