"""Training with deliberate hazards (experiments/training.py): real Fast Downward, real files.

One short mission up the robot's east aisle, oil planted there: the steady state, the
journal (the same seed gives the same journal but for elapsed_s), resuming a journal a
killed run left, and the control game that never writes to the knowledge store."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from antifragile_pddl.agent import designs
from antifragile_pddl.agent.game import load, options_for
from antifragile_pddl.agent.memory import Session
from antifragile_pddl.authoring.schedule import SteadyState, read_schedule
from antifragile_pddl.errors import InputError
from antifragile_pddl.experiments.training import exit_code, train
from antifragile_pddl.planning.solve import PlanRequest
from antifragile_pddl.store import open_store
from conftest import ROOT

HERE = Path(__file__).parent / "training"
DOMAIN = str(ROOT / "domains/robot/domain.pddl")
REQUEST = PlanRequest(config="optimal")


@pytest.fixture(scope="module")
def aisle():
    sc = load(DOMAIN, str(HERE / "aisle.toml"))
    objects = {o.name for o in sc.problem.objects} | {c.name for c in sc.authored.domain.constants}
    schedule = read_schedule(HERE / "aisle-spills.toml", sc.authored, objects, sc.problem.init)
    return sc, schedule, options_for(sc, designs.ANTIFRAGILE, hazards="declared")


def lines(path: Path) -> list[dict]:
    return [{k: v for k, v in json.loads(ln).items() if k != "elapsed_s"} for ln in path.read_text().splitlines()]


@pytest.fixture(scope="module")
def full(aisle, tmp_path_factory):
    sc, schedule, opts = aisle
    path = tmp_path_factory.mktemp("train") / "journal.jsonl"
    seen = []
    records = train(sc, schedule, 2, 0, opts, REQUEST, journal_path=path, progress=seen.append)
    return path, records, seen


def test_each_episode_probes_the_steady_state_before_and_after(full):
    path, records, seen = full
    assert [r["episode"] for r in records] == [1, 2] and [r["seed"] for r in records] == [0, 1]
    assert seen == records  # told of each as it ended
    for r in records:
        assert r["status"] == "completed" and r["error"] is None
        before, after = r["steady_states"]["before"], r["steady_states"]["after"]
        assert before == {"achieved": 1, "missions": 1, "cost": 8.0, "met": True}  # the aisle, no oil
        assert r["injected"] >= 1 and r["injected"] == sum(h["injected"] for h in r["hazards"])
        planted = {a for h in r["hazards"] if h["injected"] for a in h["planted"]}  # none: struck on its own spill
        assert planted and planted <= {"(oil c4_1)", "(oil c4_2)", "(oil c4_3)"}
        # a slip on planted oil costs the small steps back: far above 1.25 x 8
        assert after["achieved"] == 1 and after["cost"] > 1.25 * before["cost"] and not after["met"]
        assert r["deviated"] is True
        assert r["experiment"] == str(HERE / "aisle-spills.toml") and r["base_seed"] == 0
    assert exit_code(records) == 1
    assert lines(path) == [{k: v for k, v in r.items() if k != "elapsed_s"} for r in records]


def test_a_resumed_journal_is_the_journal_of_an_uninterrupted_run(aisle, full, tmp_path):
    sc, schedule, opts = aisle
    path = tmp_path / "journal.jsonl"
    train(sc, schedule, 1, 0, opts, REQUEST, journal_path=path)  # killed after episode 1 ...
    with open(path, "a") as f:
        f.write('{"experiment": "half a li')  # ... while writing episode 2's line
    played = []
    records = train(sc, schedule, 2, 0, opts, REQUEST, journal_path=path, progress=played.append, resume=True)
    assert [r["episode"] for r in played] == [2]  # episode 1 was not played again
    assert lines(path) == lines(full[0])  # the same seed, the same journal but for elapsed_s
    assert [r["episode"] for r in records] == [1, 2]


def test_a_journal_of_another_seed_is_not_resumed(aisle, full, tmp_path):
    sc, schedule, opts = aisle
    before = full[0].read_bytes()
    with pytest.raises(InputError) as e:
        train(sc, schedule, 3, 1, opts, REQUEST, journal_path=full[0], resume=True)
    assert (e.value.loc.line, e.value.loc.col) == (1, 1) and "base_seed is 0, not 1" in e.value.message
    assert full[0].read_bytes() == before


def test_the_injected_game_learns_into_the_store_and_the_control_never_writes(aisle, tmp_path):
    sc, schedule, opts = aisle
    store_path = tmp_path / "knowledge.sqlite"
    with open_store(str(store_path)) as store:
        factory = lambda e: Session(store, sc.authored.domain.name, sc.problem.name, "agent-1", f"train#{e}")  # noqa: E731
        (record,) = train(sc, schedule, 1, 0, opts, REQUEST, factory)
        runs = {r.run for r in store.recall(sc.authored.domain.name, sc.problem.name)}
    assert record["injected"] >= 1
    assert runs == {"train#1"}  # the facts the injected game learned (the planted oil among them)


def test_the_steady_state_hypothesis():
    s = SteadyState(0.75, 0.25)
    assert s.met(3, 4, 100.0) and not s.met(2, 4, 1.0)
    assert s.met(4, 4, 125.0, 100.0) and not s.met(4, 4, 126.0, 100.0)
