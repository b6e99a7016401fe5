"""FOND domains read as afplan domains: intended outcomes as actions, the others as bound hazards.

Reads every FOND benchmark domain in ../shared/benchmarks/fond (real files others
wrote); the small domains written here test the expansion rules and bad input.
"""

from __future__ import annotations

import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest

from antifragile_pddl.authoring.declarations import determinised, read_authored
from antifragile_pddl.authoring.fond import determinise, outcomes
from antifragile_pddl.authoring.scenario import problem_scenario
from antifragile_pddl.authoring.declarations_writer import write_authored
from antifragile_pddl.environment import Environment
from antifragile_pddl.errors import InputError
from antifragile_pddl.planning.plans import Step
from antifragile_pddl.pddl.writer import write_effect

FOND = Path(__file__).resolve().parents[3] / "shared" / "benchmarks" / "fond"
needs_fond = pytest.mark.skipif(not FOND.is_dir(), reason=f"the FOND benchmarks are absent ({FOND})")


def fond_domains() -> list[Path]:
    if not FOND.is_dir():
        return []
    return sorted(p for p in FOND.rglob("*.pddl") if "_results" not in p.parts
                  and (p.name in ("domain.pddl", "dom.pddl") or p.name.startswith("d0")
                       or p.name.endswith("-domain.pddl")))


def write(tmp_path: Path, name: str, text: str) -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


@needs_fond
@pytest.mark.parametrize("path", fond_domains(), ids=lambda p: str(p.relative_to(FOND)))
def test_every_fond_benchmark_domain_reads_and_its_text_reads_back_the_same(path, tmp_path):
    authored = read_authored(path)
    assert authored.hazards, "every FOND benchmark domain has some non-deterministic action"
    assert all(h.probability is not None and 0 < h.probability < 1 for h in authored.hazards)
    # each hazard strikes only when its own action is executed, with that action's arguments
    for h in authored.hazards:
        action = authored.domain.action(h.triggers[0])
        assert h.trigger_args == ((action.name, tuple(p.name for p in action.parameters)),)
        assert h.source == action.precondition
    again = read_authored(write(tmp_path, "determinised.pddl", write_authored(authored)))
    assert again.hazards == authored.hazards and again.domain.actions == authored.domain.actions


@needs_fond
def test_outcome_shares_follow_the_file():
    doors = read_authored(FOND / "doors" / "domain.pddl")
    shares = Counter(h.triggers[0] for h in doors.hazards)
    assert shares["move-forward-door-open"] == 3  # a oneof of four: three hazards of 1/4 each
    assert {h.probability for h in doors.hazards if h.triggers[0] == "move-forward-door-open"} == {0.25}
    tire = read_authored(FOND / "tireworld" / "domain.pddl")
    assert "(flattire)" in write_effect(tire.hazard("move-car-outcome-2").effect)
    assert "(flattire)" not in write_effect(tire.domain.action("move-car").effect)


COIN = """(define (domain coin)
  (:requirements :strips :non-deterministic)
  (:predicates (heads) (tails) (done) (bent))
  (:action flip :parameters () :precondition (and)
    :effect (and (not (done))
                 (oneof (and (heads) (not (tails))) (and (tails) (not (heads))))
                 (oneof (bent) (and))))
  (:action finish :parameters () :precondition (heads) :effect (done)))
"""


def test_oneof_distributes_over_and_and_nested_oneof_flattens():
    from antifragile_pddl.pddl.reader import parse_domain
    from antifragile_pddl.pddl.sexpr import Source

    domain = parse_domain(Source("coin.pddl", COIN))
    found = outcomes(domain.action("flip").effect, "flip")
    texts = [sorted(write_effect(x) for x in parts) for _, parts in found]
    assert texts == [["(bent)", "(heads)", "(not (done))", "(not (tails))"],
                     ["(heads)", "(not (done))", "(not (tails))"],
                     ["(bent)", "(not (done))", "(not (heads))", "(tails)"],
                     ["(not (done))", "(not (heads))", "(tails)"]]
    assert [float(p) for p, _ in found] == [0.25] * 4


def test_the_same_outcome_twice_is_one_outcome_with_both_shares():
    from antifragile_pddl.pddl.reader import parse_domain
    from antifragile_pddl.pddl.sexpr import Source

    text = COIN.replace("(oneof (bent) (and))", "(oneof (bent) (and) (bent))")
    found = outcomes(parse_domain(Source("coin.pddl", text)).action("flip").effect, "flip")
    assert [float(p) for p, _ in found] == [1 / 3, 1 / 6, 1 / 3, 1 / 6]


def test_intended_picks_an_outcome_and_the_others_become_hazards(tmp_path):
    path = write(tmp_path, "coin.pddl", COIN)
    first = read_authored(path)
    assert [h.name for h in first.hazards] == ["flip-outcome-2", "flip-outcome-3", "flip-outcome-4"]
    second = read_authored(path, {"flip": 3})
    assert [h.name for h in second.hazards] == ["flip-outcome-1", "flip-outcome-2", "flip-outcome-4"]
    assert "(tails)" in write_effect(second.domain.action("flip").effect)
    assert sum(h.probability for h in second.hazards) == pytest.approx(0.75)


@pytest.mark.parametrize("text, message", [
    (COIN.replace("(oneof (bent) (and))", "(oneof)"), "a 'oneof' with no outcomes"),
    (COIN.replace("(oneof (bent) (and))", "(oneof (bent) (and (done) (not (done))))"),
     "both adds and deletes (done)"),
    (COIN.replace("(oneof (bent) (and))", "(probabilistic 0.7 (bent) 0.6 (and))"), "sum to at most 1"),
])
def test_bad_fond_input_is_located(tmp_path, text, message):
    path = write(tmp_path, "coin.pddl", text)
    with pytest.raises(InputError) as e:
        read_authored(path)
    assert message in e.value.message and e.value.loc is not None and e.value.loc.line > 1


def test_intended_naming_no_outcome_is_refused(tmp_path):
    path = write(tmp_path, "coin.pddl", COIN)
    with pytest.raises(InputError, match="has 4 outcome"):
        read_authored(path, {"flip": 5})
    with pytest.raises(InputError, match="no non-deterministic action 'finish'"):
        read_authored(path, {"finish": 1})


UPPER = """(DEFINE (DOMAIN Coin)
  (:REQUIREMENTS :STRIPS :NON-DETERMINISTIC)
  (:PREDICATES (heads) (tails) (done))
  (:ACTION flip :PARAMETERS () :PRECONDITION (AND)
    :EFFECT (ONEOF (AND (heads) (NOT (tails))) (AND (tails) (NOT (heads))) (AND)))
  (:ACTION finish :PARAMETERS () :PRECONDITION (AND (heads) (NOT (done))) :EFFECT (done)))
"""


def test_uppercase_keywords_undeclared_negative_preconditions_and_no_objects(tmp_path):
    domain = write(tmp_path, "d.pddl", UPPER)
    problem = write(tmp_path, "p.pddl", "(DEFINE (PROBLEM c1) (:DOMAIN coin) (:INIT (tails)) (:GOAL (done)))\n")
    authored = read_authored(domain)
    assert ":negative-preconditions" in authored.domain.requirements
    assert ":non-deterministic" not in authored.domain.requirements
    scenario = problem_scenario(authored, problem)
    assert scenario.missions[0].name == "c1"


TIRE = """(define (domain tire)
  (:requirements :typing :strips :non-deterministic)
  (:types location)
  (:predicates (vehicle-at ?l - location) (road ?a ?b - location) (flattire))
  (:action move-car :parameters (?from ?to - location)
    :precondition (and (vehicle-at ?from) (road ?from ?to) (not (flattire)))
    :effect (oneof (and (vehicle-at ?to) (not (vehicle-at ?from)))
                   (and (vehicle-at ?to) (not (vehicle-at ?from)) (flattire)))))
"""
TIRE_PROBLEM = """(define (problem star) (:domain tire) (:objects a b c d - location)
  (:init (vehicle-at a) (road a b) (road a c) (road a d)) (:goal (vehicle-at b)))
"""


def test_the_environment_strikes_only_in_the_executed_grounding_with_the_files_odds(tmp_path):
    authored = read_authored(write(tmp_path, "tire.pddl", TIRE))
    scenario = problem_scenario(authored, write(tmp_path, "p.pddl", TIRE_PROBLEM))
    flats = 0
    for seed in range(400):
        env = Environment(scenario, seed)
        strike = env.execute(Step("move-car", ("a", "b")))
        at = {a.args[0] for a in env.state if a.predicate == "vehicle-at"}
        assert at == {"b"}, "a bound hazard never takes the car along another road"
        if strike is not None:
            assert strike.hazard == "move-car-outcome-2" and dict(strike.binding) == {"?from": "a", "?to": "b"}
            flats += 1
    assert 160 <= flats <= 240  # one in two (binomial, 400 draws: beyond 4 sigma otherwise)


def test_robust_compilation_forbids_the_bound_grounding_only(tmp_path):
    from antifragile_pddl.authoring.compiler import ActionSet, compile_task
    from antifragile_pddl.pddl.semantics import Semantics

    hazard = """;@ (:hazard skid :parameters (?x ?y - location) :triggers ((move-car ?x ?y))
;@   :source (and (vehicle-at ?x) (wet ?y)) :effect (flattire))
"""
    text = hazard + TIRE.replace("(flattire))", "(flattire) (wet ?l - location))", 1).replace(
        ":non-deterministic", ":negative-preconditions")
    text = text.replace("(oneof (and (vehicle-at ?to) (not (vehicle-at ?from)))", "(and (and (vehicle-at ?to) (not (vehicle-at ?from)))")
    text = text.replace("\n                   (and (vehicle-at ?to) (not (vehicle-at ?from)) (flattire)))))", ")))")
    authored = read_authored(write(tmp_path, "wet.pddl", text))
    problem_text = TIRE_PROBLEM.replace("(road a d))", "(road a d) (wet b))")
    scenario = problem_scenario(authored, write(tmp_path, "p.pddl", problem_text))
    task = compile_task(authored, scenario.problem, ActionSet.ALL, avoid=authored.hazards)
    sem = Semantics(task.domain, task.problem)
    state = frozenset(task.problem.init)
    assert not sem.applicable("move-car", ("a", "b"), state), "into the wet cell: the hazard's grounding"
    assert sem.applicable("move-car", ("a", "c"), state), "another road from the same cell stays open"


@needs_fond
def test_compile_writes_the_determinised_domain_that_reads_back(tmp_path):
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "antifragile_pddl", "compile",
                           str(FOND / "faults-ipc08" / "d03.pddl"), str(FOND / "faults-ipc08" / "p03.pddl"),
                           "-o", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in out.iterdir()) == ["determinised.pddl", "domain.pddl", "problem.pddl"]
    again = read_authored(out / "determinised.pddl")
    assert again.hazards == read_authored(FOND / "faults-ipc08" / "d03.pddl").hazards
    assert "oneof" not in (out / "domain.pddl").read_text()
    bad = subprocess.run([sys.executable, "-m", "antifragile_pddl", "compile",
                          str(FOND / "faults-ipc08" / "d03.pddl"), str(FOND / "faults-ipc08" / "p03.pddl"),
                          "-o", str(tmp_path / "bad"), "--intended", "perform_operation_1_fault=5"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "has 2 outcome(s)" in bad.stderr and "Traceback" not in bad.stderr
    assert not (tmp_path / "bad").exists()


def test_determinise_keeps_a_deterministic_domain_as_it_is(tmp_path):
    robot = read_authored(Path(__file__).resolve().parents[2] / "domains" / "robot" / "domain.pddl")
    assert determinise(robot.domain) == (robot.domain, ()) and determinised(robot) is robot


@needs_fond
def test_undeclared_constants_of_a_real_file_are_objects_of_their_argument_type():
    """first-responders (the corner case every FOND planner answers unsolvable) uses `hurt` and
    `healthy` in its actions without declaring them; Fast Downward's translator takes them as
    objects, and so does afplan, typed by the predicate argument where they appear."""
    from antifragile_pddl.pddl.reader import read_problem

    folder = FOND / "corner-cases" / "unsolvable" / "first-responders-1_1-w2"
    authored = read_authored(folder / "dom.pddl")
    problem = read_problem(folder / "prob.pddl", authored.domain)
    implicit = {o.name: o.type for o in problem.objects if o.name in ("hurt", "healthy")}
    assert implicit == {"hurt": "status", "healthy": "status"}


def test_the_unsolvable_corner_case_has_no_strong_cyclic_policy():
    from antifragile_pddl.analysis.deep import analyze_depth
    from antifragile_pddl.analysis.system import from_problem
    from antifragile_pddl.pddl.reader import read_problem

    if not FOND.is_dir():
        pytest.skip(f"the FOND benchmarks are absent ({FOND})")
    folder = FOND / "corner-cases" / "unsolvable" / "first-responders-1_1-w2"
    authored = read_authored(folder / "dom.pddl")
    system = from_problem(authored, read_problem(folder / "prob.pddl", authored.domain), "prob.pddl")
    choice = system.visible_only()
    r = analyze_depth(system, None, [[system.start_state(ms, choice)] for ms in system.missions], choice)
    assert r.complete and r.strong_cyclic is False and r.strong is False
