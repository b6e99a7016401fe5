"""The learning-quality measures: walks of the real environment, strikes against the
environment itself, and precision and recall that notice a wrong model."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

from antifragile_pddl.agent.game import load
from antifragile_pddl.agent.learner import HazardModel
from antifragile_pddl.authoring.scenario import HazardActivation
from antifragile_pddl.environment import Environment
from antifragile_pddl.experiments.learning_quality import learn, quality, strikes_at, true_hazards, walk
from antifragile_pddl.pddl import model as m
from antifragile_pddl.pddl.semantics import Semantics

ROOT = Path(__file__).resolve().parents[2]
WAREHOUSE = str(ROOT / "domains" / "warehouse" / "domain.pddl")
ROBOT = str(ROOT / "domains" / "robot" / "domain.pddl")


def test_a_walk_is_its_seed_and_strikes_exactly_where_a_true_hazard_can():
    scenario = load(ROBOT, None)
    first, again = walk(scenario, 7, 600), walk(scenario, 7, 600)
    assert [(x.step, x.strike) for x in first] == [(x.step, x.strike) for x in again]
    assert any(x.strike for x in first) and any(not x.strike for x in first)
    sem = Semantics(scenario.authored.domain, scenario.problem)
    truth = true_hazards(scenario)
    assert {h.name for h in truth} == {"oil-slip", "ice-slip"}  # what the scenario activates
    for x in first:
        can = [h.name for h in truth if strikes_at(h, sem, x.before, x.step)]
        # the scenario's hazards strike with probability 1: a step strikes if and only if one can
        assert bool(can) == (x.strike is not None), x.step
        if x.strike is not None:
            assert x.strike.hazard in can and x.strike.trigger == x.step


def test_strikes_at_agrees_with_the_environment_in_sampled_situations():
    scenario = load(WAREHOUSE, None)
    situations = [(x.before, x.step) for x in walk(scenario, 3, 300)]
    sem = Semantics(scenario.authored.domain, scenario.problem)
    (skid,) = true_hazards(scenario)
    for state, step in situations:
        env = Environment(scenario, 1)
        env.mission_number, env.state = 1, state
        assert strikes_at(skid, sem, state, step) == (env.execute(step) is not None)


def test_a_wrong_observation_costs_effect_precision_and_the_scores_are_reported():
    scenario = replace(load(ROBOT, None), hazards=(HazardActivation("oil-slip"),))
    labelled = walk(scenario, 2, 2000, strikes=3)
    situations = [(x.before, x.step) for x in walk(scenario, 102, 150)]
    sem = Semantics(scenario.authored.domain, scenario.problem)
    good = quality(learn(scenario, labelled), labelled, true_hazards(scenario), situations, sem, "sound")
    assert good.overall.effect_precision == good.overall.effect_recall == 1.0
    assert good.seen == 1 and good.declared == 1 and [k for k, _ in good.hazards] == ["oil-slip"]
    k = next(i for i, x in enumerate(labelled) if x.strike is not None)
    noisy = labelled[:k] + [replace(labelled[k], observed=labelled[k].observed | {m.Atom("sand", ("c0_0",))})]
    bad = quality(learn(scenario, noisy), noisy, true_hazards(scenario), situations, sem, "sound")
    assert bad.overall.effect_recall == 1.0 and bad.overall.effect_precision < 1.0
    record = json.loads(json.dumps(good.as_dict()))
    assert record["bound"] == "sound" and record["hazards"]["oil-slip"]["strikes"] == 3
    for scores in (record["overall"], record["hazards"]["oil-slip"]):
        for key, v in scores.items():
            assert key in ("strikes", "situations") or v is None or 0 <= v <= 1, key


def test_a_model_that_saw_no_strike_scores_nothing_and_sees_no_hazard():
    scenario = load(WAREHOUSE, None)
    quiet = [x for x in walk(scenario, 5, 200) if x.strike is None]
    sem = Semantics(scenario.authored.domain, scenario.problem)
    situations = [(x.before, x.step) for x in quiet]
    model = learn(scenario, quiet, HazardModel.empty(scenario.authored.domain, scenario.problem))
    q = quality(model, quiet, true_hazards(scenario), situations, sem, "complete")
    assert q.seen == 0 and q.hazards == () and q.overall.source_precision is None
    assert q.overall.strike_precision is None  # it never strikes
    assert q.overall.agreement == 1.0 - sum(strikes_at(h, sem, s, st) for s, st in situations
                                            for h in true_hazards(scenario)) / len(situations)
