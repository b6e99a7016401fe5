"""The resilient routes' outcome graphs kept for a game memo (agent/routes.py): a complete graph
answers for every state in it, one the state limit cut only for the state it was explored
from, a belief with other static facts is another graph, and at most GRAPHS_KEPT are kept."""

from __future__ import annotations

from antifragile_pddl.agent import routes
from antifragile_pddl.agent.game import load
from antifragile_pddl.agent.routes import ResilientRoutes
from antifragile_pddl.pddl import model as m
from antifragile_pddl.pddl.semantics import Semantics

from conftest import ROOT

ZOO = ROOT / "tests" / "domains" / "zoo" / "two_surfaces"  # glue and tar catch half the time: chance outcomes
GOAL = m.Atom("at", ("c4_0",))


def start():
    sc = load(str(ZOO / "domain.pddl"), str(ZOO / "scenario.toml"))
    state = frozenset(a for a in sc.problem.init if isinstance(a, m.Atom))
    return sc, ResilientRoutes(sc.authored, sc.problem), state, sc.authored.initially_visible()


def after_first_step(sc, state, plan):
    step = plan.steps[0]
    return Semantics(sc.authored.domain, sc.problem).apply(step.action, step.args, state).state


def test_a_complete_graph_answers_for_every_state_in_it():
    sc, r, s0, visible = start()
    plan = r.route(s0, GOAL, visible)
    assert plan is not None and len(r._graphs) == 1 and r._graphs[0].graph.complete
    s1 = after_first_step(sc, s0, plan)
    assert r.route(s1, GOAL, visible).steps == plan.steps[1:]
    assert len(r._graphs) == 1  # the same graph


def test_a_cut_graph_answers_only_for_its_start_and_other_static_facts_are_another_graph(monkeypatch):
    sc, r, s0, visible = start()
    full = ResilientRoutes(sc.authored, sc.problem)
    monkeypatch.setattr(routes, "STATE_LIMIT", 6)
    plan = r.route(s0, m.Atom("at", ("c1_0",)), visible)
    assert not r._graphs[0].graph.complete
    again = r.route(s0, m.Atom("at", ("c1_0",)), visible)
    assert again == plan and len(r._graphs) == 1  # its own start: the same graph
    s1 = Semantics(sc.authored.domain, sc.problem).apply("move", ("c0_0", "c0_1"), s0).state
    r.route(s1, m.Atom("at", ("c1_0",)), visible)
    assert len(r._graphs) == 2 and r._graphs[1].start >= s1  # explored anew from there
    monkeypatch.setattr(routes, "STATE_LIMIT", 200_000)
    full.route(s0, GOAL, visible)
    glue = s0 | {m.Atom("glue", ("c3_0",))}  # a spill inferred: another graph
    full.route(glue, GOAL, visible)
    assert len(full._graphs) == 2 and full._graphs[1].key != full._graphs[0].key


def test_at_most_graphs_kept(monkeypatch):
    monkeypatch.setattr(routes, "GRAPHS_KEPT", 2)
    _, r, s0, visible = start()
    for x in range(3):
        r.route(s0, m.Atom("at", (f"c{x}_2",)), visible)
    assert [e.key[0] for e in r._graphs] == [m.Atom("at", ("c1_2",)), m.Atom("at", ("c2_2",))]
