"""Secrets never echo: a PostgreSQL URL that does not parse, or names a server that is not
there, is reported without any part of its user part.  Each password is tried as typed (its
'@', '/', '%' or space unescaped: the URL does not parse as meant) and percent-encoded (the
URL parses; the server at port 1 refuses the connection)."""

from __future__ import annotations

from urllib.parse import quote

import pytest
from click.testing import CliRunner

from antifragile_pddl.cli.main import main
from antifragile_pddl.store.postgres import mask

PASSWORDS = ["Xy7@Qw9Kp3", "Xy7:Qw9:Kp3", "Xy7/Qw9/Kp3", "Xy7%Qw9%zz", "Xy7 Qw9 Kp3", "Xyä7Qwö9Kp€",
             "Xy7?Qw9#Kp3", "Xy7@:/% äQw9"]


def _fragments(secret: str) -> set[str]:
    return {secret[i:i + 4] for i in range(len(secret) - 3)}


@pytest.mark.parametrize("password", PASSWORDS)
@pytest.mark.parametrize("escaped", [False, True])
def test_no_fragment_of_a_password_is_shown(password, escaped):
    pytest.importorskip("psycopg")
    secret = quote(password, safe="") if escaped else password
    for url in (f"postgresql://alice:{secret}@127.0.0.1:1/db", f"postgres://alice:{secret}@127.0.0.1:1/db?sslmode=disable",
                f"postgresql://127.0.0.1:1/db?user=alice&password={secret}"):
        r = CliRunner().invoke(main, ["knowledge", "show", url], catch_exceptions=False)
        assert r.exit_code == 2, r.output
        said = r.stderr + r.stdout
        assert not {f for f in _fragments(password) | _fragments(secret) if f in said}, said
        assert "internal error" not in said
        assert not {f for f in _fragments(password) | _fragments(secret) if f in mask(url)}


def test_an_unescaped_at_is_named_as_the_fault():
    pytest.importorskip("psycopg")
    r = CliRunner().invoke(main, ["knowledge", "show", "postgresql://alice:Xy7@Qw9@127.0.0.1:1/db"],
                           catch_exceptions=False)
    assert r.exit_code == 2
    assert r.stderr.startswith("postgresql://***@127.0.0.1:1/db: not a PostgreSQL URL: ") and "%40" in r.stderr
