"""The design registry: a design is its mechanisms, and the agent reads nothing else.

Real games of the case study (the real Fast Downward): a design registered under another
name with the antifragile agent's mechanisms plays the antifragile agent's game; each
mechanism switched off alone changes what it should and nothing it should not.
"""

from __future__ import annotations

from dataclasses import replace

import pytest

from antifragile_pddl.agent import designs
from antifragile_pddl.agent.designs import Design, Mechanisms, Registry
from antifragile_pddl.agent.game import load, options_for, run_game
from antifragile_pddl.planning.solve import PlanRequest

from conftest import ROOT

REQUEST = PlanRequest(config="optimal")


@pytest.fixture(scope="module")
def case():
    return load(str(ROOT / "domains/robot/domain.pddl"), None)


def _play(case, design: Design):
    return run_game(case, options_for(case, design), REQUEST, seed=1)


def _events(run, kind):
    return [e for e in run.trace.events if e["type"] == kind]


def _without(events, *keys):
    return [{k: v for k, v in e.items() if not k.endswith("_s") and k not in keys} for e in events]


@pytest.fixture(scope="module")
def antifragile(case):
    return _play(case, designs.ANTIFRAGILE)


def test_the_agent_reads_the_mechanisms_never_the_name(case, antifragile):
    twin = Design("my-own-agent", "the antifragile mechanisms under another name", designs.ANTIFRAGILE.mechanisms)
    run = _play(case, twin)
    assert run.trace.events[0]["design"] == "my-own-agent"
    assert _without(run.trace.events[1:], "planner_s", "route", "engine") == \
        _without(antifragile.trace.events[1:], "planner_s", "route", "engine")


def test_without_unlocking_the_agent_learns_sources_but_never_empowers(case, antifragile):
    run = _play(case, designs.design("visible-only-learning"))
    assert not _events(run, "analysis") and not [e for e in _events(run, "plan") if e["purpose"] == "empower"]
    hazards = _events(run, "hazard")
    assert hazards and hazards[0]["hazard"] == "oil-slip"  # identified: its source is learned
    assert any(a.predicate == "oil" for a in run.summary.knowledge.belief) if run.summary else True
    assert _events(antifragile, "analysis")  # the antifragile agent analyses the same slip


def test_all_visible_learning_starts_with_every_action_and_plans_around_known_sources(case):
    run = _play(case, designs.design("all-visible-learning"))
    first = _events(run, "mission")[0]
    assert {"small-move", "small-turn"} <= set(first["visible"])
    assert run.all_achieved
    later = [e for e in _events(run, "plan") if e["mission"] > 1 and e["purpose"] == "mission"]
    assert later and all(e["mode"] == "robust" for e in later)  # it learned where the oil is
    bare = _play(case, designs.ALL_VISIBLE)
    assert all(e["hazard"] is None for e in _events(bare, "hazard"))  # the baseline identifies nothing


def test_a_new_design_is_one_registration_and_unknown_names_say_what_exists():
    reg = Registry()
    mine = reg.register(Design("careful", "plans around known sources, never unlocks", Mechanisms(unlocking=False)))
    assert reg.get("careful") is mine and reg.names() == ["careful"]
    with pytest.raises(ValueError, match="registered twice"):
        reg.register(mine)
    with pytest.raises(ValueError, match="did you mean 'careful'"):
        reg.get("carefull")
    assert replace(mine.mechanisms, unlocking=True) == Mechanisms()


def test_every_registered_design_has_a_description_the_help_lists():
    from antifragile_pddl.cli.main import main
    from click.testing import CliRunner

    text = CliRunner().invoke(main, ["batch", "--help"], terminal_width=200).output
    for name, doc in designs.REGISTRY.forms():
        assert name in text and len(doc) > 20
