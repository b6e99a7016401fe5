"""bench/macq_observer.py's conversion to and from macq (skipped without macq: it is a
benchmark extra, bench/.venv-macq; run with
``PYTHONPATH=. bench/.venv-macq/bin/python -m pytest tests/experiments/test_macq_observer.py``)."""

import sys
from pathlib import Path

import pytest

pytest.importorskip("macq")

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))

import macq_observer  # noqa: E402

from antifragile_pddl.agent.game import load  # noqa: E402
from antifragile_pddl.experiments.learning_quality import true_hazards, walk  # noqa: E402
from antifragile_pddl.pddl.semantics import Semantics  # noqa: E402


def test_observer_learns_the_intersection_and_the_union_of_the_strikes():
    scenario = load(str(ROOT / "domains" / "robot" / "domain.pddl"), None)
    labelled = walk(scenario, 1, 2000, strikes=5)
    strikes = [x for x in labelled if x.strike is not None]
    assert strikes
    learned = macq_observer.Observer(scenario).learn(strikes)
    assert set(learned) == {(x.step.action, x.step.args) for x in strikes}
    for key, (source, effect) in learned.items():
        mine = [x for x in strikes if (x.step.action, x.step.args) == key]
        assert {a for _, a in source} == frozenset.intersection(*(x.before for x in mine))
        assert effect == set().union(*({(True, a) for a in x.observed - x.before}
                                       | {(False, a) for a in x.before - x.observed} for x in mine))
    situations = [(x.before, x.step) for x in walk(scenario, 2, 50)]
    scores = macq_observer.score(learned, labelled, true_hazards(scenario), situations,
                                 Semantics(scenario.authored.domain, scenario.problem), scenario.authored.domain)
    # the whole state before is learned: every atom true at each strike of the ground action
    assert 0 < scores["source_precision"] < 0.5 < scores["source_recall"] <= 1
    assert all(v is None or 0 <= v <= 1 for v in scores.values())
