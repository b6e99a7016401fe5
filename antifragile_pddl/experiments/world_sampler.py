"""Seeded worlds for any domain: the user's problem, hazard sources placed on drawn objects,
missions drawn from goal templates, each with an explicit start.

``generate(params, seed, domain, out_dir)`` writes ``world-<seed>.pddl`` (the problem) and
``world-<seed>.toml`` (the scenario) and returns the scenario's path, as the robot worlds
(``worlds.py``) do; ``afplan run DOMAIN --scenario world-<seed>.toml`` plays it.  Drawn with
``random.Random(seed)`` alone, objects always taken in sorted order, so that the same
parameters and seed give byte-identical files in any process:

1. the start: the ``start`` facts, or a ``start`` template's atom on a drawn object, or
   (neither given) the initial state's facts of the predicates the goals name;
2. the goals, template by template in the order written: a template's variable takes an
   object of its ``over`` that neither the start nor an earlier goal names (every mission
   ends somewhere new); a goal without a variable is itself;
3. the placements, in the order written: ``count`` facts ``(predicate o)``, each on an
   object of ``over`` that no other placement took (never two on one object), that the
   start and the goals do not name (unless ``avoid`` says otherwise), and, with
   ``connected_by``, whose removal leaves the objects of ``over`` without the fact
   connected along that relation (read both ways); a placement that cannot be made is an
   error (``SamplerError``), never a smaller world.

Mission 1 starts at the start (waypoint ``start``); with ``chain`` (the default) mission k
starts where mission k-1's goal holds (waypoint ``goal k-1``, the goal's facts), else at the
start: every mission names its start, so that any mission order plays the same missions.
Placed facts go into the true world (``[world] facts``, unknown to the agent) or, ``known``,
into the problem's initial state.

The graph drawing is ``world_graphs.py``'s, which ``worlds.build`` draws the robot's grids
with too (shelves taken out keeping the free cells connected, as ``connected_by`` keeps the
objects without a placed fact connected here).
"""

from __future__ import annotations

import random
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Iterable

from ..authoring.declarations import AuthoredDomain, read_authored
from ..pddl import model as m
from ..pddl.reader import Scope, read_problem
from ..pddl.semantics import Semantics
from ..pddl.sexpr import Source, parse
from ..pddl.writer import write_problem
from .results_dir import write_atomically
from .spec import Objects, Placement, SampledWorld, Template
from .world_graphs import Neighbours, connected, shortest_path

VARIABLE = re.compile(r"\?[A-Za-z][\w-]*")


class SamplerError(Exception):
    """A world the parameters cannot give: ``key`` (start, missions, place) and the index of
    its entry say which part (the experiment reader turns it into ``file:line:col``)."""

    def __init__(self, message: str, key: str, index: int | None = None, inner: str | None = None):
        super().__init__(message)
        self.key, self.index, self.inner = key, index, inner


# ---------------------------------------------------------------- a world of the user's problem


@dataclass(frozen=True)
class Drawn:
    """What one seed drew: the start's facts, each mission's goal, the facts placed."""

    start: tuple[str, ...]
    goals: tuple[str, ...]
    placed: tuple[tuple[str, str, bool], ...]  # (predicate, object, known), in the order drawn


class Base:
    """The user's domain and problem, read once, and what drawing on them needs."""

    def __init__(self, domain: str | Path, problem: str | Path):
        self.authored: AuthoredDomain = read_authored(domain)
        self.problem = read_problem(problem, self.authored.domain)
        self.semantics = Semantics(self.authored.domain, self.problem)
        self.names = {o.name for o in (*self.authored.domain.constants, *self.problem.objects)}
        self.arity = {p.name: p.arity for p in self.authored.domain.predicates}

    def objects(self, over: Objects) -> list[str]:
        """The objects of a type (its subtypes' too) or the objects named, sorted."""
        if isinstance(over, str):
            return sorted(set(self.semantics.objects_of.get(over, [])))
        return sorted(set(over))

    def neighbours(self, relation: str) -> Neighbours:
        """Along a static relation's first two arguments, both ways, in sorted order."""
        out: dict[str, set[str]] = {}
        for a in self.problem.init:
            if a.predicate == relation and len(a.args) >= 2:
                out.setdefault(a.args[0], set()).add(a.args[1])
                out.setdefault(a.args[1], set()).add(a.args[0])
        ordered = {k: sorted(v) for k, v in out.items()}
        return lambda n: ordered.get(n, [])

    def atom(self, text: str) -> m.Atom:
        """A ground atom written as text (checked by the experiment reader)."""
        src = Source("<sampler>", text)
        (node,) = parse(src)
        return Scope.of_problem(src, self.authored.domain, self.names).atom(node)

    def named(self, text: str) -> set[str]:
        return {t for t in re.findall(r"[^\s()]+", text) if t in self.names}

    def draw(self, params: SampledWorld, seed: int) -> Drawn:
        rng = random.Random(seed)
        start = self._start(params, rng)
        used = set().union(*(self.named(f) for f in start))
        goals = []
        for i, t in enumerate(params.missions):
            for _ in range(t.count):
                goals.append(self._goal(t, i, used, rng))
        ends = {"start": set().union(*(self.named(f) for f in start)),
                "goals": set().union(*(self.named(g) for g in goals))}
        legs = self._legs(params, start, goals)
        placed: list[tuple[str, str, bool]] = []
        for i, p in enumerate(params.place):
            for k in range(p.count):
                placed.append((p.predicate, self._place(p, i, k, ends, legs, placed, rng), p.known))
        return Drawn(start, tuple(goals), tuple(placed))

    def _start(self, params: SampledWorld, rng: random.Random) -> tuple[str, ...]:
        if isinstance(params.start, Template):
            pool = self.objects(params.start.over)
            if not pool:
                raise SamplerError(f"no object to draw the start over ({_over(params.start.over)})", "start")
            return (substitute(params.start.text, rng.choice(pool)),)
        if params.start is not None:
            return params.start
        preds = goal_predicates(params)
        found = tuple(str(a) for a in self.problem.init if a.predicate in preds)
        if not found:
            raise SamplerError("the initial state holds no fact of the predicates the goals name, to start "
                               "from: give 'start' (facts, or { state = \"(at ?p)\", over = ... })", "start")
        return found

    def _goal(self, t: Template, i: int, used: set[str], rng: random.Random) -> str:
        if t.over is None:
            return t.text
        pool = [o for o in self.objects(t.over) if o not in used]
        if not pool:
            raise SamplerError(f"no object of {_over(t.over)} is left for another goal: the start and the goals "
                               "before it name every one (each mission ends somewhere new)", "missions", i, "count")
        o = rng.choice(pool)
        used.add(o)
        return substitute(t.text, o)

    def _legs(self, params: SampledWorld, start: tuple[str, ...], goals: list[str]) -> list[tuple[set, set]]:
        """Each mission's (objects its start names, objects its goal names)."""
        first = set().union(*(self.named(f) for f in start))
        out, before = [], first
        for g in goals:
            out.append((before, self.named(g)))
            before = self.named(g) if params.chain else first
        return out

    def _route(self, p: Placement, legs: list[tuple[set, set]]) -> list[str]:
        """The objects strictly between each mission's start and goal on a shortest way along
        ``p.on_route``, in the order met, each once."""
        nodes, around = set(self.objects(p.over)), self.neighbours(p.on_route)
        out: list[str] = []
        for a, b in legs:
            for x in sorted(a & nodes):
                for y in sorted(b & nodes):
                    path = shortest_path(nodes, x, y, around)
                    if path and path[0] == x:
                        out += [c for c in path[1:-1] if c not in out]
        return out

    def _place(self, p: Placement, i: int, k: int, ends: dict[str, set[str]], legs: list[tuple[set, set]],
               placed: list[tuple[str, str, bool]], rng: random.Random) -> str:
        """The object of the ``k``-th fact of placement ``i``."""
        avoided = set().union(*(ends[a] for a in p.avoid))
        taken = {o for _, o, _ in placed}
        everything = self.objects(p.over)
        candidates = [o for o in everything if o not in avoided and o not in taken]
        first = [o for o in self._route(p, legs) if o in candidates] if p.on_route else []
        rest = [o for o in candidates if o not in first]
        rng.shuffle(first)
        rng.shuffle(rest)
        candidates = first + rest  # on a mission's way first, when asked
        if p.connected_by is not None:
            around = self.neighbours(p.connected_by)
            having = {a.args[0] for a in self.problem.init if a.predicate == p.predicate}
            having |= {o for q, o, _ in placed if q == p.predicate}
            left = set(everything) - having
            candidates = [o for o in candidates if connected(left - {o}, around)]
        if not candidates:
            why = " whose removal keeps the rest connected" if p.connected_by else ""
            raise SamplerError(f"only {k} of {p.count} '{p.predicate}' fit: no object of {_over(p.over)} is left "
                               f"that the start, the goals and the other placements leave free{why}",
                               "place", i, "count")
        return candidates[0]


def goal_predicates(params: SampledWorld) -> set[str]:
    """The predicates the missions' goals name."""
    return {a for t in params.missions for a in re.findall(r"\(\s*([^\s()?]+)", t.text)} - {"and", "or", "not"}


def substitute(text: str, obj: str) -> str:
    """A template's variable (every writing of it) replaced by ``obj``."""
    return VARIABLE.sub(obj, text)


def _over(over: Objects) -> str:
    return f"type '{over}'" if isinstance(over, str) else "[" + ", ".join(over) + "]"


# ---------------------------------------------------------------- the files


def generate(params: SampledWorld, seed: int, domain: Path, out_dir: Path) -> Path:
    """Write the world of ``params`` and ``seed`` into ``out_dir``; the scenario's path."""
    base = Base(domain, params.problem)
    drawn = base.draw(params, seed)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    name = f"world-{seed}"
    write_if_changed(out_dir / f"{name}.pddl", problem_text(base, drawn, params, seed))
    toml = out_dir / f"{name}.toml"
    write_if_changed(toml, scenario_text(base, drawn, params, seed))
    return toml


def problem_text(base: Base, drawn: Drawn, params: SampledWorld, seed: int) -> str:
    """The user's problem, the start's facts in place of its own (predicate by predicate, as
    a scenario's start), the known placements added."""
    start = [base.atom(f) for f in drawn.start]
    preds = {a.predicate for a in start}
    init = [a for a in base.problem.init if a.predicate not in preds] + start
    init += [m.Atom(q, (o,)) for q, o, known in drawn.placed if known]
    p = replace(base.problem, name=f"{base.problem.name}-world-{seed}", init=tuple(init))
    return (f"; A sampled world (afplan experiments, world_sampler.generate): seed {seed},\n"
            f"; from {Path(params.problem).name}: its objects and facts, the start's facts in place of its own\n"
            + write_problem(p, base.authored.domain))


def scenario_text(base: Base, drawn: Drawn, params: SampledWorld, seed: int) -> str:
    hidden = [f"({q} {o})" for q, o, known in drawn.placed if not known]
    known = [f"({q} {o})" for q, o, k in drawn.placed if k]
    out = [f"# A sampled world (afplan experiments, world_sampler.generate): seed {seed}, from "
           f"{Path(params.problem).name}.",
           f"# Run it with its domain: afplan run DOMAIN --scenario world-{seed}.toml",
           f"#   start: {' '.join(drawn.start)}",
           f"#   placed, unknown to the agent: {' '.join(hidden) or 'nothing'}",
           f"#   placed, known (in the problem): {' '.join(known) or 'nothing'}",
           f'problem = "world-{seed}.pddl"',
           f"seed = {seed}",
           ""]
    out += _waypoint("start", drawn.start)
    if params.chain:
        for k, g in enumerate(drawn.goals[:-1], 1):
            out += _waypoint(f"goal {k}", goal_facts(g))
    for k, g in enumerate(drawn.goals, 1):
        start = f"goal {k - 1}" if params.chain and k > 1 else "start"
        out += ["[[mission]]", f"name = {_quoted(f'mission {k}: {g}')}", f"goal = {_quoted(g)}",
                f'start = "{start}"', ""]
    if params.max_hazards != SampledWorld.max_hazards:
        out += ["[agent]", f"max_hazards = {params.max_hazards}", ""]
    out += ["[world]", "facts = [" + ", ".join(_quoted(f) for f in hidden) + "]", "",
            "[environment]", f"hazard_probability = {float(params.hazard_probability)!r}"]
    if params.camera:
        out.append("camera = [" + ", ".join(_quoted(c) for c in params.camera) + "]")
    if params.camera_near is not None:
        out.append(f"camera_near = {_quoted(params.camera_near)}")
    if params.active_from != 1:  # every hazard the domain declares, from that mission on
        for h in base.authored.hazards:
            out += ["", "[[hazard]]", f"schema = {_quoted(h.name)}", f"active_from = {params.active_from}"]
    return "\n".join(out) + "\n"


def goal_facts(goal: str) -> tuple[str, ...]:
    """The facts of a goal that is one atom or a conjunction of atoms (the next mission's
    start); the experiment reader refuses ``chain`` with any other goal."""
    inner = goal.strip()
    head = re.match(r"\(\s*and\b", inner, re.IGNORECASE)
    if head:
        inner = inner[head.end():].rstrip()[:-1]
    return tuple(re.findall(r"\([^()]*\)", inner))


def _waypoint(name: str, facts: Iterable[str]) -> list[str]:
    return ["[[waypoint]]", f'name = "{name}"', "state = [" + ", ".join(_quoted(f) for f in facts) + "]", ""]


def _quoted(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def write_if_changed(path: Path, text: str) -> None:
    """``text`` into ``path`` unless it holds it already: a temporary file, then os.replace
    (workers writing the same world at once leave one whole copy)."""
    try:
        if path.read_text(encoding="utf-8") == text:
            return
    except (FileNotFoundError, UnicodeDecodeError):
        pass
    write_atomically(path, text)
