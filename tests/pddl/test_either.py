"""``(either a b)`` types: read, meant, and compiled away for stock Fast Downward.

IPC-2006 domains (storage) type predicate parameters with ``either``, which Fast
Downward's translator reads; other files type action parameters with it, which the
translator refuses ("Type value is expected to be a single word").  afplan reads both;
an object of type t matches ``(either a b)`` when t is a subtype of a or of b; and the
compiler replaces every either type by the closest common type plus a static guard
predicate, keeping the action's name, so plans come back in the author's names.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from antifragile_pddl.authoring.compiler import ActionSet, compile_task
from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.cli.main import main
from antifragile_pddl.errors import InputError
from antifragile_pddl.pddl import model as m
from antifragile_pddl.pddl.reader import parse_domain, parse_problem, read_problem
from antifragile_pddl.pddl.semantics import Semantics
from antifragile_pddl.pddl.sexpr import Source
from antifragile_pddl.pddl.writer import write_domain, write_problem
from antifragile_pddl.planning.fast_downward import driver_path
from antifragile_pddl.planning.solve import PlanRequest, Route, plan
from antifragile_pddl.planning.results import PlanStatus

# A yard: crates and pallets are loads; a heavy crate is a crate.  lift and drop take
# (either crate pallet); lift-heavy is hidden behind rig.  Quantifiers use either too.
YARD = """;@ (:hidden (lift-heavy :cost 2))
;@ (:empowering (rig :makes-visible (lift-heavy)))
(define (domain yard)
  (:requirements :adl)
  (:types crate pallet - load heavy-crate - crate truck place)
  (:predicates (on ?x - (either crate pallet) ?p - place) (at ?p - place ?t - (either truck heavy-crate))
               (in ?x - (either crate pallet) ?t - truck) (heavy ?x - load) (inspected ?x - load))
  (:action drive
    :parameters (?t - truck ?from ?to - place)
    :precondition (at ?from ?t)
    :effect (and (not (at ?from ?t)) (at ?to ?t)))
  (:action lift
    :parameters (?x - (either crate pallet) ?t - truck ?p - place)
    :precondition (and (on ?x ?p) (at ?p ?t) (not (heavy ?x)))
    :effect (and (not (on ?x ?p)) (in ?x ?t)))
  (:action lift-heavy
    :parameters (?x - (either crate pallet) ?t - truck ?p - place)
    :precondition (and (on ?x ?p) (at ?p ?t))
    :effect (and (not (on ?x ?p)) (in ?x ?t)))
  (:action rig :parameters () :precondition (and) :effect (and))
  (:action inspect-all
    :parameters (?p - place)
    :precondition (exists (?t - (either truck heavy-crate)) (at ?p ?t))
    :effect (forall (?x - (either crate pallet)) (when (on ?x ?p) (inspected ?x))))
  (:action drop
    :parameters (?x - (either crate pallet) ?t - truck ?p - place)
    :precondition (and (in ?x ?t) (at ?p ?t)
                       (forall (?y - (either heavy-crate pallet)) (imply (on ?y ?p) (inspected ?y))))
    :effect (and (not (in ?x ?t)) (on ?x ?p))))
"""
YARD_PROBLEM = """(define (problem move-three)
  (:domain yard)
  (:objects c1 - crate h1 - heavy-crate p1 - pallet t1 - truck a b - place)
  (:init (on c1 a) (on h1 a) (on p1 a) (at a t1) (heavy p1))
  (:goal (and (on c1 b) (on h1 b) (on p1 b))))
"""

# Storage-like (IPC-2006): either only in predicate declarations, which FD reads as is.
STORE = """(define (domain store)
  (:requirements :typing)
  (:types hoist surface place area - object container depot - place crate - surface storearea - area)
  (:predicates (clear ?s - storearea) (in ?x - (either storearea crate) ?p - place)
               (on ?c - crate ?s - storearea) (available ?h - hoist) (lifting ?h - hoist ?c - crate)
               (at ?h - hoist ?a - area))
  (:action lift
    :parameters (?h - hoist ?c - crate ?a1 - storearea ?a2 - area ?p - place)
    :precondition (and (available ?h) (at ?h ?a2) (on ?c ?a1) (in ?a1 ?p))
    :effect (and (not (on ?c ?a1)) (clear ?a1) (not (available ?h)) (lifting ?h ?c) (not (in ?c ?p))))
  (:action drop
    :parameters (?h - hoist ?c - crate ?a1 - storearea ?a2 - area ?p - place)
    :precondition (and (at ?h ?a2) (lifting ?h ?c) (clear ?a1) (in ?a1 ?p))
    :effect (and (not (lifting ?h ?c)) (available ?h) (not (clear ?a1)) (on ?c ?a1) (in ?c ?p))))
"""
STORE_PROBLEM = """(define (problem store-1)
  (:domain store)
  (:objects h0 - hoist c0 - crate s0 s1 - storearea dep - depot)
  (:init (available h0) (at h0 s1) (on c0 s0) (in s0 dep) (in s1 dep) (in c0 dep) (clear s1))
  (:goal (on c0 s1)))
"""


def write(tmp_path: Path, domain: str, problem: str) -> tuple[str, str]:
    d, p = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    d.write_text(domain)
    p.write_text(problem)
    return str(d), str(p)


def stock_fd(domain: Path, problem: Path, alias: str = "lama-first") -> list[str]:
    """The plan the stock Fast Downward driver finds for the files, as '(op args)' lines."""
    plan_file = domain.parent / "sas_plan"
    done = subprocess.run([sys.executable, str(driver_path()), "--plan-file", str(plan_file), "--alias", alias,
                           str(domain), str(problem)], capture_output=True, text=True, timeout=300,
                          cwd=domain.parent)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    return [ln.strip() for ln in plan_file.read_text().splitlines() if ln.startswith("(")]


# ---------------------------------------------------------------- reading and meaning


def test_either_types_are_read_for_predicates_actions_and_quantifiers():
    d = parse_domain(Source("yard.pddl", YARD))
    assert d.predicate("on").parameters[0].type == "(either crate pallet)"
    lift = d.action("lift")
    assert lift.parameters[0].alternatives == ("crate", "pallet")
    inspect = d.action("inspect-all")
    assert inspect.precondition.parameters[0].alternatives == ("truck", "heavy-crate")
    assert inspect.effect.parameters[0].alternatives == ("crate", "pallet")


def test_an_object_matches_either_when_its_type_is_below_a_member():
    d = parse_domain(Source("yard.pddl", YARD))
    sem = Semantics(d, parse_problem(Source("p.pddl", YARD_PROBLEM), d))
    assert sem.is_of_type("h1", "(either crate pallet)")  # heavy-crate < crate
    assert sem.is_of_type("p1", "(either crate pallet)")
    assert not sem.is_of_type("t1", "(either crate pallet)")
    lift = d.action("lift")
    assert [b["?x"] for b in sem.bindings(lift.parameters[:1])] == ["c1", "h1", "p1"]
    assert sem.binding(lift, ("h1", "t1", "a")) is not None
    assert sem.binding(lift, ("t1", "t1", "a")) is None


# ---------------------------------------------------------------- compiled away


@pytest.mark.parametrize("action_set", list(ActionSet))
def test_the_compiled_task_has_no_either_and_runs_on_stock_fast_downward(tmp_path, action_set):
    d, p = write(tmp_path, YARD, YARD_PROBLEM)
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["compile", d, p, "-o", str(out), "--actions", action_set.value],
                           catch_exceptions=False)
    assert r.exit_code == 0, r.stdout + r.stderr
    text = (out / "domain.pddl").read_text()
    assert "either " not in text.replace("(either-", "")
    if action_set in (ActionSet.VISIBLE, ActionSet.ALL_OUTCOMES):
        return  # lift-heavy is hidden (and the yard has no hazard outcomes): no plan moves the heavy pallet
    steps = stock_fd(out / "domain.pddl", out / "problem.pddl")
    assert {s[1:].split()[0] for s in steps} <= {"drive", "lift", "lift-heavy", "rig", "inspect-all", "drop"}
    from pddl import parse_domain as pddl_domain, parse_problem as pddl_problem
    from unified_planning.io import PDDLReader

    PDDLReader().parse_problem(str(out / "domain.pddl"), str(out / "problem.pddl"))
    pddl_domain(str(out / "domain.pddl"))
    pddl_problem(str(out / "problem.pddl"))


def test_the_raw_file_is_what_fast_downward_refuses(tmp_path):
    # The reason for compiling either away: the translator refuses it on action parameters.
    d, p = write(tmp_path, YARD, YARD_PROBLEM)
    done = subprocess.run([sys.executable, str(driver_path()), "--alias", "lama-first", d, p],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert done.returncode != 0 and "single word" in done.stdout + done.stderr


@pytest.mark.parametrize("route", ["up", "driver"])
def test_afplan_plan_answers_in_the_authors_action_names(tmp_path, route):
    d, p = write(tmp_path, YARD, YARD_PROBLEM)
    # allow: lama-first (A* with LM-cut, the default of minimize, refuses conditional effects)
    r = CliRunner().invoke(main, ["plan", d, p, "--hidden", "allow", "--route", route], catch_exceptions=False)
    assert r.exit_code == 0, r.stdout + r.stderr
    steps = [ln for ln in r.stdout.splitlines() if ln.startswith("(")]
    assert "(rig)" in steps and "(lift-heavy p1 t1 a)" in steps
    assert {"(lift c1 t1 a)", "(lift h1 t1 a)", "(drop h1 t1 b)"} <= set(steps)
    assert not any("either" in s for s in steps)


def test_the_plan_is_valid_for_the_authored_domain_too(tmp_path):
    # Semantics over the authored model (either types and all) accepts what the compiled task gave.
    d, p = write(tmp_path, YARD, YARD_PROBLEM)
    authored = read_authored(d)
    problem = read_problem(p, authored.domain)
    result = plan(compile_task(authored, problem, ActionSet.ALL), PlanRequest(route=Route.DRIVER))
    assert result.status is PlanStatus.SOLVED
    sem = Semantics(authored.domain, problem)
    state = frozenset(problem.init)
    for step in result.plan.steps:
        assert sem.applicable(step.action, step.args, state), step
        state = sem.apply(step.action, step.args, state).state
    assert sem.holds(problem.goal, state, {})


def test_either_in_predicates_only_like_ipc_2006_storage(tmp_path):
    d, p = write(tmp_path, STORE, STORE_PROBLEM)
    raw = stock_fd(Path(d), Path(p))  # FD reads this file as it is
    out = tmp_path / "out"
    runner = CliRunner()
    for args in (["check", "--strict", d, p], ["compile", d, p, "-o", str(out)], ["plan", d, p]):
        r = runner.invoke(main, args, catch_exceptions=False)
        assert r.exit_code == 0, f"{args[0]}: {r.stdout}{r.stderr}"
    compiled = stock_fd(out / "domain.pddl", out / "problem.pddl")
    assert len(compiled) == len(raw) == 2
    # storearea < area and crate < surface meet at object only
    assert "(in ?x - object ?p - place)" in (out / "domain.pddl").read_text()


def test_a_hazard_with_an_either_parameter_is_avoided(tmp_path):
    decl = (";@ (:hazard slip :parameters (?x - (either crate pallet) ?p - place) :triggers (drive)\n"
            ";@   :source (and (on ?x ?p) (heavy ?x)) :effect (not (at ?p t1)))\n")
    d, p = write(tmp_path, decl + YARD.replace("(forall (?y - (either heavy-crate pallet)) "
                                                "(imply (on ?y ?p) (inspected ?y)))", ""), YARD_PROBLEM)
    authored = read_authored(d)
    task = compile_task(authored, read_problem(p, authored.domain), ActionSet.ALL, avoid=authored.hazards)
    (tmp_path / "cd.pddl").write_text(write_domain(task.domain))
    (tmp_path / "cp.pddl").write_text(write_problem(task.problem, task.domain))
    assert "either " not in (tmp_path / "cd.pddl").read_text().replace("(either-", "")
    # drive is forbidden while a heavy load stands where the truck is: p1 at a (heavy) must go first
    steps = stock_fd(tmp_path / "cd.pddl", tmp_path / "cp.pddl")
    first_drive = next(i for i, s in enumerate(steps) if s.startswith("(drive"))
    assert any(s.startswith("(lift-heavy p1") for s in steps[:first_drive]), steps


LIFT = "(?x - (either crate pallet) ?t - truck ?p - place)\n    :precondition (and (on ?x ?p) (at ?p ?t) (not"


def test_an_unknown_member_of_either_is_an_error():
    with pytest.raises(InputError) as e:
        parse_domain(Source("d.pddl", YARD.replace(LIFT, LIFT.replace("pallet", "box"))))
    assert str(e.value) == "d.pddl:13:18: unknown type 'box'"


def test_either_of_one_type_is_that_type():
    d = parse_domain(Source("d.pddl", YARD.replace(LIFT, LIFT.replace("pallet", "crate"))))
    assert d.action("lift").parameters[0] == m.Typed("?x", "crate")


def test_classify_analyses_an_either_domain_on_its_own_model(tmp_path):
    # The analysis grounds the compiled model against states of its own: either types stay
    # in the model (no guard facts it would have to know of), only the written text loses them.
    d, p = write(tmp_path, YARD, YARD_PROBLEM)
    r = CliRunner().invoke(main, ["classify", d, "--problem", p, "--no-plan"], catch_exceptions=False)
    assert r.exit_code == 0, r.stdout + r.stderr
    assert "cannot be achieved" not in r.stdout + r.stderr


def test_members_below_another_member_collapse_and_quantifiers_expand(tmp_path):
    from antifragile_pddl.pddl.either import planner_domain

    dom = parse_domain(Source("yard.pddl", YARD.replace("(?y - (either heavy-crate pallet))",
                                                        "(?y - (either crate heavy-crate))")))
    out = planner_domain(dom)
    drop = out.action("drop")
    assert drop.parameters[0] == m.Typed("?x", "load")  # crate, pallet: closest common type
    foralls = [c for c in m.conjuncts(drop.precondition) if isinstance(c, m.Forall)]
    assert [f.parameters[0].type for f in foralls] == ["crate"]  # heavy-crate is a crate
    inspect = out.action("inspect-all")
    assert isinstance(inspect.precondition, m.Or)  # exists over truck, then over heavy-crate
    assert [q.parameters[0].type for q in inspect.precondition.parts] == ["truck", "heavy-crate"]
    assert ":disjunctive-preconditions" not in out.requirements  # :adl covers it
