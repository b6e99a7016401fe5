"""What is not a store this afplan reads: exit 2, a message naming the file or URL, and the
store left untouched (the same bytes, the same mtime, no -wal or -shm file beside it).

Every command that opens a store is tried on each bad file: ``show``, ``export``,
``forget`` and ``import``; and ``open_store`` itself for what the agent does
(``afplan run --knowledge``)."""

from __future__ import annotations

import json
import os
import socket
import sqlite3
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from antifragile_pddl.agent.memory import Fact
from antifragile_pddl.cli.main import main
from antifragile_pddl.errors import InputError
from antifragile_pddl.store import open_store
from antifragile_pddl.store import sqlite as store_sqlite


def knowledge(*args: str):
    return CliRunner().invoke(main, ["knowledge", *args], catch_exceptions=False)


def _store(path: Path, n: int = 2000) -> Path:
    with open_store(str(path)) as s:
        for i in range(n):
            s.learn("robot", "a1", "r1", Fact("hazard", f"k{i}", {"i": i, "pad": "x" * 100}, "w1"))
    return path


def _export(tmp_path: Path) -> Path:
    f = tmp_path / "export.json"
    f.write_text(json.dumps({"format": "afplan-knowledge", "version": 1, "facts": [
        {"domain": "robot", "world": "w1", "kind": "source", "key": "(oil c1_1)", "body": {"atom": "(oil c1_1)"},
         "mission": 0, "agent": "a", "run": "r", "learned_at": "2026-01-02T03:04:05Z"}]}))
    return f


def _not_sqlite(p: Path) -> None:
    p.write_text("(define (domain robot))\n;; a PDDL file given where the store goes\n")


def _short(p: Path) -> None:
    p.write_bytes(b"SQLite")


def _truncated(p: Path) -> None:
    _store(p)
    data = p.read_bytes()
    p.write_bytes(data[:len(data) // 2])


def _corrupt(p: Path) -> None:
    _store(p)
    data = bytearray(p.read_bytes())
    third = len(data) // 3
    data[third:third + 8192] = bytes(range(256)) * 32  # garbage over two pages in the middle
    p.write_bytes(bytes(data))


def _other_database(p: Path) -> None:
    c = sqlite3.connect(p)
    c.execute("CREATE TABLE users (name TEXT)")
    c.execute("INSERT INTO users VALUES ('ada')")
    c.commit()
    c.close()


def _other_format(p: Path) -> None:
    c = sqlite3.connect(p)
    c.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
    c.execute("INSERT INTO meta VALUES ('format', 'somebody-else')")
    c.execute("PRAGMA user_version = 1")
    c.commit()
    c.close()


def _newer(p: Path) -> None:
    _store(p, 3)
    c = sqlite3.connect(p)
    c.execute("PRAGMA user_version = 2")
    c.commit()
    c.close()


BAD = {
    "not SQLite": (_not_sqlite, "not an SQLite database"),
    "shorter than a header": (_short, "not an SQLite database"),
    "truncated": (_truncated, "corrupt knowledge store: truncated"),
    "corrupt": (_corrupt, "corrupt knowledge store"),
    "another SQLite database": (_other_database, "not an afplan knowledge store"),
    "another format": (_other_format, "not an afplan knowledge store"),
    "a newer schema": (_newer, "knowledge store schema version 2 is newer than this afplan reads (1): upgrade afplan"),
}


def _state(p: Path):
    st = p.stat()
    return p.read_bytes(), st.st_mtime_ns, sorted(x.name for x in p.parent.iterdir())


@pytest.mark.parametrize("case", list(BAD), ids=list(BAD))
@pytest.mark.parametrize("command", ["show", "export", "forget", "import"])
def test_a_bad_store_is_refused_and_left_untouched(tmp_path, case, command):
    make, message = BAD[case]
    store = tmp_path / "knowledge.db"
    make(store)
    export = _export(tmp_path)
    time.sleep(0.01)  # an mtime changed by the command would differ
    before = _state(store)
    args = {"show": ["show", str(store)], "export": ["export", str(store)],
            "forget": ["forget", str(store), "--all"], "import": ["import", str(store), str(export)]}[command]
    r = knowledge(*args)
    assert r.exit_code == 2, r.output
    assert r.stderr.startswith(f"{store}: "), r.stderr
    assert message in r.stderr
    assert r.stdout == ""
    assert _state(store) == before


@pytest.mark.parametrize("case", list(BAD), ids=list(BAD))
def test_open_store_refuses_it_too(tmp_path, case):
    make, message = BAD[case]
    store = tmp_path / "knowledge.db"
    make(store)
    before = _state(store)
    with pytest.raises(InputError) as e:
        open_store(str(store))
    assert message in str(e.value) and e.value.loc.file == str(store)
    assert _state(store) == before


def test_the_bad_cases_are_bad_only_for_what_they_break(tmp_path):
    # The control: the same store before it is broken opens, with its facts.
    store = _store(tmp_path / "good.db")
    with open_store(str(store), create=False) as s:
        assert len(s.facts()) == 2000


def test_a_store_open_elsewhere_is_checked_without_leaving_files(tmp_path):
    """Being refused while another process has the store open changes nothing of its -wal."""
    store = _store(tmp_path / "knowledge.db", 3)
    with open_store(str(store)) as s:  # -wal and -shm exist while it is open
        s.learn("robot", "a1", "r1", Fact("source", "(x)", {}, "w1"))
        c = sqlite3.connect(store)
        c.execute("PRAGMA user_version = 2")
        c.commit()
        c.close()
        r = knowledge("show", str(store))
        assert r.exit_code == 2 and "newer than this afplan reads" in r.stderr
    assert sorted(x.name for x in tmp_path.iterdir()) == ["knowledge.db"]


def test_a_directory(tmp_path):
    for command in (["show"], ["export"], ["forget", "--all"]):
        r = knowledge(command[0], str(tmp_path), *command[1:])
        assert r.exit_code == 2 and r.stderr.startswith(f"{tmp_path}: is a directory"), r.stderr
    r = knowledge("import", str(tmp_path), str(_export(tmp_path)))
    assert r.exit_code == 2 and r.stderr.startswith(f"{tmp_path}: is a directory")


def test_a_missing_store_is_not_created_but_by_import(tmp_path):
    store = tmp_path / "knowledge.db"
    for command in (["show"], ["export"], ["forget", "--all"], ["forget", "--domain", "robot"]):
        r = knowledge(command[0], str(store), *command[1:])
        assert r.exit_code == 2 and r.stderr == f"{store}: no such knowledge store\n", r.stderr
        assert list(tmp_path.iterdir()) == []
    r = knowledge("import", str(store), str(_export(tmp_path)))
    assert r.exit_code == 0, r.output
    assert "1 new, 0 already known" in r.stdout


def test_a_missing_directory(tmp_path):
    store = tmp_path / "no" / "such" / "knowledge.db"
    r = knowledge("import", str(store), str(_export(tmp_path)))
    assert r.exit_code == 2
    assert r.stderr == f"{store}: cannot create the knowledge store: no such directory '{store.parent}'\n"
    assert not (tmp_path / "no").exists()
    with pytest.raises(InputError, match="no such directory"):
        open_store(str(store))


def test_an_empty_file_becomes_a_store(tmp_path):
    # Version 0 (an empty or new file) is migrated to 1; so is an empty SQLite database.
    empty = tmp_path / "empty.db"
    empty.touch()
    blank = tmp_path / "blank.db"
    sqlite3.connect(blank).execute("VACUUM").connection.close()
    for p in (empty, blank):
        with open_store(str(p)) as s:
            assert s.learn("robot", "a", "r", Fact("source", "(x)", {}, "w"))
            assert s.summary().schema_version == 1
        c = sqlite3.connect(p)
        assert c.execute("PRAGMA user_version").fetchone() == (1,)
        assert dict(c.execute("SELECT key, value FROM meta"))["format"] == "afplan-knowledge"
        assert c.execute("PRAGMA journal_mode").fetchone() == ("wal",)
        c.close()


def test_a_migration_runs_in_one_transaction(tmp_path, monkeypatch):
    """A migration that fails half-way leaves the file as it was: no table, version 0."""
    monkeypatch.setattr(store_sqlite, "MIGRATIONS", [(*store_sqlite.MIGRATIONS[0], "CREATE TABLE facts (x)")])
    p = tmp_path / "knowledge.db"
    p.touch()
    with pytest.raises(InputError, match="knowledge store: table facts already exists"):
        open_store(str(p))
    c = sqlite3.connect(p)
    assert c.execute("SELECT name FROM sqlite_master").fetchall() == []
    assert c.execute("PRAGMA user_version").fetchone() == (0,)
    c.close()
    monkeypatch.undo()
    with open_store(str(p)) as s:  # and a good afplan makes a store of it after all
        assert s.summary().schema_version == 1


# -- PostgreSQL


def test_an_unreachable_server_names_the_url_without_its_password(tmp_path):
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    url = f"postgresql://afplan:hunter2secret@127.0.0.1:{port}/knowledge"
    for args in (["show", url], ["export", url], ["forget", url, "--all"], ["import", url, str(_export(tmp_path))]):
        r = knowledge(*args)
        assert r.exit_code == 2, r.output
        assert r.stderr.startswith(f"postgresql://afplan:***@127.0.0.1:{port}/knowledge: cannot connect"), r.stderr
        assert "hunter2secret" not in r.output + r.stderr


def test_a_server_that_never_answers_times_out(tmp_path):
    """Connect timeout: a listening socket that accepts and says nothing (as a firewall that
    drops packets would leave the client waiting)."""
    pytest.importorskip("psycopg")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(8)
        url = f"postgres://afplan:pw@127.0.0.1:{s.getsockname()[1]}/knowledge?password=hunter2secret"
        start = time.monotonic()
        r = knowledge("show", url)
        took = time.monotonic() - start
    assert r.exit_code == 2
    assert r.stderr.startswith(f"postgres://afplan:***@127.0.0.1:{url.split(':')[3].split('/')[0]}/knowledge"
                               f"?password=***: cannot connect"), r.stderr
    assert "hunter2secret" not in r.stderr and ":pw@" not in r.stderr
    assert 4 <= took < 30


def test_postgres_bad_stores_are_refused_and_left_untouched(pg_server):
    import psycopg

    newer = pg_server.create_database("afplan_bad_newer")
    with open_store(newer) as s:
        s.learn("robot", "a", "r", Fact("source", "(x)", {}, "w"))
    with psycopg.connect(newer, autocommit=True) as c:
        c.execute("UPDATE afplan_meta SET value = '2' WHERE key = 'schema_version'")
    foreign = pg_server.create_database("afplan_bad_foreign")
    with psycopg.connect(foreign, autocommit=True) as c:
        c.execute("CREATE TABLE afplan_facts (id INT)")
    other = pg_server.create_database("afplan_bad_other")
    with psycopg.connect(other, autocommit=True) as c:
        c.execute("CREATE TABLE afplan_meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
        c.execute("INSERT INTO afplan_meta VALUES ('format', 'somebody-else')")
    empty = pg_server.create_database("afplan_bad_empty")

    def dump(url):
        with psycopg.connect(url) as c:
            tables = [r[0] for r in c.execute("SELECT tablename FROM pg_tables WHERE schemaname = 'public' "
                                              "ORDER BY tablename")]
            return {t: sorted(map(str, c.execute(f"SELECT * FROM {t}"))) for t in tables}

    cases = [(newer, "knowledge store schema version 2 is newer than this afplan reads (1): upgrade afplan"),
             (foreign, "not an afplan knowledge store: an afplan_facts table without afplan_meta"),
             (other, "not an afplan knowledge store: afplan_meta names the format 'somebody-else'")]
    for url, message in cases:
        before = dump(url)
        for args in (["show", url], ["export", url], ["forget", url, "--all"]):
            r = knowledge(*args)
            assert r.exit_code == 2 and r.stderr.startswith(f"{url}: {message}"), r.stderr
        assert dump(url) == before
    r = knowledge("show", empty)  # a database without a store: not created by show
    assert r.exit_code == 2 and "no such knowledge store" in r.stderr
    assert dump(empty) == {}


def test_no_psycopg_says_how_to_install_it(monkeypatch):
    import builtins

    real = builtins.__import__

    def no_psycopg(name, *a, **k):
        if name == "psycopg" or name.startswith("psycopg."):
            raise ImportError(name)
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_psycopg)
    r = knowledge("show", "postgresql://u:secret@127.0.0.1/db")
    assert r.exit_code == 2
    assert r.stderr == ("postgresql://u:***@127.0.0.1/db: a PostgreSQL knowledge store needs psycopg: "
                        "pip install 'antifragile-pddl[postgres]'\n")


def test_nothing_but_the_store_is_touched(tmp_path):
    # the CLI's own temporary files: none left anywhere near the store
    store = _store(tmp_path / "k.db", 3)
    assert knowledge("export", str(store), "-o", str(tmp_path / "out.json")).exit_code == 0
    assert sorted(os.listdir(tmp_path)) == ["k.db", "out.json"]
