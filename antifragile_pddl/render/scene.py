"""What a trace says happened, in the terms the figures draw: points, paths, hazard sources, strikes.

Everything comes from the trace's events and the static problem and scenario:
nothing is re-run.  A planned path is the plan's actions applied (by the
domain's own semantics) to the state the agent was in when it planned.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cached_property
from typing import Any

from .layout import Grid, changed_predicates
from .sources import Site, hazard_sites, known_facts, mistaken, place_status, unplaced
from ..authoring.robot_grid import OFFSETS
from ..authoring.declarations import AuthoredDomain
from ..authoring.hazards import Strikes
from ..pddl import model as m
from ..agent.trace import atom_of
from ..pddl.semantics import Semantics

Events = list[dict[str, Any]]
Point = tuple[float, float]
_ATOM = re.compile(r"\(([^()]+)\)")


def formula_atoms(text: str) -> list[m.Atom]:
    """The atoms written in a formula's text (the positive and negative ones alike)."""
    return [atom_of(f"({x})") for x in _ATOM.findall(text) if x.split()[0] not in ("and", "not", "or")]


@dataclass(frozen=True)
class SceneStrike:
    """A hazard event on the map: where it struck and, when it moved the agent, where to."""
    index: int  # the hazard event's index in the trace
    hazard: str | None
    at: Point  # where it struck: the agent's place (a mark), or the place it threw the agent from
    landed: Point | None  # None: it moved the agent nowhere it would not have been (a mark, no arrow)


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
        """The agent's point (a cell's or a place's centre, the robot's sub-cell); None off the map."""
        parsed = [atom_of(a) if isinstance(a, str) else a for a in atoms]
        cell = self.cell_of(parsed)
        if cell is None:
            return None
        x, y = self.grid.cells[cell]
        off = next((a.args[0] for a in parsed if a.predicate == self.grid.fine), None)
        ox, oy = OFFSETS.get(off, (0, 0)) if self.grid.fine else (0, 0)
        return x + ox / 3, y + oy / 3

    def cell_of(self, atoms: list[str] | list[m.Atom]) -> str | None:
        """The place the agent is in, by the grid's position predicate."""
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

    @cached_property
    def sites(self) -> list[Site]:
        """Every hazard source of the true world (``sources.hazard_sites``)."""
        world = frozenset(self.problem.init) | frozenset(self.world_facts)
        return hazard_sites(self.authored, self.problem, world, self.grid)

    def known_places(self, until: int | None) -> dict[tuple[str, str], bool]:
        """(place, hazard) -> did the agent know it after the events before ``until``."""
        return place_status(self.sites, known_facts(self.events, self.problem, until))

    def mistaken_places(self, until: int | None) -> set[tuple[str, str]]:
        """(place, hazard) the agent took for a source after the events before ``until``, wrongly."""
        known = known_facts(self.events, self.problem, until)
        return mistaken(self.sites, hazard_sites(self.authored, self.problem, known, self.grid))

    def unplaced(self, until: int | None):
        """The hazard sources with no place: (hazard, facts, known after the events before ``until``)."""
        return unplaced(self.sites, known_facts(self.events, self.problem, until))

    def hazard_predicates(self, schema: str) -> set[str]:
        """The static unary predicates that mark the places of ``schema``'s sites (wet, oil, crowded)."""
        return {a.predicate for s in self.sites if s.hazard == schema for a in s.facts
                if len(a.args) == 1 and a.args[0] in s.places}

    def strike(self, index: int) -> SceneStrike | None:
        """The hazard event ``index`` on the map (None when the agent's place is not on it).

        A hazard moved the agent when it ended in a place neither where it was nor where
        its step was to take it: an arrow from where it struck (before the step for a
        triggered hazard, after it for an unrestricted one).  Otherwise (a bump that drops a
        cup, grease, a drained battery, a fall where the agent stands) it moved nothing:
        a mark where the agent ended up."""
        hz = self.events[index]
        before, expected = hz.get("source") or [], hz.get("expected") or []
        actual = self.position(hz.get("actual") or [])
        if actual is None:
            return None
        here = self.cell_of(hz["actual"])
        if here in (self.cell_of(before), self.cell_of(expected)):
            return SceneStrike(index, hz.get("hazard"), actual, None)
        after = self._strikes(hz.get("hazard")) is Strikes.AFTER
        origin = self.position(expected if after or not before else before)
        return SceneStrike(index, hz.get("hazard"), origin, actual) if origin else SceneStrike(index, hz.get("hazard"),
                                                                                      actual, None)

    def _strikes(self, name: str | None) -> Strikes | None:
        try:
            return self.authored.hazard(name).strikes if name else None
        except KeyError:
            return None
