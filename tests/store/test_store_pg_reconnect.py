"""A PostgreSQL connection that drops mid-run (its backend terminated by the server, as a
restart or an administrator does) is opened again and the work done again; a server that
will not take it back within ``RECONNECT_S`` is an InputError (exit 2) naming the URL."""

from __future__ import annotations

import threading
import time

import pytest

from antifragile_pddl.agent.memory import Fact
from antifragile_pddl.errors import InputError
from antifragile_pddl.store import open_store
from antifragile_pddl.store import postgres as store_postgres


def _fact(n: int) -> Fact:
    return Fact("source", f"(oil c{n}_{n})", {"atom": f"(oil c{n}_{n})"}, "warehouse", 1)


def _drop(pg_server, url: str, allow: bool = True) -> None:
    """Every connection to ``url``'s database terminated by the server (and, ``allow`` False,
    no new one let in)."""
    import psycopg

    db = url.split("?")[0].rsplit("/", 1)[1]
    with psycopg.connect(pg_server.url(), autocommit=True) as c:
        if not allow:
            c.execute(f"ALTER DATABASE {db} ALLOW_CONNECTIONS false")
        c.execute("SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE datname = %s", (db,))


def _allow(pg_server, url: str) -> None:
    import psycopg

    db = url.split("?")[0].rsplit("/", 1)[1]
    with psycopg.connect(pg_server.url(), autocommit=True) as c:
        c.execute(f"ALTER DATABASE {db} ALLOW_CONNECTIONS true")


def test_a_dropped_connection_is_opened_again(pg_server, pg_url):
    with open_store(pg_url) as s:
        assert s.learn("robot", "a", "r", _fact(1))
        _drop(pg_server, pg_url)
        assert s.learn("robot", "a", "r", _fact(2))  # reconnected, written
        _drop(pg_server, pg_url)
        assert [r.fact.key for r in s.recall("robot", "warehouse")] == ["(oil c1_1)", "(oil c2_2)"]


def test_a_server_back_within_the_bound_is_waited_for(pg_server, pg_url):
    with open_store(pg_url) as s:
        s.learn("robot", "a", "r", _fact(1))
        _drop(pg_server, pg_url, allow=False)
        threading.Timer(0.5, _allow, (pg_server, pg_url)).start()
        start = time.monotonic()
        assert s.learn("robot", "a", "r", _fact(2))
        assert 0.4 < time.monotonic() - start < store_postgres.RECONNECT_S
        assert len(s.facts()) == 2


def test_a_server_gone_past_the_bound_is_exit_2_naming_the_url(pg_server, pg_url, monkeypatch):
    monkeypatch.setattr(store_postgres, "RECONNECT_S", 1.0)
    try:
        with open_store(pg_url) as s:
            s.learn("robot", "a", "r", _fact(1))
            _drop(pg_server, pg_url, allow=False)
            start = time.monotonic()
            with pytest.raises(InputError) as e:
                s.learn("robot", "a", "r", _fact(2))
            assert time.monotonic() - start < 1.0 + store_postgres.CONNECT_TIMEOUT_S
            assert e.value.exit_code == 2
            assert str(e.value).startswith(f"{s.where}: lost the connection to the knowledge store and could not "
                                           "connect again within 1 s: ")
    finally:
        _allow(pg_server, pg_url)
    with open_store(pg_url) as s:  # what was written before is kept
        assert [r.fact.key for r in s.facts()] == ["(oil c1_1)"]
