"""Names Fast Downward would not read the same way are refused at read time, in every command.

Fast Downward's translator refuses any non-ASCII character outside comments and splits a
name at a '?' inside it; before, ``check`` was clean on such files, ``plan`` failed with
exit 3 and ``compile`` wrote files Fast Downward refused.  Now every command exits 2 at the
name: ``non-ASCII name 'café': Fast Downward reads ASCII names only``.  Comments may hold
any text.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from antifragile_pddl.cli.main import main
from antifragile_pddl.planning.fast_downward import driver_path

DOMAIN = """; Ein Lager: Kisten, Plätze und ein Roboter (comments may say anything, even ☃)
(define (domain depot)
  (:requirements :strips :typing)
  (:types place crate)
  (:predicates (at ?c - crate ?p - place) (robot-at ?p - place) (holding ?c - crate) (free))
  (:action go
    :parameters (?from ?to - place)
    :precondition (robot-at ?from)
    :effect (and (not (robot-at ?from)) (robot-at ?to)))
  (:action pick
    :parameters (?c - crate ?p - place)
    :precondition (and (robot-at ?p) (at ?c ?p) (free))
    :effect (and (holding ?c) (not (at ?c ?p)) (not (free)))))
"""
PROBLEM = """(define (problem move-one)
  (:domain depot)
  (:objects a b - place c1 - crate)
  (:init (robot-at a) (at c1 b) (free))
  (:goal (holding c1)))
"""
SCENARIO = """problem = "problem.pddl"
[[mission]]
name = "fetch"
goal = "GOAL"
"""


def write(tmp_path: Path, domain: str = DOMAIN, problem: str = PROBLEM, goal: str = "(holding c1)") -> tuple:
    d, p, s = tmp_path / "domain.pddl", tmp_path / "problem.pddl", tmp_path / "scenario.toml"
    d.write_text(domain, encoding="utf-8")
    p.write_text(problem, encoding="utf-8")
    s.write_text(SCENARIO.replace("GOAL", goal), encoding="utf-8")
    return str(d), str(p), str(s)


def every_command(d: str, p: str, s: str, out: Path) -> dict[str, list[str]]:
    return {"check": ["check", d, p], "compile": ["compile", d, p, "-o", str(out / "compiled")],
            "plan": ["plan", d, p, "--plan-file", str(out / "plan.txt")],
            "classify": ["classify", d, "--problem", p, "--no-plan"],
            "classify-scenario": ["classify", d, "--scenario", s, "--no-plan"],
            "run": ["run", d, "--scenario", s, "--trace", str(out / "trace.jsonl")]}


def assert_refused(tmp_path: Path, files: tuple, expected: str) -> None:
    runner = CliRunner()
    for name, args in every_command(*files, tmp_path).items():
        r = runner.invoke(main, args, catch_exceptions=False)
        text = r.stdout + r.stderr
        assert r.exit_code == 2, f"{name}: {text}"
        assert "Traceback" not in text and "internal error" not in text, f"{name}: {text}"
        wanted = expected.replace(": ", ": error: ", 1) if name == "check" else expected
        assert wanted in text.splitlines(), f"{name}: {text}"
    assert not any((tmp_path / f).exists() for f in ("compiled", "plan.txt", "trace.jsonl"))


@pytest.mark.parametrize("old, new, line, col, shown", [
    ("(:types place crate)", "(:types place crate café)", 4, 23, "café"),  # a type
    ("(free))\n  (:action", "(free) (ölig ?p - place))\n  (:action", 5, 94, "ölig"),  # a predicate
    ("(:action pick", "(:action pîck", 10, 12, "pîck"),  # an action
    ("?from ?to - place", "?from ?tö - place", 7, 24, "?tö"),  # a variable
])
def test_a_non_ascii_name_in_the_domain_is_refused_by_every_command(tmp_path, old, new, line, col, shown):
    files = write(tmp_path, domain=DOMAIN.replace(old, new, 1))
    assert_refused(tmp_path, files, f"{files[0]}:{line}:{col}: non-ASCII name '{shown}': "
                   "Fast Downward reads ASCII names only")


def test_a_non_ascii_object_in_the_problem_is_refused_by_every_command(tmp_path):
    files = write(tmp_path, problem=PROBLEM.replace("a b - place", "a b straße - place"))
    assert_refused(tmp_path, files, f"{files[1]}:3:17: non-ASCII name 'straße': "
                   "Fast Downward reads ASCII names only")


def test_a_non_ascii_name_in_a_declaration_is_refused(tmp_path):
    files = write(tmp_path, domain=";@ (:hidden (pick :visibility sichtbär))\n" + DOMAIN)
    assert_refused(tmp_path, files, f"{files[0]}:1:31: non-ASCII name 'sichtbär': "
                   "Fast Downward reads ASCII names only")


def test_a_non_ascii_name_in_a_scenario_goal_is_refused():
    # The scenario's formulas go through the same reader.
    from antifragile_pddl.authoring.scenario import read_scenario
    from antifragile_pddl.errors import InputError

    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        d, _, s = write(Path(tmp), goal="(holding cé)")
        with pytest.raises(InputError, match=r"non-ASCII name 'cé': Fast Downward reads ASCII names only"):
            read_scenario(s, d)


def test_a_question_mark_inside_a_name_is_refused(tmp_path):
    files = write(tmp_path, problem=PROBLEM.replace("c1 - crate", "c?1 - crate").replace("holding c1", "free"))
    assert_refused(tmp_path, files, f"{files[1]}:3:26: '?' inside the name 'c?1': only a variable "
                   "starts with '?' (Fast Downward splits the name there)")


def test_a_control_character_in_a_name_is_refused(tmp_path):
    files = write(tmp_path, problem=PROBLEM.replace("c1 - crate", "c\x071 - crate").replace("holding c1", "free"))
    assert_refused(tmp_path, files, f"{files[1]}:3:26: control character U+0007 in a name")


def test_non_ascii_comments_are_fine_and_the_output_runs_on_fast_downward(tmp_path):
    d, p, _ = write(tmp_path)
    out = tmp_path / "out"
    runner = CliRunner()
    for args in (["check", "--strict", d, p], ["compile", d, p, "-o", str(out)], ["plan", d, p]):
        r = runner.invoke(main, args, catch_exceptions=False)
        assert r.exit_code == 0, f"{args[0]}: {r.stdout}{r.stderr}"
    done = subprocess.run([sys.executable, str(driver_path()), "--plan-file", str(out / "sas_plan"), "--alias",
                           "lama-first", str(out / "domain.pddl"), str(out / "problem.pddl")],
                          capture_output=True, text=True, timeout=300, cwd=out)
    assert done.returncode == 0, done.stdout[-2000:]
