"""The resilient routes' outcome graphs kept for the games of a memo (agent/routes.py): a game
reuses the graph it last used for the same question; from the memo, a complete graph
answers for every state in it, one the state limit cut only for the state it was explored
from; a belief with other static facts is another graph; at most GRAPHS_KEPT are kept."""

from __future__ import annotations

from antifragile_pddl.agent import routes
from antifragile_pddl.agent.game import load
from antifragile_pddl.agent.routes import ResilientRoutes
from antifragile_pddl.pddl import model as m
from antifragile_pddl.pddl.semantics import Semantics
from antifragile_pddl.planning.plans import Step

from conftest import ROOT

ZOO = ROOT / "tests" / "domains" / "zoo" / "two_surfaces"  # glue and tar catch half the time: chance outcomes
GOAL, NEAR = m.Atom("at", ("c4_0",)), m.Atom("at", ("c1_0",))


def start():
    sc = load(str(ZOO / "domain.pddl"), str(ZOO / "scenario.toml"))
    state = frozenset(a for a in sc.problem.init if isinstance(a, m.Atom))
    return sc, ResilientRoutes(sc.authored, sc.problem), state, sc.authored.initially_visible()


def moved(sc, state, step):
    return Semantics(sc.authored.domain, sc.problem).apply(step.action, step.args, state).state


def test_a_complete_graph_answers_for_every_state_in_it_in_every_game():
    sc, kept, s0, visible = start()
    game = kept.for_game()
    plan = game.route(s0, GOAL, visible)
    assert plan is not None and len(kept._graphs) == 1 and kept._graphs[0].graph.complete
    s1 = moved(sc, s0, plan.steps[0])
    assert game.route(s1, GOAL, visible).steps == plan.steps[1:]
    assert kept.for_game().route(s1, GOAL, visible).steps == plan.steps[1:]  # another game
    assert len(kept._graphs) == 1  # the same graph


def test_a_cut_graph_answers_in_its_own_game_and_elsewhere_only_for_its_start(monkeypatch):
    sc, kept, s0, visible = start()
    monkeypatch.setattr(routes, "STATE_LIMIT", 6)
    game = kept.for_game()
    first = game.route(s0, NEAR, visible)
    assert not kept._graphs[0].graph.complete
    s1 = moved(sc, s0, Step("move", ("c0_0", "c0_1")))
    assert kept._graphs[0].id_of(s1 | {m.Atom(v) for v in visible}) is not None  # in the cut graph
    game.route(s1, NEAR, visible)
    assert len(kept._graphs) == 1  # the game's own graph
    other = kept.for_game()
    assert other.route(s0, NEAR, visible) == first and len(kept._graphs) == 1  # its start: the same graph
    other = kept.for_game()
    other.route(s1, NEAR, visible)
    assert len(kept._graphs) == 2 and kept._graphs[1].start >= s1  # a fresh game explores from there


def test_other_static_facts_are_another_graph_and_at_most_graphs_kept(monkeypatch):
    _, kept, s0, visible = start()
    game = kept.for_game()
    game.route(s0, GOAL, visible)
    game.route(s0 | {m.Atom("glue", ("c3_0",))}, GOAL, visible)  # a spill inferred
    assert len(kept._graphs) == 2 and kept._graphs[1].key != kept._graphs[0].key
    monkeypatch.setattr(routes, "GRAPHS_KEPT", 2)
    for x in range(3):
        game.route(s0, m.Atom("at", (f"c{x}_2",)), visible)
    assert [e.key[0] for e in kept._graphs] == [m.Atom("at", ("c1_2",)), m.Atom("at", ("c2_2",))]
