"""``afplan compile`` output re-read by unified-planning's reader and by the ``pddl``
package gives the actions, predicates and initial state of afplan's own model.

One known exception, where Fast Downward wins: the ``pddl`` package wants
``:numeric-fluents`` for any cost function other than ``total-cost`` (elevators'
``travel-slow``), and Fast Downward refuses that flag.  afplan writes what Fast
Downward runs; the tests below show the ``pddl`` package rejects exactly that file for
exactly that reason and reads it in full once the flag is added.
"""

from __future__ import annotations

import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pddl
import pytest
from pddl.exceptions import PDDLValidationError
from pddl.parser.domain import DomainParser
from pddl.parser.problem import ProblemParser

from antifragile_pddl.authoring.compiler import ActionSet
from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.pddl.reader import read_domain, read_problem
from antifragile_pddl.planning import unified
from antifragile_pddl.planning.fast_downward import driver_path
from conftest import BENCHMARKS, ROOT, afplan, require_benchmarks

WAREHOUSE = (ROOT / "domains/warehouse/domain.pddl", ROOT / "problems/warehouse/p01.pddl")
NUMERIC_FLUENTS_MESSAGE = "numeric-fluents requirement is not specified"


@dataclass(frozen=True)
class Summary:
    """What a reader made of a task, in terms every reader shares."""

    actions: frozenset[tuple[str, int]]  # name, arity
    predicates: frozenset[tuple[str, int]]
    init: frozenset[tuple[str, tuple[str, ...]]]  # the true ground atoms
    numeric: frozenset[tuple[str, tuple[str, ...], float]]  # function values, total-cost aside


def ours(domain_file: Path, problem_file: Path) -> Summary:
    d = read_domain(domain_file)
    p = read_problem(problem_file, d)
    return Summary(frozenset((a.name, len(a.parameters)) for a in d.actions),
                   frozenset((q.name, q.arity) for q in d.predicates),
                   frozenset((a.predicate, a.args) for a in p.init),
                   frozenset((t.name, t.args, float(v)) for t, v in p.numeric_init if t.name != "total-cost"))


def by_unified_planning(domain_text: str, problem_text: str) -> Summary:
    with unified.session() as env:
        from unified_planning.io import PDDLReader

        task = PDDLReader(env).parse_problem_string(domain_text, problem_text)
        init, numeric = set(), set()
        for k, v in task.explicit_initial_values.items():
            name, args = k.fluent().name, tuple(a.object().name for a in k.args)
            if v.is_bool_constant():
                if v.bool_constant_value():
                    init.add((name, args))
            elif name != "total-cost":
                numeric.add((name, args, float(v.constant_value())))
        return Summary(frozenset((a.name, len(a.parameters)) for a in task.actions),
                       frozenset((f.name, f.arity) for f in task.fluents if f.type.is_bool_type()),
                       frozenset(init), frozenset(numeric))


def by_pddl_package(domain_text: str, problem_text: str) -> Summary:
    d, p = DomainParser()(domain_text), ProblemParser()(problem_text)
    init, numeric = set(), set()
    for fact in p.init:
        if isinstance(fact, pddl.logic.predicates.Predicate):
            init.add((fact.name, tuple(t.name for t in fact.terms)))
        else:  # (= (f args) value)
            function, value = fact.operands
            if function.name != "total-cost":
                numeric.add((function.name, tuple(t.name for t in function.terms), float(value.value)))
    return Summary(frozenset((a.name, len(a.parameters)) for a in d.actions),
                   frozenset((q.name, q.arity) for q in d.predicates), frozenset(init), frozenset(numeric))


def _cases() -> list:
    out = [pytest.param(WAREHOUSE, s.value, id=f"warehouse-{s.value}") for s in ActionSet]
    classical = BENCHMARKS / "classical"
    if classical.is_dir():
        for d in sorted(p for p in classical.iterdir() if p.is_dir()):
            prob = sorted(p for p in d.glob("*.pddl") if p.name != "domain.pddl")[0]
            out.append(pytest.param((d / "domain.pddl", prob), "visible", id=f"{d.name}/{prob.stem}"))
    else:
        out.append(pytest.param(None, "visible", id="benchmarks-absent"))
    return out


def _compile(files: tuple[Path, Path], action_set: str, out: Path) -> tuple[str, str]:
    done = afplan("compile", str(files[0]), str(files[1]), "-o", str(out), "--actions", action_set)
    assert done.returncode == 0, done.stderr
    return (out / "domain.pddl").read_text(), (out / "problem.pddl").read_text()


def with_numeric_fluents(domain_text: str) -> str:
    return re.sub(r"\(:requirements ", "(:requirements :numeric-fluents ", domain_text, count=1)


@pytest.mark.parametrize("files, action_set", _cases())
def test_both_parsers_read_what_afplan_wrote(files, action_set, tmp_path):
    if files is None:
        require_benchmarks()
    domain_text, problem_text = _compile(files, action_set, tmp_path)
    expected = ours(tmp_path / "domain.pddl", tmp_path / "problem.pddl")
    assert expected.actions and expected.init

    assert by_unified_planning(domain_text, problem_text) == expected
    if expected.numeric:  # a cost function other than total-cost: the documented exception
        with pytest.raises(PDDLValidationError, match=NUMERIC_FLUENTS_MESSAGE):
            DomainParser()(domain_text)
        domain_text = with_numeric_fluents(domain_text)
    assert by_pddl_package(domain_text, problem_text) == expected


def test_the_compiled_model_is_the_authored_one(tmp_path):
    """The compiled all-visible warehouse keeps every authored action and atom."""
    _compile(WAREHOUSE, "all", tmp_path)
    authored = read_authored(WAREHOUSE[0])
    compiled = ours(tmp_path / "domain.pddl", tmp_path / "problem.pddl")
    assert compiled.actions == {(a.name, len(a.parameters)) for a in authored.domain.actions}
    assert compiled.init == {(a.predicate, a.args) for a in read_problem(WAREHOUSE[1], authored.domain).init}


def test_fast_downward_wins_over_the_pddl_package_on_elevators(tmp_path):
    """The exception the README documents, both halves of it."""
    bench = require_benchmarks() / "classical" / "elevators-opt08-strips"
    domain_text, problem_text = _compile((bench / "domain.pddl", bench / "p01.pddl"), "visible", tmp_path)
    assert ":numeric-fluents" not in domain_text

    with pytest.raises(PDDLValidationError, match=NUMERIC_FLUENTS_MESSAGE):
        DomainParser()(domain_text)
    flagged = with_numeric_fluents(domain_text)
    assert by_pddl_package(flagged, problem_text) == by_unified_planning(domain_text, problem_text)

    # Fast Downward's translator refuses the flag the pddl package wants.
    (tmp_path / "flagged.pddl").write_text(flagged)
    done = subprocess.run([sys.executable, str(driver_path()), "--translate", "flagged.pddl", "problem.pddl"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert done.returncode == 31, done.stdout[-1000:]  # TRANSLATE_INPUT_ERROR
    assert ":numeric-fluents" in done.stdout and "Expected:" in done.stdout
    # ...and translates afplan's file as written.
    done = subprocess.run([sys.executable, str(driver_path()), "--translate", "domain.pddl", "problem.pddl"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout[-1000:]
