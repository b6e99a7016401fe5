"""Injection schedules (TOML): deliberate hazards, chaos-engineering style (docs/training.md).

A schedule says which declared hazard schemas the environment strikes with on purpose
(``[[inject]]``: where -- the blast radius --, how often, in which missions, what it
plants to make the hazard's source hold) and what the game must still achieve
(``[steady_state]``: the hypothesis ``afplan train`` checks before and after).  A
schedule file holds only those two tables; an experiment file may embed them
(``schedule_from``).  Errors name the file, line and column.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

from .declarations import AuthoredDomain
from .hazards import HazardSchema
from .toml_text import TomlText, decode
from ..errors import InputError, Loc, read_input_bytes
from ..pddl import model as m

INJECT_KEYS = {"hazard", "where", "except", "probability", "min_gap", "missions", "plant"}
STEADY_KEYS = {"missions_achieved", "cost_tolerance"}
TABLES = ("inject", "steady_state")


@dataclass(frozen=True)
class Injection:
    """One ``[[inject]]`` entry: a declared hazard struck on purpose."""

    hazard: str
    where: frozenset[str] = frozenset()  # the blast radius; empty: everywhere
    exceptions: frozenset[str] = frozenset()  # objects never struck
    probability: float = 1.0  # per step at which it can strike
    min_gap: int = 0  # steps that pass between two of its strikes, at least
    missions: tuple[int, int] | None = None  # inclusive mission numbers; None: every mission
    plant: tuple[str, ...] = ()  # predicates of the hazard's source planted to make it hold
    loc: Loc | None = field(default=None, compare=False)

    def in_mission(self, number: int) -> bool:
        return self.missions is None or self.missions[0] <= number <= self.missions[1]


@dataclass(frozen=True)
class SteadyState:
    """The hypothesis: at least ``missions_achieved`` of the missions achieved, and an
    executed cost at most (1 + ``cost_tolerance``) times the control game's."""

    missions_achieved: float = 1.0
    cost_tolerance: float = 0.25

    def met(self, achieved: int, missions: int, cost: float, control_cost: float | None = None) -> bool:
        fraction = achieved / missions if missions else 1.0
        if fraction < self.missions_achieved:
            return False
        return control_cost is None or cost <= (1 + self.cost_tolerance) * control_cost + 1e-9


@dataclass(frozen=True)
class Schedule:
    path: str
    injections: tuple[Injection, ...]
    steady_state: SteadyState = SteadyState()


def default_plant(authored: AuthoredDomain, hazard: HazardSchema, init: Iterable[m.Atom]) -> tuple[str, ...]:
    """The predicates of ``hazard``'s source that are static (no action or hazard effect
    changes them) and of which the problem's initial state has no atom: the facts the
    world hides (oil, for oil-slip)."""
    used = {a.predicate for a in init}
    fluent = authored.fluent_predicates | set(authored.visibility_predicates)
    return tuple(dict.fromkeys(a.predicate for a in m.atoms_of(hazard.source)
                               if a.predicate not in fluent and a.predicate not in used
                               and a.predicate != "="))


def read_schedule(path: str | Path, authored: AuthoredDomain, objects: Iterable[str],
                  init: Iterable[m.Atom] = ()) -> Schedule:
    """A schedule file: ``[[inject]]`` tables and a ``[steady_state]`` table, nothing else.

    ``objects``: the names the problem (and the domain's constants) give; ``init``: the
    problem's initial state, for the default ``plant``."""
    p = Path(path)
    text = decode(read_input_bytes(p, "schedule ", "a schedule file (TOML)"), p, "a schedule")
    doc = TomlText(p, text)
    data = doc.loads()
    known = set(TABLES)
    for k in data:
        if k not in known:
            is_table = isinstance(data[k], (dict, list))
            raise doc.error(f"unknown key '{k}' (known: {', '.join(TABLES)})",
                            table=k if is_table else None, key=None if is_table else k, at_key=True)
    return schedule_from(doc, data, authored, objects, str(p), init)


def read_scenario_schedule(path: str | Path, scenario) -> Schedule:
    """``read_schedule`` against a scenario's objects (the problem's and the domain's
    constants) and initial state."""
    objects = {o.name for o in scenario.problem.objects} | {c.name for c in scenario.authored.domain.constants}
    return read_schedule(path, scenario.authored, objects, scenario.problem.init)


def schedule_from(doc: TomlText, data: dict[str, Any], authored: AuthoredDomain, objects: Iterable[str],
                  path: str, init: Iterable[m.Atom] = ()) -> Schedule:
    """The ``[[inject]]`` and ``[steady_state]`` tables of an open TOML file (a schedule
    file, or an experiment file embedding them); other keys are the caller's."""
    return _ScheduleReader(doc, authored, set(objects), tuple(init)).read(data, path)


class _ScheduleReader:
    def __init__(self, doc: TomlText, authored: AuthoredDomain, objects: set[str], init: tuple[m.Atom, ...]):
        self.doc, self.authored, self.objects, self.init = doc, authored, objects, init

    def error(self, message: str, table: str | None, index: int | None = None, key: str | None = None,
              at_key: bool = False, item: Any = None) -> InputError:
        return self.doc.error(message, table, index, key, at_key, item=item)

    def read(self, data: dict, path: str) -> Schedule:
        value = data.get("inject", [])
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise self.error("'inject' must be written as [[inject]] tables", "inject")
        injections = tuple(self.injection(x, i) for i, x in enumerate(value))
        return Schedule(path, injections, self.steady(data.get("steady_state", {})))

    def steady(self, table: Any) -> SteadyState:
        if not isinstance(table, dict):
            raise self.error("[steady_state] must be a table", "steady_state")
        self._keys(table, STEADY_KEYS, "steady_state", None)
        fraction = table.get("missions_achieved", SteadyState.missions_achieved)
        if not _number(fraction) or not 0 <= fraction <= 1:
            raise self.error(f"'missions_achieved' must be a number from 0 to 1, not {fraction!r}",
                             "steady_state", None, "missions_achieved")
        tol = table.get("cost_tolerance", SteadyState.cost_tolerance)
        if not _number(tol) or tol < 0:
            raise self.error(f"'cost_tolerance' must be a number of at least 0, not {tol!r}",
                             "steady_state", None, "cost_tolerance")
        return SteadyState(float(fraction), float(tol))

    def _keys(self, table: dict, allowed: set[str], name: str, index: int | None) -> None:
        for k in table:
            if k not in allowed:
                raise self.error(f"unknown key '{k}' in [{name}] (known: {', '.join(sorted(allowed))})",
                                 name, index, k, at_key=True)

    def injection(self, x: dict, i: int) -> Injection:
        self._keys(x, INJECT_KEYS, "inject", i)
        if "hazard" not in x:
            raise self.error(f"[[inject]] number {i + 1} has no 'hazard'", "inject", i)
        declared = [h.name for h in self.authored.hazards]
        name = x["hazard"]
        if name not in declared:
            raise self.error(f"unknown hazard schema {name!r} (the domain declares: "
                             f"{', '.join(declared) or 'none'})", "inject", i, "hazard")
        hazard = self.authored.hazard(name)
        where = self.names(x, i, "where")
        exceptions = self.names(x, i, "except")
        p = x.get("probability", 1.0)
        if not _number(p) or not 0 <= p <= 1:
            raise self.error(f"'probability' must be a number from 0 to 1, not {p!r}", "inject", i, "probability")
        gap = x.get("min_gap", 0)
        if not isinstance(gap, int) or isinstance(gap, bool) or gap < 0:
            raise self.error(f"'min_gap' must be an integer of at least 0, not {gap!r}", "inject", i, "min_gap")
        return Injection(name, where, exceptions, float(p), gap, self.missions(x, i), self.plant(x, i, hazard),
                         self.doc.loc_of("inject", i, None))

    def names(self, x: dict, i: int, key: str) -> frozenset[str]:
        value = x.get(key, [])
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise self.error(f"'{key}' must be a list of object names", "inject", i, key)
        for v in value:
            if v not in self.objects:
                raise self.error(f"unknown object '{v}' in '{key}'", "inject", i, key, item=v)
        return frozenset(value)

    def missions(self, x: dict, i: int) -> tuple[int, int] | None:
        if "missions" not in x:
            return None
        r = x["missions"]
        ok = (isinstance(r, list) and len(r) == 2 and all(isinstance(n, int) and not isinstance(n, bool) for n in r)
              and 1 <= r[0] <= r[1])
        if not ok:
            raise self.error(f"'missions' must be [from, to], mission numbers with 1 <= from <= to, not {r!r}",
                             "inject", i, "missions")
        return r[0], r[1]

    def plant(self, x: dict, i: int, hazard: HazardSchema) -> tuple[str, ...]:
        if "plant" not in x:
            return default_plant(self.authored, hazard, self.init)
        value = x["plant"]
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise self.error("'plant' must be a list of predicate names", "inject", i, "plant")
        in_source = list(dict.fromkeys(a.predicate for a in m.atoms_of(hazard.source) if a.predicate != "="))
        for v in value:
            if v not in in_source:
                raise self.error(f"'{v}' is not a predicate of {hazard.name}'s source (it has: "
                                 f"{', '.join(in_source)})", "inject", i, "plant", item=v)
        return tuple(dict.fromkeys(value))


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)
