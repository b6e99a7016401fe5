"""Scenario files (TOML): the missions, the true world and the hazards of one game.

One schema serves the agent (``afplan run``) and the analyses (``afplan classify``);
README.md, section "Scenario files", documents every key with a complete example
(``_TOP`` below lists the top-level keys).  Errors name the scenario file, line and
column.  A waypoint or mission start naming two values of a single-valued predicate
(``single_valued``: two positions of the robot, say) is an error of the file.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from .policy import Duration, Mode, Recommendation, Strategy, Timing
from .fluents import single_valued
from .toml_text import TomlText, decode
from .declarations import AuthoredDomain, read_authored
from ..errors import InputError, Loc, read_input_bytes
from ..pddl import model as m
from ..pddl.reader import Scope, formula, read_problem
from ..pddl.sexpr import SList, Source, parse


@dataclass(frozen=True)
class Waypoint:
    name: str
    facts: tuple[m.Atom, ...]
    loc: Loc | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Mission:
    name: str
    goal: m.Formula
    start: str | tuple[m.Atom, ...] | None = None  # a waypoint name, facts, or where the last ended
    loc: Loc | None = field(default=None, compare=False)


@dataclass(frozen=True)
class HazardActivation:
    schema: str
    active_from: int = 1
    recommendation: Recommendation | None = None
    loc: Loc | None = field(default=None, compare=False)


@dataclass(frozen=True)
class EnvironmentSettings:
    """How the environment plays: how often hazards strike, what its camera shows."""

    hazard_probability: float = 1.0
    camera: tuple[str, ...] = ()  # predicates the camera recognises (e.g. oil, ice, sand)
    camera_near: str | None = None  # a static relation (?a ?b ...): the camera also sees b near a


@dataclass(frozen=True)
class Scenario:
    path: str
    authored: AuthoredDomain
    problem: m.Problem
    missions: tuple[Mission, ...]
    waypoints: tuple[Waypoint, ...] = ()
    world_facts: tuple[m.Atom, ...] = ()
    hazards: tuple[HazardActivation, ...] = ()
    recommendation: Recommendation = Recommendation()
    strategy: Strategy = Strategy.REJOIN
    seed: int = 0
    reset: str | None = None
    visible: frozenset[str] | None = None  # visibility predicates true at the start ([agent] visible)
    environment: EnvironmentSettings = EnvironmentSettings()
    max_hazards: int = 12  # [agent] max_hazards: hazards per mission attempt before asking for help
    extra: dict[str, Any] = field(default_factory=dict, compare=False)  # tables other parts read
    # [agent] cost_tolerance: a step whose executed cost exceeds the cost the agent expected by
    # more than this share (executed > expected * (1 + tolerance)) is a deviation, a hazard
    cost_tolerance: float = 0.25

    def waypoint(self, name: str) -> Waypoint:
        for w in self.waypoints:
            if w.name == name:
                return w
        raise KeyError(name)

    def known_state(self) -> frozenset[m.Atom]:
        """What the agent knows at the start: the problem's initial state."""
        return frozenset(self.problem.init)

    def true_state(self) -> frozenset[m.Atom]:
        """The true world at the start: the problem's state and the facts the agent does not know."""
        return frozenset(self.problem.init) | frozenset(self.world_facts)

    def start_state(self, mission: Mission, base: frozenset[m.Atom]) -> frozenset[m.Atom]:
        """The state a mission starts in, from ``base`` (the world before it)."""
        if mission.start is None:
            return base
        facts = self.waypoint(mission.start).facts if isinstance(mission.start, str) else mission.start
        return override(base, facts)


def override(state: frozenset[m.Atom], facts: tuple[m.Atom, ...]) -> frozenset[m.Atom]:
    """``state`` with every atom of the predicates in ``facts`` replaced by ``facts``."""
    preds = {f.predicate for f in facts}
    return frozenset(a for a in state if a.predicate not in preds) | frozenset(facts)


def problem_scenario(authored: AuthoredDomain, problem_path: str | Path,
                     allow_domain_mismatch: bool = False) -> Scenario:
    """The one-mission scenario of a problem file: its goal from its initial state, every
    declared hazard active (``afplan run DOMAIN --problem PROBLEM``: any benchmark,
    no scenario file)."""
    problem = read_problem(problem_path, authored.domain, allow_domain_mismatch)
    return Scenario(str(problem_path), authored, problem,
                    (Mission(problem.name, problem.goal, loc=problem.loc),), max_hazards=PROBLEM_MAX_HAZARDS)


# A FOND action's other outcomes strike often (tireworld: one move in two), so a problem's
# mission may meet many hazards before its goal: the agent asks for help only after this many.
PROBLEM_MAX_HAZARDS = 100


# ---------------------------------------------------------------- reading

_TOP = {"domain", "problem", "seed", "strategy", "reset", "recommendation", "waypoint", "mission",
        "world", "hazard", "agent", "environment"}
# Tables a later part of afplan reads (batch options, say) pass through to `extra`.
EXTRA_TABLES = {"figures", "batch"}


def read_scenario(path: str | Path, domain_path: str | Path | None = None,
                  allow_domain_mismatch: bool = False, intended: dict[str, int] | None = None) -> Scenario:
    return _ScenarioReader(Path(path), domain_path, allow_domain_mismatch, intended).read()


class _ScenarioReader:
    def __init__(self, path: Path, domain_path: str | Path | None, allow_domain_mismatch: bool = False,
                 intended: dict[str, int] | None = None):
        self.intended = intended
        self.path, self.domain_path, self.allow_domain_mismatch = path, domain_path, allow_domain_mismatch
        self.text = _decode(read_input_bytes(path, "scenario ", "a scenario file (TOML)"), path)
        self.doc = TomlText(path, self.text)
        self.lines, self.starts = self.doc.lines, self.doc.starts

    # ---- locations

    def loc_of(self, table: str | None, index: int | None, key: str | None, at_key: bool = False) -> Loc:
        """Where the value of ``key`` of the ``index``-th ``[[table]]`` (or ``[table]``, or the
        top) is written; with ``at_key``, where the key itself is."""
        return self.doc.loc_of(table, index, key, at_key)

    def error(self, message: str, table: str | None = None, index: int | None = None,
              key: str | None = None, at_key: bool = False) -> InputError:
        return InputError(message, self.loc_of(table, index, key, at_key))

    # ---- the file

    def read(self) -> Scenario:
        data = self._toml()
        authored, problem, facts = self._world(data)
        recommendation = self.recommendation(data.get("recommendation", {}), Recommendation(),
                                             "recommendation", None)
        waypoints = self._waypoints(data)
        names = [w.name for w in waypoints]
        missions = tuple(self.mission(x, i, set(names)) for i, x in enumerate(self._tables(data, "mission")))
        if not missions:
            raise self.error("the scenario has no [[mission]]")
        hazards = tuple(self.hazard(h, i, recommendation, len(missions))
                        for i, h in enumerate(self._tables(data, "hazard")))
        strategy = self._enum(Strategy, data.get("strategy", "rejoin"), None, None, "strategy")
        seed = data.get("seed", 0)
        if not isinstance(seed, int) or isinstance(seed, bool):
            raise self.error("'seed' must be an integer", key="seed")
        reset = data.get("reset")
        if reset is not None and reset not in names:
            raise self.error(f"'reset' names an unknown waypoint '{reset}'", key="reset")
        agent = data.get("agent", {})
        visible, max_hazards = self.agent(agent), self.max_hazards(agent)
        cost_tolerance = self.cost_tolerance(agent)
        environment = self.environment(data.get("environment", {}))
        extra = {k: data[k] for k in EXTRA_TABLES if k in data}
        return Scenario(str(self.path), authored, problem, missions, waypoints, facts, hazards,
                        recommendation, strategy, seed, reset, visible, environment,
                        max_hazards=max_hazards, extra=extra, cost_tolerance=cost_tolerance)

    def _toml(self) -> dict:
        """The TOML table, with only the known top-level keys."""
        data = self.doc.loads()
        for k in data:
            if k not in _TOP and k not in EXTRA_TABLES:
                raise self.error(f"unknown key '{k}' (known: {', '.join(sorted(_TOP | EXTRA_TABLES))})",
                                 key=k if not isinstance(data[k], (dict, list)) else None,
                                 table=k if isinstance(data[k], (dict, list)) else None, at_key=True)
        return data

    def _world(self, data: dict):
        """The domain, the problem and the true world's facts (and the single-valued predicates)."""
        if "problem" not in data:
            raise self.error("the scenario names no 'problem' file")
        domain_file = self._path(data, "domain") if "domain" in data else self.domain_path
        if domain_file is None:
            raise self.error("the scenario names no 'domain' file and none was given")
        authored = read_authored(domain_file, self.intended)
        problem = read_problem(self._path(data, "problem"), authored.domain, self.allow_domain_mismatch)
        self.authored, self.problem = authored, problem
        self.names = {o.name for o in problem.objects} | {c.name for c in authored.domain.constants}
        world = data.get("world", {})
        if not isinstance(world, dict):
            raise self.error("[world] must be a table", "world")
        self._keys(world, {"facts"}, "world", None)
        facts = tuple(self.facts(world.get("facts", []), "world", None, "facts"))
        self.single = single_valued(authored, (*problem.init, *facts))
        return authored, problem, facts

    def _waypoints(self, data: dict) -> tuple[Waypoint, ...]:
        waypoints = tuple(self.waypoint(w, i) for i, w in enumerate(self._tables(data, "waypoint")))
        names = [w.name for w in waypoints]
        for i, n in enumerate(names):
            if n in names[:i]:
                raise self.error(f"waypoint '{n}' is defined twice", "waypoint", i, "name")
        return waypoints

    def max_hazards(self, table: dict) -> int:
        n = table.get("max_hazards", Scenario.max_hazards)
        if not isinstance(n, int) or isinstance(n, bool) or n < 1:
            raise self.error(f"'max_hazards' must be an integer of at least 1, not {n!r}",
                             "agent", None, "max_hazards")
        return n

    def cost_tolerance(self, table: dict) -> float:
        t = table.get("cost_tolerance", Scenario.cost_tolerance)
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not 0 <= t < float("inf"):
            raise self.error(f"'cost_tolerance' must be a number of at least 0, not {t!r}",
                             "agent", None, "cost_tolerance")
        return float(t)

    def agent(self, table: Any) -> frozenset[str] | None:
        if not isinstance(table, dict):
            raise self.error("[agent] must be a table", "agent")
        self._keys(table, {"visible", "max_hazards", "cost_tolerance"}, "agent", None)
        if "visible" not in table:
            return None
        names = table["visible"]
        roles = {r.action: r for r in self.authored.roles}
        if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
            raise self.error("'visible' must be a list of action names", "agent", None, "visible")
        for n in names:
            if n not in roles:
                raise self.error(f"unknown action '{n}' (the domain has: {', '.join(roles)})",
                                 "agent", None, "visible")
            if roles[n].visibility is None:
                raise self.error(f"'{n}' is an empowering action: it has no visibility",
                                 "agent", None, "visible")
        return frozenset(roles[n].visibility for n in names)

    def environment(self, table: Any) -> EnvironmentSettings:
        if not isinstance(table, dict):
            raise self.error("[environment] must be a table", "environment")
        self._keys(table, {"hazard_probability", "camera", "camera_near"}, "environment", None)
        p = table.get("hazard_probability", 1.0)
        if isinstance(p, bool) or not isinstance(p, (int, float)) or not 0 <= p <= 1:
            raise self.error("'hazard_probability' must be a number from 0 to 1",
                             "environment", None, "hazard_probability")
        preds = {q.name for q in self.authored.domain.predicates}
        camera = table.get("camera", [])
        if not isinstance(camera, list) or not all(isinstance(c, str) for c in camera):
            raise self.error("'camera' must be a list of predicate names", "environment", None, "camera")
        for c in camera:
            if c not in preds:
                raise self.error(f"unknown predicate '{c}' in 'camera'", "environment", None, "camera")
        near = table.get("camera_near")
        if near is not None and near not in preds:
            raise self.error(f"unknown predicate '{near}' in 'camera_near'", "environment", None, "camera_near")
        return EnvironmentSettings(float(p), tuple(camera), near)

    def _path(self, data: dict, key: str) -> str:
        value = data[key]
        if not isinstance(value, str):
            raise self.error(f"'{key}' must be a file name", key=key)
        p = (self.path.parent / value)
        if not p.is_file():
            raise self.error(f"'{key}' file '{value}' does not exist (relative to the scenario)", key=key)
        return str(p)

    def _tables(self, data: dict, name: str) -> list[dict]:
        value = data.get(name, [])
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise self.error(f"'{name}' must be written as [[{name}]] tables", table=name)
        return value

    def _keys(self, table: dict, allowed: set[str], name: str, index: int | None) -> None:
        for k in table:
            if k not in allowed:
                raise self.error(f"unknown key '{k}' in [{name}] (known: {', '.join(sorted(allowed))})",
                                 name, index, k, at_key=True)

    def _enum(self, enum_cls, value, table, index, key, field_name: str | None = None):
        try:
            return enum_cls(value)
        except ValueError:
            known = " | ".join(e.value for e in enum_cls)
            raise self.error(f"'{field_name or key}' must be one of {known}, not {value!r}",
                             table, index, key) from None

    def recommendation(self, value: Any, base: Recommendation, table: str, index: int | None,
                       key: str | None = None) -> Recommendation:
        where = (table, index, key)
        if not isinstance(value, dict):
            raise self.error("a recommendation is a table of when, duration, mode", *where)
        for k in value:
            if k not in ("when", "duration", "mode"):
                raise self.error(f"unknown key '{k}' in a recommendation (known: when, duration, mode)",
                                 *where)
        out = base
        for name, cls in (("when", Timing), ("duration", Duration), ("mode", Mode)):
            if name in value:
                # a [recommendation] table: point at the field; an inline one: at its key
                at = (table, index, key or name)
                out = replace(out, **{name: self._enum(cls, value[name], *at, field_name=name)})
        return out

    def waypoint(self, w: dict, i: int) -> Waypoint:
        self._keys(w, {"name", "state"}, "waypoint", i)
        for k in ("name", "state"):
            if k not in w:
                raise self.error(f"[[waypoint]] number {i + 1} has no '{k}'", "waypoint", i)
        if not isinstance(w["name"], str):
            raise self.error("a waypoint's 'name' must be a string", "waypoint", i, "name")
        what = f"waypoint '{w['name']}'"
        return Waypoint(w["name"], tuple(self.facts(w["state"], "waypoint", i, "state", what)),
                        self.loc_of("waypoint", i, None))

    def mission(self, x: dict, i: int, waypoints: set[str]) -> Mission:
        self._keys(x, {"name", "goal", "start"}, "mission", i)
        if "goal" not in x:
            raise self.error(f"[[mission]] number {i + 1} has no 'goal'", "mission", i)
        goal = self.pddl_formula(x["goal"], "mission", i, "goal")
        start = x.get("start")
        if isinstance(start, str):
            if start not in waypoints:
                raise self.error(f"'start' names an unknown waypoint '{start}'", "mission", i, "start")
        name = x.get("name", f"mission {i + 1}")
        if start is not None and not isinstance(start, str):
            start = tuple(self.facts(start, "mission", i, "start", f"the start of mission '{name}'"))
        return Mission(str(name), goal, start, self.loc_of("mission", i, None))

    def hazard(self, h: dict, i: int, default: Recommendation, n_missions: int) -> HazardActivation:
        self._keys(h, {"schema", "active_from", "recommendation"}, "hazard", i)
        if "schema" not in h:
            raise self.error(f"[[hazard]] number {i + 1} has no 'schema'", "hazard", i)
        known = [s.name for s in self.authored.hazards]
        if h["schema"] not in known:
            raise self.error(f"unknown hazard schema '{h['schema']}' (the domain declares: "
                             f"{', '.join(known) or 'none'})", "hazard", i, "schema")
        start = h.get("active_from", 1)
        if not isinstance(start, int) or isinstance(start, bool) or not 1 <= start <= n_missions:
            raise self.error(f"'active_from' must be a mission number from 1 to {n_missions}",
                             "hazard", i, "active_from")
        rec = None
        if "recommendation" in h:
            rec = self.recommendation(h["recommendation"], default, "hazard", i, "recommendation")
        return HazardActivation(h["schema"], start, rec, self.loc_of("hazard", i, None))

    # ---- PDDL inside strings

    def pddl_source(self, table: str | None, index: int | None, key: str, snippet: str,
                    nth: int = 0) -> tuple[Source, int]:
        """A Source holding ``snippet`` at its place in the file, so errors point into the TOML."""
        loc = self.loc_of(table, index, key)
        line_start = self.starts[loc.line - 1]
        offset = self.text.find(snippet, line_start)
        for _ in range(nth):
            offset = self.text.find(snippet, offset + 1)
        if offset < 0:  # written with escapes: point at the key instead
            offset = line_start + loc.col - 1
            blank = "".join(c if c == "\n" else " " for c in self.text[:offset])
            return Source(str(self.path), blank + snippet), offset
        blank = "".join(c if c == "\n" else " " for c in self.text[:offset])
        return Source(str(self.path), blank + snippet), offset

    def _scope(self, src: Source) -> Scope:
        return Scope.of_problem(src, self.authored.domain, self.names)

    def pddl_formula(self, value: Any, table: str, index: int, key: str) -> m.Formula:
        if not isinstance(value, str):
            raise self.error(f"'{key}' must be a PDDL formula in a string", table, index, key)
        src, offset = self.pddl_source(table, index, key, value)
        nodes = parse(src)
        if len(nodes) != 1 or not isinstance(nodes[0], SList):
            raise src.error(offset, f"'{key}' must be one PDDL formula such as (at c1)")
        return formula(self._scope(src), nodes[0])

    def facts(self, value: Any, table: str, index: int | None, key: str,
              state: str | None = None) -> list[m.Atom]:
        """The ground atoms of a list; with ``state`` (what the list describes), a state:
        no two values of one single-valued predicate (see ``single_valued``)."""
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise self.error(f"'{key}' must be a list of ground atoms such as [\"(at c1)\"]", table, index, key)
        out: list[m.Atom] = []
        seen: dict[str, int] = {}
        first: dict[str, m.Atom] = {}
        for v in value:
            src, offset = self.pddl_source(table, index, key, v, seen.get(v, 0))
            seen[v] = seen.get(v, 0) + 1
            nodes = parse(src)
            if len(nodes) != 1 or not isinstance(nodes[0], SList):
                raise src.error(offset, f"expected one ground atom such as (at c1), found {v!r}")
            atom = m.Atom(*_atom_parts(self._scope(src).atom(nodes[0])))
            p = atom.predicate
            if state is not None and p in self.single and first.setdefault(p, atom) != atom:
                raise src.error(offset, f"{state} names two values of '{p}', {first[p]} and {atom}: "
                                        f"'{p}' holds for one object at a time (the initial state has "
                                        "one, and every action and hazard that adds one deletes one)")
            out.append(atom)
        return out


def _decode(raw: bytes, path: Path) -> str:
    """The text of a scenario file: UTF-8, with or without a byte-order mark."""
    return decode(raw, path, "a scenario")


def _atom_parts(a: m.Atom) -> tuple[str, tuple[str, ...]]:
    return a.predicate, a.args
