"""The learner baseline (``q-learning``, antifragile_pddl/gym/qlearning.py) on the slippery
chain: a design of the registry, trained then frozen, the same game for the same seed, its
trace read as every design's, and a small batch of it beside another design that
``afplan report`` reads."""

from __future__ import annotations

import copy
import json
import subprocess
import sys

import pytest

from antifragile_pddl.agent.designs import Q_GAMES, design
from antifragile_pddl.agent.game import load, options_for
from antifragile_pddl.experiments.metrics import mission_metrics
from antifragile_pddl.gym.env import AfplanEnv
from antifragile_pddl.gym.qlearning import Settings, play, run_q_game, train
from conftest import ROOT, without_timings

CHAIN = ROOT / "tests/domains/chain"


@pytest.fixture(scope="module")
def chain():
    return load(str(CHAIN / "domain.pddl"), str(CHAIN / "scenario.toml"))


def test_the_design_and_its_budgets():
    q = design("q-learning")
    assert q.mechanisms.acts_by == "q-learning" and q.mechanisms.q_games == Q_GAMES and not q.memory
    assert design("q-learning-20").mechanisms == q.mechanisms.__class__(**{**q.mechanisms.__dict__, "q_games": 20})
    for bad in ("q-learning-0", "q-learning-020", "q-learning-x", "q-learning-100001"):
        with pytest.raises(ValueError, match="q-learning-<N>"):
            design(bad)
    s = Settings(11)
    assert s.epsilon(0) == 1.0 and s.epsilon(10) == pytest.approx(0.05) and s.epsilon(5) == pytest.approx(0.525)


def test_training_learns_and_the_recorded_game_is_frozen(chain):
    env = AfplanEnv(chain)
    table = train(env, Settings(30), seed=1)
    assert table.values, "training met no state"
    kept = copy.deepcopy(table.values)
    outcomes = play(env, table, seed=1)
    assert table.values == kept  # frozen: playing changed nothing
    assert [o.achieved for o in outcomes] == [True, True, True]


def test_the_same_seed_gives_the_same_game_traced_as_every_design(chain):
    options = options_for(chain, design("q-learning-30"))
    first, second = (run_q_game(chain, options, seed=2) for _ in range(2))
    assert [without_timings(e) for e in first.trace.events] == [without_timings(e) for e in second.trace.events]
    run = first.trace.events[0]
    assert run["type"] == "run" and run["design"] == "q-learning-30" and run["training"]["learning"] == "frozen"
    metrics = mission_metrics(first.trace.events, chain)
    assert [(m["achieved"], m["steps"], m["cost"], m["hazards"]) for m in metrics] == \
        [(o.achieved, o.steps, o.cost, o.hazards) for o in first.summary.missions]
    assert first.all_achieved and sum(m["hazards"] for m in metrics) == len(first.strikes)


def test_a_small_batch_with_the_learner_goes_through_the_report(tmp_path):
    exp = tmp_path / "exp.toml"
    exp.write_text('name = "q"\nseeds = [1, 2]\ndesigns = ["q-learning-30", "visible-only"]\n'
                   f'[[scenario]]\nname = "chain"\nfile = "{CHAIN / "scenario.toml"}"\n')
    afplan = [sys.executable, "-m", "antifragile_pddl.cli.main"]
    out = tmp_path / "out"
    r = subprocess.run([*afplan, "batch", str(exp), "-o", str(out), "--workers", "1"], capture_output=True,
                       text=True, timeout=300, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    records = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    learner = [x for x in records if x["design"] == "q-learning-30"]
    assert len(learner) == 2 and all(x["status"] == "ok" and len(x["missions"]) == 3 for x in learner)
    assert all(m["achieved"] and m["optimum"] is not None for x in learner for m in x["missions"])
    r = subprocess.run([*afplan, "report", str(out), "-o", str(tmp_path / "report")], capture_output=True,
                       text=True, timeout=300, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert "q-learning-30" in r.stdout and (tmp_path / "report" / "summary.csv").is_file()


def test_afplan_run_plays_the_learner_and_says_so(tmp_path):
    """`afplan run --design q-learning-N` (and so a batch record's replay command) plays the
    Q-learning game: no plan is made, and a hazard is told without a prediction."""
    from click.testing import CliRunner

    from antifragile_pddl.cli.main import main

    trace = tmp_path / "t.jsonl"
    r = CliRunner().invoke(main, ["run", str(CHAIN / "domain.pddl"), "--scenario", str(CHAIN / "scenario.toml"),
                                  "--design", "q-learning-20", "--seed", "1", "--trace", str(trace)])
    assert r.exit_code in (0, 1), r.output
    assert "q-learning-20 agent" in r.output and "plan (" not in r.output
    events = [json.loads(line) for line in trace.read_text().splitlines()]
    assert events[0]["training"] == {"games": 20, "states": events[0]["training"]["states"], "learning": "frozen"}
    assert not [e for e in events if e["type"] == "plan"]
    with pytest.raises(ValueError, match="gym"):  # the agent layer's game refuses it
        from antifragile_pddl.agent.game import run_game
        from antifragile_pddl.planning.solve import PlanRequest

        sc = load(str(CHAIN / "domain.pddl"), str(CHAIN / "scenario.toml"))
        run_game(sc, options_for(sc, design("q-learning-20")), PlanRequest(), seed=1)
