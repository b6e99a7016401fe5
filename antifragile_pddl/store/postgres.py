"""The server store: a PostgreSQL database (psycopg 3, ``pip install 'antifragile-pddl[postgres]'``).

The same schema as the SQLite file (text compared byte by byte, as SQLite does: the
identity and time columns are ``COLLATE "C"``), in two tables that share the database with whatever
else it holds: ``afplan_facts`` (BIGINT identity ids, unique (domain, world, kind, md5(key)),
``INSERT ... ON CONFLICT DO NOTHING``) and ``afplan_meta`` (the format, the schema version,
the afplan that created it).  Creating and migrating take an advisory lock, so that
processes opening a new database at once create it once.

One caveat the SQLite store does not have: ids are handed out when a row is inserted, and
concurrent transactions may commit in another order, so a row of a smaller id can become
visible after one of a larger id.  ``recall(..., after=N)`` is therefore safe only between
barriers (when no writer is in the middle of a write, e.g. between a fleet's rounds); a
caller that cannot know recalls with ``after=0`` and drops the ids it has seen.

The URL is never shown with its password: messages name it masked (``mask``).
"""

from __future__ import annotations

import re
import threading
import time
from contextlib import contextmanager
from datetime import datetime
from typing import Iterable, Iterator
from urllib.parse import unquote

from ..agent.memory import DOMAIN_WIDE, Fact, Recalled
from ..errors import InputError, Loc
from .base import (FORMAT, INSERT, SCHEMA_VERSION, SELECT, KnowledgeStore, Summary, afplan_version,
                   checked_values, counts_of, recalled_values, selection, utc_now)

CONNECT_TIMEOUT_S = 5
RECONNECT_S = 30.0  # how long a dropped connection is retried (each attempt CONNECT_TIMEOUT_S at most)
LOCK = 0x61667061_6C616E  # pg_advisory_lock key: creating or migrating the afplan tables

MIGRATIONS: list[tuple[str, ...]] = [
    (  # 0 -> 1: the first schema
        "CREATE TABLE afplan_meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)",
        "CREATE TABLE afplan_facts ("
        " id BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,"
        " domain TEXT COLLATE \"C\" NOT NULL, world TEXT COLLATE \"C\" NOT NULL,"
        " kind TEXT COLLATE \"C\" NOT NULL, key TEXT COLLATE \"C\" NOT NULL,"
        " body TEXT NOT NULL, mission INTEGER NOT NULL DEFAULT 0,"
        " agent TEXT NOT NULL, run TEXT NOT NULL, learned_at TEXT COLLATE \"C\" NOT NULL)",
        # UNIQUE (domain, world, kind, key), the key hashed: a B-tree entry holds at most
        # 2704 bytes, and a class fact's key (its JSON) may be longer
        "CREATE UNIQUE INDEX afplan_facts_identity ON afplan_facts (domain, world, kind, md5(key))",
        "CREATE INDEX afplan_facts_recall ON afplan_facts (domain, world, id)",
    ),
]
assert len(MIGRATIONS) == SCHEMA_VERSION


# a URL's user part as RFC 3986 has it (and raw non-ASCII, which libpq takes): what may stand
# before the '@'; anything else (an '@', '/', '?', '#', '%' not of %XX, a space) is to be percent-encoded
_USERINFO = re.compile(r"(?:[A-Za-z0-9\-._~!$&'()*+,;=:]|%[0-9A-Fa-f]{2}|[^\x00-\x7f\s])*")


def _userinfo(url: str) -> tuple[str, str, str] | None:
    """(``scheme://``, user part, what follows its '@') of a URL with a user part.  The last
    '@' ends it: a password's unescaped '@', '/' or '?' is then inside it, never shown."""
    scheme, sep, rest = url.partition("://")
    if not sep or "@" not in rest:
        return None
    userinfo, _, after = rest.rpartition("@")
    return scheme + sep, userinfo, after


def mask(url: str) -> str:
    """``url`` with its password (in the user part or a ``password=`` parameter) as ***; a user
    part that is not a well-formed one (``_USERINFO``) is *** whole."""
    parts = _userinfo(url)
    if parts is not None:
        scheme, userinfo, after = parts
        if not _USERINFO.fullmatch(userinfo):  # an '@' of the query's may have ended it: show no query
            return f"{scheme}***" if "?" in userinfo else f"{scheme}***@{after.partition('?')[0]}"
        elif ":" in userinfo:
            url = f"{scheme}{userinfo.split(':', 1)[0]}:***@{after}"
    base, q, query = url.partition("?")
    if not q:
        return base
    return base + "?" + "&".join(f"{x.split('=', 1)[0]}=***" if x.split("=", 1)[0].lower() == "password" else x
                                 for x in query.split("&"))


def _password(url: str) -> str | None:
    try:
        from psycopg.conninfo import conninfo_to_dict

        return conninfo_to_dict(url).get("password")
    except Exception:
        return None


def _scrub(message: str, url: str) -> str:
    """``message`` without any part of ``url``'s user part or password."""
    secrets = [_password(url) or ""]
    parts = _userinfo(url)
    if parts is not None:
        secrets += [parts[1], unquote(parts[1]), *parts[1].split(":", 1)[1:], *unquote(parts[1]).split(":", 1)[1:]]
    for x in url.partition("?")[2].split("&"):
        if x.split("=", 1)[0].lower() == "password":
            secrets += [x.split("=", 1)[-1], unquote(x.split("=", 1)[-1])]
    message = message.replace(url, mask(url))
    for secret in sorted({x for x in secrets if len(x) >= 3}, key=len, reverse=True):
        message = message.replace(secret, "***")
    return " ".join(message.split())  # libpq's messages run over several lines


def check_url(url: str, loc: Loc) -> None:
    """InputError, naming nothing of the user part, for a URL whose user part is not well formed
    (libpq would read a password's unescaped '@' as the host's beginning, and say so)."""
    parts = _userinfo(url)
    if parts is not None and not _USERINFO.fullmatch(parts[1]):
        raise InputError("not a PostgreSQL URL: its user part (before the last '@') holds a character "
                         "to be percent-encoded (in a password: '@' as %40, ':' as %3A, '/' as %2F, "
                         "'%' as %25, a space as %20)", loc)


def open_postgres(url: str, create: bool = True) -> PostgresStore:
    loc = Loc(mask(url))
    try:
        import psycopg
        from psycopg.conninfo import conninfo_to_dict
    except ImportError:
        raise InputError("a PostgreSQL knowledge store needs psycopg: pip install 'antifragile-pddl[postgres]'",
                         loc) from None
    check_url(url, loc)
    try:
        params = conninfo_to_dict(url)
    except psycopg.Error as e:
        quoted = re.sub(r'"[^"]*"', '"***"', str(e))  # libpq quotes the token it cannot read: a password's
        raise InputError(f"not a PostgreSQL URL: {_scrub(quoted, url)}", loc) from None
    params.setdefault("connect_timeout", CONNECT_TIMEOUT_S)
    params.setdefault("application_name", "afplan")
    try:
        conn = psycopg.connect(**params, autocommit=True)
    except psycopg.Error as e:
        raise InputError(f"cannot connect to the knowledge store: {_scrub(str(e), url)}", loc) from None
    try:
        return PostgresStore(conn, url, loc, create, params)
    except BaseException:
        conn.close()
        raise


class PostgresStore(KnowledgeStore):
    backend = "postgresql"

    def __init__(self, conn, url: str, loc: Loc, create: bool, params: dict | None = None):
        import psycopg

        self._psycopg = psycopg
        self._conn = conn
        self._params = params  # to connect again after the connection dropped
        self._closed = False
        self._url = url
        self._loc = loc
        self.where = str(loc)
        self._lock = threading.RLock()
        with self._errors():
            with conn.transaction():  # read-only first: a store refused is left untouched
                version = self._version()
            if version is None and not create:
                raise InputError("no such knowledge store (the database has no afplan_meta table)", loc)
            if version != SCHEMA_VERSION:
                self._migrate()

    @contextmanager
    def _errors(self) -> Iterator[None]:
        try:
            yield
        except self._psycopg.Error as e:
            raise InputError(f"knowledge store: {_scrub(str(e), self._url)}", self._loc) from None

    def _do(self, work):
        """``work(connection)``'s answer.  A connection that drops (the server restarted, the
        backend terminated, the network gone) is opened again, with backoff, for at most
        ``RECONNECT_S`` from the first failure (each attempt ``CONNECT_TIMEOUT_S`` at most), and
        the work done again: each piece of work is one transaction, so none is done half; then
        InputError, naming the URL masked.  Any other error is an InputError at once."""
        with self._lock:
            deadline, delay = None, 0.05
            while True:
                try:
                    return work(self._conn)
                except self._psycopg.Error as e:
                    if self._params is None or self._closed or not (self._conn.broken or self._conn.closed):
                        raise InputError(f"knowledge store: {_scrub(str(e), self._url)}", self._loc) from None
                    last = e
                deadline = deadline if deadline is not None else time.monotonic() + RECONNECT_S
                while True:
                    if time.monotonic() + delay > deadline:
                        raise InputError(f"lost the connection to the knowledge store and could not connect again "
                                         f"within {RECONNECT_S:g} s: {_scrub(str(last), self._url)}", self._loc)
                    time.sleep(delay)
                    delay = min(2 * delay, 2.0)
                    try:
                        self._conn = self._psycopg.connect(**self._params, autocommit=True)
                        break
                    except self._psycopg.Error as e:
                        last = e

    def _version(self) -> int | None:
        """The schema version (None: no afplan tables), or InputError for what this afplan cannot read."""
        c = self._conn
        # pg_class read under the statement's snapshot (to_regclass goes by the backend's
        # catalog cache, which may not have seen another process's tables yet)
        tables = {r[0] for r in c.execute(
            "SELECT c.relname FROM pg_catalog.pg_class c JOIN pg_catalog.pg_namespace n ON n.oid = c.relnamespace "
            "WHERE c.relname IN ('afplan_meta', 'afplan_facts') AND n.nspname = current_schema()")}
        if "afplan_meta" not in tables:
            if "afplan_facts" in tables:
                raise InputError("not an afplan knowledge store: an afplan_facts table without afplan_meta",
                                 self._loc)
            return None
        try:
            meta = dict(c.execute("SELECT key, value FROM afplan_meta").fetchall())
        except self._psycopg.Error as e:
            raise InputError(f"not an afplan knowledge store: its afplan_meta table is not afplan's "
                             f"({_scrub(str(e), self._url)})", self._loc) from None
        if meta.get("format") != FORMAT:
            raise InputError(f"not an afplan knowledge store: afplan_meta names the format "
                             f"{meta.get('format')!r}, not {FORMAT!r}", self._loc)
        try:
            version = int(meta.get("schema_version", ""))
        except ValueError:
            raise InputError(f"damaged knowledge store: schema version {meta.get('schema_version')!r}",
                             self._loc) from None
        if version > SCHEMA_VERSION:
                raise InputError(f"knowledge store schema version {version} is newer than this afplan reads "
                             f"({SCHEMA_VERSION}): upgrade afplan", self._loc)
        return version

    def _migrate(self) -> None:
        c = self._conn
        # The lock is taken before the transaction starts, so that the transaction sees what
        # the process that held it before committed (a new store created once, not twice).
        c.execute("SELECT pg_advisory_lock(%s)", (LOCK,))
        try:
            with c.transaction():
                version = self._version() or 0  # again: another process may have done it meanwhile
                for v in range(version, SCHEMA_VERSION):
                    for statement in MIGRATIONS[v]:
                        c.execute(statement)
                if version == 0:
                    with c.cursor() as cur:
                        cur.executemany("INSERT INTO afplan_meta (key, value) VALUES (%s, %s)",
                                        [("format", FORMAT), ("created_by", afplan_version()),
                                         ("created_at", utc_now())])
                if version < SCHEMA_VERSION:
                    c.execute("INSERT INTO afplan_meta (key, value) VALUES ('schema_version', %s) "
                              "ON CONFLICT (key) DO UPDATE SET value = EXCLUDED.value", (str(SCHEMA_VERSION),))
        finally:
            c.execute("SELECT pg_advisory_unlock(%s)", (LOCK,))

    # -- Memory

    def recall(self, domain: str, world: str, after: int = 0) -> list[Recalled]:
        """As ``Memory.recall``; ``after`` is safe only between barriers (see the module)."""
        rows = self._do(lambda c: c.execute(
            SELECT.format(table="afplan_facts") + " WHERE domain = %s AND world IN (%s, %s) AND id > %s ORDER BY id",
            (domain, world, DOMAIN_WIDE, after)).fetchall())
        return self._read(rows)

    def learn(self, domain: str, agent: str, run: str, fact: Fact) -> bool:
        values = checked_values(domain, agent, run, fact, utc_now(), self.where)
        sql = INSERT.format(verb="", table="afplan_facts", marks=", ".join(["%s"] * 9), tail="ON CONFLICT DO NOTHING")
        # autocommit: a transaction of its own; done again after a drop, a fact kept already is known
        return self._do(lambda c: c.execute(sql, values).rowcount) == 1

    # -- managing

    def facts(self, domain: str | None = None, world: str | None = None,
              before: datetime | None = None) -> list[Recalled]:
        return self._read(self._rows(domain, world, before))

    def _rows(self, domain: str | None, world: str | None, before: datetime | None = None) -> list[tuple]:
        where, params = selection(domain, world, before, "%s")
        return self._do(lambda c: c.execute(SELECT.format(table="afplan_facts") + where + " ORDER BY id",
                                            params).fetchall())

    def forget_ids(self, ids: Iterable[int]) -> int:
        ids = [int(i) for i in ids]
        if not ids:
            return 0
        return self._do(lambda c: c.execute("DELETE FROM afplan_facts WHERE id = ANY(%s)", (ids,)).rowcount)

    def forget(self, domain: str | None = None, world: str | None = None,
               before: datetime | None = None) -> int:
        where, params = selection(domain, world, before, "%s")
        return self._do(lambda c: c.execute("DELETE FROM afplan_facts" + where, params).rowcount)

    def add(self, recalled: Iterable[Recalled]) -> int:
        rows = [recalled_values(r, self.where) for r in recalled]
        if not rows:
            return 0
        sql = INSERT.format(verb="", table="afplan_facts", marks=", ".join(["%s"] * 9), tail="ON CONFLICT DO NOTHING")
        def work(c) -> int:
            with c.transaction(), c.cursor() as cur:
                cur.executemany(sql, rows)
                return cur.rowcount

        return self._do(work)

    def summary(self, domain: str | None = None, world: str | None = None) -> Summary:
        where, params = selection(domain, world, None, "%s")
        def work(c):
            with c.transaction():
                return (c.execute("SELECT domain, world, kind, COUNT(*) FROM afplan_facts" + where +
                                  " GROUP BY domain, world, kind ORDER BY domain, world, kind", params).fetchall(),
                        dict(c.execute("SELECT key, value FROM afplan_meta").fetchall()))

        rows, meta = self._do(work)
        return Summary(self.where, self.backend, int(meta.get("schema_version", SCHEMA_VERSION)),
                       meta.get("created_by", "?"), counts_of(rows))

    def close(self) -> None:
        with self._lock:
            self._closed = True  # closed by its owner: not to be opened again
            self._conn.close()
