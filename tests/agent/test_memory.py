"""Knowledge that outlives a run: the case study played twice on one real SQLite store.

The second run starts from what the first one learned -- where the oil and the ice are,
the hazard class, the capabilities that handle it -- and meets none of them by surprise.
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

from click.testing import CliRunner

from antifragile_pddl.agent import designs
from antifragile_pddl.agent.game import load, options_for, run_game
from antifragile_pddl.agent.memory import DOMAIN_WIDE, Fact, Session, facts_of, with_facts
from antifragile_pddl.cli.main import main
from antifragile_pddl.pddl.semantics import State
from antifragile_pddl.planning.solve import PlanRequest
from antifragile_pddl.store import open_store

ROOT = Path(__file__).resolve().parents[2]
DOMAIN = str(ROOT / "domains/robot/domain.pddl")


def _play(store_path: Path, run: str, design: designs.Design = designs.ANTIFRAGILE):
    sc = load(DOMAIN, None)
    with open_store(str(store_path)) as store:
        session = Session(store, sc.authored.domain.name, sc.problem.name, "agent-1", run)
        result = run_game(sc, options_for(sc, design), PlanRequest(config="optimal"), seed=1, memory=session)
    return result, session


def _hazards(result) -> list[dict]:
    return [e for e in result.trace.events if e["type"] == "hazard"]


def test_a_second_run_knows_what_the_first_one_met(tmp_path):
    store = tmp_path / "knowledge.sqlite"
    first, s1 = _play(store, "run-1")
    met = {a for e in _hazards(first) for a in e["inferred"] + e["camera"]}
    assert first.all_achieved and len(_hazards(first)) == 3 and s1.recalled == 0 and s1.written > 0

    second, s2 = _play(store, "run-2")
    assert second.all_achieved
    assert _hazards(second) == []  # every spill and the ice planned around from the first mission on
    recalled = [e for e in second.trace.events if e["type"] == "recalled"]
    assert recalled and recalled[0]["mission"] == 1 and s2.recalled == s1.written
    sources = {f["key"] for f in recalled[0]["facts"] if f["kind"] == "source"}
    assert {"(oil c1_1)", "(oil c2_4)", "(ice c0_4)"} <= sources and sources <= met | sources
    assert not any(f["other_agent"] for f in recalled[0]["facts"])
    # the capabilities unlocked for good are regained before the first mission
    first_plan = next(e for e in second.trace.events if e["type"] == "plan")
    assert first_plan["purpose"] == "empower" and first_plan["actions"] == ["(enable-fine-sensors)"]
    assert s2.written == 0  # nothing new was learned

    with sqlite3.connect(store) as db:
        assert db.execute("PRAGMA integrity_check").fetchone() == ("ok",)


def test_facts_of_a_knowledge_come_back_as_the_same_knowledge(tmp_path):
    first, _ = _play(tmp_path / "k.sqlite", "run-1")
    k = first.summary.knowledge
    facts = facts_of(k, "warehouse", frozenset({"visible-move", "visible-turn"}))
    kinds = {f.kind for f in facts}
    assert kinds == {"source", "hazard", "avoid", "class", "unlocked"}
    assert all(f.world == (DOMAIN_WIDE if f.kind in ("class", "avoid") else "warehouse") for f in facts)
    with open_store(str(tmp_path / "round.sqlite")) as store:
        for f in facts:
            assert store.learn("robot", "agent-1", "run-1", f)
            assert not store.learn("robot", "agent-1", "run-1", f)  # the same fact, once
        recalled = store.recall("robot", "warehouse")
    fresh = type(k).initial(k.authored, k.problem, State(k.problem.init), frozenset({"visible-move", "visible-turn"}))
    back, unfit = with_facts(fresh, recalled)
    assert unfit == []
    assert back.avoid == k.avoid and back.classes == k.classes
    statics = lambda kn: {a for a in kn.belief if a.predicate in ("oil", "ice")}  # noqa: E731
    assert statics(back) == statics(k)
    fluent = lambda s: {a for a in s if a.predicate in k.authored.fluent_predicates}  # noqa: E731
    assert [(r.hazard, r.step, r.expected, r.actual) for r in back.history] == \
           [(r.hazard, r.step, fluent(r.expected), fluent(r.actual)) for r in k.history]  # e, c: their fluents
    assert all(r.origin == "agent-1@run-1" for r in back.history)
    assert back.internal_goals == {"visible-small-move", "visible-small-turn"}


def test_facts_that_do_not_fit_the_domain_are_set_apart(tmp_path):
    path = tmp_path / "k.sqlite"
    with open_store(str(path)) as store:
        store.learn("robot", "a", "r", Fact("source", "(lava c1_1)", {"atom": "(lava c1_1)"}, "warehouse"))
        store.learn("robot", "a", "r", Fact("source", "(oil c9_9)", {"atom": "(oil c9_9)"}, "warehouse"))
        store.learn("robot", "a", "r", Fact("avoid", "quicksand", {"schema": "quicksand"}, DOMAIN_WIDE))
        store.learn("robot", "a", "r", Fact("source", "(oil c2_1)", {"atom": "(oil c2_1)"}, "warehouse"))
    result = CliRunner().invoke(main, ["run", DOMAIN, "--knowledge", str(path), "--json"])
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert out["memory"]["recalled"] == 1 and out["memory"]["unfit"] == 3
    assert "3 recalled facts do not fit this domain" in result.stderr


def test_designs_that_learn_nothing_leave_the_store_alone(tmp_path):
    path = tmp_path / "k.sqlite"
    result = CliRunner().invoke(main, ["run", DOMAIN, "--design", "visible-only", "--knowledge", str(path)])
    assert result.exit_code == 1  # visible-only fails the case study
    assert "neither learns nor recalls" in result.stderr and not path.exists()


def test_a_bad_store_is_refused_before_the_run(tmp_path):
    path = tmp_path / "k.sqlite"
    path.write_bytes(b"not a database at all, just text\n" * 10)
    trace = tmp_path / "trace.jsonl"
    result = CliRunner().invoke(main, ["run", DOMAIN, "--knowledge", str(path), "--trace", str(trace)])
    assert result.exit_code == 2 and str(path) in result.stderr and "Traceback" not in result.output
    assert path.read_bytes().startswith(b"not a database") and not trace.exists()
