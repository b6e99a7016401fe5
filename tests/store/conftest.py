"""Fixtures of the store tests: a real PostgreSQL server for the session (``pg_server``) and
a fresh database in it for each test (``pg_url``), and ``spec``: a new store's spec on each
backend in turn (an SQLite path, then a PostgreSQL URL).

The server is ``pg_server.postgres_server`` (a plain module, so that other tests and
bench/store.py can start one the same way); where it cannot run (no Debian server binaries,
no psycopg) the tests that need it are skipped with the reason.
"""

from __future__ import annotations

import itertools

import pytest

from . import pg_server as pg

_names = itertools.count(1)


@pytest.fixture(scope="session")
def pg_server():
    try:
        with pg.postgres_server(pg.FAST) as server:
            yield server
    except pg.Unavailable as e:
        pytest.skip(str(e))


@pytest.fixture
def pg_url(pg_server) -> str:
    """A new, empty database of the session's server."""
    return pg_server.create_database(f"afplan_test_{next(_names)}")


@pytest.fixture(params=["sqlite", "postgresql"])
def spec(request, tmp_path) -> str:
    """Where a new store goes, on each backend."""
    if request.param == "sqlite":
        return str(tmp_path / "knowledge.db")
    return request.getfixturevalue("pg_url")
