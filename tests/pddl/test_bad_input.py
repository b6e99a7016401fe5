"""Bad input that used to crash or mislead: deep nesting, a problem for another domain,
byte-order marks, NUL bytes and binary files.  Each answers ``file:line:col: message``
(or ``file: not a text file``) with exit 2 from every command, and nothing is written.

Text that the reader accepts must go through every later stage: a formula nested to
the reader's limit compiles, plans on both routes, and its compiled files run on the
stock Fast Downward driver and parse with unified-planning's reader and the ``pddl``
package.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from antifragile_pddl.authoring.compiler import ActionSet, compile_task
from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.cli.main import main
from antifragile_pddl.pddl.reader import read_problem
from antifragile_pddl.pddl.sexpr import MAX_DEPTH
from antifragile_pddl.pddl.writer import write_domain, write_problem
from antifragile_pddl.planning.fast_downward import driver_path
from antifragile_pddl.planning.solve import PlanRequest, Route, plan
from antifragile_pddl.planning.results import PlanStatus

DOMAIN = """(define (domain depot)
  (:requirements :strips :typing)
  (:types place crate)
  (:predicates (at ?c - crate ?p - place) (robot-at ?p - place) (holding ?c - crate) (free))
  (:action go
    :parameters (?from ?to - place)
    :precondition PRE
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
  (:goal GOAL))
"""


def nested(levels: int, inner: str) -> str:
    return "(and " * levels + inner + ")" * levels


def files(tmp_path: Path, pre: str = "(robot-at ?from)", goal: str = "(holding c1)", decl: str = "",
          problem: str | None = None) -> tuple[str, str]:
    d, p = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    d.write_text(decl + DOMAIN.replace("PRE", pre))
    p.write_text(problem if problem is not None else PROBLEM.replace("GOAL", goal))
    return str(d), str(p)


def commands(domain: str, problem: str, out: Path) -> dict[str, list[str]]:
    return {"check": ["check", domain, problem],
            "compile": ["compile", domain, problem, "-o", str(out / "compiled")],
            "plan": ["plan", domain, problem, "--plan-file", str(out / "plan.txt")],
            "classify": ["classify", domain, "--problem", problem, "--no-plan"]}


def refused_everywhere(domain: str, problem: str, out: Path, expected: str) -> None:
    """Every command exits 2 with ``expected`` (check: as an error finding) and writes nothing."""
    runner = CliRunner()
    for name, args in commands(domain, problem, out).items():
        r = runner.invoke(main, args, catch_exceptions=False)
        text = r.stdout + r.stderr
        assert r.exit_code == 2, f"{name}: {text}"
        assert "Traceback" not in text and "internal error" not in text, f"{name}: {text}"
        wanted = expected.replace(": ", ": error: ", 1) if name == "check" and ": " in expected else expected
        assert wanted in text.splitlines(), f"{name}: {text}"
    assert not (out / "compiled").exists() and not (out / "plan.txt").exists()


# ---------------------------------------------------------------- deep nesting


def test_a_precondition_500_levels_deep_is_refused_where_it_goes_too_deep(tmp_path):
    d, p = files(tmp_path, pre=nested(500, "(robot-at ?from)"))
    col = len("    :precondition ") + 5 * (MAX_DEPTH - 2) + 1  # (define, (:action, then the ands
    refused_everywhere(d, p, tmp_path, f"{d}:7:{col}: nesting deeper than {MAX_DEPTH} levels of "
                       "parentheses (afplan's limit, so that every PDDL tool reads what it writes)")


def test_a_goal_500_levels_deep_is_refused(tmp_path):
    d, p = files(tmp_path, goal=nested(500, "(holding c1)"))
    col = len("  (:goal ") + 5 * (MAX_DEPTH - 2) + 1
    refused_everywhere(d, p, tmp_path, f"{p}:5:{col}: nesting deeper than {MAX_DEPTH} levels of "
                       "parentheses (afplan's limit, so that every PDDL tool reads what it writes)")


def test_a_declaration_500_levels_deep_is_refused(tmp_path):
    decl = f";@ (:hazard spill :source {nested(500, '(free)')} :effect (not (free)))\n"
    d, p = files(tmp_path, decl=decl)
    col = len(";@ (:hazard spill :source ") + 5 * (MAX_DEPTH - 1) + 1
    refused_everywhere(d, p, tmp_path, f"{d}:1:{col}: nesting deeper than {MAX_DEPTH} levels of "
                       "parentheses (afplan's limit, so that every PDDL tool reads what it writes)")


def test_bare_parentheses_500_deep_are_refused_too(tmp_path):
    d, p = files(tmp_path, pre="(robot-at ?from)")
    Path(d).write_text(Path(d).read_text().replace("(free))", "(free) " + "(" * 500 + ")" * 500 + ")", 1))
    r = CliRunner().invoke(main, ["check", d, p], catch_exceptions=False)
    assert r.exit_code == 2 and f"nesting deeper than {MAX_DEPTH} levels" in r.stdout + r.stderr


def _deepest_accepted(tmp_path: Path) -> tuple[str, str]:
    """A precondition, a goal and a hazard source nested to the reader's very limit."""
    pre = nested(MAX_DEPTH - 3, "(robot-at ?from)")  # (define, (:action, the ands, the atom
    goal = nested(MAX_DEPTH - 3, "(holding c1)")  # (define, (:goal, the ands, the atom
    source = nested(MAX_DEPTH - 2, "(holding ?c)")  # (:hazard, the ands, the atom
    decl = f";@ (:hazard spill :parameters (?c - crate) :triggers (go) :source {source} :effect (not (free)))\n"
    return files(tmp_path, pre=pre, goal=goal, decl=decl)


def test_the_deepest_accepted_input_goes_through_every_stage(tmp_path):
    d, p = _deepest_accepted(tmp_path)
    out = tmp_path / "out"
    for args in (["check", d, p], ["compile", d, p, "-o", str(out)], ["plan", d, p, "--route", "up"],
                 ["plan", d, p, "--route", "driver"], ["classify", d, "--problem", p, "--no-plan"]):
        r = CliRunner().invoke(main, args, catch_exceptions=False)
        assert r.exit_code == 0, f"{args[0]}: {r.stdout}{r.stderr}"
    assert_readers_accept(out / "domain.pddl", out / "problem.pddl")


def test_the_deepest_accepted_input_compiled_with_hazard_guards_plans(tmp_path):
    # Avoiding the hazard adds (not (exists ...)) around its source in go's precondition:
    # the compiled task is deeper than the input, and every planner route must still read it.
    d, p = _deepest_accepted(tmp_path)
    authored = read_authored(d)
    task = compile_task(authored, read_problem(p, authored.domain), ActionSet.ALL, avoid=authored.hazards)
    for route in (Route.UP, Route.DRIVER):
        result = plan(task, PlanRequest(route=route))
        assert result.status is PlanStatus.SOLVED, (route, result.status, result.reason)
    (tmp_path / "d.pddl").write_text(write_domain(task.domain))
    (tmp_path / "p.pddl").write_text(write_problem(task.problem, task.domain))
    assert_readers_accept(tmp_path / "d.pddl", tmp_path / "p.pddl")


def assert_readers_accept(domain: Path, problem: Path) -> None:
    """Stock Fast Downward solves the files; unified-planning's reader and ``pddl`` parse them."""
    done = subprocess.run([sys.executable, str(driver_path()), "--plan-file", str(domain.parent / "sas_plan"),
                           "--alias", "lama-first", str(domain), str(problem)],
                          capture_output=True, text=True, timeout=300, cwd=domain.parent)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    from pddl import parse_domain, parse_problem
    from unified_planning.io import PDDLReader

    PDDLReader().parse_problem(str(domain), str(problem))
    parse_domain(str(domain))
    parse_problem(str(problem))


# ---------------------------------------------------------------- a problem for another domain


MISMATCH = PROBLEM.replace("(:domain depot)", "(:domain warehouse)").replace("GOAL", "(holding c1)")


def test_a_problem_for_another_domain_is_refused_at_its_domain_name(tmp_path):
    d, p = files(tmp_path, problem=MISMATCH)
    refused_everywhere(d, p, tmp_path, f"{p}:2:12: the problem is for domain 'warehouse', but the domain "
                       "file defines 'depot' (Fast Downward refuses the pair; --allow-domain-mismatch "
                       "reads it anyway)")


def test_allow_domain_mismatch_reads_it_and_writes_the_domain_name(tmp_path):
    d, p = files(tmp_path, problem=MISMATCH)
    out = tmp_path / "out"
    runner = CliRunner()
    r = runner.invoke(main, ["check", d, p, "--allow-domain-mismatch"], catch_exceptions=False)
    assert r.exit_code == 0, r.stdout + r.stderr
    assert f"{p}:2:12: warning: the problem is for domain 'warehouse'" in r.stdout + r.stderr
    for args in (["compile", d, p, "-o", str(out)], ["plan", d, p], ["classify", d, "--problem", p, "--no-plan"]):
        r = runner.invoke(main, [*args, "--allow-domain-mismatch"], catch_exceptions=False)
        assert r.exit_code == 0, f"{args[0]}: {r.stdout}{r.stderr}"
    assert "(:domain depot)" in (out / "problem.pddl").read_text()
    assert_readers_accept(out / "domain.pddl", out / "problem.pddl")


# ---------------------------------------------------------------- bytes that are not PDDL text


def test_a_byte_order_mark_is_dropped_and_columns_stay_the_users(tmp_path):
    d, p = files(tmp_path)
    plain = "(define (domain depot) (:predicates (free)) (:action go :effect (freee)))\n"
    Path(d).write_text(plain, encoding="utf-8")
    r_plain = CliRunner().invoke(main, ["check", d, p], catch_exceptions=False)
    Path(d).write_text("\ufeff" + plain, encoding="utf-8")
    r_bom = CliRunner().invoke(main, ["check", d, p], catch_exceptions=False)
    assert f"{d}:1:66: error: unknown predicate 'freee'" in r_plain.stdout + r_plain.stderr
    assert r_bom.exit_code == r_plain.exit_code == 2
    assert r_bom.stdout + r_bom.stderr == r_plain.stdout + r_plain.stderr
    d2, p2 = files(tmp_path)
    Path(d2).write_bytes(b"\xef\xbb\xbf" + Path(d2).read_bytes())
    Path(p2).write_bytes(b"\xef\xbb\xbf" + Path(p2).read_bytes())
    for args in (["check", "--strict", d2, p2], ["plan", d2, p2]):
        r = CliRunner().invoke(main, args, catch_exceptions=False)
        assert r.exit_code == 0, r.stdout + r.stderr


def test_a_nul_byte_in_a_name_is_refused_where_it_is(tmp_path):
    d, p = files(tmp_path, problem=PROBLEM.replace("c1 - crate", "c\x001 - crate").replace("GOAL", "(free)"))
    refused_everywhere(d, p, tmp_path, f"{p}:3:26: NUL byte in the text (is this a text file?)")


def test_a_nul_byte_in_a_comment_is_harmless(tmp_path):
    d, p = files(tmp_path)
    Path(d).write_text("; a comment with a \x00 in it\n" + Path(d).read_text())
    r = CliRunner().invoke(main, ["check", "--strict", d, p], catch_exceptions=False)
    assert r.exit_code == 0, r.stdout + r.stderr


def _png() -> bytes:
    import struct
    import zlib

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    header = struct.pack(">IIBBBBB", 2, 2, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(b"\x00" * 14))
            + chunk(b"IEND", b""))


@pytest.mark.parametrize("content", [_png(), bytes(range(256)) * 4, os.urandom(4096),
                                     "(define (domain d))".encode("utf-16")],
                         ids=["png", "all-bytes", "random", "utf-16"])
def test_binary_garbage_is_not_a_text_file(tmp_path, content):
    good_d, good_p = files(tmp_path)
    bad = tmp_path / "garbage.pddl"
    bad.write_bytes(content)
    for d, p in ((str(bad), good_p), (good_d, str(bad))):
        r = CliRunner().invoke(main, ["compile", d, p, "-o", str(tmp_path / "compiled")], catch_exceptions=False)
        assert r.exit_code == 2, r.stdout + r.stderr
        assert r.stderr.startswith(f"{bad}: not a text file (not valid UTF-8"), r.stderr
        assert "unbalanced" not in r.stderr
    assert not (tmp_path / "compiled").exists()


def test_a_latin1_comment_still_reads(tmp_path):
    # Fast Downward reads every file as Latin-1: old files with accents in comments work there.
    d, p = files(tmp_path)
    Path(d).write_bytes(b"; d\xe9p\xf4t, \xe9crit en Latin-1\n" + Path(d).read_bytes())
    r = CliRunner().invoke(main, ["plan", d, p], catch_exceptions=False)
    assert r.exit_code == 0, r.stdout + r.stderr


def test_a_real_process_says_not_a_text_file(tmp_path):
    _, p = files(tmp_path)
    bad = tmp_path / "image.pddl"
    bad.write_bytes(_png())
    done = subprocess.run([sys.executable, "-m", "antifragile_pddl.cli.main", "plan", str(bad), p],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.startswith(f"{bad}: not a text file"), done.stderr


def test_a_scenario_whose_problem_is_for_another_domain(tmp_path):
    # run and classify --scenario read the problem through the scenario reader.
    d, p = files(tmp_path, problem=MISMATCH)
    s = tmp_path / "scenario.toml"
    s.write_text('problem = "problem.pddl"\n[[mission]]\nname = "fetch"\ngoal = "(holding c1)"\n')
    expected = (f"{p}:2:12: the problem is for domain 'warehouse', but the domain file defines 'depot' "
                "(Fast Downward refuses the pair; --allow-domain-mismatch reads it anyway)")
    runner = CliRunner()
    for args in (["run", d, "--scenario", str(s), "--route", "driver"],
                 ["classify", d, "--scenario", str(s), "--no-plan"]):
        r = runner.invoke(main, args, catch_exceptions=False)
        assert r.exit_code == 2 and expected in (r.stdout + r.stderr).splitlines(), r.stdout + r.stderr
        r = runner.invoke(main, [*args, "--allow-domain-mismatch"], catch_exceptions=False)
        assert r.exit_code == 0, r.stdout + r.stderr
