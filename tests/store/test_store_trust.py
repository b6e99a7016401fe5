"""A store is a trust boundary: what comes back from an import or a shared store is judged.

Every malformed export of the corpus (``malformed_facts``) is refused whole (exit 2, the file,
the fact and the field named, no internal error, nothing imported); every malformed fact
written straight into a shared SQLite or PostgreSQL store, bypassing import, is quarantined:
a fleet on that store runs every agent to its missions, reports each quarantined fact and
exits 0; ``show --quarantined`` lists them and ``forget --quarantined`` removes them."""

from __future__ import annotations

import json
import re
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from antifragile_pddl.agent.memory import Fact
from antifragile_pddl.cli.main import main
from antifragile_pddl.errors import InputError
from antifragile_pddl.store import open_store
from antifragile_pddl.store.base import Quarantined, read_row

from .malformed_facts import CASES, FIELDS, GOOD, export, rows

ROOT = Path(__file__).resolve().parents[2]
DOMAIN = str(ROOT / "domains/robot/domain.pddl")
# facts the agent would have crashed on, or used although malformed, before they were judged
MUST_QUARANTINE = ("source atom a number", "unlocked predicate a list", "escalation an integer response",
                   "learned declaration a number", "hazard hazard a number", "hazard step a string",
                   "a body not JSON", "hazard too deep", "learned_at far in the future", "an unknown kind")


def knowledge(*args: str):
    return CliRunner().invoke(main, ["knowledge", *args], catch_exceptions=False)


def test_the_corpus_covers_every_kind_and_is_large_enough():
    assert len(CASES) >= 49
    assert {kind for _, kind, _, _ in FIELDS} == set(GOOD)


@pytest.mark.parametrize("name,text", CASES, ids=[name for name, _ in CASES])
def test_every_malformed_export_is_refused_whole(tmp_path, name, text):
    f = tmp_path / "bad.json"
    f.write_text(text, encoding="utf-8")
    store = tmp_path / "k.db"
    r = knowledge("import", str(store), str(f))
    assert r.exit_code == 2, (r.exit_code, r.output)
    assert "internal error" not in r.stderr and "Traceback" not in r.stderr
    assert re.match(rf"{re.escape(str(f))}(:\d+:\d+)?: (facts\[[01]\] \(\w+\): \S|not a knowledge export: )",
                    r.stderr), r.stderr
    assert len(r.stderr.splitlines()) == 1
    assert not store.exists()  # nothing imported, not even the good fact before it


def test_a_bad_fact_is_named_with_its_line_and_column(tmp_path):
    f = tmp_path / "bad.json"
    bad = json.loads(export(GOOD["escalation"]))["facts"][0]
    bad["body"]["response"] = 2
    f.write_text(export(GOOD["source"]).replace("]}", ",\n   " + json.dumps(bad) + "]}"))
    r = knowledge("import", str(tmp_path / "k.db"), str(f))
    assert r.exit_code == 2
    assert r.stderr.startswith(f"{f}:2:4: facts[1] (escalation): body.response is 2, expected one of "), r.stderr


def test_the_good_facts_import(tmp_path):
    f = tmp_path / "good.json"
    f.write_text(export(*GOOD.values()))
    r = knowledge("import", str(tmp_path / "k.db"), str(f))
    assert r.exit_code == 0 and "7 new" in r.output, r.output


def test_the_store_refuses_to_write_what_would_hurt_a_reader(tmp_path):
    with open_store(str(tmp_path / "k.db")) as s:
        for body in ({"atom": 5}, {"atom": "oil ))("}, {"atom": float("nan")}, {"atom": "(a)", "x": "\ud800"}):
            with pytest.raises(InputError, match="refused a malformed source fact"):
                s.learn("robot", "a", "r", Fact("source", "(oil c1_1)", body, "w"))
        with pytest.raises(InputError, match="mission"):
            s.learn("robot", "a", "r", Fact("source", "(oil c1_1)", {"atom": "(oil c1_1)"}, "w", 2 ** 70))
        assert s.facts() == []


def _write_sqlite(path: str) -> list[tuple[str, int]]:
    """The malformed rows written straight into the SQLite store at ``path``: (name, id)."""
    open_store(path).close()
    conn = sqlite3.connect(path)
    out = []
    for name, row in [*rows(), ("mission too large for SQLite", ("robot", "warehouse", "source", "(oil c6_6)",
                                                                  '{"atom": "(oil c6_6)"}', "9" * 30, "a", "r",
                                                                  GOOD["source"]["learned_at"]))]:
        cur = conn.execute("INSERT INTO facts (domain, world, kind, key, body, mission, agent, run, learned_at) "
                           "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)", row)
        out.append((name, cur.lastrowid))
    conn.commit()
    conn.close()
    return out


def _write_postgres(url: str) -> list[tuple[str, int]]:
    import psycopg

    open_store(url).close()
    out = []
    with psycopg.connect(url, autocommit=True) as conn:
        for name, row in rows():
            (id_,) = conn.execute("INSERT INTO afplan_facts (domain, world, kind, key, body, mission, agent, run, "
                                  "learned_at) VALUES (%s, %s, %s, %s, %s, %s, %s, %s, %s) RETURNING id",
                                  row).fetchone()
            out.append((name, id_))
    return out


@pytest.fixture(params=["sqlite", "postgresql"])
def poisoned(request, tmp_path) -> tuple[str, list[tuple[str, int]]]:
    """A shared store holding every malformed fact, and the (name, id) of each."""
    if request.param == "sqlite":
        spec = str(tmp_path / "fleet.sqlite")
        return spec, _write_sqlite(spec)
    spec = request.getfixturevalue("pg_url")
    return spec, _write_postgres(spec)


def test_a_fleet_member_cannot_stop_the_fleet(poisoned, tmp_path):
    spec, written = poisoned
    with open_store(spec) as s:
        quarantined = {q.id: q for q in s.quarantined()}
    ids = dict(written)
    assert all(ids[name] in quarantined for name in MUST_QUARANTINE if name in ids)
    p = subprocess.run([sys.executable, "-m", "antifragile_pddl", "fleet", DOMAIN, "--agents", "2", "--knowledge",
                        spec, "--json"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    agents = json.loads(p.stdout)["agents"]
    assert len(agents) == 2 and all(a["achieved"] == len(a["missions"]) == 4 and a["stopped"] is None for a in agents)
    for id_, q in quarantined.items():  # each reported once by each agent, with its id and reason
        said = [line for line in p.stderr.splitlines() if f"fact #{id_} " in line]
        assert len(said) == 2 and all("quarantined" in line and q.reason in line for line in said), p.stderr
    assert "Traceback" not in p.stderr and "internal error" not in p.stderr

    # kept and listed; forget --quarantined removes exactly those
    shown = json.loads(knowledge("show", spec, "--quarantined", "--json").stdout)["quarantined"]
    assert sorted(q["id"] for q in shown) == sorted(quarantined)
    with open_store(spec) as s:
        kept = len(s.facts())
    r = knowledge("forget", spec, "--quarantined")
    assert r.exit_code == 0 and f"forgot {len(quarantined)} quarantined facts" in r.output, r.output
    with open_store(spec) as s:
        assert s.quarantined() == [] and len(s.facts()) == kept


def test_a_row_is_judged_whatever_it_holds():
    for name, row in rows():
        v = read_row((1, *row))
        if name in MUST_QUARANTINE:
            assert isinstance(v, Quarantined) and v.reason, name
