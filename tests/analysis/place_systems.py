"""Random systems on places, written as authored PDDL, read back as the analysis reads them
(the visibility and obtainability oracle tests share this): a mission's goal is a set of
places, its start a place (or none: where the previous mission ended)."""

from __future__ import annotations

from dataclasses import dataclass, replace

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


GAIN, LOSS, KEEP = "gain", "loss", "keep"  # what a hazard does to visible-act-b


@dataclass(frozen=True)
class Schema:
    name: str
    triggers: frozenset[str] | None
    visibility: str  # GAIN, LOSS or KEEP
    pairs: tuple[tuple[int, int], ...]  # (source place, consequence place)


@dataclass(frozen=True)
class Case:
    places: int
    edges: tuple[tuple[int, str, int], ...]  # (place, action letter, place)
    schemas: tuple[Schema, ...]
    missions: tuple[tuple[int | None, frozenset[int], frozenset[str]], ...]  # start place, goal places, active


def state(p: int, visible: int) -> int:
    """The explicit state of place ``p`` with visible-act-b holding (1) or not (0)."""
    return 2 * p + visible


def to_pddl(c: Case, name: str, actions: dict[str, str], declarations: list[str]) -> tuple[str, str]:
    """The domain and problem texts of ``c``: each action letter's ``(e-<letter> ?x ?y)`` edges
    moving the robot, each schema a hazard moving it along its pairs, after ``declarations``."""
    decl = list(declarations)
    for h in c.schemas:
        trig = f" :triggers ({' '.join(sorted(h.triggers))})" if h.triggers else ""
        vis = {GAIN: " (visible-act-b)", LOSS: " (not (visible-act-b))", KEEP: ""}[h.visibility]
        decl.append(f";@ (:hazard {h.name} :parameters (?x ?y - st){trig}\n"
                    f";@   :source (and (at ?x) (h-{h.name} ?x ?y)) :effect (and (not (at ?x)) (at ?y){vis}))")
    preds = " ".join([f"(e-{a} ?x ?y - st)" for a in actions] + [f"(h-{h.name} ?x ?y - st)" for h in c.schemas])
    acts = "".join(f"""
  (:action {op} :parameters (?x ?y - st)
    :precondition (and (at ?x) (e-{a} ?x ?y)) :effect (and (not (at ?x)) (at ?y)))""" for a, op in actions.items())
    domain = "\n".join(decl) + f"""
(define (domain {name})
  (:requirements :strips :typing)
  (:types st)
  (:predicates (at ?s - st) {preds}){acts})
"""
    facts = [f"(e-{a} s{s} s{t})" for s, a, t in c.edges]
    facts += [f"(h-{h.name} s{s} s{t})" for h in c.schemas for s, t in h.pairs]
    objects = " ".join(f"s{i}" for i in range(c.places))
    problem = f"""(define (problem p) (:domain {name}) (:objects {objects} - st)
  (:init (at s{c.missions[0][0]}) {' '.join(facts)}) (:goal (at s0)))"""
    return domain, problem


def explicit_system(c: Case, edges: list):
    """The oracle's explicit system of ``c``: ``edges`` (the actions, at both visibilities of
    act-b as the test wants them) and every hazard pair at both visibilities, what the hazard
    does to visible-act-b applied."""
    import oracle

    hazards = [oracle.Hazard(h.name, state(s, v), state(t, {GAIN: 1, LOSS: 0, KEEP: v}[h.visibility]), h.triggers)
               for h in c.schemas for s, t in h.pairs for v in (0, 1)]
    return oracle.ExplicitSystem(2 * c.places, tuple(dict.fromkeys(edges)), tuple(hazards))
