"""The store's contract, the same on SQLite and on PostgreSQL (``spec`` runs each test on both):
learn and recall, duplicates, domain-wide facts, forget by domain, world and date,
export and import giving the same facts back, on either backend from either."""

from __future__ import annotations

import json
import random
import time
from datetime import datetime, timedelta, timezone

import pytest

from antifragile_pddl.agent.memory import DOMAIN_WIDE, KINDS, Fact, Recalled
from antifragile_pddl.store import SCHEMA_VERSION, open_store
from antifragile_pddl.store.base import parse_before, utc_iso
from antifragile_pddl.store.exchange import export_text, facts_of_export


def _facts() -> list[Fact]:
    cls = {"name": "slippery", "schemas": ["slip"], "visibility": ["oil", "ölfleck-✓"],
           "recommendation": {"when": "now", "duration": "all", "mode": "robust"}}
    return [Fact("source", "(oil c1_1)", {"atom": "(oil c1_1)"}, "seed-1", 1),
            Fact("hazard", "1:3:0", {"hazard": "slip", "step": 3, "expected": ["(at c2_1)"], "actual": ["(at c1_1)"],
                                     "action": "(move c1_1 c2_1 east)", "mission": 1, "hazard_class": None,
                                     "source_facts": ["(oil c1_1)"], "cost": [1, 2.5]}, "seed-1", 1),
            Fact("avoid", "slip", {"schema": "slip"}, DOMAIN_WIDE, 2),
            Fact("class", json.dumps(cls, sort_keys=True), cls, DOMAIN_WIDE, 2),
            Fact("escalation", "slippery:robust", {"class": "slippery", "response": "robust"}, "seed-2", 3),
            Fact("unlocked", "oil-visible", {"predicate": "oil-visible"}, "seed-2", 3)]


def _same(r: Recalled) -> tuple:
    """A fact as it must survive any trip (ids aside)."""
    f = r.fact
    return (r.domain, f.kind, f.key, f.world, f.mission, json.dumps(f.body, sort_keys=True), r.agent, r.run,
            r.learned_at)


def test_learn_and_recall(spec):
    with open_store(spec) as s:
        facts = _facts()
        assert [s.learn("robot", "agent-1", "run-a", f) for f in facts] == [True] * len(facts)
        s.learn("robot", "agent-2", "run-b", Fact("source", "(oil c9_9)", {"atom": "(oil c9_9)"}, "seed-3"))
        s.learn("rovers", "agent-3", "run-c", Fact("avoid", "slip", {"schema": "slip"}, DOMAIN_WIDE))
        got = s.recall("robot", "seed-1")
        # its world's facts and the domain's domain-wide ones, by id; not another world's, not another domain's
        assert [(r.fact.kind, r.fact.key) for r in got] == [(f.kind, f.key) for f in facts[:4]]
        assert [r.id for r in got] == sorted(r.id for r in got)
        assert [r.fact for r in got] == facts[:4] and [r.fact.body for r in got] == [f.body for f in facts[:4]]
        assert {(r.domain, r.agent, r.run) for r in got} == {("robot", "agent-1", "run-a")}
        assert [r.fact.key for r in s.recall("robot", "seed-3")] == ["slip", facts[3].key, "(oil c9_9)"]
        assert [r.fact.key for r in s.recall("robot", "nowhere")] == ["slip", facts[3].key]  # domain-wide only
        assert [r.fact.key for r in s.recall("rovers", "seed-1")] == ["slip"]
        assert s.recall("blocks", "seed-1") == []
        # after: only what came since
        first = got[1].id
        assert [r.fact.key for r in s.recall("robot", "seed-1", after=first)] == [f.key for f in facts[2:4]]
        assert s.recall("robot", "seed-1", after=max(r.id for r in s.facts())) == []
        # learned_at: UTC, ISO 8601, now
        for r in got:
            t = datetime.fromisoformat(r.learned_at)
            assert t.tzinfo is not None and abs(datetime.now(timezone.utc) - t) < timedelta(minutes=5)
            assert utc_iso(r.learned_at) == r.learned_at


def test_learning_twice_is_learning_once(spec):
    with open_store(spec) as s:
        f = Fact("source", "(oil c1_1)", {"atom": "(oil c1_1)"}, "seed-1")
        assert s.learn("robot", "a1", "r1", f) is True
        assert s.learn("robot", "a1", "r1", f) is False
        # another agent, another run, another body, another mission: the same fact (insert-only)
        assert s.learn("robot", "a2", "r2", Fact("source", "(oil c1_1)", {"atom": "(other)"}, "seed-1", 5)) is False
        (r,) = s.facts()
        assert (r.agent, r.run, r.fact.body, r.fact.mission) == ("a1", "r1", {"atom": "(oil c1_1)"}, 0)
        # the identity is (domain, world, kind, key): any of them differing is another fact
        assert s.learn("rovers", "a1", "r1", f)
        assert s.learn("robot", "a1", "r1", Fact("source", "(oil c1_1)", {}, "seed-2"))
        assert s.learn("robot", "a1", "r1", Fact("unlocked", "(oil c1_1)", {}, "seed-1"))
        assert s.learn("robot", "a1", "r1", Fact("source", "(oil c1_2)", {}, "seed-1"))
        assert len(s.facts()) == 5
    with open_store(spec, create=False) as s:  # kept: another connection sees them
        assert len(s.facts()) == 5


def test_select_and_forget(spec):
    with open_store(spec) as s:
        for f in _facts():
            s.learn("robot", "a", "r", f)
        s.learn("rovers", "a", "r", Fact("source", "(at r1 w1)", {"atom": "(at r1 w1)"}, "p01"))
        assert [r.fact.kind for r in s.facts(domain="robot", world="seed-1")] == ["source", "hazard"]
        assert [r.fact.kind for r in s.facts(world=DOMAIN_WIDE)] == ["avoid", "class"]  # exactly '' here
        assert [r.domain for r in s.facts(domain="rovers")] == ["rovers"]
        summary = s.summary()
        assert summary.schema_version == SCHEMA_VERSION and summary.total == 7
        assert summary.backend == ("sqlite" if "://" not in spec else "postgresql")
        assert summary.created_by.startswith("afplan ")
        assert [tuple(c) for c in summary.counts] == sorted(
            [("robot", "seed-1", "source", 1), ("robot", "seed-1", "hazard", 1), ("robot", "", "avoid", 1),
             ("robot", "", "class", 1), ("robot", "seed-2", "escalation", 1), ("robot", "seed-2", "unlocked", 1),
             ("rovers", "p01", "source", 1)])
        assert s.summary(domain="robot", world="seed-2").total == 2
        assert s.forget(domain="robot", world="seed-2") == 2
        assert s.forget(domain="robot", world="seed-2") == 0
        assert s.forget(world=DOMAIN_WIDE) == 2
        assert [r.fact.key for r in s.recall("robot", "seed-1")] == ["(oil c1_1)", "1:3:0"]
        assert s.forget(domain="robot") == 2
        assert [r.domain for r in s.facts()] == ["rovers"]
        last = max(r.id for r in s.facts())
        assert s.forget() == 1 and s.facts() == []
        # ids are never reused, not even after everything was forgotten
        s.learn("robot", "a", "r", _facts()[0])
        assert s.facts()[0].id > last


def test_before_a_date(spec):
    with open_store(spec) as s:
        s.learn("robot", "a", "r", Fact("source", "(old)", {}, "w"))
        time.sleep(0.02)
        cut = datetime.now(timezone.utc)
        time.sleep(0.02)
        s.learn("robot", "a", "r", Fact("source", "(new)", {}, "w"))
        assert [r.fact.key for r in s.facts(before=cut)] == ["(old)"]
        # a time with another zone is the same instant
        assert [r.fact.key for r in s.facts(before=cut.astimezone(timezone(timedelta(hours=-5))))] == ["(old)"]
        assert s.facts(before=parse_before("2000-01-01")) == []
        assert len(s.facts(before=parse_before("2999-12-31"))) == 2
        assert s.forget(before=cut) == 1
        assert [r.fact.key for r in s.facts()] == ["(new)"]


def test_export_then_import_gives_the_same_facts(spec, tmp_path):
    with open_store(spec) as s:
        for i, f in enumerate(_facts()):
            s.learn("robot", f"agent-{i % 2}", f"run-{i % 3}", f)
        s.learn("rovers", "x", "y", Fact("source", "(at r1 w1)", {"atom": "(at r1 w1)"}, "p01"))
        original = s.facts()
        text = export_text(original)
    doc = json.loads(text)
    assert doc["format"] == "afplan-knowledge" and doc["version"] == SCHEMA_VERSION
    assert [set(f) for f in doc["facts"]] == [{"id", "domain", "world", "kind", "key", "body", "mission", "agent",
                                               "run", "learned_at"}] * len(original)
    back = facts_of_export(doc, "export.json")
    assert [_same(r) for r in back] == [_same(r) for r in original]
    other = str(tmp_path / "other.db")
    with open_store(other) as t:
        assert t.add(back) == len(original)
        assert t.add(back) == 0  # known already
        assert [_same(r) for r in t.facts()] == [_same(r) for r in original]
    with open_store(spec) as s:  # back into the first: nothing new
        assert s.add(back) == 0
        assert s.forget(domain="rovers") == 1
        assert s.add(back) == 1
        assert sorted(map(_same, s.facts())) == sorted(map(_same, original))


def test_sqlite_and_postgresql_trade_facts(tmp_path, pg_url):
    """An export of one backend imports into the other, and back, the same."""
    with open_store(str(tmp_path / "k.db")) as lite:
        for f in _facts():
            lite.learn("robot", "a", "r", f)
        original = lite.facts()
    with open_store(pg_url) as pg:
        assert pg.add(facts_of_export(json.loads(export_text(original)), "x")) == len(original)
        there = pg.facts()
    assert [_same(r) for r in there] == [_same(r) for r in original]
    with open_store(str(tmp_path / "again.db")) as again:
        again.add(facts_of_export(json.loads(export_text(there)), "x"))
        assert [_same(r) for r in again.facts()] == [_same(r) for r in original]


def test_every_kind_and_odd_text_round_trips(spec):
    odd = ["", "a'b\"c", "; DROP TABLE facts; --", "ünïcödé ✓ 🤖", "tab\there\nnewline"]
    with open_store(spec) as s:
        for i, text in enumerate(odd):
            for kind in KINDS:
                s.learn(text or "d", text, text, Fact(kind, f"{text}{i}", {"text": text}, text))
        got = s.facts()
        assert len(got) == len(odd) * len(KINDS)
        assert {(r.agent, r.fact.body["text"]) for r in got} == {(t, t) for t in odd}
        # a long key that does not compress (a class fact's key is its JSON): kept, and known again
        rng = random.Random(1)
        long = "".join(rng.choice("abcdefghijklmnopqrstuvwxyz0123456789") for _ in range(20_000))
        assert s.learn("robot", "a", "r", Fact("class", long, {"name": "big"}, DOMAIN_WIDE))
        assert not s.learn("robot", "a", "r", Fact("class", long, {"name": "big"}, DOMAIN_WIDE))
        assert s.learn("robot", "a", "r", Fact("class", long[:-1] + "!", {"name": "big2"}, DOMAIN_WIDE))
        assert [r.fact.key for r in s.facts(domain="robot")] == [long, long[:-1] + "!"]


def test_a_store_is_a_context_manager_and_closes(spec):
    with open_store(spec) as s:
        s.learn("robot", "a", "r", _facts()[0])
    with pytest.raises(Exception):
        s.facts()  # closed


def test_threads_may_share_a_store(spec):
    """The agent's manager may learn from another thread than the one that opened the store."""
    import threading

    with open_store(spec) as s:
        errors = []

        def work(t):
            try:
                for n in range(50):
                    s.learn("robot", f"t{t}", "r", Fact("source", f"({t} {n})", {}, "w"))
                    s.recall("robot", "w")
            except Exception as e:  # noqa: BLE001
                errors.append(e)

        threads = [threading.Thread(target=work, args=(t,)) for t in range(4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert errors == [] and len(s.facts()) == 200
