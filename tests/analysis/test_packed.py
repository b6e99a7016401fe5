"""Successors and state graphs by blocks (analysis/packed.py) against the state-by-state reference.

``PackedSuccessors`` must give, for every state of a block, ``successors.SuccessorGenerator``'s
answers in its order; ``explore`` by blocks must give the graph ``explore`` one state at a
time gives: the same states with the same ids, the same rows of edges and hazards, the same
stop at the state limit and the same progress calls.  On shared benchmarks (one-word and
several-word states, packed fields and single bits, FOND outcomes as hazards bound to their
action's arguments), the robot case study's slips, and a small domain made to need what
the tables cannot say (a disjunction, a negated packed atom, conditional effects).
"""

from __future__ import annotations

import numpy as np
import pytest

from antifragile_pddl.analysis.graph import explore
from antifragile_pddl.analysis.packed import PackedSuccessors, StateIndex, Words
from antifragile_pddl.analysis.successor_index import IndexedSuccessors
from antifragile_pddl.analysis.successors import SuccessorGenerator
from antifragile_pddl.analysis.system import HazardKnowledge, System, from_problem, from_scenario
from antifragile_pddl.authoring.declarations import parse_authored, read_authored
from antifragile_pddl.authoring.scenario import read_scenario
from antifragile_pddl.pddl.reader import parse_problem, read_problem
from antifragile_pddl.pddl.sexpr import Source
from conftest import ROOT, require_benchmarks

ODD = """;@ (:visible move fetch toggle drop)
;@ (:hazard bump
;@   :parameters (?a ?b - cell)
;@   :triggers ((move ?a ?b))
;@   :source (and (at ?a) (link ?a ?b) (or (lit ?a) (holding)))
;@   :effect (and (when (holding) (and (not (holding)) (loose))) (scratched)))
;@ (:hazard flicker
;@   :parameters (?c - cell)
;@   :source (and (lit ?c) (not (at ?c)))
;@   :effect (not (lit ?c)))
;@ (:hazard slip
;@   :parameters (?a - cell)
;@   :triggers (toggle fetch)
;@   :source (and (at ?a) (not (lit ?a)))
;@   :effect (and (not (at ?a)) (at c0)))
(define (domain odd)
  (:requirements :strips :typing :negative-preconditions :disjunctive-preconditions
                 :conditional-effects :universal-preconditions)
  (:types cell)
  (:constants c0 - cell)
  (:predicates (at ?c - cell) (link ?a ?b - cell) (lit ?c - cell) (holding) (loose) (scratched))
  (:action move
    :parameters (?a ?b - cell)
    :precondition (and (at ?a) (link ?a ?b) (or (lit ?b) (not (holding))))
    :effect (and (not (at ?a)) (at ?b)))
  (:action fetch
    :parameters (?c - cell)
    :precondition (and (at ?c) (not (at c0)) (not (holding)) (imply (loose) (lit ?c)))
    :effect (holding))
  (:action toggle
    :parameters (?c - cell)
    :precondition (at ?c)
    :effect (and (when (lit ?c) (not (lit ?c))) (when (not (lit ?c)) (lit ?c))
                 (forall (?d - cell) (when (and (link ?c ?d) (lit ?d)) (not (lit ?d))))))
  (:action drop
    :parameters ()
    :precondition (and (holding) (exists (?c - cell) (and (at ?c) (lit ?c))))
    :effect (and (not (holding)) (not (loose)))))
"""

ODD_PROBLEM = """(define (problem odd-1) (:domain odd)
  (:objects c1 c2 c3 c4 - cell)
  (:init (at c0) (lit c2) (lit c4) (link c0 c1) (link c1 c0) (link c1 c2) (link c2 c3) (link c3 c1)
         (link c3 c4) (link c4 c0) (link c2 c4))
  (:goal (and (at c4) (holding))))
"""


def straddle_system() -> System:
    """22 dials of 8 positions, each a packed field of 3 bits: the 22nd lies across two words."""
    dials = [f"d{k}" for k in range(22)]
    actions = "\n".join(f"""  (:action turn-{d} :parameters (?a ?b - pos)
    :precondition (and ({d} ?a) (next ?a ?b) {f'(or (free) ({dials[k - 1]} ?b))' if k % 2 else ''})
    :effect (and (not ({d} ?a)) ({d} ?b) {f'(when ({d} p7) (not (free)))' if k % 3 == 0 else ''}))"""
                        for k, d in enumerate(dials))
    domain = f"""(define (domain dials) (:requirements :strips :typing :disjunctive-preconditions :conditional-effects)
  (:types pos) (:predicates {' '.join(f'({d} ?p - pos)' for d in dials)} (next ?a ?b - pos) (free))
{actions})"""
    links = " ".join(f"(next p{i} p{(i + 1) % 8})" for i in range(8))
    problem = f"""(define (problem dials-1) (:domain dials) (:objects {' '.join(f'p{i}' for i in range(8))} - pos)
  (:init {' '.join(f'({d} p0)' for d in dials)} (free) {links}) (:goal ({dials[-1]} p7)))"""
    authored = parse_authored(Source("dials.pddl", domain))
    return from_problem(authored, parse_problem(Source("p.pddl", problem), authored.domain), "p.pddl")


def odd_system() -> System:
    authored = parse_authored(Source("odd.pddl", ODD))
    return from_problem(authored, parse_problem(Source("p.pddl", ODD_PROBLEM), authored.domain), "p.pddl")


def benchmark_system(path: str) -> System:
    p = require_benchmarks() / path
    domain = p.parent / "domain.pddl"
    if not domain.exists():
        domain = p.parent / ("d" + p.name[1:])
    authored = read_authored(domain)
    return from_problem(authored, read_problem(p, authored.domain), str(p))


def robot_system() -> System:
    return from_scenario(read_scenario(ROOT / "problems/robot/scenario.toml"), HazardKnowledge.ALL)


SYSTEMS = {
    "odd": odd_system,
    "straddle": straddle_system,
    "robot": robot_system,
    "gripper": lambda: benchmark_system("classical/gripper/prob01.pddl"),  # a packed field, one word
    "blocks": lambda: benchmark_system("classical/blocks/probBLOCKS-5-0.pddl"),  # single bits only
    "elevators": lambda: benchmark_system("classical/elevators-opt08-strips/p01.pddl"),  # two words
    "grid": lambda: benchmark_system("classical/grid/prob01.pddl"),  # five words
    "blocksworld-fond": lambda: benchmark_system("fond/blocksworld-ipc08/p01.pddl"),  # bound hazards
    "tireworld-fond": lambda: benchmark_system("fond/tireworld/p02.pddl"),
}


def test_the_odd_domain_needs_python():
    """The small domain has what the tables leave to Python, and hazards of every kind."""
    task = odd_system().ground
    assert any(a.pre.rest is not None for a in task.actions)
    assert any(a.effect.conditional for a in task.actions)
    assert any(h.source.rest is not None for h in task.hazards)
    assert any(h.effect.conditional for h in task.hazards)
    assert task.bound_actions and any(h.triggers is None for h in task.hazards)


def test_a_packed_field_lies_across_two_words():
    groups = straddle_system().ground.encoding.groups
    assert len(groups) == 22 and any(g.shift % 64 + g.width > 64 for g in groups)


def prefix(system: System, n: int) -> list[int]:
    """The first ``n`` states of the every-action graph, breadth first."""
    choice = system.everything()
    g = explore(system.ground, choice.actions, [system.start_state(system.missions[0], choice)],
                frozenset(h.name for h in system.hazards), limit=n)
    return g.states[:n]


@pytest.mark.parametrize("name", sorted(SYSTEMS))
def test_packed_successors_are_the_successor_generators(name):
    system = SYSTEMS[name]()
    task, choice = system.ground, system.everything()
    ops = [(i, a.pre, a.effect) for i, a in enumerate(task.actions) if a.schema in choice.actions]
    hz = [(i, h.source, h.effect) for i, h in enumerate(task.hazards)]
    words = Words(task.encoding.base + len(task.encoding.plain))
    states = prefix(system, 400)
    cols = words.columns(states)
    for listed in (ops, hz):
        reference = SuccessorGenerator(task, listed)
        packed = PackedSuccessors(IndexedSuccessors(task, listed), words)
        block = packed(cols)
        targets = words.ints(block.target)
        got: list[list[tuple[int, int]]] = [[] for _ in states]
        for src, op, t in zip(block.src.tolist(), block.op.tolist(), targets):
            got[src].append((int(packed.index[op]), t))
        assert got == [reference(s) for s in states]


def same_graph(a, b) -> None:
    assert (a.states, a.starts, a.expanded, a.complete) == (b.states, b.starts, b.expanded, b.complete)
    assert a.ids == b.ids == {s: i for i, s in enumerate(a.states)}
    for x, y in ((a.edge_offsets, b.edge_offsets), (a.edge_action, b.edge_action), (a.edge_target, b.edge_target),
                 (a.hazard_offsets, b.hazard_offsets), (a.hazard_index, b.hazard_index),
                 (a.hazard_target, b.hazard_target)):
        assert x == y


@pytest.mark.parametrize("name", sorted(SYSTEMS))
def test_explored_by_blocks_is_explored_state_by_state(name):
    system = SYSTEMS[name]()
    task = system.ground
    hazards = frozenset(h.name for h in system.hazards)
    for choice in (system.visible_only(), system.everything()):
        starts = [s for s in (system.start_state(ms, choice) for ms in system.missions) if s is not None]
        for limit in (3000, 333, 40):
            graphs, calls = [], []
            for block_from in (10 ** 9, 1, 7):  # state by state; blocks from the start; mixed
                called: list[tuple[int, int]] = []
                graphs.append(explore(task, choice.actions, starts, hazards, limit,
                                      lambda i, n: called.append((i, n)), every=97, block_from=block_from))
                calls.append(called)
            one, *others = graphs
            for g, c in zip(others, calls[1:]):
                same_graph(one, g)
                assert c == calls[0]
            if one.complete:
                break


def test_a_hash_two_wide_states_share_is_looked_up_exactly():
    class Colliding(StateIndex):
        def key(self, cols):
            return np.zeros(len(cols[0]), dtype=np.uint64)

    words = Words(130)
    states = [1, 2 ** 70, 2 ** 129 + 5, 3 << 64]
    index = Colliding(words)
    cols = words.columns(states)
    index.add(cols, 0)
    ids = {s: i for i, s in enumerate(states)}
    asked = [2 ** 129 + 5, 7, 1, 3 << 64, 2 ** 70, 2 ** 128]
    assert index.lookup(words.columns(asked), cols, ids).tolist() == [2, -1, 0, 3, 1, -1]
    assert words.ints(words.columns(asked)) == asked
