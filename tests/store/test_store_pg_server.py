"""The test server itself: a real PostgreSQL, on a Unix socket only, gone without a trace after."""

from __future__ import annotations

import pytest

from . import pg_server as pg


def test_the_server_starts_answers_and_leaves_nothing():
    try:
        cm = pg.postgres_server(pg.FAST)
        server = cm.__enter__()
    except pg.Unavailable as e:
        pytest.skip(str(e))
    try:
        import psycopg

        assert server.alive()
        url = server.create_database("afplan_probe")
        with psycopg.connect(url) as c:
            assert c.execute("SELECT current_database()").fetchone() == ("afplan_probe",)
            assert c.execute("SHOW listen_addresses").fetchone() == ("",)  # no TCP port opened
            assert c.execute("SHOW fsync").fetchone() == ("off",)
        assert (server.directory / f".s.PGSQL.{server.port}").exists()
    finally:
        cm.__exit__(None, None, None)
    assert not server.alive(), "the postmaster is still running"
    assert not server.directory.exists()


def test_the_session_server_is_shared(pg_server):
    assert pg_server.alive() and pg_server.url("x").startswith("postgresql://postgres@/x?host=")
