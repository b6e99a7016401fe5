"""The scenario reader on bad input: binary files, encodings, two values of a single-valued
predicate, [agent] max_hazards.  Every error is located; every command reading a scenario
(run, classify) rejects it with exit 2."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.authoring.fluents import single_valued
from antifragile_pddl.authoring.scenario import read_scenario
from antifragile_pddl.errors import InputError
from antifragile_pddl.pddl import model as m
from antifragile_pddl.pddl.reader import read_problem
from conftest import ROOT, afplan

ROBOT = ROOT / "domains/robot/domain.pddl"
WAREHOUSE = ROOT / "problems/robot/warehouse.pddl"
HEAD = f'problem = "{WAREHOUSE}"\ndomain = "{ROBOT}"\n'
MISSION = '\n[[mission]]\ngoal = "(at c4_0)"\n'


def write(tmp_path: Path, text: str | bytes, name: str = "scenario.toml") -> Path:
    p = tmp_path / name
    (p.write_bytes if isinstance(text, bytes) else p.write_text)(text)
    return p


def error_of(path: Path) -> InputError:
    with pytest.raises(InputError) as e:
        read_scenario(path)
    return e.value


# ---------------------------------------------------------------- bytes and encodings


def test_random_bytes_are_not_a_text_file(tmp_path):
    p = write(tmp_path, os.urandom(200) + b"\x00")
    e = error_of(p)
    assert str(e) == f"{p}: not a text file (it holds NUL bytes; a scenario is a TOML text file)"


def test_a_png_renamed_toml_is_not_a_text_file(tmp_path):
    png = b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x01\x00\x00\x00\x01\x08\x02"
    p = write(tmp_path, png, "picture.toml")
    assert str(error_of(p)).startswith(f"{p}: not a text file")


def test_invalid_utf8_is_located(tmp_path):
    p = write(tmp_path, HEAD.encode() + b"seed = 1  # caf\xe9\n" + MISSION.encode())
    e = error_of(p)
    assert (e.loc.line, e.loc.col) == (3, 16)
    assert e.message.startswith("not valid UTF-8 (byte 0xe9)")


def test_a_byte_order_mark_reads_fine(tmp_path):
    plain = read_scenario(write(tmp_path, HEAD + "seed = 4\n" + MISSION, "plain.toml"))
    bom = read_scenario(write(tmp_path, b"\xef\xbb\xbf" + (HEAD + "seed = 4\n" + MISSION).encode(), "bom.toml"))
    assert bom.seed == 4 and bom.missions == plain.missions


def test_a_byte_order_mark_keeps_columns(tmp_path):
    p = write(tmp_path, b"\xef\xbb\xbf" + (HEAD + "seed = true\n" + MISSION).encode())
    e = error_of(p)
    assert (e.loc.line, e.loc.col, e.message) == (3, 8, "'seed' must be an integer")


@pytest.mark.parametrize("command", ["run", "classify"])
def test_commands_exit_2_on_a_binary_scenario(tmp_path, command):
    p = write(tmp_path, b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "picture.toml")
    extra = ["--no-plan"] if command == "classify" else []
    r = afplan(command, str(ROBOT), "--scenario", str(p), *extra)
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith(f"{p}: not a text file") and "Traceback" not in r.stderr


def test_a_missing_scenario_is_located(tmp_path):
    e = error_of(tmp_path / "nowhere.toml")
    assert str(e) == f"{tmp_path / 'nowhere.toml'}: no such scenario file"


# ---------------------------------------------------------------- single-valued predicates


def test_the_robot_position_heading_and_offset_are_single_valued():
    authored = read_authored(ROBOT)
    problem = read_problem(WAREHOUSE, authored.domain)
    # at: move deletes the (at ?from) it requires; small-move under its `when`; the slips in
    # their effects.  Static relations (adj, free) have many atoms; fine-sensors-on no arguments.
    assert single_valued(authored, problem.init) == {"at", "facing", "fine-pos"}


def test_world_facts_count_in_the_initial_state():
    authored = read_authored(ROBOT)
    problem = read_problem(WAREHOUSE, authored.domain)
    assert "at" not in single_valued(authored, (*problem.init, m.Atom("at", ("c4_0",))))


DOMAIN = """(define (domain d) (:requirements :strips :conditional-effects)
  (:predicates (at ?x) (link ?x ?y) (flag))
  (:action go :parameters (?x ?y) :precondition {pre} :effect {eff}))"""
PROBLEM = "(define (problem p) (:domain d) (:objects a b) (:init (at a) (link a b)) (:goal (at b)))"


@pytest.mark.parametrize("pre,eff,single", [
    ("(and (at ?x) (link ?x ?y))", "(and (not (at ?x)) (at ?y))", True),
    # deletes an atom it does not require: (at ?y) may be false, two would hold after
    ("(link ?x ?y)", "(and (not (at ?x)) (at ?y))", False),
    ("(and (at ?x) (link ?x ?y))", "(at ?y)", False),  # adds without deleting
    ("(and (at ?x) (link ?x ?y))", "(and (not (at ?x)) (at ?y) (at ?x))", False),  # adds two
    # under a condition the delete does not share: the add may fire alone
    ("(and (at ?x) (link ?x ?y))", "(and (at ?y) (when (flag) (not (at ?x))))", False),
    # both under the same condition, the delete required by the precondition
    ("(and (at ?x) (link ?x ?y))", "(when (flag) (and (not (at ?x)) (at ?y)))", True),
    # the required atom given by the when condition
    ("(link ?x ?y)", "(when (at ?x) (and (not (at ?x)) (at ?y)))", True),
    ("(and (at ?x) (link ?x ?y))", "(forall (?z) (when (link ?z ?y) (at ?z)))", False),
    # nothing adds it: a fixed fact, not a fluent (a state changing it is unreachable anyway)
    ("(and (at ?x) (link ?x ?y))", "(not (at ?x))", False),
])
def test_the_single_valued_rule(tmp_path, pre, eff, single):
    d = write(tmp_path, DOMAIN.format(pre=pre, eff=eff), "d.pddl")
    p = write(tmp_path, PROBLEM, "p.pddl")
    authored = read_authored(d)
    assert ("at" in single_valued(authored, read_problem(p, authored.domain).init)) is single


def test_a_fact_nothing_changes_is_not_single_valued():
    authored = read_authored(ROBOT)
    problem = read_problem(WAREHOUSE, authored.domain)
    assert "ice" not in single_valued(authored, (*problem.init, m.Atom("ice", ("c0_4",))))


def test_hazards_count_like_actions(tmp_path):
    text = DOMAIN.format(pre="(and (at ?x) (link ?x ?y))", eff="(and (not (at ?x)) (at ?y))")
    ok = read_authored(write(tmp_path, ";@ (:hazard h :parameters (?x ?y) :source (and (at ?x) (link ?x ?y))"
                                       " :effect (and (not (at ?x)) (at ?y)))\n" + text, "ok.pddl"))
    bad = read_authored(write(tmp_path, ";@ (:hazard h :parameters (?x ?y) :source (link ?x ?y)"
                                        " :effect (at ?y))\n" + text, "bad.pddl"))
    init = (m.Atom("at", ("a",)), m.Atom("link", ("a", "b")))
    assert "at" in single_valued(ok, init) and "at" not in single_valued(bad, init)


def two_positions(tmp_path: Path) -> tuple[Path, str]:
    text = (HEAD + '\n[[waypoint]]\nname = "dock"\nstate = ["(at c0_1)", "(facing east)", "(at c1_1)"]\n'
            + MISSION)
    msg = ("waypoint 'dock' names two values of 'at', (at c0_1) and (at c1_1): 'at' holds for one "
           "object at a time")
    return write(tmp_path, text), msg


def test_a_waypoint_with_two_positions_is_rejected_at_the_second(tmp_path):
    p, msg = two_positions(tmp_path)
    e = error_of(p)
    assert (e.loc.line, e.loc.col) == (6, 41) and e.message.startswith(msg)


def test_a_mission_start_with_two_headings_is_rejected(tmp_path):
    text = HEAD + '\n[[mission]]\nname = "m"\ngoal = "(at c4_0)"\nstart = ["(facing east)", "(facing north)"]\n'
    e = error_of(write(tmp_path, text))
    assert (e.loc.line, e.loc.col) == (7, 28)
    assert e.message.startswith("the start of mission 'm' names two values of 'facing', (facing east) "
                                "and (facing north)")


def test_the_same_atom_twice_and_world_facts_are_not_two_values(tmp_path):
    text = (HEAD + '\n[[waypoint]]\nname = "dock"\nstate = ["(at c0_1)", "(at c0_1)"]\n'
            + '\n[world]\nfacts = ["(oil c1_1)", "(oil c2_1)"]\n' + MISSION)
    sc = read_scenario(write(tmp_path, text))
    assert sc.waypoints[0].facts == (m.Atom("at", ("c0_1",)),) * 2


@pytest.mark.parametrize("command", ["run", "classify"])
def test_every_command_rejects_two_positions(tmp_path, command):
    p, msg = two_positions(tmp_path)
    trace = tmp_path / "out" / "deep" / "trace.jsonl"
    extra = ["--no-plan"] if command == "classify" else ["--trace", str(trace)]
    r = afplan(command, str(ROBOT), "--scenario", str(p), *extra)
    assert r.returncode == 2, r.stdout + r.stderr
    assert r.stderr.startswith(f"{p}:6:41: {msg}") and "Traceback" not in r.stderr
    assert not (tmp_path / "out").exists()  # no trace, no empty directory left behind


# ---------------------------------------------------------------- [agent] max_hazards


def test_max_hazards_defaults_to_12_and_reads(tmp_path):
    assert read_scenario(write(tmp_path, HEAD + MISSION, "a.toml")).max_hazards == 12
    assert read_scenario(write(tmp_path, HEAD + MISSION + "\n[agent]\nmax_hazards = 3\n",
                               "b.toml")).max_hazards == 3


@pytest.mark.parametrize("value", ["0", "-2", "2.5", "true", '"many"'])
def test_bad_max_hazards_is_located(tmp_path, value):
    p = write(tmp_path, HEAD + MISSION + f'\n[agent]\nvisible = ["move", "turn"]\nmax_hazards = {value}\n')
    e = error_of(p)
    assert (e.loc.line, e.loc.col) == (9, 15)
    assert e.message.startswith("'max_hazards' must be an integer of at least 1")
