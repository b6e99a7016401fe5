"""The statistics of a batch (experiments/statistics.py) on hand-made missions, each value
checked against a computation made here: scipy called directly on the numbers worked out
by hand, a Clopper-Pearson bound in closed form, a paired difference averaged by hand.
And the hazard-free optimum (experiments/optimum.py) against a fresh Fast Downward call."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from antifragile_pddl.experiments import statistics as st

ROBOT = "domains/robot/domain.pddl"
CASE = "problems/robot/scenario.toml"


def _scipy_percentile(values) -> tuple[float, float]:
    """The interval statistics.py should give: scipy's own, on the same numbers."""
    ci = stats.bootstrap((np.asarray(values, dtype=float),), np.mean, confidence_level=0.95, n_resamples=9999,
                         method="percentile", rng=np.random.default_rng(st.SEED)).confidence_interval
    return ci.low, ci.high


def _missions(table: dict[tuple[str, int, int], list[float]], column: str = "value", design: str = "d") -> pd.DataFrame:
    """Missions from {(family, world, seed): [value of mission 1, 2, ...]}."""
    return pd.DataFrame([{"family": f, "world": w, "seed": s, "number": k, "agent": "agent-1", "design": design,
                          column: v} for (f, w, s), values in table.items() for k, v in enumerate(values, 1)])


# Four worlds, three seeds each; every seed of a world plays the same game (hazards that
# always strike): the seeds do not vary, the worlds do.
SAME_SEEDS = {("grid", w, s): values for w, values in enumerate([[1, 1, 0, 0], [1, 1, 1, 0], [0, 0, 0, 0],
                                                                 [1, 1, 1, 1]]) for s in (1, 2, 3)}


# ---------------------------------------------------------------- intervals


def test_the_bootstrap_is_scipys_on_the_same_numbers():
    values = [0.2, 0.4, 0.0, 0.6, 0.2, 0.8, 0.4]
    assert st.bootstrap_interval(values) == pytest.approx(_scipy_percentile(values))
    assert st.bootstrap_interval(values) == st.bootstrap_interval(values)  # seeded: the same each time
    assert st.bootstrap_interval([3.0, 3.0, 3.0]) == (3.0, 3.0)  # no spread: a point
    assert all(math.isnan(x) for x in st.bootstrap_interval([0.4, float("nan")]))  # one value: none


def test_the_world_is_the_unit_not_the_seed():
    frame = _missions(SAME_SEEDS)
    # A world's value: its missions over every seed -- 2/4, 3/4, 0, 1.
    by_world = st.summarise(frame, ["family"], {"value": "v"}).iloc[0]
    assert by_world["v"] == pytest.approx(0.5625)
    assert (by_world["v_low"], by_world["v_high"]) == pytest.approx(_scipy_percentile([0.5, 0.75, 0.0, 1.0]))
    assert by_world["v_low"] < by_world["v_high"] and by_world["v_n"] == 4
    assert by_world["v_interval"] == "95% percentile bootstrap over 4 worlds"
    # The old unit: each seed pooling every world -- 9/16 three times, an interval of nothing.
    by_seed = st.summarise(frame, ["family"], {"value": "v"}, unit="seed").iloc[0]
    assert by_seed["v"] == pytest.approx(0.5625) and by_seed["v_low"] == by_seed["v_high"] == pytest.approx(0.5625)


def test_one_world_is_the_spread_of_its_seeds_and_says_so():
    frame = _missions({("case", 0, s): v for s, v in [(1, [10.0, 20.0]), (2, [10.0, 30.0]), (3, [14.0, 20.0])]})
    row = st.summarise(frame, ["family"], {"value": "v"}).iloc[0]
    assert row["v"] == pytest.approx((15 + 20 + 17) / 3)
    assert (row["v_low"], row["v_high"]) == pytest.approx(_scipy_percentile([15.0, 20.0, 17.0]))
    assert row["v_interval"] == "95% percentile bootstrap over 3 seeds of one world"
    one = st.summarise(frame[frame["seed"] == 1], ["family"], {"value": "v"}).iloc[0]
    assert one["v"] == 15.0 and math.isnan(one["v_low"]) and one["v_interval"] == "none: one world, one seed"


def test_clopper_pearson_in_closed_form():
    # n of n achieved: the lower bound solves p^n = 0.025; none of n: 1 - 0.025^(1/n) above
    low, high = st.exact_interval(20, 20)
    assert low == pytest.approx(0.025 ** (1 / 20)) and low == pytest.approx(0.8315665, abs=1e-7) and high == 1.0
    assert st.exact_interval(0, 80) == pytest.approx((0.0, 1 - 0.025 ** (1 / 80)))
    assert st.exact_interval(3, 10) == pytest.approx((stats.beta.ppf(0.025, 3, 8), stats.beta.ppf(0.975, 4, 7)))


def test_a_rate_at_100_or_0_percent_has_an_exact_interval_over_its_missions():
    # Five worlds x four missions, each achieved in both seeds: 20 distinct missions.
    frame = _missions({("grid", w, s): [1.0] * 4 for w in range(5) for s in (1, 2)}, "success")
    row = st.summarise(frame, ["family"], {"success": "rate"}, rates=("success",)).iloc[0]
    assert (row["rate"], row["rate_low"], row["rate_high"]) == pytest.approx((1.0, 0.025 ** (1 / 20), 1.0))
    assert row["rate_n"] == 20 and row["rate_interval"] == "95% exact binomial over 20 missions"
    none = st.summarise(frame.assign(success=0.0), ["family"], {"success": "rate"}, rates=("success",)).iloc[0]
    assert (none["rate_low"], none["rate_high"]) == pytest.approx((0.0, 1 - 0.025 ** (1 / 20)))
    # a rate between: the bootstrap over worlds, not the exact interval
    mixed = _missions(SAME_SEEDS, "success")
    row = st.summarise(mixed, ["family"], {"success": "rate"}, rates=("success",)).iloc[0]
    assert (row["rate_low"], row["rate_high"]) == pytest.approx(_scipy_percentile([0.5, 0.75, 0.0, 1.0]))


# ---------------------------------------------------------------- relative cost and the profile


def test_relative_cost_counts_a_failure_at_the_penalty():
    ms = pd.DataFrame({"achieved": [True, False, True, True, True, False],
                       "cost": [30.0, 4.0, 0.0, 5.0, 12.0, 3.0],
                       "optimum": [10.0, 8.0, 0.0, 0.0, None, None]})
    got = st.relative_cost(ms).tolist()
    assert got[:3] == [3.0, st.PENALTY, 1.0] and st.PENALTY == 10.0
    assert all(math.isnan(x) for x in got[3:5])  # a cost with a 0 optimum; achieved, no optimum known
    assert got[5] == st.PENALTY  # not achieved where no plan reaches the goal: a failure all the same
    older = ms.assign(optimum=[None] * 6)  # records from before optima: no relative cost at all
    assert st.relative_cost(older).isna().all()


def test_the_performance_profile_by_hand():
    rows = []
    # run (world 0, seed 1): 20 / 10 = 2; (0, 2): 33 / 10 = 3.3; (1, 1): a failure; (1, 2): 10 / 10 = 1
    for (w, s), missions in {(0, 1): [(True, 8, 4), (True, 12, 6)], (0, 2): [(True, 13, 4), (True, 20, 6)],
                             (1, 1): [(True, 5, 5), (False, 1, 5)], (1, 2): [(True, 5, 5), (True, 5, 5)]}.items():
        for k, (a, c, o) in enumerate(missions, 1):
            rows.append({"design": "d", "family": "f", "world": w, "seed": s, "agent": "agent-1", "number": k,
                         "achieved": a, "cost": float(c), "optimum": float(o)})
    ms = pd.DataFrame(rows)
    runs = st.performance_profile(ms, [1.0, 2.0, 3.3, 100.0], per="run")
    assert runs["share"].tolist() == [0.25, 0.5, 0.75, 0.75] and set(runs["n"]) == {4}
    # missions: 2, 2, 3.25, 3.33, 1, failed, 1, 1
    missions = st.performance_profile(ms, [1.0, 2.0, 3.3, 100.0], per="mission")
    assert missions["share"].tolist() == [3 / 8, 5 / 8, 6 / 8, 7 / 8]


# ---------------------------------------------------------------- paired differences


def _pairs():
    """Two designs on three worlds x two seeds x two missions: design a's values and b's."""
    a = {("g", 0, 1): [3.0, 5.0], ("g", 0, 2): [3.0, 6.0], ("g", 1, 1): [2.0, 2.0], ("g", 1, 2): [4.0, 2.0],
         ("g", 2, 1): [9.0, 1.0], ("g", 2, 2): [9.0, 1.0]}
    b = {("g", 0, 1): [1.0, 5.0], ("g", 0, 2): [2.0, 5.0], ("g", 1, 1): [2.0, 3.0], ("g", 1, 2): [3.0, 3.0],
         ("g", 2, 1): [1.0, 1.0], ("g", 2, 2): [2.0, 1.0]}
    return pd.concat([_missions(a, design="a"), _missions(b, design="b")], ignore_index=True)


def test_a_paired_difference_by_hand():
    p = st.paired(_pairs(), "a", "b", "value", lower_is_better=True)
    # differences a - b, world by world: (2, 0, 1, 1) -> 1; (0, -1, 1, -1) -> -1/4; (8, 0, 7, 0) -> 15/4
    worlds = [1.0, -0.25, 3.75]
    assert p.pairs == 12 and p.difference.value == pytest.approx(sum(worlds) / 3)
    assert (p.difference.low, p.difference.high) == pytest.approx(_scipy_percentile(worlds))
    assert p.difference.words == "95% percentile bootstrap over 3 worlds"
    # lower is better: a is better where its value is lower (2 pairs), worse in 6, tied in 4
    assert (p.better, p.worse, p.tied) == pytest.approx((2 / 12, 6 / 12, 4 / 12))
    # rank-biserial of the worlds' mean differences: ranks of |1|, |-0.25|, |3.75| are 2, 1, 3
    assert p.effect == pytest.approx((2 + 3 - 1) / 6)
    assert p.p == pytest.approx(stats.wilcoxon(worlds).pvalue)
    assert st.paired(_pairs(), "b", "a", "value").difference.value == pytest.approx(-sum(worlds) / 3)


def test_the_rank_biserial_is_the_wilcoxon_statistic_rescaled():
    d = [0.5, -1.5, 2.0, 3.0, -0.25, 4.0, 1.0]
    positive = stats.wilcoxon(d, alternative="greater").statistic  # the sum of the positive ranks
    total = len(d) * (len(d) + 1) / 2
    assert st.rank_biserial(d) == pytest.approx(2 * positive / total - 1)
    assert st.rank_biserial([0.0, 0.0]) != st.rank_biserial([0.0, 0.0])  # no difference: NaN
    assert st.wilcoxon_p([0.0, 0.0, 0.0]) == 1.0 and math.isnan(st.wilcoxon_p([1.0]))


def test_a_pair_needs_both_missions_and_one_world_has_no_test():
    frame = _pairs()
    frame = frame[frame["world"] == 0]
    frame.loc[(frame["design"] == "b") & (frame["seed"] == 2) & (frame["number"] == 2), "value"] = float("nan")
    p = st.paired(frame, "a", "b", "value")
    assert p.pairs == 3 and p.difference.unit == "seed" and math.isnan(p.p)
    # seed 1: (2, 0) -> 1; seed 2: (1,) -> 1
    assert p.difference.value == pytest.approx(1.0) and p.difference.low == p.difference.high == 1.0
    assert p.difference.words == "95% percentile bootstrap over 2 seeds of one world"


# ---------------------------------------------------------------- the hazard-free optimum


def test_the_optimum_is_a_fresh_optimal_plans_cost():
    from antifragile_pddl.agent.game import load
    from antifragile_pddl.authoring.compiler import ActionSet, compile_task
    from antifragile_pddl.experiments.optimum import Optima, mission_optimum
    from antifragile_pddl.pddl.writer import write_formula
    from antifragile_pddl.planning.solve import PlanRequest, Route, plan

    scenario = load(ROBOT, CASE)
    mission = scenario.missions[0]
    dock = scenario.waypoint("dock").facts
    start = sorted(str(a) for a in dock)
    fluents = scenario.authored.fluent_predicates
    init = frozenset({a for a in scenario.true_state() if a.predicate not in fluents} | set(dock))
    fresh = plan(compile_task(scenario.authored, scenario.problem, ActionSet.ALL, init=init, goal=mission.goal),
                 PlanRequest(config="optimal", route=Route.DRIVER))
    goal = write_formula(mission.goal)
    assert mission_optimum(scenario, start, goal) == fresh.plan.cost == 11  # coarse moves round the shelves
    optima = Optima()  # on the scenario's translation, as a batch worker asks it
    assert optima.of(scenario, ("case",), start, goal) == 11.0 and len(optima.translations) == 1
    off_centre = [s.replace("(fine-pos mid)", "(fine-pos n)") for s in start]
    assert optima.of(scenario, ("case",), off_centre, goal) > 11.0  # small steps first, at their cost
    assert mission_optimum(scenario, start, "(at nowhere)") is None


def test_missions_pair_within_one_mission_order():
    # two orders of one world and seed: a mission pairs with the same order's, never across
    frame = pd.concat([_missions({("g", 0, 1): [1.0, 2.0]}, design="a").assign(variant="as-written"),
                       _missions({("g", 0, 1): [5.0, 7.0]}, design="a").assign(variant="reversed"),
                       _missions({("g", 0, 1): [0.0, 1.0]}, design="b").assign(variant="as-written"),
                       _missions({("g", 0, 1): [4.0, 4.0]}, design="b").assign(variant="reversed")])
    p = st.paired(frame, "a", "b", "value")
    assert p.pairs == 4 and p.difference.value == pytest.approx((1 + 1 + 1 + 3) / 4)
