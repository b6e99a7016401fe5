"""Named designs and the metrics read off a trace, on real games (no mocks): the metrics
agree with the run's own summary, mission by mission, on the case study and on a
generated world, for every base design and some antifragile variants."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from antifragile_pddl.agent import designs
from antifragile_pddl.agent.game import load, options_for, run_game
from antifragile_pddl.authoring.policy import Duration, Mode, Recommendation, Strategy, Timing
from antifragile_pddl.agent.designs import REGISTRY
from antifragile_pddl.experiments.metrics import mission_metrics
from antifragile_pddl.experiments.spec import WorldParams
from antifragile_pddl.experiments.worlds import generate
from antifragile_pddl.planning.solve import PlanRequest

ROOT = Path(__file__).resolve().parents[2]  # not from conftest: tests/experiments has its own

ROBOT = str(ROOT / "domains/robot/domain.pddl")
CASE = str(ROOT / "problems/robot/scenario.toml")
REQUEST = PlanRequest(config="optimal")
BASE = ["plan-once", "visible-only", "all-visible", "antifragile"]
VARIANTS = ["antifragile-later-current-resilient-direct", "antifragile-now-all-resilient",
            "antifragile-later-all-robust-leave-first"]


@pytest.fixture(scope="module")
def case():
    return load(ROBOT, CASE)


@pytest.fixture(scope="module")
def games(case):
    """One game of the case study per design (seed 1)."""
    return {d: run_game(case, options_for(case, designs.design(d)), REQUEST, seed=1) for d in BASE + VARIANTS}


# ---------------------------------------------------------------- designs


def test_every_named_design_is_documented_and_parses_to_itself():
    names = REGISTRY.names()
    assert names[:4] == BASE and len(names) == len(set(names))
    assert designs.design("antifragile-memory").memory and designs.design("antifragile-learning").learn
    assert not designs.design("antifragile-learning").memory and not designs.design("antifragile").learn
    trained = designs.design("antifragile-trained")
    assert trained.learn and trained.trained and not designs.design("antifragile-learning").trained
    for name, doc in REGISTRY.forms():
        assert len(doc) > 20 and "\n" not in doc
        if "<" not in name:
            assert designs.design(name).name == name and designs.design(name).description == doc
    for name in ("antifragile-now-all-robust", "antifragile-later-current-resilient-direct",
                 "antifragile-now-current-resilient-leave-first"):
        assert designs.design(name).name == name


def test_fleet_designs_name_their_size():
    for n in (1, 2, 8, 64):
        spec = designs.design(f"fleet-{n}")
        assert spec.fleet == n and spec.mechanisms == replace(designs.ANTIFRAGILE.mechanisms, fleet=n)
        assert not spec.memory and spec.description.startswith(f"{n} antifragile agents")
    for bad in ("fleet", "fleet-0", "fleet-65", "fleet-04", "fleet-x", "fleet-2-robust"):
        with pytest.raises(ValueError, match="fleet-<N>"):
            designs.design(bad)


def test_design_names_mean_what_they_say():
    assert designs.design("plan-once") is designs.PLAN_ONCE and not designs.PLAN_ONCE.mechanisms.replans
    assert designs.design("visible-only") is designs.VISIBLE_ONLY
    assert designs.design("all-visible") is designs.ALL_VISIBLE and not designs.ALL_VISIBLE.mechanisms.partition
    plain = designs.design("antifragile")
    assert plain is designs.ANTIFRAGILE and plain.strategy is None and plain.recommendation is None
    v = designs.design("antifragile-later-current-resilient-direct")
    assert v.mechanisms == designs.ANTIFRAGILE.mechanisms and v.strategy is Strategy.DIRECT
    assert v.recommendation == Recommendation(Timing.LATER, Duration.CURRENT, Mode.RESILIENT)
    w = designs.design("antifragile-now-all-robust")
    assert w.strategy is None and w.recommendation == Recommendation(Timing.NOW, Duration.ALL, Mode.ROBUST)
    assert designs.design("antifragile-now-all-robust-leave-first").strategy is Strategy.LEAVE_FIRST


@pytest.mark.parametrize("bad", ["antifragle", "antifragile-soon-all-robust", "antifragile-now-all",
                                 "antifragile-now-all-robust-sideways", "", "ANTIFRAGILE"])
def test_an_unknown_design_is_a_value_error_naming_the_valid_forms(bad):
    with pytest.raises(ValueError) as e:
        designs.design(bad)
    text = str(e.value)
    assert repr(bad) in text and "antifragile-<when>-<duration>-<mode>[-<strategy>]" in text
    assert "plan-once" in text and "rejoin | leave-first | direct" in text


def test_run_options_take_the_scenarios_policy_unless_the_design_sets_one(case):
    assert options_for(case, designs.design("antifragile")) == options_for(case, designs.ANTIFRAGILE)
    assert options_for(case, designs.design("visible-only")) == options_for(case, designs.VISIBLE_ONLY)
    o = options_for(case, designs.design("antifragile-later-current-resilient-direct"))
    assert o.mechanisms == designs.ANTIFRAGILE.mechanisms and o.strategy is Strategy.DIRECT
    assert o.recommendation == Recommendation(Timing.LATER, Duration.CURRENT, Mode.RESILIENT)
    assert o.max_hazards == case.max_hazards
    kept = options_for(case, designs.design("antifragile-now-all-resilient"))
    assert kept.strategy is case.strategy and kept.recommendation.mode is Mode.RESILIENT


# ---------------------------------------------------------------- metrics


def _agree(events, scenario, summary):
    metrics = mission_metrics(events, scenario)
    assert [x["number"] for x in metrics] == [o.number for o in summary.missions]
    for x, o in zip(metrics, summary.missions):
        assert (x["achieved"], x["cost"], x["steps"], x["hazards"], x["attempts"], x["name"]) == \
            (o.achieved, o.cost, o.steps, o.hazards, o.attempts, o.name), (x, o)
        assert x["reason"] == o.reason
    return metrics


@pytest.mark.parametrize("design", BASE + VARIANTS)
def test_metrics_agree_with_the_summary_on_the_case_study(games, case, design):
    r = games[design]
    metrics = _agree(r.trace.events, case, r.summary)
    assert metrics == mission_metrics(r.trace.events, case.authored)  # the domain alone will do here
    assert all(x["planning_s"] >= 0 and x["support_cost"] >= 0 for x in metrics)
    before = 0
    for x in metrics:
        assert x["hazards_before"] == before
        before += x["hazards"]


def test_the_antifragile_agent_unlocks_the_small_actions_once_and_carries_their_support(games):
    first, *rest = mission_metrics(games["antifragile"].trace.events, load(ROBOT, CASE))
    assert first["achieved"] and first["hazards"] >= 1 and first["replans"] >= 1
    assert first["empowering"] == 1 and first["empowering_cost"] == 1.0  # enable-fine-sensors, cost 1
    assert first["unlocked"] == 2  # visible-small-move, visible-small-turn
    assert all(x["empowering"] == 0 and x["unlocked"] == 0 for x in rest)
    # once small-move (3) and small-turn (2) are visible, a step carries more than move + turn (2)
    later = rest[1]
    assert later["support_cost"] > 2 * (later["steps"])
    # D = current: what was unlocked is given up after each goal, and unlocked again
    current = mission_metrics(games["antifragile-later-current-resilient-direct"].trace.events, load(ROBOT, CASE))
    assert sum(x["unlocked"] for x in current) > 2


def test_support_cost_is_visible_actions_times_steps(games, case):
    """visible-only carries move + turn (1 + 1) at every step; all-visible also small-move (3)
    and small-turn (2), from the start and whatever it executes: 7 a step."""
    only = mission_metrics(games["visible-only"].trace.events, case)
    every = mission_metrics(games["all-visible"].trace.events, case)
    assert sum(x["steps"] for x in only) > 0 and sum(x["steps"] for x in every) > 0
    for a, b in zip(only, every):
        assert a["support_cost"] == 2 * a["steps"] and b["support_cost"] == 7 * b["steps"]
        assert b["unlocked"] == 0  # nothing hidden to unlock


def test_plan_once_meets_its_hazard_and_stops(games, case):
    metrics = mission_metrics(games["plan-once"].trace.events, case)
    assert metrics[0]["hazards"] == 1 and not metrics[0]["achieved"] and metrics[0]["replans"] == 0
    assert metrics[0]["reason"].startswith("a deviation from its only plan")


def test_the_missions_metrics_add_up_to_the_game(games, case):
    metrics = mission_metrics(games["antifragile"].trace.events, case)
    assert len(metrics) == 4 and all(m["achieved"] for m in metrics)
    assert sum(m["cost"] for m in metrics) == sum(o.cost for o in games["antifragile"].summary.missions)
    assert sum(m["hazards"] for m in metrics) == 3 and games["antifragile"].stopped is None


def test_a_trace_cut_short_lists_the_missions_never_reached(games, case):
    events = games["antifragile"].trace.events
    cut = next(i for i, e in enumerate(events) if e["type"] == "mission" and e["number"] == 3)
    metrics = mission_metrics(events[:cut] + [{"type": "stopped", "reason": "planner failure: x"}], case)
    assert [x["number"] for x in metrics] == [1, 2, 3, 4]
    assert [x["achieved"] for x in metrics] == [True, True, False, False]
    assert metrics[2]["attempts"] == 0 and metrics[3]["name"] == case.missions[3].name


@pytest.mark.parametrize("design", BASE + ["antifragile-later-all-robust"])
def test_metrics_agree_with_the_summary_on_a_generated_world(tmp_path_factory, design):
    out = tmp_path_factory.mktemp("world")
    params = WorldParams(width=5, height=5, blocked=0.1, oil=2, ice=1, missions=3, hazard_probability=0.8)
    scenario = load(ROBOT, str(generate(params, 3, ROOT / "domains/robot/domain.pddl", out)))
    for seed in (1, 2):
        r = run_game(scenario, options_for(scenario, designs.design(design)), REQUEST, seed=seed)
        assert r.stopped is None
        _agree(r.trace.events, scenario, r.summary)
