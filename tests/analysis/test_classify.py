"""Plan and system classification on hand-built systems whose verdicts are known by hand.

Each system is a robot on a few places joined by one-way roads; hazards push it
somewhere else.  They pin down the independence of robustness and resilience,
the conventions for triggered hazards (the next action of a plan, plans that
revisit states, the goal state), witnesses and the networkx views.
"""

from __future__ import annotations

import pytest

from antifragile_pddl.analysis.verdicts import WitnessKind, can_reach, classify_mission
from antifragile_pddl.analysis.evaluate import evaluate
from antifragile_pddl.analysis.graph import explore
from antifragile_pddl.analysis.system import System, from_problem
from antifragile_pddl.authoring.declarations import parse_authored
from antifragile_pddl.pddl.reader import parse_problem
from antifragile_pddl.pddl.sexpr import Source

DOMAIN = """\
{declarations}
(define (domain places)
  (:requirements :strips :typing)
  (:types place)
  (:predicates (at ?p - place) (road ?a ?b - place) (lane ?a ?b - place)
               (risky ?p - place) (pit ?a ?b - place))
  (:action move :parameters (?a ?b - place)
    :precondition (and (at ?a) (road ?a ?b)) :effect (and (not (at ?a)) (at ?b)))
  (:action drive :parameters (?a ?b - place)
    :precondition (and (at ?a) (lane ?a ?b)) :effect (and (not (at ?a)) (at ?b))))
"""

PUSH = """;@ (:hazard push :parameters (?a ?b - place){triggers}
;@   :source (and (at ?a) (pit ?a ?b)) :effect (and (not (at ?a)) (at ?b)))"""


def system_of(init: str, goal: str = "(at goal)", triggers: str | None = None,
              declarations: str | None = None, domain: str = DOMAIN) -> System:
    """A system over the places domain; ``init`` lists roads, lanes and pits (hazard push)."""
    trig = f" :triggers ({triggers})" if triggers else ""
    decl = PUSH.format(triggers=trig) if declarations is None else declarations
    authored = parse_authored(Source("places.pddl", domain.format(declarations=decl)))
    places = "start safe risky mid goal x dead"
    problem = parse_problem(Source("places-p.pddl", f"""(define (problem p) (:domain places)
      (:objects {places} - place) (:init (at start) {init}) (:goal {goal}))"""), authored.domain)
    return from_problem(authored, problem, "places-p.pddl")


def verdicts(system: System):
    e = evaluate(system, system.visible_only())
    assert e.complete
    return e.result.properties, e


def kinds(e) -> set[WitnessKind]:
    return {w.kind for w in e.result.witnesses}


def where(system: System, state: int) -> list[str]:
    """The state's atoms without the visibility predicates."""
    return [a for a in system.ground.show(state) if not a.startswith("(visible-")]


def plan_text(system: System, w) -> list[str]:
    return [str(system.ground.actions[a]) for a in w.plan]


def test_robust_but_not_resilient():
    # a safe way and a risky way; on the risky one a hazard throws the robot into a dead end
    s = system_of("(road start safe) (road safe goal) (road start risky) (road risky goal) (pit risky dead)")
    props, e = verdicts(s)
    assert (props.fragile, props.robust, props.resilient) == (False, True, False)
    robust = next(w for w in e.result.witnesses if w.kind is WitnessKind.ROBUST_PLAN)
    assert plan_text(s, robust) == ["(move start safe)", "(move safe goal)"]
    bad = next(w for w in e.result.witnesses if w.kind is WitnessKind.NON_RESILIENT_PLAN)
    assert plan_text(s, bad) == ["(move start risky)", "(move risky goal)"]
    assert where(s, bad.state) == ["(at risky)"] and where(s, bad.consequence) == ["(at dead)"]
    assert bad.recoverable is False and bad.position == 1


def test_resilient_but_not_robust():
    # the only way passes a hazard source, but the hazard only pushes the robot back to the start
    s = system_of("(road start mid) (road mid goal) (pit mid start)")
    props, e = verdicts(s)
    assert (props.fragile, props.robust, props.resilient) == (False, False, True)
    w = next(w for w in e.result.witnesses if w.kind is WitnessKind.NO_ROBUST_PLAN)
    assert where(s, w.state) == ["(at mid)"] and w.recoverable is True


def test_fragile_when_every_plan_meets_a_fatal_hazard():
    s = system_of("(road start mid) (road mid goal) (road start risky) (road risky goal) "
                  "(pit mid dead) (pit risky dead)")
    props, e = verdicts(s)
    assert (props.fragile, props.robust, props.resilient) == (True, False, False)
    w = next(w for w in e.result.witnesses if w.kind is WitnessKind.ALL_PLANS_FRAGILE)
    assert w.recoverable is False and where(s, w.consequence) == ["(at dead)"]


def test_no_plan_at_all_is_fragile_and_not_resilient():
    s = system_of("(road start mid)")
    props, e = verdicts(s)
    assert (props.fragile, props.robust, props.resilient) == (True, False, False)
    assert kinds(e) == {WitnessKind.NO_PLAN}


def test_a_triggered_hazard_counts_only_for_its_triggers():
    # the pit at mid strikes only on 'drive'; the plan leaves mid by 'move'
    s = system_of("(road start mid) (road mid goal) (lane mid goal) (pit mid dead)", triggers="drive")
    props, _ = verdicts(s)
    assert (props.fragile, props.robust, props.resilient) == (False, True, False)
    # with the drive lane gone no plan can trigger it: robust and resilient
    s = system_of("(road start mid) (road mid goal) (pit mid dead)", triggers="drive")
    props, e = verdicts(s)
    assert (props.fragile, props.robust, props.resilient) == (False, True, True)
    assert e.graph.n_hazards == 0  # never recorded where no trigger is applicable


def test_a_triggered_hazard_at_the_goal_does_not_count_when_the_plan_ends_there():
    s = system_of("(road start goal) (pit goal dead)", triggers="move")
    props, _ = verdicts(s)
    assert (props.fragile, props.robust, props.resilient) == (False, True, True)


def test_an_unrestricted_hazard_at_the_goal_counts_at_the_end():
    s = system_of("(road start goal) (pit goal dead)")
    props, e = verdicts(s)
    assert (props.fragile, props.robust, props.resilient) == (True, False, False)
    w = next(w for w in e.result.witnesses if w.kind is WitnessKind.ALL_PLANS_FRAGILE)
    assert w.action is None and w.position == 1  # at the end of the plan


def test_plans_that_revisit_the_goal_and_leave_it_by_a_trigger():
    # start -> goal is robust; start -> goal -> x -> goal leaves the goal by 'move', which
    # triggers the fatal pit there: the system is robust but not every plan is resilient
    s = system_of("(road start goal) (road goal x) (road x goal) (pit goal dead)", triggers="move")
    props, e = verdicts(s)
    assert (props.fragile, props.robust, props.resilient) == (False, True, False)
    bad = next(w for w in e.result.witnesses if w.kind is WitnessKind.NON_RESILIENT_PLAN)
    assert plan_text(s, bad) == ["(move start goal)", "(move goal x)", "(move x goal)"]
    assert str(s.ground.actions[bad.action]) == "(move goal x)"


def test_a_loop_through_a_hazard_is_avoidable():
    # a detour loop through the risky place is a plan too (plans may revisit states)
    s = system_of("(road start goal) (road start risky) (road risky start) (pit risky dead)")
    props, e = verdicts(s)
    assert (props.fragile, props.robust, props.resilient) == (False, True, False)
    bad = next(w for w in e.result.witnesses if w.kind is WitnessKind.NON_RESILIENT_PLAN)
    assert plan_text(s, bad) == ["(move start risky)", "(move risky start)", "(move start goal)"]


def test_the_corollary_on_every_hand_built_system():
    for init, trig in [("(road start safe) (road safe goal) (road start risky) (road risky goal) "
                        "(pit risky dead)", None), ("(road start mid) (road mid goal) (pit mid start)", None),
                       ("(road start goal) (pit goal dead)", None), ("(road start goal) (pit goal x)", "move")]:
        props, _ = verdicts(system_of(init, triggers=trig))
        assert not ((props.robust or props.resilient) and props.fragile)


def test_networkx_views_agree_with_the_arrays():
    import networkx as nx

    s = system_of("(road start mid) (road mid goal) (lane mid goal) (road goal x) (pit mid start)")
    e = evaluate(s, s.visible_only())
    graph = e.graph
    dg, hg = graph.digraph(), graph.hazard_digraph()
    assert dg.number_of_nodes() == len(graph) == hg.number_of_nodes()
    labels = {lab for _, _, d in dg.edges(data=True) for lab in d["actions"]}
    assert labels == {"(move start mid)", "(move mid goal)", "(drive mid goal)", "(move goal x)"}
    both = [d["actions"] for _, _, d in dg.edges(data=True) if len(d["actions"]) == 2]
    assert both and sorted(both[0]) == ["(drive mid goal)", "(move mid goal)"]  # two actions, one edge
    assert [d["hazards"][0][0] for _, _, d in hg.edges(data=True)] == ["push(mid start)"]
    goal = s.ground.condition(s.missions[0].goal)
    cor = can_reach(graph, goal)
    goals = [i for i in dg if goal.holds(graph.states[i])]
    for i in dg:
        assert bool(cor[i]) == any(nx.has_path(dg, i, t) for t in goals)


def test_an_incomplete_graph_decides_nothing():
    s = system_of("(road start mid) (road mid goal) (road goal x)")
    g = s.ground
    start = s.start_state(s.missions[0], s.visible_only())
    graph = explore(g, s.visible_only().actions, [start], frozenset(), limit=1)
    assert not graph.complete and graph.expanded < len(graph)
    with pytest.raises(ValueError):
        classify_mission(graph, "m", g.condition(s.missions[0].goal), [0], frozenset())
