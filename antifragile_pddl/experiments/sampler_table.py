"""The ``[scenario.world]`` table of a family that samples worlds of the user's own domain
(``world_sampler.py``), read into a ``SampledWorld`` with every error at ``file:line:col``.

A family with a ``domain``, a ``problem`` and a ``[scenario.world]`` table samples
``count`` worlds of that problem (world seeds ``world_seed``, ``world_seed + 1``, ...)::

    [scenario.world]
    start = ["(at dock)"]          # the first mission's start: facts, or a template drawn
                                   # over objects ({ state = "(at ?p)", over = "place" });
                                   # default: the initial state's facts of the goals' predicates
    missions = [{ goal = "(at ?p)", over = "place", count = 3 },   # goals drawn from a template
                { goal = "(at dock)" }]                              # or written out
    place = [{ predicate = "wet", count = 1, over = "place" }]     # hazard sources placed
    chain = true                   # mission k starts at mission k-1's goal (else at the start)
    active_from = 1                # the first mission (position) the domain's hazards strike in
    hazard_probability = 1.0
    max_hazards = 12
    camera = ["wet"]               # optional, as a scenario's [environment]
    camera_near = "link"

A ``place`` entry: ``predicate`` (one argument), ``count`` (at least 0), ``over`` (a type,
or a list of objects; default the predicate's argument type), ``avoid`` (a list of
``"start"`` and ``"goals"``, default both: the objects they name get none), ``connected_by``
(a relation: the objects of ``over`` left without the fact stay connected along it) and
``on_route`` (a relation: objects strictly between a mission's start and its goal on a
shortest way along it are drawn first, as the robot's spills are: a hazard source nobody
crosses measures nothing) and ``known`` (true: in the problem's initial state, where the
agent sees it; default false: in the true world only).  A ``missions`` entry: a ``goal`` with at most one variable,
``over`` (needed with one, refused without) and ``count`` (with a variable; default 1).

Every world of the family is drawn here once, so that a world the parameters cannot give
(too few objects for the goals, placements that do not fit) is refused before any episode
runs, at the key that asks for it; and the first is written to a temporary directory and
read back as a scenario, so that an error the scenario reader would find is found here.
"""

from __future__ import annotations

import re
import tempfile
from pathlib import Path
from typing import Any

from ..authoring.scenario import read_scenario
from ..authoring.toml_text import TomlText
from ..errors import InputError, Loc
from ..pddl import model as m
from ..pddl.reader import Scope, formula
from ..pddl.sexpr import SList, Source, parse
from .spec import Objects, Placement, SampledWorld, Template
from .world_sampler import VARIABLE, Base, SamplerError, generate, substitute

SAMPLER_KEYS = ("start", "missions", "place", "chain", "active_from", "hazard_probability", "max_hazards",
                "camera", "camera_near")
_PLACE_KEYS = ("predicate", "count", "over", "avoid", "connected_by", "on_route", "known")
_MISSION_KEYS = ("goal", "over", "count")
_AVOID = ("start", "goals")


class SamplerTable:
    """Reads one ``[scenario.world]`` (of the ``index``-th ``[[scenario]]``) against its base."""

    def __init__(self, doc: TomlText, index: int, domain: Path, problem: Path, where_problem: Loc):
        self.doc, self.index, self.domain, self.problem = doc, index, domain, problem
        try:
            self.base = Base(domain, problem)
        except InputError as e:
            raise InputError(f"the sampled worlds' problem is bad: {e}", where_problem) from None

    # ---- places in the file

    def loc(self, key: str | None = None, entry: int | None = None, inner: str | None = None) -> Loc:
        """Where ``key`` of the table is written; with ``entry``, that entry of its array of
        inline tables (with ``inner``, that key inside it)."""
        where = ("scenario.world", self.index)
        if key is None or entry is None:
            return self.doc.loc_of(*where, key, inner=inner) if key else self.doc.loc_of(*where, None)
        line = self.doc.find(*where, key)
        start = self.doc.loc_of(*where, key)
        if line is None:
            return start
        offset = _entry_offset(self.doc.text, self.doc.starts[start.line - 1] + start.col - 1, entry)
        if offset is None:
            return start
        if inner is not None:
            found = re.compile(rf"(?<![\w-]){re.escape(inner)}\s*=\s*").search(
                self.doc.text, offset, _closing(self.doc.text, offset))
            if found is not None:
                return self.doc.loc_at(found.end())
        return self.doc.loc_at(offset)

    def error(self, message: str, key: str | None = None, entry: int | None = None,
              inner: str | None = None) -> InputError:
        return InputError(message, self.loc(key, entry, inner))

    # ---- the table

    def read(self, table: dict, count: int, world_seed: int) -> SampledWorld:
        for k in table:
            if k not in SAMPLER_KEYS:
                raise InputError(f"unknown key '{k}' in [scenario.world] of sampled worlds (known: "
                                 f"{', '.join(SAMPLER_KEYS)}; width, height and the spills are the robot "
                                 "worlds', for a family with no 'problem')",
                                 self.doc.loc_of("scenario.world", self.index, k, at_key=True))
        if "missions" not in table:
            raise self.error("sampled worlds need 'missions' (goal templates such as "
                             "[{ goal = \"(at ?p)\", over = \"place\", count = 3 }])")
        chain = table.get("chain", True)
        if not isinstance(chain, bool):
            raise self.error(f"'chain' must be true or false, not {chain!r}", "chain")
        missions = self.missions(table["missions"], chain)
        params = SampledWorld(self.problem, missions, self.places(table.get("place", [])),
                              self.start(table.get("start")), chain, **self.numbers(table, missions))
        self.draw_every_world(params, count, world_seed)
        return params

    def numbers(self, table: dict, missions: tuple[Template, ...]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        n = sum(t.count for t in missions)
        for key, low, high in (("active_from", 1, n), ("max_hazards", 1, None)):
            if key in table:
                v = table[key]
                if not _int(v) or v < low or (high is not None and v > high):
                    span = f"from {low} to {high}" if high is not None else f"of at least {low}"
                    raise self.error(f"'{key}' must be an integer {span}, not {v!r}", key)
                out[key] = v
        if "hazard_probability" in table:
            v = table["hazard_probability"]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 <= v <= 1:
                raise self.error(f"'hazard_probability' must be a number from 0 to 1, not {v!r}", "hazard_probability")
            out["hazard_probability"] = float(v)
        if "camera" in table:
            v = table["camera"]
            if not isinstance(v, list) or not all(isinstance(c, str) for c in v):
                raise self.error("'camera' must be a list of predicate names", "camera")
            for c in v:
                self.predicate(c, "camera")
            out["camera"] = tuple(v)
        if "camera_near" in table:
            out["camera_near"] = self.predicate(table["camera_near"], "camera_near")
        return out

    def predicate(self, name: Any, key: str, entry: int | None = None, inner: str | None = None) -> str:
        if not isinstance(name, str) or name not in self.base.arity:
            raise self.error(f"unknown predicate {name!r} (the domain has: {', '.join(sorted(self.base.arity))})",
                             key, entry, inner)
        return name

    def over(self, value: Any, key: str, entry: int | None) -> Objects:
        """A type of the domain, or a list of the problem's objects; one object at least."""
        if isinstance(value, str):
            if not self.base.objects(value):
                raise self.error(f"no object of type '{value}' in the problem", key, entry, "over")
            return value
        if not isinstance(value, list) or not value or not all(isinstance(o, str) for o in value):
            raise self.error("'over' must be a type or a non-empty list of objects", key, entry, "over")
        for o in value:
            if o not in self.base.names:
                raise self.error(f"unknown object '{o}' in 'over'", key, entry, "over")
        return tuple(dict.fromkeys(value))

    def entries(self, value: Any, key: str, known: tuple[str, ...]) -> list[dict]:
        if not isinstance(value, list) or not all(isinstance(e, dict) for e in value):
            raise self.error(f"'{key}' must be a list of tables such as [{{ {known[0]} = ... }}]", key)
        for i, e in enumerate(value):
            for k in e:
                if k not in known:
                    raise self.error(f"unknown key '{k}' in a '{key}' entry (known: {', '.join(known)})", key, i)
        return value

    # ---- missions and the start

    def missions(self, value: Any, chain: bool) -> tuple[Template, ...]:
        entries = self.entries(value, "missions", _MISSION_KEYS)
        if not entries:
            raise self.error("'missions' is empty: give at least one goal", "missions")
        out = []
        for i, e in enumerate(entries):
            if "goal" not in e or not isinstance(e["goal"], str):
                raise self.error("a 'missions' entry needs a 'goal' (a PDDL formula in a string)", "missions", i)
            variables = sorted(set(VARIABLE.findall(e["goal"])))
            if len(variables) > 1:
                raise self.error(f"a goal template has one variable, not {len(variables)} ({', '.join(variables)}): "
                                 "write such goals out", "missions", i, "goal")
            count = e.get("count", 1)
            if not _int(count) or count < 1 or (count > 1 and not variables):
                what = "an integer of at least 1" if variables else "1 for a goal without a variable"
                raise self.error(f"'count' must be {what}, not {count!r}", "missions", i, "count")
            if variables and "over" not in e:
                raise self.error(f"the goal template's {variables[0]} needs 'over' (a type, or a list of objects)",
                                 "missions", i, "goal")
            if not variables and "over" in e:
                raise self.error("'over' is for a goal template, and this goal has no variable", "missions", i, "over")
            over = self.over(e["over"], "missions", i) if variables else None
            example = substitute(e["goal"], self.base.objects(over)[0]) if over is not None else e["goal"]
            goal = self.formula(example, "missions", i, "goal")
            if chain and not _facts(goal):
                raise self.error("with chain = true the next mission starts where this goal holds, so it must be "
                                 "facts: an atom or (and ...) of atoms; set chain = false", "missions", i, "goal")
            out.append(Template(e["goal"], over, count))
        return tuple(out)

    def start(self, value: Any) -> tuple[str, ...] | Template | None:
        if value is None:
            return None
        if isinstance(value, dict):
            for k in value:
                if k not in ("state", "over"):
                    raise self.error(f"unknown key '{k}' in 'start' (known: state, over)", "start", inner=k)
            text = value.get("state")
            if not isinstance(text, str) or len(set(VARIABLE.findall(text))) != 1 or "over" not in value:
                raise self.error("a drawn 'start' is { state = \"(at ?p)\", over = ... }: one atom with one "
                                 "variable, and the objects it ranges over", "start")
            over = self.over(value["over"], "start", None)
            self.atom(substitute(text, self.base.objects(over)[0]), "start", inner="state")
            return Template(text, over)
        if not isinstance(value, list) or not value or not all(isinstance(f, str) for f in value):
            raise self.error("'start' must be a list of ground atoms such as [\"(at dock)\"], or "
                             "{ state = \"(at ?p)\", over = ... }", "start")
        for f in value:
            self.atom(f, "start")
        return tuple(value)

    # ---- placements

    def places(self, value: Any) -> tuple[Placement, ...]:
        out = []
        for i, e in enumerate(self.entries(value, "place", _PLACE_KEYS)):
            if "predicate" not in e:
                raise self.error("a 'place' entry needs a 'predicate' (the hazard source to place)", "place", i)
            pred = self.predicate(e["predicate"], "place", i, "predicate")
            decl = next(p for p in self.base.authored.domain.predicates if p.name == pred)
            if decl.arity != 1:
                raise self.error(f"'{pred}' takes {decl.arity} arguments: a placed fact is on one object",
                                 "place", i, "predicate")
            count = e.get("count", 1)
            if not _int(count) or count < 0:
                raise self.error(f"'count' must be an integer of at least 0, not {count!r}", "place", i, "count")
            over = self.over(e.get("over", decl.parameters[0].type), "place", i)
            avoid = e.get("avoid", list(_AVOID))
            if not isinstance(avoid, list) or not all(a in _AVOID for a in avoid):
                raise self.error(f"'avoid' must be a list of {', '.join(_AVOID)}, not {avoid!r}", "place", i, "avoid")
            known = e.get("known", False)
            if not isinstance(known, bool):
                raise self.error(f"'known' must be true or false, not {known!r}", "place", i, "known")
            relation = e.get("connected_by")
            if relation is not None:
                self.connected_to_begin_with(pred, over, self.relation(relation, i, "connected_by"), i)
            route = self.relation(e["on_route"], i, "on_route") if "on_route" in e else None
            out.append(Placement(pred, count, over, tuple(dict.fromkeys(avoid)), relation, known, route))
        return tuple(out)

    def relation(self, name: Any, i: int, key: str) -> str:
        self.predicate(name, "place", i, key)
        if self.base.arity[name] < 2:
            raise self.error(f"'{key}' is a relation (?a ?b ...); '{name}' takes {self.base.arity[name]} "
                             "argument(s)", "place", i, key)
        return name

    def connected_to_begin_with(self, pred: str, over: Objects, relation: str, i: int) -> None:
        from .world_graphs import connected

        having = {a.args[0] for a in self.base.problem.init if a.predicate == pred}
        if not connected(set(self.base.objects(over)) - having, self.base.neighbours(relation)):
            raise self.error(f"the objects of 'over' are not connected along '{relation}' to begin with",
                             "place", i, "connected_by")

    # ---- PDDL in strings, and every world drawn

    def formula(self, text: str, key: str, entry: int | None, inner: str | None) -> m.Formula:
        src, node = self._node(text, key, entry, inner)
        return formula(Scope.of_problem(src, self.base.authored.domain, self.base.names), node)

    def atom(self, text: str, key: str, entry: int | None = None, inner: str | None = None) -> m.Atom:
        src, node = self._node(text, key, entry, inner)
        return Scope.of_problem(src, self.base.authored.domain, self.base.names).atom(node)

    def _node(self, text: str, key: str, entry: int | None, inner: str | None) -> tuple[Source, SList]:
        """``text`` parsed where it is written (its errors point into the experiment file)."""
        loc = self.loc(key, entry, inner)
        offset = self.doc.starts[loc.line - 1] + loc.col - 1
        if self.doc.text[offset:offset + 1] in ("\"", "'") and text.startswith("("):
            offset += 1  # the formula starts after the quote
        blank = "".join(c if c == "\n" else " " for c in self.doc.text[:offset])
        src = Source(str(self.doc.path), blank + text)
        nodes = parse(src)
        if len(nodes) != 1 or not isinstance(nodes[0], SList):
            raise InputError(f"expected one PDDL formula such as (at dock), found {text!r}", loc)
        return src, nodes[0]

    def draw_every_world(self, params: SampledWorld, count: int, world_seed: int) -> None:
        for seed in range(world_seed, world_seed + count):
            try:
                self.base.draw(params, seed)
            except SamplerError as e:
                raise self.error(f"world seed {seed}: {e}", e.key, e.index, e.inner) from None
        with tempfile.TemporaryDirectory(prefix="afplan-sampled-") as d:
            path = generate(params, world_seed, self.domain, Path(d))
            try:
                read_scenario(path, self.domain)
            except InputError as e:
                raise self.error(f"the sampled world of seed {world_seed} is not a scenario afplan runs: {e}") from None


def _facts(f: m.Formula) -> bool:
    return isinstance(f, m.Atom) or (isinstance(f, m.And) and bool(f.parts)
                                     and all(isinstance(p, m.Atom) for p in f.parts))


def _int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _entry_offset(text: str, start: int, entry: int) -> int | None:
    """The offset of the ``entry``-th inline table of the array whose value starts at
    ``start`` (strings skipped), or None."""
    depth, seen, i, quote = 0, -1, start, None
    while i < len(text):
        c = text[i]
        if quote:
            if c == "\\" and quote == '"':
                i += 1
            elif c == quote:
                quote = None
        elif c in "\"'":
            quote = c
        elif c == "#":
            i = text.find("\n", i)
            if i < 0:
                return None
        elif c in "[{":
            depth += 1
            if c == "{" and depth == 2:
                seen += 1
                if seen == entry:
                    return i
        elif c in "]}":
            depth -= 1
            if depth == 0:
                return None
        i += 1
    return None


def _closing(text: str, start: int) -> int:
    """The offset of the ``}`` closing the inline table at ``start`` (strings not counted)."""
    depth, quote = 0, None
    for i in range(start, len(text)):
        c = text[i]
        if quote:
            if c == quote:
                quote = None
        elif c in "\"'":
            quote = c
        elif c == "{":
            depth += 1
        elif c == "}":
            depth -= 1
            if depth == 0:
                return i
    return len(text)

