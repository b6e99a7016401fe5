"""The hazard sources of the true world, and which of them the agent knew at a point of a trace.

A *site* is one grounding of a declared hazard whose source's static part (its literals
over predicates no action and no hazard changes) holds in the true world: the problem's
initial state and the scenario's [world] facts.  It sits at a place when its source ties
it to one: the places the source's static unary facts name (``(wet ?p)``, ``(crowded ?to)``),
the agent's own place first when it is one of them (the robot's ``(oil ?c)``, not the
``(free ?n)`` it would slide to), else the agent's place when the static part binds it.
A site with no place (a greasy gripper: ``(oily ?i)``) is listed beside the map.

The agent knew a site when all its static facts were in its knowledge by then: the
problem's initial state, and what each hazard event so far says the agent learnt
(``inferred``, ``camera``, ``source``).  What it learnt may make a source the true world
does not have (ice where there is oil: the agent took one hazard for the other); such a
place is drawn as believed, not as a source.  Nothing is re-run: the trace and the input files.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..agent.trace import atom_of
from ..authoring.declarations import AuthoredDomain
from ..authoring.hazards import HazardSchema
from ..pddl import model as m
from ..pddl.semantics import Semantics
from .layout import Grid

Events = list[dict]


@dataclass(frozen=True)
class Site:
    hazard: str
    binding: tuple[tuple[str, str], ...]  # the grounding, (parameter, object) in parameter order
    places: tuple[str, ...]  # () when no place ties it down
    facts: tuple[m.Atom, ...]  # the static facts of its source, ground (the ones to know)


def static_literals(h: HazardSchema, fluents: frozenset[str]) -> list[m.Formula]:
    """The source's top-level literals over static predicates (equalities too)."""
    out = []
    for c in m.conjuncts(h.source):
        atom = c.arg if isinstance(c, m.Not) else c
        if isinstance(atom, m.Atom) and (atom.predicate == "=" or atom.predicate not in fluents):
            out.append(c)
    return out


def place_variables(h: HazardSchema, lits: list[m.Formula], grid: Grid | None) -> tuple[str, ...]:
    """The parameters that say where a site of ``h`` is (see the module's docstring)."""
    params = {p.name for p in h.parameters}
    marked = [a.args[0] for a in lits if isinstance(a, m.Atom) and len(a.args) == 1 and a.args[0] in params]
    own = None
    if grid is not None and grid.position is not None:
        pred, i = grid.position
        own = next((a.args[i] for a in m.conjuncts(h.source)
                    if isinstance(a, m.Atom) and a.predicate == pred and len(a.args) > i), None)
    if own in marked:
        return (own,)
    if marked:
        return tuple(dict.fromkeys(marked))
    bound = {x for lit in lits for a in m.atoms_of(lit) for x in a.args}
    return (own,) if own in bound else ()


def hazard_sites(authored: AuthoredDomain, problem: m.Problem, world: frozenset[m.Atom],
                 grid: Grid | None) -> list[Site]:
    """Every site of every declared hazard in the true world ``world``, in the domain's
    order of hazards, then by grounding."""
    sem = Semantics(authored.domain, problem)
    fluents = authored.fluent_predicates
    out: list[Site] = []
    for h in authored.hazards:
        lits = static_literals(h, fluents)
        named = {x for lit in lits for a in m.atoms_of(lit) for x in a.args}
        params = tuple(p for p in h.parameters if p.name in named)
        where = place_variables(h, lits, grid)
        cells = grid.cells if grid is not None else {}
        positive = [lit for lit in lits if isinstance(lit, m.Atom) and lit.predicate != "="]
        found = []
        for b in sem.satisfying(params, m.conjoin(*lits) if lits else m.And(()), world):
            key = tuple((p.name, b[p.name]) for p in params)
            places = tuple(dict.fromkeys(b[v] for v in where if b.get(v) in cells))
            found.append(Site(h.name, key, places, tuple(sorted({a.ground(b) for a in positive}, key=str))))
        out += sorted(found, key=lambda s: s.binding)
    return out


def known_facts(events: Events, problem: m.Problem, until: int | None = None) -> frozenset[m.Atom]:
    """What the agent knew of the world after the events before index ``until`` (all of
    them when None): the problem's initial state and what the hazard events taught it."""
    known = set(problem.init)
    for e in events[:until]:
        if e.get("type") == "hazard":
            for key in ("inferred", "camera", "source"):
                known |= {atom_of(a) for a in e.get(key) or ()}
    return frozenset(known)


def is_known(site: Site, known: frozenset[m.Atom]) -> bool:
    return all(a in known for a in site.facts)


def place_status(sites: list[Site], known: frozenset[m.Atom]) -> dict[tuple[str, str], bool]:
    """For each (place, hazard) with a site there: did the agent know one of them?"""
    out: dict[tuple[str, str], bool] = {}
    for s in sites:
        for p in s.places:
            out[(p, s.hazard)] = out.get((p, s.hazard), False) or is_known(s, known)
    return out


def mistaken(sites: list[Site], believed: list[Site]) -> set[tuple[str, str]]:
    """(place, hazard) where the agent's knowledge makes a source (``believed``: the sites of
    what it knew) and the true world has none: a hazard it took for another, say."""
    true = {(p, s.hazard) for s in sites for p in s.places}
    return {(p, s.hazard) for s in believed for p in s.places} - true


def unplaced(sites: list[Site], known: frozenset[m.Atom]) -> list[tuple[str, tuple[m.Atom, ...], bool]]:
    """The sites no place ties down, one per hazard and set of facts: (hazard, facts, known)."""
    out: dict[tuple[str, tuple[m.Atom, ...]], bool] = {}
    for s in sites:
        if not s.places:
            out[(s.hazard, s.facts)] = out.get((s.hazard, s.facts), False) or is_known(s, known)
    return [(h, facts, k) for (h, facts), k in out.items()]
