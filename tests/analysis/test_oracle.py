"""The fast analysis against the brute-force oracle, on random small systems written as PDDL.

Each random system (states, labelled deterministic actions, hazards with and
without triggers, one or two missions) is written as an authored PDDL domain and
problem and goes through the whole pipeline -- reader, declarations, compiler,
grounding, state graph, classification -- while the oracle reads the definitions
literally on the explicit system (analysis/oracle.py enumerates plans).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import oracle
from antifragile_pddl.analysis.verdicts import Properties, WitnessKind, can_reach, classify_plan
from antifragile_pddl.analysis.evaluate import evaluate
from antifragile_pddl.analysis.successors import hazard_generator
from antifragile_pddl.analysis.system import MissionSpec, System, from_problem
from antifragile_pddl.authoring.declarations import parse_authored
from antifragile_pddl.pddl import model as m
from antifragile_pddl.pddl.reader import parse_problem
from antifragile_pddl.pddl.sexpr import Source
from antifragile_pddl.authoring.scenario import override

ACTIONS = ("a", "b", "c")


@dataclass(frozen=True)
class Mission:
    start: int | None  # None: where the previous mission ends
    goal: frozenset[int]
    active: frozenset[str]


@dataclass(frozen=True)
class Random:
    system: oracle.ExplicitSystem
    n_actions: int
    schemas: tuple[tuple[str, frozenset[str] | None], ...]  # hazard schema name, triggers
    missions: tuple[Mission, ...]
    plan_choice: int


@st.composite
def systems(draw, diamond: bool = False) -> Random:
    """A random system; a ``diamond`` has a hazard-free way and a hazardous way from s0 to s3,
    with a sink s4, under the random edges and hazards (robust-not-resilient is then common)."""
    n = 5 if diamond else draw(st.integers(1, 5))
    n_actions = draw(st.integers(1, 3))
    state = st.integers(0, n - 1)
    edges = draw(st.lists(st.tuples(state, st.sampled_from(ACTIONS[:n_actions]), state),
                          max_size=4 if diamond else 9, unique=True))
    schemas = []
    hazards = []
    if diamond:
        edges = list(dict.fromkeys([(0, "a", 1), (1, "a", 3), (0, ACTIONS[n_actions - 1], 2), (2, "a", 3)]
                                   + [e for e in edges if e[0] != 4]))
        trig = draw(st.none() | st.just(frozenset({"act-a"})))
        schemas.append(("hz-risk", trig))
        hazards.append(oracle.Hazard("hz-risk", 2, 4, trig))
    for k in range(draw(st.integers(0, 3))):
        trig = draw(st.none() | st.frozensets(st.sampled_from([f"act-{a}" for a in ACTIONS[:n_actions]]),
                                              min_size=1))
        schemas.append((f"hz{k}", trig))
        for s, t in draw(st.lists(st.tuples(state, state), min_size=1, max_size=3, unique=True)):
            hazards.append(oracle.Hazard(f"hz{k}", s, t, trig))
    names = frozenset(name for name, _ in schemas)
    goal = st.frozensets(state, min_size=1)
    if diamond:
        goal = st.just(frozenset({3})) | st.frozensets(state, min_size=1)
    missions = [Mission(0 if diamond else draw(state), draw(goal), draw(st.frozensets(st.sampled_from(sorted(names))))
                        if names else frozenset())]
    if draw(st.booleans()):
        missions.append(Mission(draw(st.none() | state), draw(goal),
                                draw(st.frozensets(st.sampled_from(sorted(names)))) if names else frozenset()))
    sysx = oracle.ExplicitSystem(n, tuple(oracle.Edge(s, f"act-{a}", t) for s, a, t in edges), tuple(hazards))
    return Random(sysx, n_actions, tuple(schemas), tuple(missions), draw(st.integers(0, 10_000)))


def to_pddl(r: Random) -> tuple[str, str]:
    acts = ACTIONS[:r.n_actions]
    decl = []
    for name, trig in r.schemas:
        triggers = f" :triggers ({' '.join(sorted(trig))})" if trig else ""
        decl.append(f";@ (:hazard {name} :parameters (?x ?y - st){triggers}\n"
                    f";@   :source (and (at ?x) (h-{name} ?x ?y)) :effect (and (not (at ?x)) (at ?y)))")
    preds = " ".join([f"(e-{a} ?x ?y - st)" for a in acts] + [f"(h-{name} ?x ?y - st)" for name, _ in r.schemas])
    actions = "".join(f"""
  (:action act-{a} :parameters (?x ?y - st)
    :precondition (and (at ?x) (e-{a} ?x ?y)) :effect (and (not (at ?x)) (at ?y)))""" for a in acts)
    domain = "\n".join(decl) + f"""
(define (domain random)
  (:requirements :strips :typing)
  (:types st)
  (:predicates (at ?s - st) {preds}){actions})
"""
    facts = [f"(e-{e.action[-1]} s{e.source} s{e.target})" for e in r.system.edges]
    facts += [f"(h-{h.name} s{h.source} s{h.consequence})" for h in r.system.hazards]
    objects = " ".join(f"s{i}" for i in range(r.system.n))
    problem = f"""(define (problem p) (:domain random) (:objects {objects} - st)
  (:init (at s{r.missions[0].start}) {' '.join(facts)}) (:goal (at s0)))"""
    return domain, problem


def goal_formula(goal: frozenset[int]) -> m.Formula:
    atoms = tuple(m.Atom("at", (f"s{i}",)) for i in sorted(goal))
    return atoms[0] if len(atoms) == 1 else m.Or(atoms)


def build(r: Random) -> System:
    dtext, ptext = to_pddl(r)
    authored = parse_authored(Source("random.pddl", dtext))
    problem = parse_problem(Source("random-p.pddl", ptext), authored.domain)
    system = from_problem(authored, problem, "random-p.pddl")
    base = frozenset(problem.init)
    missions = tuple(
        MissionSpec(f"m{k}", goal_formula(ms.goal),
                    None if ms.start is None else override(base, (m.Atom("at", (f"s{ms.start}",)),)), ms.active)
        for k, ms in enumerate(r.missions))
    return replace(system, missions=missions)


def where(system: System, state: int) -> int:
    at = next(a for a in system.ground.fluents(state) if a.predicate == "at")
    return int(at.args[0][1:])


def oracle_missions(r: Random) -> list[tuple[frozenset[int], oracle.Verdicts, frozenset[int]]]:
    """(starts, verdicts, ends) of each mission, straight from the definitions."""
    out = []
    prev_ends: frozenset[int] = frozenset()
    for ms in r.missions:
        starts = frozenset({ms.start}) if ms.start is not None else prev_ends
        per = [oracle.classify_start(r.system, c, ms.goal, ms.active) for c in starts]
        v = oracle.Verdicts(any(x.fragile for x in per), all(x.robust for x in per),
                            all(x.resilient for x in per))
        ends = oracle.ends(r.system, starts, ms.goal, ms.active)
        out.append((starts, v, ends))
        prev_ends = ends
    return out


def as_props(v: oracle.Verdicts) -> Properties:
    return Properties(v.fragile, v.robust, v.resilient)


SETTINGS = dict(deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@settings(max_examples=520, **SETTINGS)
@given(systems())
def test_every_verdict_agrees_with_the_oracle(r: Random) -> None:
    check_against_oracle(r)


@settings(max_examples=150, **SETTINGS)
@given(systems(diamond=True))
def test_every_verdict_agrees_with_the_oracle_on_diamonds(r: Random) -> None:
    check_against_oracle(r)


def check_against_oracle(r: Random) -> None:
    system = build(r)
    e = evaluate(system, system.visible_only())
    assert e.complete
    expected = oracle_missions(r)
    for res, (starts, verdicts, ends) in zip(e.result.missions, expected):
        assert {where(system, e.graph.states[i]) for i in res.starts} == set(starts)
        assert res.properties == as_props(verdicts), (res.name, r)
        assert {where(system, e.graph.states[i]) for i in res.ends} == set(ends), (res.name, r)
        # the corollary, on both sides: robust or resilient implies not fragile
        for p in (res.properties, as_props(verdicts)):
            assert not ((p.robust or p.resilient) and p.fragile)
    props = e.result.properties
    for res in e.result.missions:
        event(f"mission verdicts {res.properties.as_dict()}")
    event(f"{len(r.missions)} missions, second without start: {len(r.missions) > 1 and r.missions[1].start is None}")
    event(f"triggered hazards: {any(h.triggers for h in r.system.hazards)}")
    assert props.fragile == any(v.fragile for _, v, _ in expected)
    assert props.robust == all(v.robust for _, v, _ in expected)
    assert props.resilient == all(v.resilient for _, v, _ in expected)
    # a witness names a plan that really has the property it claims
    edge_of = {(e_.source, e_.action, e_.target): k for k, e_ in enumerate(r.system.edges)}
    for w in e.result.witnesses:
        if w.kind is WitnessKind.NO_PLAN:
            continue
        ms = r.missions[int(w.mission[1:])]
        acts = [system.ground.actions[a] for a in w.plan]
        plan = tuple(edge_of[(int(a.args[0][1:]), a.schema, int(a.args[1][1:]))] for a in acts)
        start = where(system, w.start)
        assert plan in oracle.plans(r.system, start, ms.goal, len(plan))
        v = oracle.classify_plan(r.system, start, plan, ms.goal, ms.active)
        expect = {WitnessKind.ROBUST_PLAN: v.robust, WitnessKind.ALL_PLANS_FRAGILE: v.fragile,
                  WitnessKind.NO_ROBUST_PLAN: not v.robust, WitnessKind.NON_RESILIENT_PLAN: not v.resilient}
        assert expect[w.kind], (w, r)
    # one plan of the first mission, classified both ways
    first = r.missions[0]
    every = oracle.plans(r.system, first.start, first.goal, 2 * r.system.n - 1)
    if not every:
        return
    plan = every[r.plan_choice % len(every)]
    g = system.ground
    steps = [g.action_index[(r.system.edges[k].action, (f"s{r.system.edges[k].source}",
                                                        f"s{r.system.edges[k].target}"))] for k in plan]
    goal = g.condition(system.missions[0].goal)
    cor = can_reach(e.graph, goal)
    got = classify_plan(g, system.start_state(system.missions[0], system.visible_only()), steps, goal,
                        first.active, lambda t: bool(cor[e.graph.ids[t]]), hazard_generator(g, first.active))
    want = oracle.classify_plan(r.system, first.start, plan, first.goal, first.active)
    assert got.properties == as_props(want), (plan, r)
    assert not (got.properties.robust and got.properties.fragile)
    assert got.properties.resilient == (not got.properties.fragile)
