"""Deep resilience (analysis/deep.py) against brute force, the one-step analysis and a
policy validator of its own.

The random systems are the oracle's (test_oracle.py: states, labelled actions, hazards
with and without triggers, one or two missions), written as authored PDDL and run
through the whole pipeline.  Here the explicit system gives the outcome sets straight
from the hazard-trigger convention, and brute force reads the definitions literally:
R_k by enumerating simple routes, strong-cyclic and strong by enumerating every policy.
"""

from __future__ import annotations

import copy
from dataclasses import replace
from itertools import product

import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

import oracle
from policy_validator import PolicyError, validate
from test_oracle import SETTINGS, Random, build, systems
from antifragile_pddl.analysis import deep
from antifragile_pddl.analysis.evaluate import evaluate
from antifragile_pddl.analysis.policy_document import policy_document, searched_document
from antifragile_pddl.analysis.system import System, from_problem
from antifragile_pddl.authoring.declarations import parse_authored
from antifragile_pddl.authoring.scenario import override
from antifragile_pddl.pddl import model as m
from antifragile_pddl.pddl.reader import parse_problem
from antifragile_pddl.pddl.sexpr import Source

# ---------------------------------------------------------------- brute force on the explicit system


class Explicit:
    """The outcome sets of one mission of an explicit system, by the convention: a step's own
    target, the triggered hazards at its source it triggers, the unrestricted ones at its target."""

    def __init__(self, sysx: oracle.ExplicitSystem, goal: frozenset[int], active: frozenset[str]):
        self.n, self.goal = sysx.n, goal
        unrestricted = [h for h in sysx.hazards if h.name in active and h.triggers is None]
        triggered = [h for h in sysx.hazards if h.name in active and h.triggers is not None]
        self.after = {s: {h.consequence for h in unrestricted if h.source == s} for s in range(sysx.n)}
        self.steps: dict[int, list[tuple[int, frozenset[int]]]] = {s: [] for s in range(sysx.n)}
        for e in sysx.edges:
            if e.source in goal:
                continue  # the mission ends at a goal state
            hz = {h.consequence for h in triggered if h.source == e.source and e.action in h.triggers}
            self.steps[e.source].append((e.target, frozenset({e.target} | hz | self.after[e.target])))

    def routes_ok(self, s: int, ok_step) -> bool:
        """Is there a simple route from ``s`` along own targets through steps ``ok_step`` accepts?"""
        def rec(u: int, seen: frozenset[int]) -> bool:
            if u in self.goal:
                return True
            return any(t not in seen and ok_step(outs) and rec(t, seen | {t}) for t, outs in self.steps[u])
        return rec(s, frozenset({s}))

    def levels(self) -> list[frozenset[int]]:
        """R_0, R_1, ... literally, until R_k = R_{k-1} (the last is the limit)."""
        everything = frozenset(range(self.n))
        out = [frozenset(s for s in range(self.n) if self.routes_ok(s, lambda outs: True))]
        while True:
            prev = out[-1]
            nxt = frozenset(s for s in everything if self.routes_ok(s, lambda outs: outs <= prev))
            if nxt == prev:
                return out
            out.append(nxt)

    def k_resilient(self, levels: list[frozenset[int]], start: int, k: int | None) -> bool:
        def r(j: int) -> frozenset[int]:
            return frozenset(range(self.n)) if j < 0 else levels[min(j, len(levels) - 1)]
        k = len(levels) if k is None else k
        return start in r(k) and self.after[start] <= r(k - 1)

    def policies(self):
        """Every policy: each non-goal state takes one of its steps or none."""
        states = [s for s in range(self.n) if s not in self.goal]
        for choice in product(*([None, *range(len(self.steps[s]))] for s in states)):
            yield {s: self.steps[s][c] for s, c in zip(states, choice) if c is not None}

    def has_policy(self, initial: set[int], kind: str) -> bool:
        return any(self.works(p, initial, kind) for p in self.policies())

    def works(self, policy, initial: set[int], kind: str) -> bool:
        """Closed from ``initial``; every state reaches a goal (through any outcome, or through
        own targets for "own"); acyclic for "strong"."""
        seen, stack = set(initial), list(initial)
        while stack:
            u = stack.pop()
            if u in self.goal:
                continue
            if u not in policy:
                return False
            for t in policy[u][1]:
                if t not in seen:
                    seen.add(t)
                    stack.append(t)
        succ = {u: ({policy[u][0]} if kind == "own" else set(policy[u][1])) if u in policy else set() for u in seen}
        if not all(self._reaches_goal(u, succ) for u in seen):
            return False
        return kind != "strong" or not self._cyclic(seen, {u: set(policy[u][1]) if u in policy else set()
                                                           for u in seen})

    def _reaches_goal(self, u: int, succ) -> bool:
        seen, stack = {u}, [u]
        while stack:
            v = stack.pop()
            if v in self.goal:
                return True
            for t in succ[v]:
                if t not in seen:
                    seen.add(t)
                    stack.append(t)
        return False

    @staticmethod
    def _cyclic(nodes, succ) -> bool:
        done: set[int] = set()

        def rec(u: int, path: set[int]) -> bool:
            if u in path:
                return True
            if u in done:
                return False
            found = any(rec(t, path | {u}) for t in succ[u])
            done.add(u)
            return found
        return any(rec(u, set()) for u in nodes)


# ---------------------------------------------------------------- the pipeline on the same systems


def starts_of(r: Random) -> list[frozenset[int]]:
    """Each mission's start places: its own, or where the previous one ends (the oracle's)."""
    out, prev = [], frozenset()
    for ms in r.missions:
        starts = frozenset({ms.start}) if ms.start is not None else prev
        out.append(starts)
        prev = oracle.ends(r.system, starts, ms.goal, ms.active)
    return out


def encoded(system: System, place: int) -> int:
    ms = replace(system.missions[0], start=override(system.base, (m.Atom("at", (f"s{place}",)),)))
    return system.start_state(ms, system.visible_only())


def one_start(system: System, i: int, place: int, depth: int | None, search: bool = False) -> deep.MissionDepth:
    starts = [[encoded(system, place)] if j == i else None for j in range(len(system.missions))]
    return deep.analyze_depth(system, depth, starts, search=search).missions[i]


@settings(max_examples=220, **SETTINGS)
@given(systems())
def test_deep_verdicts_agree_with_brute_force(r: Random) -> None:
    system = build(r)
    for i, (ms, starts) in enumerate(zip(r.missions, starts_of(r))):
        x = Explicit(r.system, ms.goal, ms.active)
        levels = x.levels()
        for c in sorted(starts):
            got = one_start(system, i, c, None)
            assert got.graph.complete
            initial = {c} | x.after[c]
            for k in range(len(levels) + 2):
                assert got.levels[min(k, len(got.levels) - 1)] == x.k_resilient(levels, c, k), (k, c, r)
            assert got.k_resilient == x.k_resilient(levels, c, None)
            assert got.strong_cyclic == x.has_policy(initial, "strong-cyclic"), (c, r)
            assert got.strong == x.has_policy(initial, "strong"), (c, r)
            # R_inf: exactly the strong-cyclic policies progressing along own successors; within SC
            assert got.k_resilient == x.has_policy(initial, "own"), (c, r)
            assert not got.k_resilient or got.strong_cyclic
            assert not got.strong or got.strong_cyclic
            # depth 0 is "a plan exists", depth 1 "not fragile" of the one-step analysis
            one = oracle.classify_start(r.system, c, ms.goal, ms.active)
            assert got.levels[0] == oracle.has_plan(r.system, c, ms.goal)
            assert got.levels[min(1, len(got.levels) - 1)] == (not one.fragile), (c, r)
            for depth in (0, 1, 2):
                assert one_start(system, i, c, depth).k_resilient == x.k_resilient(levels, c, depth)
            if got.policy is not None:
                check_policy(system, i, c, got)
            # the policy searches from the start (the product's default) give the same verdicts
            for depth in (None, 1):
                found = one_start(system, i, c, depth, search=True)
                assert (found.k_resilient, found.strong_cyclic, found.strong) == (
                    x.k_resilient(levels, c, depth), got.strong_cyclic, got.strong), (depth, c, r)
            if found.graph is None and found.searched is not None:
                check_policy(system, i, c, found)
            event(f"k-resilient {got.k_resilient}, strong-cyclic {got.strong_cyclic}, strong {got.strong}")
            event(f"limit after {len(levels)} levels")


def check_policy(system: System, i: int, place: int, got: deep.MissionDepth) -> None:
    ms = system.missions[i]
    if got.policy is not None:
        doc = policy_document(system, ms, system.visible_only(), got.policy)
        assert doc["kind"] == ("strong" if got.strong else "strong-cyclic")
    else:  # found by search: strong when it has no cycle (a strong-cyclic one may exist beside a strong)
        doc = searched_document(system, ms, system.visible_only(), got.searched)
        assert doc["kind"] == got.searched.kind and (got.strong or doc["kind"] == "strong-cyclic")
    start = override(system.base, (m.Atom("at", (f"s{place}",)),)) | {
        m.Atom(v) for v in system.visible_only().visibility}
    validate(doc, system.authored, system.problem, goal=ms.goal, start=start, hazards=ms.hazards)


# ---------------------------------------------------------------- hand-built systems

LOOP = """\
;@ (:hazard lucky :parameters (?a ?b - place) :triggers (wait)
;@   :source (and (at ?a) (lift ?a ?b)) :effect (and (not (at ?a)) (at ?b)))
;@ (:hazard slip :parameters (?a ?b - place) :triggers (move)
;@   :source (and (at ?a) (slide ?a ?b)) :effect (and (not (at ?a)) (at ?b)))
(define (domain loop)
  (:requirements :strips :typing)
  (:types place)
  (:predicates (at ?p - place) (road ?a ?b - place) (lift ?a ?b - place) (slide ?a ?b - place)
               (bench ?p - place))
  (:action move :parameters (?a ?b - place)
    :precondition (and (at ?a) (road ?a ?b)) :effect (and (not (at ?a)) (at ?b)))
  (:action wait :parameters (?a - place) :precondition (and (at ?a) (bench ?a)) :effect (and)))
"""


def loop_system(init: str) -> System:
    authored = parse_authored(Source("loop.pddl", LOOP))
    problem = parse_problem(Source("loop-p.pddl", f"""(define (problem p) (:domain loop)
      (:objects start mid side goal dead - place) (:init (at start) {init}) (:goal (at goal)))"""), authored.domain)
    return from_problem(authored, problem, "loop-p.pddl")


def deep_of(system: System, depth: int | None = None, limit: int | None = None) -> deep.DeepResult:
    e = evaluate(system, system.visible_only())
    starts = [[e.graph.states[i] for i in ms.starts] for ms in e.result.missions]
    return deep.analyze_depth(system, depth, starts, limit=limit, search=False)


def test_a_hazard_that_helps_is_strong_cyclic_but_not_a_plan():
    """Waiting on the bench does nothing; a lucky lift (a hazard) takes the robot to the goal.
    Under fairness the goal is reached (strong-cyclic), but no plan reaches it (not 0-resilient)."""
    r = deep_of(loop_system("(bench start) (lift start goal)"))
    assert (r.k_resilient, r.strong_cyclic, r.strong) == (False, True, False)
    assert not any(r.missions[0].levels)
    assert r.missions[0].policy.kind == "strong-cyclic" and r.missions[0].policy.size == 1


def test_strong_resilient_and_levels():
    """start -> mid -> goal; the move from mid can slip to side, from which a road leads to goal,
    whose move can slip back to mid: every k, strong-cyclic, not strong (side and mid loop)."""
    r = deep_of(loop_system("(road start mid) (road mid goal) (slide mid side) (road side goal) (slide side mid)"))
    assert (r.k_resilient, r.strong_cyclic, r.strong) == (True, True, False)
    r = deep_of(loop_system("(road start mid) (road mid goal) (slide mid side) (road side goal)"))
    assert (r.k_resilient, r.strong_cyclic, r.strong) == (True, True, True)
    assert r.missions[0].policy.kind == "strong" and r.missions[0].policy.size == 3


def test_depth_counts_successive_hazards():
    """start -> mid -> goal; the move from mid can slip to side, and the move back from side to
    mid can slip to a dead end: one hazard leaves a plan, two may not."""
    r = deep_of(loop_system("(road start mid) (road mid goal) (slide mid side) (road side mid) (slide side dead)"),
                depth=5)
    assert r.missions[0].levels == (True, True, False, False) and r.missions[0].stable
    assert (r.k_resilient, r.strong_cyclic, r.strong) == (False, False, False)
    assert deep_of(r_system := loop_system("(road start mid) (road mid goal) (slide mid side) (road side mid) "
                                           "(slide side dead)"), depth=1).k_resilient is True
    assert deep_of(r_system, depth=0).missions[0].levels == (True,)
    assert "k-resilient for k = 0 .. 1, not for k >= 2" in "\n".join(deep.describe(r))


def test_state_limit_leaves_verdicts_open_or_proves_them():
    system = loop_system("(road start mid) (road mid goal) (slide mid side) (road side goal)")
    full = deep_of(system)
    for limit in (1, 2, 3, 4):
        r = deep_of(system, limit=limit)
        for a, b in ((r.k_resilient, full.k_resilient), (r.strong_cyclic, full.strong_cyclic),
                     (r.strong, full.strong)):
            assert a is None or a == b
    assert deep_of(system, limit=1).strong is None


# ---------------------------------------------------------------- the validator can fail


def strong_cyclic_doc():
    system = loop_system("(road start mid) (road mid goal) (slide mid side) (road side goal) (slide side mid)")
    r = deep_of(system)
    return system, policy_document(system, system.missions[0], system.visible_only(), r.missions[0].policy)


def test_the_validator_accepts_a_true_policy():
    system, doc = strong_cyclic_doc()
    validate(doc, system.authored, system.problem)


def corrupt_action(doc):
    s = next(s for s in doc["states"] if s["action"] == "(move mid goal)")
    s["action"] = "(move mid side)"  # no road from mid to side


def drop_outcome(doc):
    s = next(s for s in doc["states"] if len(s["outcomes"]) > 1)
    s["outcomes"].pop()
    s["causes"].pop()


def claim_strong(doc):
    doc["kind"] = "strong"


def open_end(doc):
    s = next(s for s in doc["states"] if s["action"] == "(move side goal)")
    s["action"], s["outcomes"], s["causes"] = None, [], []
    doc["size"] -= 1


def wrong_start(doc):
    doc["initial"] = [next(s["id"] for s in doc["states"] if "(at mid)" in s["atoms"])]


@pytest.mark.parametrize("corrupt", [corrupt_action, drop_outcome, claim_strong, open_end, wrong_start])
def test_the_validator_rejects_a_corrupted_policy(corrupt):
    system, doc = strong_cyclic_doc()
    bad = copy.deepcopy(doc)
    corrupt(bad)
    with pytest.raises(PolicyError):
        validate(bad, system.authored, system.problem)


def test_the_validator_rejects_a_policy_that_never_reaches_the_goal():
    """A closed policy that loops: waiting on the bench forever, with the lucky lift removed."""
    system = loop_system("(bench start) (lift start goal)")
    r = deep_of(system)
    doc = policy_document(system, system.missions[0], system.visible_only(), r.missions[0].policy)
    validate(doc, system.authored, system.problem)
    other = loop_system("(bench start)")
    with pytest.raises(PolicyError):
        validate(doc, other.authored, other.problem)
    loops = copy.deepcopy(doc)
    s = loops["states"][0]
    s["outcomes"], s["causes"] = [s["id"]], [None]
    with pytest.raises(PolicyError, match="outcomes listed|no goal state"):
        validate(loops, system.authored, system.problem)


# ---------------------------------------------------------------- real FOND instances


def fond_system(benchmarks, family: str, problem: str, domain: str = "domain.pddl",
                intended: dict[str, int] | None = None) -> System:
    from antifragile_pddl.authoring.declarations import read_authored
    from antifragile_pddl.pddl.reader import read_problem

    d, p = benchmarks / "fond" / family / domain, benchmarks / "fond" / family / problem
    authored = read_authored(d, intended)
    return from_problem(authored, read_problem(p, authored.domain), str(p))


def deep_from_start(system: System, depth: int | None = None, limit: int | None = None,
                    merge: bool = True, search: bool = False) -> deep.DeepResult:
    """The deep analysis from the problem's start: by default the enumerating one (the oracle)."""
    choice = system.visible_only()
    return deep.analyze_depth(system, depth, [[system.start_state(ms, choice)] for ms in system.missions],
                              limit=limit, merge=merge, search=search)


def validated(system: System, r: deep.DeepResult) -> dict:
    doc = policy_document(system, system.missions[0], system.visible_only(), r.missions[0].policy)
    validate(doc, system.authored, system.problem)
    return doc


@pytest.mark.parametrize("family, problem, strong", [
    ("triangle-tireworld", "p01.pddl", True), ("triangle-tireworld", "p02.pddl", True),
    ("tireworld", "p03.pddl", False),
    ("corner-cases", "repeat-state-problem.pddl", False)])
def test_fond_instances_with_a_strong_cyclic_policy(benchmarks, family, problem, strong):
    """Strong-cyclic, as every planner of the cfond-asp records found (repeat-state: by hand)."""
    domain = "repeat-state-domain.pddl" if family == "corner-cases" else "domain.pddl"
    system = fond_system(benchmarks, family, problem, domain)
    r = deep_from_start(system)
    assert r.complete and r.strong_cyclic is True and r.strong is strong
    doc = validated(system, r)
    assert doc["kind"] == ("strong" if strong else "strong-cyclic")


def test_tireworld_p01_has_no_strong_cyclic_policy(benchmarks):
    """The first move can leave a flat tire where there is no spare: every planner of the cfond-asp
    records answers "no solution" for tireworld 01 (PRP's policy of 6 states is not a solution)."""
    r = deep_from_start(fond_system(benchmarks, "tireworld", "p01.pddl"))
    assert r.complete and (r.k_resilient, r.strong_cyclic, r.strong) == (False, False, False)
    assert r.missions[0].levels[0] is True and r.missions[0].policy is None


def test_the_intended_outcome_decides_k_but_not_strong_cyclic(benchmarks):
    """tireworld's changetire lists its empty outcome first: changing the tire is then a "hazard",
    no plan gets past a flat tire, and the car is strong-cyclic but not 1-resilient.  With the
    change as the intended outcome R_inf is the strong-cyclic set again."""
    first = deep_from_start(fond_system(benchmarks, "tireworld", "p03.pddl"))
    second = deep_from_start(fond_system(benchmarks, "tireworld", "p03.pddl", intended={"changetire": 2}))
    assert (first.k_resilient, first.strong_cyclic) == (False, True)
    assert first.missions[0].levels[:2] == (True, False)
    assert (second.k_resilient, second.strong_cyclic, second.strong) == (True, True, False)


@pytest.mark.parametrize("merge, limits", [(False, (50, 300, 700)), (True, (5, 15, 30))])
def test_fond_state_limit_is_sound(benchmarks, merge, limits):
    """triangle-tireworld p02: 946 states, 37 once merged."""
    system = fond_system(benchmarks, "triangle-tireworld", "p02.pddl")
    full = deep_from_start(system)
    seen = set()
    for limit in limits:
        r = deep_from_start(system, limit=limit, merge=merge)
        assert not r.complete
        for got, want in ((r.k_resilient, full.k_resilient), (r.strong_cyclic, full.strong_cyclic),
                          (r.strong, full.strong)):
            assert got in (None, want)
            seen.add(got)
        if r.missions[0].policy is not None:
            validated(system, r)
    assert None in seen


RECORDED = ("beam-walk", "doors", "faults-ipc08", "tireworld", "triangle-tireworld", "blocksworld-ipc08")


def recorded_verdicts(benchmarks) -> dict[tuple[str, str], bool]:
    """(domain, instance) -> strong-cyclic, from the cfond-asp records: True when some planner found
    a policy (status 1), False when every planner answered that there is none (status 0)."""
    import csv

    status: dict[tuple[str, str], list[int]] = {}
    with open(benchmarks / "fond" / "_results" / "cfond-asp" / "cfond_benchexec_stats.csv") as f:
        for row in csv.DictReader(f):
            status.setdefault((row["domain"], row["instance"]), []).append(int(row["status"]))
    return {k: 1 in v for k, v in status.items() if 1 in v or all(s == 0 for s in v)}


def test_strong_cyclic_agrees_with_the_recorded_planners_wherever_decided(benchmarks):
    """Every instance of the recorded families that the analysis decides within 1,500 states
    (the others are the benchmark's business, bench/): the strong-cyclic verdict is the records'."""
    records = recorded_verdicts(benchmarks)
    compared = 0
    for family in RECORDED:
        folder = benchmarks / "fond" / family
        for problem in sorted(folder.glob("p*.pddl")):
            key = (family, problem.stem[1:].zfill(2))
            domain = "domain.pddl" if (folder / "domain.pddl").exists() else "d" + problem.name[1:]
            system = fond_system(benchmarks, family, problem.name, domain)
            r = deep_from_start(system, limit=1_500)
            if r.strong_cyclic is None or key not in records:
                continue
            assert r.strong_cyclic == records[key], key
            compared += 1
    assert compared >= 42  # every triangle-tireworld instance among them once states are merged


# ---------------------------------------------------------------- merged states (relevance.py)


SMALL = [("triangle-tireworld", "p01.pddl"), ("triangle-tireworld", "p02.pddl"), ("triangle-tireworld", "p03.pddl"),
         ("doors", "p01.pddl"), ("doors", "p04.pddl"), ("faults-ipc08", "p03.pddl"), ("faults-ipc08", "p06.pddl"),
         ("tireworld", "p01.pddl"), ("tireworld", "p03.pddl"), ("beam-walk", "p03.pddl")]


def fond_instance(benchmarks, family: str, problem: str) -> System:
    domain = "domain.pddl" if (benchmarks / "fond" / family / "domain.pddl").exists() else "d" + problem[1:]
    return fond_system(benchmarks, family, problem, domain)


def same_verdicts(a: deep.MissionDepth, b: deep.MissionDepth) -> None:
    assert (a.levels, a.stable, a.k_resilient, a.strong_cyclic, a.strong) == \
           (b.levels, b.stable, b.k_resilient, b.strong_cyclic, b.strong)


@pytest.mark.parametrize("family, problem", SMALL)
def test_merged_states_keep_every_verdict(benchmarks, family, problem):
    """The graph of relevant parts against the states themselves, at every depth asked; the
    policy listed from the merged graph passes the independent validator."""
    system = fond_instance(benchmarks, family, problem)
    for depth in (None, 1):
        merged, plain = deep_from_start(system, depth), deep_from_start(system, depth, merge=False)
        assert merged.complete and plain.complete and not plain.missions[0].graph.merged
        same_verdicts(merged.missions[0], plain.missions[0])
        assert len(merged.missions[0].graph) <= len(plain.missions[0].graph)
    m = merged.missions[0]
    if m.policy is not None:
        validated(system, merged)
        assert m.graph.merged == (m.merged_policy is not None)


def test_triangle_tireworld_merges_its_spares_left_behind(benchmarks):
    """p01-p03: 42, 946 and 19,562 states, 13, 37 and 71 merged; p05 and p08, which no limit let
    the states themselves be explored, are decided on 169 and 391 merged states, and the policy
    listed changes the tyre wherever a spare is (a few states per place, not one per pattern of
    spares used), so the validator can replay it."""
    for problem, n in (("p01.pddl", 13), ("p02.pddl", 37), ("p03.pddl", 71), ("p05.pddl", 169), ("p08.pddl", 391)):
        system = fond_system(benchmarks, "triangle-tireworld", problem)
        r = deep_from_start(system, limit=1_000)
        m = r.missions[0]
        assert r.complete and len(m.graph) == n and m.graph.merged
        assert (r.k_resilient, r.strong_cyclic, r.strong) == (True, True, True)
        assert m.policy is not None and m.policy.kind == "strong"
        if problem in ("p03.pddl", "p08.pddl"):
            doc = validated(system, r)
            assert doc["size"] < 3 * n


def test_the_indexed_successors_are_the_successor_generators(benchmarks):
    """successor_index.py answers as successors.py, in its order, state by state."""
    from antifragile_pddl.analysis.successor_index import IndexedSuccessors
    from antifragile_pddl.analysis.successors import SuccessorGenerator

    for family, problem in (("triangle-tireworld", "p03.pddl"), ("tireworld", "p02.pddl"),
                            ("blocksworld-ipc08", "p01.pddl"), ("doors", "p03.pddl"), ("faults-ipc08", "p05.pddl")):
        system = fond_instance(benchmarks, family, problem)
        task, choice = system.ground, system.visible_only()
        ops = [(i, a.pre, a.effect) for i, a in enumerate(task.actions) if a.schema in choice.actions]
        hz = [(i, h.source, h.effect) for i, h in enumerate(task.hazards)]
        pairs = [(SuccessorGenerator(task, ops), IndexedSuccessors(task, ops)),
                 (SuccessorGenerator(task, hz), IndexedSuccessors(task, hz))]
        start = system.start_state(system.missions[0], choice)
        seen, queue = {start}, [start]
        while queue and len(seen) < 600:
            s = queue.pop()
            for old, new in pairs:
                assert new(s) == old(s)
                for _, t in old(s):
                    if t not in seen:
                        seen.add(t)
                        queue.append(t)


TRIANGLE = """(define (domain triangle-tire)
  (:requirements :typing :strips :non-deterministic)
  (:types location)
  (:predicates (vehicle-at ?loc - location) (spare-in ?loc - location) (road ?from - location ?to - location)
               (not-flattire))
  (:action move-car :parameters (?from - location ?to - location)
    :precondition (and (vehicle-at ?from) (road ?from ?to) (not-flattire))
    :effect (oneof (and (vehicle-at ?to) (not (vehicle-at ?from)))
                   (and (vehicle-at ?to) (not (vehicle-at ?from)) (not (not-flattire)))))
  (:action changetire :parameters (?loc - location)
    :precondition (and (spare-in ?loc) (vehicle-at ?loc))
    :effect (and (not (spare-in ?loc)) (not-flattire))))
"""


@st.composite
def road_maps(draw):
    """Up to 7 places, roads mostly one way (some back), spares here and there."""
    n = draw(st.integers(2, 7))
    roads = [(i, j) for i in range(n) for j in range(n) if i != j
             and draw(st.sampled_from((True, False, False) if i < j else (False, False, False, False, True)))]
    spares = [i for i in range(n) if draw(st.booleans())]
    return n, roads, spares, draw(st.integers(1, n - 1))


@settings(max_examples=120, **SETTINGS)
@given(road_maps())
def test_merged_states_keep_every_verdict_on_random_road_maps(case):
    from antifragile_pddl.authoring.declarations import determinised

    n, roads, spares, goal = case
    authored = determinised(parse_authored(Source("triangle.pddl", TRIANGLE)))
    init = " ".join([f"(road l{i} l{j})" for i, j in roads] + [f"(spare-in l{i})" for i in spares])
    problem = parse_problem(Source("p.pddl", f"""(define (problem p) (:domain triangle-tire)
      (:objects {' '.join(f'l{i}' for i in range(n))} - location)
      (:init (vehicle-at l0) (not-flattire) {init}) (:goal (vehicle-at l{goal})))"""), authored.domain)
    system = from_problem(authored, problem, "p.pddl")
    for depth in (None, 1, 2):
        merged, plain = deep_from_start(system, depth), deep_from_start(system, depth, merge=False)
        same_verdicts(merged.missions[0], plain.missions[0])
    event(f"merged {merged.missions[0].graph.merged}, strong-cyclic {merged.strong_cyclic}")
    if merged.missions[0].policy is not None:
        validated(system, merged)


GEARED = """(define (domain geared)
  (:requirements :typing :strips :non-deterministic)
  (:types location gear)
  (:predicates (vehicle-at ?loc - location) (in-gear ?g - gear) (spare-in ?loc - location)
               (road ?from - location ?to - location) (shift ?a - gear ?b - gear) (jack ?g - gear ?loc - location)
               (not-flattire))
  (:action move-car :parameters (?from - location ?to - location)
    :precondition (and (vehicle-at ?from) (road ?from ?to) (not-flattire))
    :effect (oneof (and (vehicle-at ?to) (not (vehicle-at ?from)))
                   (and (vehicle-at ?to) (not (vehicle-at ?from)) (not (not-flattire)))))
  (:action shift-gear :parameters (?a - gear ?b - gear)
    :precondition (and (in-gear ?a) (shift ?a ?b))
    :effect (oneof (and (in-gear ?b) (not (in-gear ?a))) (and)))
  (:action changetire :parameters (?g - gear ?loc - location)
    :precondition (and (spare-in ?loc) (vehicle-at ?loc) (in-gear ?g) (jack ?g ?loc))
    :effect (and (not (spare-in ?loc)) (not-flattire))))
"""


@st.composite
def geared_maps(draw):
    """A road map and a gearbox (one-way shifts, mostly): a spare is usable only in the gears
    that can jack it, so what a state can still read depends on both packed fields."""
    n, roads, spares, goal = draw(road_maps())
    k = draw(st.integers(2, 3))
    shifts = [(0, 1)] + [(a, b) for a in range(k) for b in range(k) if (a, b) != (0, 1) and a != b
                         and draw(st.booleans()) and (a < b or draw(st.booleans()))]
    jacks = [(g, i) for g in range(k) for i in spares if draw(st.booleans())]
    return n, roads, spares, goal, k, shifts, jacks


@settings(max_examples=80, **SETTINGS)
@given(geared_maps())
def test_merged_states_keep_every_verdict_with_two_packed_fields(case):
    from antifragile_pddl.authoring.declarations import determinised

    n, roads, spares, goal, k, shifts, jacks = case
    authored = determinised(parse_authored(Source("geared.pddl", GEARED)))
    init = " ".join([f"(road l{i} l{j})" for i, j in roads] + [f"(spare-in l{i})" for i in spares]
                    + [f"(shift g{a} g{b})" for a, b in shifts] + [f"(jack g{g} l{i})" for g, i in jacks])
    problem = parse_problem(Source("p.pddl", f"""(define (problem p) (:domain geared)
      (:objects {' '.join(f'l{i}' for i in range(n))} - location {' '.join(f'g{g}' for g in range(k))} - gear)
      (:init (vehicle-at l0) (in-gear g0) (not-flattire) {init}) (:goal (vehicle-at l{goal})))"""),
                            authored.domain)
    system = from_problem(authored, problem, "p.pddl")
    event(f"{len(system.ground.encoding.groups)} packed fields")  # 2 unless no road or no shift is grounded
    for depth in (None, 1):
        merged, plain = deep_from_start(system, depth), deep_from_start(system, depth, merge=False)
        same_verdicts(merged.missions[0], plain.missions[0])
    event(f"merged {merged.missions[0].graph.merged}, strong-cyclic {merged.strong_cyclic}")
    if merged.missions[0].policy is not None:
        validated(system, merged)


def test_a_policy_too_long_to_list_is_still_proven(benchmarks, monkeypatch):
    """Past ``LISTED`` states the policy is not listed; the verdicts and the merged policy stay."""
    monkeypatch.setattr(deep, "LISTED", 20)
    monkeypatch.setattr(deep, "FIRST_LISTED", 20)
    r = deep_from_start(fond_system(benchmarks, "triangle-tireworld", "p03.pddl"))
    m = r.missions[0]
    assert (r.strong_cyclic, r.strong) == (True, True) and m.policy is None
    assert m.merged_policy.kind == "strong" and m.merged_policy.size == 34
    assert "strong policy over 34 merged states (more than 20 states once unmerged: not listed)" in \
        "\n".join(deep.describe(r))
