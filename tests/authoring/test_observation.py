"""The observation model (authoring/observation.py) and the warnings ``afplan check`` draws
from it: a hazard that changes what the agent cannot observe, an effect that adds and
deletes the same atom."""

from __future__ import annotations

from itertools import combinations

import pytest

from antifragile_pddl.agent.monitor import Monitor
from antifragile_pddl.authoring.declarations import Partition, Severity, read_authored
from antifragile_pddl.authoring.lint import lint
from antifragile_pddl.authoring.observation import observable_predicates, sensed_patterns, unlocking
from antifragile_pddl.pddl import model as m
from antifragile_pddl.pddl.reader import read_problem
from antifragile_pddl.pddl.semantics import Semantics
from conftest import ROOT, afplan

HERE = ROOT / "tests/authoring/observation"
GREASE, PROBLEM, CAMERA = str(HERE / "grease.pddl"), str(HERE / "p01.pddl"), str(HERE / "camera.toml")
DOMAINS = {  # domain -> a problem of it (the Monitor wants the task's semantics)
    "domains/robot/domain.pddl": "problems/robot/warehouse.pddl",
    "domains/warehouse/domain.pddl": "problems/warehouse/p01.pddl",
    "tests/domains/drone/domain.pddl": "tests/domains/drone/p01.pddl",
    "tests/domains/gusty_drone/domain.pddl": "tests/domains/gusty_drone/problem.pddl",
    "tests/domains/jolt/domain.pddl": "tests/domains/jolt/p01.pddl",
    "tests/domains/opportunistic_gain/domain.pddl": "tests/domains/opportunistic_gain/problem.pddl",
    "tests/domains/unobtainable/domain.pddl": "tests/domains/unobtainable/problem.pddl",
    "tests/authoring/observation/grease.pddl": "tests/authoring/observation/p01.pddl",
}
NEW_KINDS = ("which no visible action mentions", "effect adds and deletes")


@pytest.mark.parametrize("domain", sorted(DOMAINS))
def test_sensed_patterns_are_the_monitors(domain):
    """The one home states the Monitor's rule exactly: the same patterns for the visible
    actions, for every gated action, and for every pair of actions."""
    authored = read_authored(ROOT / domain)
    monitor = Monitor(authored, Semantics(authored.domain, read_problem(ROOT / DOMAINS[domain], authored.domain)))
    names = [a.name for a in authored.domain.actions]
    gated = tuple(r.action for r in authored.roles if r.partition is not Partition.EMPOWERING)
    for actions in (authored.actions_in(Partition.VISIBLE), gated, *combinations(names, 2)):
        assert sensed_patterns(authored, actions) == monitor.patterns(tuple(actions)), actions


def test_what_the_robot_observes_before_and_after_unlocking():
    authored = read_authored(ROOT / "domains/robot/domain.pddl")
    visible = authored.actions_in(Partition.VISIBLE)
    assert ("fine-pos", ("mid",)) in sensed_patterns(authored, visible)  # MOVE asks for (fine-pos mid)
    assert ("fine-pos", (None,)) not in sensed_patterns(authored, visible)  # ... not where in the cell
    assert ("fine-pos", (None,)) in sensed_patterns(authored, (*visible, "small-move"))
    assert "oil" not in observable_predicates(authored, visible)
    once_unlocked = observable_predicates(authored, (*visible, *authored.actions_in(Partition.HIDDEN)))
    assert "fine-sensors-on" in once_unlocked  # small-move reads it
    assert "oil" not in once_unlocked  # only hazard sources mention it


def test_unlocking_and_what_only_an_empowering_action_mentions():
    authored = read_authored(GREASE)
    assert observable_predicates(authored, authored.actions_in(Partition.VISIBLE)) == {"at", "road"}
    assert unlocking(authored, "greasy") == ("wipe",)
    assert unlocking(authored, "smudged") == ()
    # has-cloth: wipe (hidden) reads it; an empowering action alone senses nothing
    gated = (*authored.actions_in(Partition.VISIBLE), *authored.actions_in(Partition.HIDDEN))
    assert {"greasy", "has-cloth", "at", "road"} == observable_predicates(authored, gated)


def _new(findings):
    return [(f.loc.line, f.loc.col, f.message) for f in findings
            if f.severity is Severity.WARNING and any(k in f.message for k in NEW_KINDS)]


NO_CAMERA = "no camera sees (no scenario given: no camera assumed)"


def test_the_warnings_and_where_they_stand():
    _, findings = lint(GREASE, PROBLEM)
    assert all(f.loc.file == GREASE for f in findings)
    assert _new(findings) == [
        (7, 4, f"hazard 'grease' sets 'greasy', which no visible action mentions and {NO_CAMERA}: "
               "the agent will not sense it until it unlocks 'wipe'"),
        (12, 4, f"hazard 'smudge' sets 'smudged', which no visible action mentions and {NO_CAMERA}: "
                "the agent will never sense it (at best it infers it from a later deviation it explains)"),
        (12, 4, f"hazard 'smudge' clears 'clean-lens', which no visible action mentions and {NO_CAMERA}: "
                "the agent will never sense it (at best it infers it from a later deviation it explains)"),
        (16, 4, "effect adds and deletes (greasy): in PDDL the add wins"),
        (16, 4, f"hazard 'flicker' sets and clears 'greasy', which no visible action mentions and "
                f"{NO_CAMERA}: the agent will not sense it until it unlocks 'wipe'"),
        (43, 3, "effect adds and deletes (has-cloth): in PDDL the add wins"),  # fetch-cloth's (:action
    ]
    # 'gift' sets only the visibility predicate visible-wipe: the agent's own, always known
    assert not any("'gift'" in f.message for f in findings)


def test_a_scenarios_camera_sees_what_it_recognises():
    _, findings = lint(GREASE, scenario_path=CAMERA)
    messages = [msg for _, _, msg in _new(findings)]
    assert not any("'smudged'" in msg for msg in messages)  # the camera recognises it
    assert ("hazard 'grease' sets 'greasy', which no visible action mentions and no camera sees: "
            "the agent will not sense it until it unlocks 'wipe'") in messages
    assert not any("no scenario given" in msg for msg in messages)


def test_a_scenario_for_another_domain_is_an_error():
    _, findings = lint(ROOT / "domains/warehouse/domain.pddl", scenario_path=CAMERA)
    assert [(f.severity, f.loc.line, f.loc.col) for f in findings] == [(Severity.ERROR, 1, 1)]
    assert "the scenario is for domain" in findings[0].message


def test_the_add_wins_as_the_semantics_says():
    """The warning's claim, checked against the interpreter (deletes first, then adds)."""
    authored = read_authored(GREASE)
    problem = read_problem(PROBLEM, authored.domain)
    sem = Semantics(authored.domain, problem)
    flicker = authored.hazard("flicker")
    after = sem.apply_effect(flicker.effect, frozenset(problem.init), {"?p": "a"}).state
    assert m.Atom("greasy") in after


def test_outcomes_of_a_oneof_never_clash_with_each_other():
    _, findings = lint(HERE / "coin.pddl")
    assert _new(findings) == [(12, 3, "effect adds and deletes (tails): in PDDL the add wins")]


@pytest.mark.parametrize("domain", ["domains/robot/domain.pddl", "domains/warehouse/domain.pddl",
                                    "tests/domains/gusty_drone/domain.pddl", "tests/domains/drone/domain.pddl"])
def test_no_new_warning_on_our_examples(domain):
    _, findings = lint(ROOT / domain)
    assert _new(findings) == []


def test_no_new_warning_with_the_case_studys_scenario():
    _, findings = lint(ROOT / "domains/robot/domain.pddl", scenario_path=ROOT / "problems/robot/scenario.toml")
    assert findings == []


def test_no_new_warning_on_the_readmes_determinised_tireworld(benchmarks, tmp_path):
    d = benchmarks / "fond" / "tireworld"
    done = afplan("compile", str(d / "domain.pddl"), str(d / "p02.pddl"), "-o", str(tmp_path))
    assert done.returncode == 0, done.stderr
    _, findings = lint(tmp_path / "determinised.pddl")
    assert findings == []


def test_check_prints_them_and_exits_0_or_1_with_strict():
    done = afplan("check", GREASE, "--scenario", CAMERA)
    assert done.returncode == 0 and done.stdout == ""
    assert (f"{GREASE}:7:4: warning: hazard 'grease' sets 'greasy', which no visible action mentions "
            "and no camera sees: the agent will not sense it until it unlocks 'wipe'") in done.stderr.splitlines()
    assert "0 errors, 5 warnings" in done.stderr
    assert afplan("check", "--strict", GREASE).returncode == 1
