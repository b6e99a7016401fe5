"""``afplan knowledge`` as a user runs it: the real command (a subprocess) for the main paths,
click's runner for the many small ones."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from antifragile_pddl.agent.memory import DOMAIN_WIDE, Fact
from antifragile_pddl.cli.main import main
from antifragile_pddl.store import open_store

ROOT = Path(__file__).resolve().parents[2]


def afplan(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "antifragile_pddl.cli.main", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)


def knowledge(*args: str):
    return CliRunner().invoke(main, ["knowledge", *args], catch_exceptions=False)


HAZARD = {"hazard": "slip", "step": 3, "expected": ["(at c2_1)"], "actual": ["(at c1_1)"], "action": None,
          "mission": 1, "hazard_class": "slippery", "source_facts": ["(oil c1_1)"]}


def _fill(spec: str) -> str:
    with open_store(spec) as s:
        s.learn("robot", "agent-1", "run-a", Fact("source", "(oil c1_1)", {"atom": "(oil c1_1)"}, "seed-1", 1))
        s.learn("robot", "agent-1", "run-a", Fact("hazard", "1:3:0", HAZARD, "seed-1", 1))
        s.learn("robot", "agent-2", "run-b", Fact("avoid", "slip", {"schema": "slip"}, DOMAIN_WIDE, 2))
        s.learn("rovers", "agent-3", "run-c", Fact("unlocked", "seen", {"predicate": "seen"}, "p01", 0))
    return spec


def test_show(tmp_path):
    store = _fill(str(tmp_path / "k.db"))
    done = afplan("knowledge", "show", store)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0] == (f"{store}: SQLite knowledge store, schema version 1 (created by afplan "
                        f"{__import__('antifragile_pddl').__version__}): 4 facts")
    assert "robot, world seed-1: 2 facts (1 source, 1 hazard)" in lines
    assert "robot, domain-wide: 1 fact (1 avoid)" in lines
    assert "rovers, world p01: 1 fact (1 unlocked)" in lines
    (oil,) = [ln for ln in lines if "(oil c1_1)" in ln]
    assert oil.startswith("  #1  source  ") and "(agent agent-1, run run-a, mission 1, 20" in oil
    assert oil.endswith(" UTC)")
    only = knowledge("show", store, "--domain", "robot", "--world", "")
    assert only.exit_code == 0
    assert only.stdout.splitlines()[0].endswith("1 fact of domain robot, domain-wide")
    assert "slip" in only.stdout and "(oil c1_1)" not in only.stdout


def test_show_json(tmp_path):
    store = _fill(str(tmp_path / "k.db"))
    done = afplan("knowledge", "show", store, "--json")
    assert done.returncode == 0
    doc = json.loads(done.stdout)
    assert {k: doc[k] for k in ("store", "backend", "format", "schema_version", "total")} == {
        "store": store, "backend": "sqlite", "format": "afplan-knowledge", "schema_version": 1, "total": 4}
    assert doc["counts"] == [{"domain": "robot", "world": "", "kind": "avoid", "facts": 1},
                             {"domain": "robot", "world": "seed-1", "kind": "hazard", "facts": 1},
                             {"domain": "robot", "world": "seed-1", "kind": "source", "facts": 1},
                             {"domain": "rovers", "world": "p01", "kind": "unlocked", "facts": 1}]
    assert [f["key"] for f in doc["facts"]] == ["(oil c1_1)", "1:3:0", "slip", "seen"]
    assert doc["facts"][0] == {"id": 1, "domain": "robot", "world": "seed-1", "kind": "source", "key": "(oil c1_1)",
                               "body": {"atom": "(oil c1_1)"}, "mission": 1, "agent": "agent-1", "run": "run-a",
                               "learned_at": doc["facts"][0]["learned_at"]}
    sub = json.loads(knowledge("show", store, "--json", "--domain", "rovers").stdout)
    assert sub["total"] == 1 and [f["kind"] for f in sub["facts"]] == ["unlocked"]


def test_export_and_import(tmp_path):
    store = _fill(str(tmp_path / "k.db"))
    out = tmp_path / "sub" / "export.json"
    done = afplan("knowledge", "export", store, "-o", str(out))
    assert done.returncode == 0 and done.stdout == ""
    assert done.stderr == f"afplan: exported 4 facts of {store} to {out}\n"
    assert afplan("knowledge", "export", store).stdout == out.read_text()  # stdout: the same
    doc = json.loads(out.read_text())
    assert doc["format"] == "afplan-knowledge" and doc["version"] == 1 and len(doc["facts"]) == 4
    new = tmp_path / "new.db"
    done = afplan("knowledge", "import", str(new), str(out))
    assert done.returncode == 0, done.stderr
    assert done.stdout == f"imported 4 facts from {out} into {new}: 4 new, 0 already known\n"
    assert afplan("knowledge", "import", str(new), str(out)).stdout.endswith(": 0 new, 4 already known\n")
    a, b = (json.loads(knowledge("show", s, "--json").stdout)["facts"] for s in (store, str(new)))
    assert [{k: v for k, v in f.items() if k != "id"} for f in a] == [{k: v for k, v in f.items() if k != "id"}
                                                                       for f in b]
    one = json.loads(knowledge("export", store, "--domain", "robot", "--world", "seed-1").stdout)
    assert [f["key"] for f in one["facts"]] == ["(oil c1_1)", "1:3:0"]


@pytest.mark.parametrize("text, where, message", [
    ('{"format": "afplan-knowledge", "version": 1,\n "facts": [\n  {"domain": "robot",, }]}', ":3:22:", "not JSON"),
    ("", ":1:1:", "not JSON"),
    ('[1, 2]', ": ", "not a knowledge export: a JSON a list"),
    ('{"format": "other", "version": 1, "facts": []}', ": ", 'not a knowledge export: "format" is \'other\''),
    ('{"format": "afplan-knowledge", "version": 9, "facts": []}', ": ",
     "knowledge export version 9 is newer than this afplan reads (1): upgrade afplan"),
    ('{"format": "afplan-knowledge", "version": 1, "facts": {}}', ": ", '"facts" is an object, expected a list'),
])
def test_a_bad_export_file_imports_nothing(tmp_path, text, where, message):
    bad = tmp_path / "bad.json"
    bad.write_text(text)
    store = tmp_path / "k.db"
    r = knowledge("import", str(store), str(bad))
    assert r.exit_code == 2
    assert r.stderr.startswith(f"{bad}{where}") and message in r.stderr, r.stderr
    assert not store.exists()  # not even created


def test_one_bad_fact_imports_nothing(tmp_path):
    store = _fill(str(tmp_path / "k.db"))
    doc = json.loads(knowledge("export", store).stdout)
    doc["facts"] = [dict(f, domain="elsewhere") for f in doc["facts"]]
    for bad, message in [({"mission": -1}, '"mission" is -1'), ({"kind": "rumour"}, '"kind" is \'rumour\''),
                         ({"learned_at": "yesterday"}, '"learned_at" is \'yesterday\''),
                         ({"body": "text"}, '"body" is a string, expected an object'),
                         ({"colour": "red"}, '"colour" is not a field of a fact')]:
        facts = [dict(f) for f in doc["facts"]]
        facts[2].update(bad)
        f = tmp_path / "bad.json"
        f.write_text(json.dumps({**doc, "facts": facts}))
        r = knowledge("import", store, str(f))
        assert r.exit_code == 2 and re.match(rf"{re.escape(str(f))}:1:\d+: facts\[2\]( \(\w+\))?: ", r.stderr)
        assert message in r.stderr, r.stderr
        assert json.loads(knowledge("show", store, "--json").stdout)["total"] == 4


def test_import_is_one_transaction_on_postgresql(tmp_path, pg_url):
    """A fact the server would refuse half-way (a NUL in a key: PostgreSQL text cannot hold one)
    is refused before the store is touched, naming the fact: nothing is imported."""
    _fill(pg_url)
    doc = json.loads(knowledge("export", pg_url).stdout)
    doc["facts"] = [dict(f, domain="elsewhere") for f in doc["facts"]]
    doc["facts"][2]["key"] = "nul\u0000here"
    f = tmp_path / "nul.json"
    f.write_text(json.dumps(doc))
    r = knowledge("import", pg_url, str(f))
    assert r.exit_code == 2 and re.match(rf"{re.escape(str(f))}:\d+:\d+: facts\[2\] \(\w+\): \"key\" holds the control "
                                         r"character \\x00", r.stderr), r.stderr
    assert json.loads(knowledge("show", pg_url, "--json").stdout)["total"] == 4


def test_forget(tmp_path):
    store = _fill(str(tmp_path / "k.db"))
    r = knowledge("forget", store)
    assert r.exit_code == 2 and "say which facts to forget" in r.stderr
    r = knowledge("forget", store, "--all", "--domain", "robot")
    assert r.exit_code == 2 and "--all forgets every fact" in r.stderr
    r = knowledge("forget", store, "--before", "last tuesday")
    assert r.exit_code == 2 and "neither YYYY-MM-DD nor an ISO 8601 time" in r.stderr
    assert json.loads(knowledge("show", store, "--json").stdout)["total"] == 4  # none of these forgot anything
    r = knowledge("forget", store, "--before", "2000-01-01")
    assert r.stdout == f"forgot 0 facts (learned before 2000-01-01 00:00:00 UTC) in {store}\n"
    r = knowledge("forget", store, "--domain", "robot", "--world", "seed-1")
    assert r.stdout == f"forgot 2 facts (domain robot, world seed-1) in {store}\n"
    r = knowledge("forget", store, "--world", "")
    assert r.stdout == f"forgot 1 fact (domain-wide) in {store}\n"
    r = knowledge("forget", store, "--before", "2999-01-01T12:00:00+02:00")
    assert r.stdout == f"forgot 1 fact (learned before 2999-01-01 10:00:00 UTC) in {store}\n"
    _fill(store)
    done = afplan("knowledge", "forget", store, "--all")
    assert done.returncode == 0 and done.stdout == f"forgot all 4 facts in {store}\n"
    assert json.loads(knowledge("show", store, "--json").stdout)["total"] == 0


def test_postgresql_from_the_command_line_never_shows_the_password(pg_server, tmp_path):
    url = pg_server.create_database("afplan_cli_pw")
    secret = url.replace("postgresql://postgres@", "postgresql://postgres:hunter2secret@")  # trust: any password
    _fill(secret)
    masked = url.replace("postgresql://postgres@", "postgresql://postgres:***@")
    done = afplan("knowledge", "show", secret)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"{masked}: PostgreSQL knowledge store, schema version 1")
    assert "robot, world seed-1: 2 facts (1 source, 1 hazard)" in done.stdout
    out = tmp_path / "e.json"
    runs = [afplan("knowledge", "show", secret, "--json"), afplan("knowledge", "export", secret, "-o", str(out)),
            afplan("knowledge", "import", secret, str(out)), afplan("knowledge", "forget", secret, "--all")]
    assert [d.returncode for d in runs] == [0, 0, 0, 0]
    assert json.loads(runs[0].stdout)["store"] == masked
    assert runs[2].stdout.endswith(f"into {masked}: 0 new, 4 already known\n")
    assert runs[3].stdout == f"forgot all 4 facts in {masked}\n"
    assert all("hunter2secret" not in d.stdout + d.stderr for d in [done, *runs])


def test_help_names_every_command():
    done = afplan("knowledge", "--help")
    assert done.returncode == 0
    for name in ("show", "export", "import", "forget"):
        assert f"  {name} " in done.stdout
