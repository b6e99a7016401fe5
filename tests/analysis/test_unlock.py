"""Minimal unlock sets: the exact subset search and the planner-based method (real Fast Downward).

Both methods must agree wherever both run; on the warehouse and the robot case
study the answers are also known by hand.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from antifragile_pddl.analysis import unlock as ul
from antifragile_pddl.analysis.verdicts import Verdict
from antifragile_pddl.analysis.evaluate import Evaluations, evaluate
from antifragile_pddl.analysis.system import HazardKnowledge, System, from_problem, from_scenario
from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.pddl.reader import read_problem
from antifragile_pddl.authoring.scenario import read_scenario
from conftest import ROOT
from test_classify import system_of

ROBOT_DOMAIN = ROOT / "domains/robot/domain.pddl"
ROBOT_SCENARIO = ROOT / "problems/robot/scenario.toml"

HIDDEN = """\
;@ (:visible move)
;@ (:hidden (drive :cost 2))
;@ (:empowering (get-car :makes-visible (drive)))
;@ (:hazard push :parameters (?a ?b - place) :triggers (move)
;@   :source (and (at ?a) (pit ?a ?b)) :effect (and (not (at ?a)) (at ?b)))
"""
HIDDEN_DOMAIN = """\
{declarations}
(define (domain places)
  (:requirements :strips :typing)
  (:types place)
  (:predicates (at ?p - place) (road ?a ?b - place) (lane ?a ?b - place)
               (risky ?p - place) (pit ?a ?b - place) (car) (wings))
  (:action move :parameters (?a ?b - place)
    :precondition (and (at ?a) (road ?a ?b)) :effect (and (not (at ?a)) (at ?b)))
  (:action drive :parameters (?a ?b - place)
    :precondition (and (at ?a) (lane ?a ?b) (car)) :effect (and (not (at ?a)) (at ?b)))
  (:action fly :parameters (?a ?b - place)
    :precondition (and (at ?a) (road ?b ?a)) :effect (and (not (at ?a)) (at ?b)))
  (:action get-car :parameters () :precondition (and) :effect (car))
  (:action get-wings :parameters () :precondition (and) :effect (wings)))
"""
TWO_HIDDEN = HIDDEN.replace(";@ (:hidden (drive :cost 2))", ";@ (:hidden (drive :cost 2) (fly :cost 1))").replace(
    ";@ (:empowering (get-car :makes-visible (drive)))",
    ";@ (:empowering (get-car :makes-visible (drive)) (get-wings :makes-visible (fly)))")


def warehouse() -> System:
    authored = read_authored(ROOT / "domains/warehouse/domain.pddl")
    problem = read_problem(ROOT / "problems/warehouse/p01.pddl", authored.domain)
    return from_problem(authored, problem, "p01")


def both(system: System) -> tuple[tuple[ul.Unlock, ul.Unlock], tuple[ul.Unlock, ul.Unlock]]:
    exact = ul.exact(system)
    planner = (ul.planner_robust(system), ul.planner_resilient(system))
    return exact, planner


def assert_agree(exact: tuple[ul.Unlock, ul.Unlock], planner: tuple[ul.Unlock, ul.Unlock]) -> None:
    for e, p in zip(exact, planner):
        assert e.proven and p.proven, (e, p)
        assert e.hidden == p.hidden, (e, p)
        assert e.support_cost == p.support_cost and e.empowering == p.empowering


def test_warehouse_minimal_unlock_sets_by_both_methods():
    exact, planner = both(warehouse())
    robust, resilient = exact
    # the aisle (crawl) avoids the wet patch; the door (push-through) is cheaper but the long way
    # passes the wet patch, where a skid only sends the robot back along the road
    assert (robust.hidden, robust.empowering, robust.support_cost) == (("crawl",), ("lower-chassis",), 4)
    assert (resilient.hidden, resilient.empowering, resilient.support_cost) == (
        ("push-through",), ("extend-arm",), 3)
    assert robust.properties.robust and resilient.properties.resilient and not resilient.properties.robust
    assert_agree(exact, planner)


@pytest.mark.parametrize("init,expected", [
    # the lane avoids the trap at mid: drive makes it robust; a push at mid sends the robot back
    ("(road start mid) (road mid goal) (lane start goal) (pit mid start)", (("drive",), ())),
    # a trap without escape on the road: drive avoids it (robust), but the plan by the road stays
    # a plan, and a fragile one, whatever is unlocked: no set makes every plan resilient
    ("(road start mid) (road mid goal) (lane start goal) (pit mid dead)", (("drive",), None)),
    # the trap's victim can drive on: drive makes it resilient, but nothing avoids the trap
    ("(road start mid) (road mid goal) (lane dead goal) (pit mid dead)", (None, ("drive",))),
    # no trap: nothing to unlock
    ("(road start mid) (road mid goal) (lane start goal)", ((), ())),
    # the lane leads into the trap too: no set helps robustness; resilience neither
    ("(road start mid) (road mid goal) (lane start mid) (pit mid dead)", (None, None)),
])
def test_both_methods_agree_on_hand_built_systems(init, expected):
    s = system_of(init, declarations=HIDDEN, domain=HIDDEN_DOMAIN)
    exact, planner = both(s)
    assert (exact[0].hidden, exact[1].hidden) == expected
    assert_agree(exact, planner)


def test_cardinality_first_then_support_cost():
    # fly (cost 1 + its empowering action 1) and drive (2 + 1) both avoid the trap; fly is cheaper,
    # and unlocking both is never minimal
    s = system_of("(road start mid) (road mid goal) (lane start goal) (road goal start) (pit mid dead)",
                  declarations=TWO_HIDDEN, domain=HIDDEN_DOMAIN)
    exact, planner = both(s)
    assert exact[0].hidden == ("fly",) and exact[0].support_cost == 2
    assert [tuple(sorted(u)) for u in ul.order(s, s.unlockable())] == [(), ("fly",), ("drive",), ("drive", "fly")]
    assert_agree(exact, planner)


def robot(knowledge: HazardKnowledge = HazardKnowledge.ALL) -> System:
    return from_scenario(read_scenario(ROBOT_SCENARIO), knowledge)


def test_robot_case_study_visible_only_is_fragile_to_the_oil():
    s = robot()
    e = evaluate(s, s.visible_only())
    props = e.result.properties
    assert (props.fragile, props.robust, props.resilient) == (True, False, False)
    first = e.result.missions[0]
    assert first.properties.fragile  # the first goal sequence: every plan can slip on the spill
    w = next(w for w in first.witnesses if w.kind.value == "all-plans-fragile")
    assert s.ground.hazards[w.hazard].schema == "oil-slip" and w.recoverable is False
    # off-centre after the slip, MOVE is impossible and TURN cannot centre the robot
    assert "(fine-pos mid)" not in s.ground.show(w.consequence)
    # the agent does not know the oil: for its knowledge the visible system is not fragile
    k = robot(HazardKnowledge.KNOWN)
    assert evaluate(k, k.visible_only()).result.properties.fragile is False


def test_robot_case_study_unlock_is_the_small_move_with_the_fine_sensors():
    s = robot()
    exact, planner = both(s)
    for u in exact:
        # small-move crosses the oil without slipping and re-centres after a slip; TURN is
        # visible, so small-turn is never needed: it is not in the minimum
        assert u.proven and u.hidden == ("small-move",) and u.empowering == ("enable-fine-sensors",)
        assert u.support_cost == 5
    for e, p in zip(exact, planner):
        assert p.hidden == e.hidden
        # missions 2 and 4 start where the previous one ends, which the planner cannot enumerate
        assert not p.proven or p.target is Verdict.RESILIENT


AVOIDABLE = """
. . . . .
. # # # .
. o o o .
"""
CORRIDOR = """
. . . . .
# o o # #
. . . . .
"""


def grid_system(tmp_path: Path, drawing: str) -> System:
    """The robot domain on a map drawn in text (o: oil, known), from the south-west corner
    facing north to the north-east corner."""
    from antifragile_pddl.authoring import robot_grid as rg
    from antifragile_pddl.pddl import model as m
    from antifragile_pddl.pddl.writer import write_problem

    authored = read_authored(ROBOT_DOMAIN)
    grid = rg.GridMap.parse(drawing)
    goal = m.Atom("at", (rg.cell(grid.width - 1, grid.height - 1),))
    prob = rg.problem("map", grid, (0, 0), "north", goal, known_surfaces=True)
    path = tmp_path / "map.pddl"
    path.write_text(write_problem(prob, authored.domain))
    return from_problem(authored, read_problem(path, authored.domain), str(path))


def test_robot_oil_that_can_be_avoided_is_robust_but_not_resilient(tmp_path):
    s = grid_system(tmp_path, AVOIDABLE)
    props = evaluate(s, s.visible_only()).result.properties
    assert (props.fragile, props.robust, props.resilient) == (False, True, False)
    exact, planner = both(s)
    assert exact[0].hidden == () and exact[1].hidden == ("small-move",)
    assert_agree(exact, planner)


def test_robot_visible_only_is_fragile_when_the_oil_cannot_be_avoided(tmp_path):
    s = grid_system(tmp_path, CORRIDOR)
    e = evaluate(s, s.visible_only())
    assert e.result.properties.fragile and not e.result.properties.robust
    exact, planner = both(s)
    # small steps do not slip: with them the robot crosses the oil robustly, and recovers from slips
    assert exact[0].hidden == ("small-move",) and exact[1].hidden == ("small-move",)
    assert exact[0].empowering == ("enable-fine-sensors",)
    assert_agree(exact, planner)


def test_exact_search_gives_up_past_its_budget_without_claiming_a_minimum():
    s = system_of("(road start mid) (road mid goal) (lane start goal) (road goal start) (pit mid dead)",
                  declarations=TWO_HIDDEN, domain=HIDDEN_DOMAIN)
    robust, resilient = ul.exact(s, budget=1)
    assert robust.hidden is None and not robust.proven and "gave up" in robust.note


def test_exact_search_stops_at_the_state_limit():
    assert ul.exact(warehouse(), Evaluations(warehouse(), limit=3)) is None
