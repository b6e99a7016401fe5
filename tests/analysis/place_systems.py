"""Random systems on places, written as authored PDDL, read back as the analysis reads them
(the visibility and obtainability oracle tests share this): a mission's goal is a set of
places, its start a place (or none: where the previous mission ended)."""

from __future__ import annotations

from dataclasses import replace

from antifragile_pddl.analysis.system import MissionSpec, System, from_problem
from antifragile_pddl.authoring.declarations import parse_authored
from antifragile_pddl.authoring.scenario import override
from antifragile_pddl.pddl import model as m
from antifragile_pddl.pddl.reader import parse_problem
from antifragile_pddl.pddl.sexpr import Source


def system_of(name: str, domain_text: str, problem_text: str,
              missions: list[tuple[int | None, frozenset[int], int]]) -> System:
    """The system of the PDDL texts, with ``missions`` as (start place or None, goal places, active from)."""
    authored = parse_authored(Source(f"{name}.pddl", domain_text))
    assert not authored.errors(), authored.errors()
    problem = parse_problem(Source(f"{name}-p.pddl", problem_text), authored.domain)
    system = from_problem(authored, problem, f"{name}-p.pddl")
    base = frozenset(problem.init)

    def goal(places: frozenset[int]) -> m.Formula:
        atoms = tuple(m.Atom("at", (f"s{i}",)) for i in sorted(places))
        return atoms[0] if len(atoms) == 1 else m.Or(atoms)

    specs = tuple(MissionSpec(f"m{k}", goal(g), None if start is None else
                              override(base, (m.Atom("at", (f"s{start}",)),)), active)
                  for k, (start, g, active) in enumerate(missions))
    return replace(system, missions=specs)
