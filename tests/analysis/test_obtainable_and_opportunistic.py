"""What the agent can obtain itself, and what hazards give it (SPEC section 2, paper "Knowledge").

Visibility predicates become true only through empowering actions or hazards, and
Act_v follows the visibility of the current state: the analysis must read the paper
the same way the agent does.
"""

from __future__ import annotations

import json

from dataclasses import replace

from antifragile_pddl.analysis import unlock as ul
from antifragile_pddl.analysis.evaluate import Evaluations, evaluate
from antifragile_pddl.analysis.planned import compiled
from antifragile_pddl.analysis.system import from_problem, from_scenario
from antifragile_pddl.analysis.verdicts import Verdict
from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.authoring.scenario import read_scenario
from antifragile_pddl.pddl import model as m
from antifragile_pddl.pddl.reader import read_problem
from conftest import ROOT, afplan

UNOBTAINABLE = ROOT / "tests/domains/unobtainable"
GAIN = ROOT / "tests/domains/opportunistic_gain"
STRANDING = ROOT / "tests/domains/stranding"


def unobtainable(problem: str = "problem.pddl"):
    authored = read_authored(UNOBTAINABLE / "domain.pddl")
    return from_problem(authored, read_problem(UNOBTAINABLE / problem, authored.domain), problem)


def classify_json(*args: str):
    proc = afplan("classify", *args, "--json")
    return proc, (json.loads(proc.stdout) if proc.stdout.strip() else None)


# ---------------------------------------------------------------- task 1: obtainable unlock sets


def test_an_unlock_set_whose_empowering_action_is_unreachable_is_not_obtainable():
    s = unobtainable()
    robust, resilient = ul.exact(s)
    # design time: granting crawl (visible from the start) avoids the hole: robust
    assert robust.hidden == ("crawl",) and robust.verified and robust.proven
    # but kneel needs the mat, and no road leads there: the agent never makes crawl visible
    assert robust.obtainable is False
    assert robust.obtainable_hidden is None and robust.obtainable_proven
    assert ul.obtainable(s, frozenset({"crawl"}), Evaluations(s), Verdict.ROBUST) is False
    assert resilient.hidden is None and resilient.proven


def test_the_same_set_is_obtainable_when_a_road_leads_to_the_mat():
    s = unobtainable("reachable.pddl")
    robust, _ = ul.exact(s)
    assert robust.hidden == ("crawl",) and robust.obtainable is True
    assert robust.obtainable_hidden == ("crawl",) and robust.obtainable_proven


def test_the_planner_decides_obtainability_past_the_state_limit():
    for problem, expected in (("problem.pddl", False), ("reachable.pddl", True)):
        s = unobtainable(problem)
        assert ul.obtainable(s, frozenset({"crawl"}), Evaluations(s, limit=0), Verdict.ROBUST) is expected


def test_classify_antifragile_only_by_what_the_agent_can_obtain():
    proc, out = classify_json(str(UNOBTAINABLE / "domain.pddl"), "--problem", str(UNOBTAINABLE / "problem.pddl"),
                              "--no-plan")
    assert out["visible"]["fragile"] is True
    assert out["min_unlock_robust"] == ["crawl"]  # the design-time answer stays
    assert out["unlock"]["robust"]["obtainable"] is False
    assert out["unlock"]["robust"]["obtainable_hidden"] is None
    assert out["antifragile_by_design"] is True
    assert out["antifragile"] is False and out["pathological"] is True
    assert proc.returncode == 1, proc.stderr
    text = afplan("classify", str(UNOBTAINABLE / "domain.pddl"), "--problem",
                  str(UNOBTAINABLE / "problem.pddl"), "--no-plan")
    assert "the agent can obtain it itself: no" in text.stdout
    assert "antifragile: no: fragile, and the agent cannot obtain" in text.stdout
    proc, out = classify_json(str(UNOBTAINABLE / "domain.pddl"), "--problem",
                              str(UNOBTAINABLE / "reachable.pddl"), "--no-plan")
    assert proc.returncode == 0 and out["antifragile"] is True
    assert out["unlock"]["robust"]["obtainable"] is True


# ---------------------------------------------------------------- obtainable only if usable


def stranding(problem: str = "problem.pddl"):
    authored = read_authored(STRANDING / "domain.pddl")
    return from_problem(authored, read_problem(STRANDING / problem, authored.domain), problem)


def test_an_unlock_set_whose_obtaining_strands_the_agent_is_not_obtainable():
    s = stranding()
    ev = Evaluations(s)
    robust, resilient = ul.exact(s, ev)
    assert robust.hidden == ("crawl",) and robust.verified and robust.proven  # granted, crawl avoids the hole
    # the agent can make crawl visible: kneeling on the pad, at the end of the one-way road ...
    own = ev(s.obtaining(frozenset({"crawl"})))
    visible_crawl = s.ground.condition(m.Atom("visible-crawl"))
    assert any(visible_crawl.holds(x) for x in own.graph.states)
    # ... but from the pad neither a road nor a lane leads on: it can never use it
    assert robust.obtainable is False and robust.obtainable_hidden is None and robust.obtainable_proven
    assert resilient.hidden is None and resilient.proven


def test_the_same_set_is_obtainable_when_a_way_leads_back_from_the_pad():
    s = stranding("usable.pddl")
    robust, _ = ul.exact(s)
    assert robust.hidden == ("crawl",) and robust.obtainable is True
    assert robust.obtainable_hidden == ("crawl",) and robust.obtainable_proven


def test_the_planner_asks_for_the_goal_and_the_visibility_at_once():
    # past the state limit: one task per mission, the mission goal and visible-crawl together
    for problem, expected in (("problem.pddl", False), ("usable.pddl", True)):
        s = stranding(problem)
        assert ul.obtainable(s, frozenset({"crawl"}), Evaluations(s, limit=0), Verdict.ROBUST) is expected
        u = ul.with_obtainable(ul.planner_robust(s), s, Evaluations(s, limit=0), None)
        assert u.hidden == ("crawl",) and u.obtainable is expected


def test_a_planner_no_proves_nothing_when_an_action_clears_the_visibility():
    s = stranding()
    choice = s.obtaining(frozenset({"crawl"}))
    task = compiled(s, choice, s.missions[0].start, m.conjoin(s.missions[0].goal, m.Atom("visible-crawl")))
    assert not ul.clears_visibility(task, ["visible-crawl"])  # the declarations let no action touch it
    moves = [a if a.name != "move" else replace(a, effect=m.combine_effects(
        a.effect, m.Delete(m.Atom("visible-crawl")))) for a in task.domain.actions]
    cleared = replace(task, domain=task.domain.with_actions(tuple(moves)))
    assert ul.clears_visibility(cleared, ["visible-crawl"])
    assert not ul.clears_visibility(cleared, ["visible-move"])


def test_only_the_missions_that_need_the_set_must_be_able_to_use_it():
    # a first mission that waits in the pit (robust and resilient: it needs nothing) cannot obtain
    # crawl, nor reach the goal from there; the mission to the goal needs crawl and can use it
    s = stranding("usable.pddl")
    home = s.missions[0]
    pit = replace(home, name="wait in the pit", goal=m.Atom("at", ("pit",)),
                  start=(home.start - {m.Atom("at", ("home",))}) | {m.Atom("at", ("pit",))})
    both = replace(s, missions=(pit, home))
    assert ul.needs(both, Verdict.ROBUST, Evaluations(both)) == (False, True)
    assert ul.obtainable(both, frozenset({"crawl"}), Evaluations(both), Verdict.ROBUST) is True
    # asked of the pit mission as well (past the state limit every mission needs it), it fails there
    assert ul.obtainable(both, frozenset({"crawl"}), Evaluations(both, limit=0), Verdict.ROBUST) is False


def test_classify_says_pathological_when_obtaining_the_set_strands_the_agent():
    domain = str(STRANDING / "domain.pddl")
    proc, out = classify_json(domain, "--scenario", str(STRANDING / "scenario.toml"), "--no-plan")
    assert proc.returncode == 1, proc.stderr
    assert out["visible"]["fragile"] is True and out["min_unlock_robust"] == ["crawl"]
    assert out["unlock"]["robust"]["obtainable"] is False and out["unlock"]["robust"]["obtainable_proven"]
    assert out["antifragile_by_design"] is True
    assert out["antifragile"] is False and out["pathological"] is True
    proc, out = classify_json(domain, "--scenario", str(STRANDING / "usable.toml"), "--no-plan")
    assert proc.returncode == 0, proc.stderr
    assert out["unlock"]["robust"]["obtainable"] is True and out["antifragile"] is True
    # the planner-based method says the same of its set; it searches no further sets, so where its
    # set strands the agent antifragility stays open (a larger set might be usable)
    for scenario, usable, code in (("scenario.toml", False, 3), ("usable.toml", True, 0)):
        proc, out = classify_json(domain, "--scenario", str(STRANDING / scenario), "--no-plan", "--unlock", "planner")
        assert proc.returncode == code, proc.stderr
        assert out["unlock"]["robust"]["method"] == "planner"
        assert out["unlock"]["robust"]["obtainable"] is usable
        assert out["antifragile"] is (True if usable else None)


def test_the_agent_keeps_the_promise_on_the_stranding_domain():
    # the fall sends the robot into the pit, whose only way out leads to the pad: where classify
    # says pathological the agent asks for external support, where it says antifragile it
    # kneels on the pad, crawls home and on to the goal
    domain = str(STRANDING / "domain.pddl")
    stranded = afplan("run", domain, "--scenario", str(STRANDING / "scenario.toml"))
    assert stranded.returncode == 1 and "0/1 missions achieved" in stranded.stdout
    assert "external support needed" in stranded.stdout
    usable = afplan("run", domain, "--scenario", str(STRANDING / "usable.toml"))
    assert usable.returncode == 0 and "1/1 missions achieved" in usable.stdout, usable.stdout
    assert "(kneel pad)" in usable.stdout and "(crawl pad home) (crawl home goal)" in usable.stdout


# ---------------------------------------------------------------- task 2: opportunistic gains


def gain():
    return from_scenario(read_scenario(GAIN / "scenario.toml"))


def test_a_hazard_that_makes_climb_visible_makes_the_visible_plan_resilient():
    s = gain()
    e = evaluate(s, s.visible_only())
    props = e.result.properties
    # the fall into the pit sets visible-climb; from the pit the robot climbs to the goal
    assert (props.fragile, props.robust, props.resilient) == (False, False, True)
    assert "climb" in s.visible_only().actions and "visible-climb" not in s.visible_only().visibility
    climbs = [e.graph.task.actions[a] for a in e.graph.edge_action]
    assert any(a.schema == "climb" for a in climbs)  # used where the hazard made it visible
    start = e.graph.states[e.graph.starts[0]]
    assert "(visible-climb)" not in s.ground.show(start)  # and nowhere else: not at the start


def test_without_the_gain_the_pit_would_be_fatal():
    # the same domain with the hazard not setting the visibility: the pit is a dead end
    text = (GAIN / "domain.pddl").read_text().replace("(at ?q) (visible-climb))", "(at ?q))")
    from antifragile_pddl.authoring.declarations import parse_authored
    from antifragile_pddl.pddl.sexpr import Source

    authored = parse_authored(Source("no-gain.pddl", text))
    s = from_problem(authored, read_problem(GAIN / "problem.pddl", authored.domain), "p")
    assert "climb" not in s.visible_only().actions
    props = evaluate(s, s.visible_only()).result.properties
    assert (props.fragile, props.robust, props.resilient) == (True, False, False)


def test_classify_says_resilient_for_the_opportunistic_gain():
    proc, out = classify_json(str(GAIN / "domain.pddl"), "--scenario", str(GAIN / "scenario.toml"))
    assert proc.returncode == 0, proc.stderr
    assert out["visible"] == {"fragile": False, "robust": False, "resilient": True}
    assert out["plan"]["resilient"] is True
    assert all(h["goal_reachable_from_consequence"] for h in out["plan"]["hazards_on_path"])


def test_the_scenarios_initial_visibility_is_the_analysis_start():
    s = gain()
    assert s.visible_only().visibility == frozenset({"visible-move"})
    from dataclasses import replace

    both = replace(s, initial_visibility=frozenset({"visible-move", "visible-climb"}))
    assert both.visible_only().visibility == frozenset({"visible-move", "visible-climb"})
