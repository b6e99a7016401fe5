"""``afplan plan --mode``: plans that avoid the known hazards' sources, or recover from them."""

from __future__ import annotations

import json

import pytest

from conftest import ROOT, afplan

DRONE = ROOT / "tests/domains/gusty_drone"
KNOWN = DRONE / "problem-gusts-known.pddl"  # the gusty column is in the problem's facts

PIT = """\
;@ (:visible walk)
;@ (:hazard fall :parameters (?c - cell) :triggers (walk) :source (and (at ?c) (crumbly ?c))
;@   :effect (and (not (at ?c)) (in-pit)))
(define (domain pit)
  (:requirements :strips :typing)
  (:types cell)
  (:predicates (at ?c - cell) (road ?a ?b - cell) (crumbly ?c - cell) (in-pit))
  (:action walk :parameters (?a ?b - cell) :precondition (and (at ?a) (road ?a ?b))
    :effect (and (not (at ?a)) (at ?b))))
"""
PIT_PROBLEM = """\
(define (problem cross) (:domain pit)
  (:objects a b c d - cell)
  (:init (at a) (road a b) (road b d) (road a c) (road c c2) (road c d) (crumbly b))
  (:goal (at d)))
""".replace(" (road c c2)", "")


def _plan(*args):
    r = afplan("plan", *map(str, args), "--route", "driver", "--json")
    return r.returncode, (json.loads(r.stdout) if r.stdout else None), r.stderr


@pytest.mark.parametrize("mode,hidden,code,hidden_steps", [
    ("none", "forbid", 0, 0),  # straight through the gusty column
    ("robust", "forbid", 1, None),  # every route east flies out of a gusty cell
    ("robust", "allow", 0, 1),  # hover-climb out of it, after deploying the stabiliser
    ("resilient", "forbid", 0, 0),  # a gust only pushes the drone back: it can try again
])
def test_modes_on_the_drone(mode, hidden, code, hidden_steps):
    rc, out, err = _plan(DRONE / "domain.pddl", KNOWN, "--mode", mode, "--hidden", hidden)
    assert rc == code, err
    if code == 0:
        assert out["hidden_steps"] == hidden_steps
        assert out["mode"] == (None if mode == "none" else mode)
        flights = [s for s in out["plan"] if s.startswith("(fly c2_")]
        assert bool(flights) == (mode != "robust")  # robust never flies out of a gusty cell
    else:
        assert "no plan with visible actions (robust)" in err


def test_a_plan_that_leads_into_a_dead_end_is_not_resilient(tmp_path):
    (tmp_path / "domain.pddl").write_text(PIT)
    (tmp_path / "problem.pddl").write_text(PIT_PROBLEM)
    plain = _plan(tmp_path / "domain.pddl", tmp_path / "problem.pddl")
    assert plain[0] == 0 and plain[1]["plan"][0] == "(walk a b)"  # through the crumbly cell
    rc, out, err = _plan(tmp_path / "domain.pddl", tmp_path / "problem.pddl", "--mode", "resilient")
    assert rc == 0 and out["mode"] == "robust", err
    assert out["plan"] == ["(walk a c)", "(walk c d)"]
    assert "not resilient (fall at step 1 leads where no plan reaches the goal)" in err


def test_help_says_the_default_mode():
    r = afplan("plan", "--help")
    assert "--mode [none|robust|resilient]" in r.stdout and "[default: none]" in r.stdout
    assert "hazards are ignored" in r.stdout
