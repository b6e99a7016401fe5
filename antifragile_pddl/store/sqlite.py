"""The embedded store: one SQLite file (stdlib ``sqlite3``), WAL mode, one transaction a fact.

Many processes may write one file at once (a fleet, a batch's workers): each write takes
the write lock up front (``BEGIN IMMEDIATE``) and waits for it as long as ``BUSY_S``, so
that a writer is never told "database is locked" while others merely write.  WAL with
``synchronous=NORMAL``: a committed fact survives the process being killed at any moment;
a power cut may lose the last facts committed, never the file's consistency.

The schema version is the file's ``PRAGMA user_version``, and a ``meta`` table names the
format (``afplan-knowledge``) and the afplan that created the file.  ``MIGRATIONS[v]``
takes a store from version ``v`` to ``v + 1`` (version 0: an empty or new file); they run
in one transaction.

Before anything is written, an existing file is checked read-only: its first bytes (an
SQLite file?), ``PRAGMA quick_check`` (corrupt or truncated?), the meta table (an afplan
store?) and the version (newer than this afplan?).  The check leaves no -wal or -shm file
behind: where none exists already (nobody has the store open), the file is opened
``immutable``, which creates neither.
"""

from __future__ import annotations

import sqlite3
import threading
import time
from contextlib import contextmanager
from datetime import datetime
from pathlib import Path
from typing import Iterable, Iterator
from urllib.parse import quote

from ..agent.memory import DOMAIN_WIDE, Fact, Recalled
from ..errors import InputError, Loc
from .base import (FORMAT, INSERT, SCHEMA_VERSION, SELECT, KnowledgeStore, Summary, afplan_version,
                   checked_values, counts_of, recalled_values, selection, utc_now)

HEADER = b"SQLite format 3\x00"  # the first 16 bytes of every SQLite 3 database
BUSY_S = 120.0  # how long a writer waits for the write lock before it gives up

MIGRATIONS: list[tuple[str, ...]] = [
    (  # 0 -> 1: the first schema
        "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)",
        "CREATE TABLE facts ("
        " id INTEGER PRIMARY KEY AUTOINCREMENT,"
        " domain TEXT NOT NULL, world TEXT NOT NULL, kind TEXT NOT NULL, key TEXT NOT NULL,"
        " body TEXT NOT NULL, mission INTEGER NOT NULL DEFAULT 0,"
        " agent TEXT NOT NULL, run TEXT NOT NULL, learned_at TEXT NOT NULL,"
        " UNIQUE (domain, world, kind, key))",
        "CREATE INDEX facts_recall ON facts (domain, world, id)",
    ),
]
assert len(MIGRATIONS) == SCHEMA_VERSION


def open_sqlite(spec: str, create: bool = True) -> SqliteStore:
    path = Path(spec)
    loc = Loc(spec)
    if path.is_dir():
        raise InputError("is a directory, expected a knowledge store (an SQLite file)", loc)
    if path.exists():
        _check(path, loc)
        return SqliteStore(path, loc, created=False)
    if not create:
        raise InputError("no such knowledge store", loc)
    parent = path.absolute().parent
    if not parent.is_dir():
        raise InputError(f"cannot create the knowledge store: no such directory '{path.parent}'", loc)
    return SqliteStore(path, loc, created=True)


def _check(path: Path, loc: Loc) -> int:
    """The schema version of the store at ``path`` (0: empty, a new store), read-only;
    InputError for what is not a store this afplan reads."""
    try:
        with open(path, "rb") as f:
            head = f.read(len(HEADER))
    except OSError as e:
        raise InputError(f"cannot read the knowledge store: {e.strerror}", loc) from None
    if not head:
        return 0  # an empty file is an empty SQLite database: a new store
    if head != HEADER:
        raise InputError("not a knowledge store: not an SQLite database (its first bytes say otherwise)", loc)
    opened = Path(f"{path}-wal").exists() and Path(f"{path}-shm").exists()
    if not Path(f"{path}-wal").exists():
        short = _truncated(path)
        if short:
            raise InputError(f"corrupt knowledge store: truncated ({short})", loc)
    uri = f"file:{quote(str(path.absolute()))}?mode=ro" + ("" if opened else "&immutable=1")
    try:
        conn = sqlite3.connect(uri, uri=True, timeout=BUSY_S)
    except sqlite3.Error as e:
        raise InputError(f"cannot open the knowledge store: {e}", loc) from None
    try:
        try:
            problems = [r[0] for r in conn.execute("PRAGMA quick_check").fetchall()]
            version = conn.execute("PRAGMA user_version").fetchone()[0]
            tables = sorted(r[0] for r in conn.execute(
                "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%'"))
        except sqlite3.DatabaseError as e:
            raise InputError(f"corrupt knowledge store: {e} (a damaged or truncated SQLite file)", loc) from None
        if problems != ["ok"]:
            lines = [ln for p in problems for ln in p.splitlines() if ln.strip() and not ln.startswith("***")]
            lines = lines or problems
            more = f" (and {len(lines) - 1} more problem{'s' * (len(lines) > 2)})" if len(lines) > 1 else ""
            raise InputError(f"corrupt knowledge store: PRAGMA quick_check says: {lines[0]}{more}", loc)
        return _version(conn, version, tables, loc)
    finally:
        conn.close()


def _truncated(path: Path) -> str:
    """What is missing of a file shorter than its header says ('' when it is not)."""
    with open(path, "rb") as f:
        head = f.read(100)
        size = f.seek(0, 2)
    if len(head) < 100:
        return f"{size} bytes, not even a whole SQLite header"
    page = int.from_bytes(head[16:18], "big")
    page = 65536 if page == 1 else page
    pages = int.from_bytes(head[28:32], "big")
    valid = head[24:28] == head[92:96] and pages > 0  # the header's page count is to be believed
    if valid and size < pages * page:
        return f"{size} bytes of the {pages * page} its header says"
    return ""


def _version(conn: sqlite3.Connection, version: int, tables: list[str], loc: Loc) -> int:
    if "meta" not in tables:
        if version == 0 and not tables:
            return 0  # an empty database: a new store
        some = ", ".join(tables[:5]) + (", ..." if len(tables) > 5 else "")
        raise InputError(f"not an afplan knowledge store: an SQLite database without afplan's meta table "
                         f"(its tables: {some or 'none'}; user_version {version})", loc)
    try:
        meta = dict(conn.execute("SELECT key, value FROM meta").fetchall())
    except sqlite3.Error as e:
        raise InputError(f"not an afplan knowledge store: its meta table is not afplan's ({e})", loc) from None
    if meta.get("format") != FORMAT:
        raise InputError(f"not an afplan knowledge store: its meta table names the format "
                         f"{meta.get('format')!r}, not {FORMAT!r}", loc)
    if version > SCHEMA_VERSION:
        raise InputError(f"knowledge store schema version {version} is newer than this afplan reads "
                         f"({SCHEMA_VERSION}): upgrade afplan", loc)
    if version < 1:
        raise InputError("damaged knowledge store: an afplan meta table but schema version 0", loc)
    return version


class SqliteStore(KnowledgeStore):
    backend = "sqlite"

    def __init__(self, path: Path, loc: Loc, created: bool):
        self.path = path
        self.where = str(loc)
        self._loc = loc
        self._lock = threading.RLock()
        try:
            self._conn = sqlite3.connect(str(path), isolation_level=None, check_same_thread=False,
                                         timeout=BUSY_S)
        except sqlite3.Error as e:
            raise InputError(f"cannot open the knowledge store: {e}", loc) from None
        try:
            with self._errors():
                self._conn.execute(f"PRAGMA busy_timeout = {int(BUSY_S * 1000)}")
                self._migrate()
                self._wal()
                self._conn.execute("PRAGMA synchronous = NORMAL")
        except BaseException:
            self._conn.close()
            if created and path.exists() and path.stat().st_size == 0:
                for p in (path, Path(f"{path}-wal"), Path(f"{path}-shm")):
                    p.unlink(missing_ok=True)
            raise

    @contextmanager
    def _errors(self) -> Iterator[None]:
        try:
            yield
        except sqlite3.Error as e:
            raise InputError(f"knowledge store: {e}", self._loc) from None

    def _migrate(self) -> None:
        c = self._conn
        if c.execute("PRAGMA user_version").fetchone()[0] == SCHEMA_VERSION:
            return
        c.execute("BEGIN IMMEDIATE")  # another process may be creating or migrating it now
        try:
            version = c.execute("PRAGMA user_version").fetchone()[0]
            tables = sorted(r[0] for r in c.execute(
                "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%'"))
            version = _version(c, version, tables, self._loc)
            for v in range(version, SCHEMA_VERSION):
                for statement in MIGRATIONS[v]:
                    c.execute(statement)
            if version == 0:
                c.executemany("INSERT INTO meta (key, value) VALUES (?, ?)",
                              [("format", FORMAT), ("created_by", afplan_version()), ("created_at", utc_now())])
            if version < SCHEMA_VERSION:
                c.execute("INSERT OR REPLACE INTO meta (key, value) VALUES ('schema_version', ?)",
                          (str(SCHEMA_VERSION),))
                c.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")
            c.execute("COMMIT")
        except BaseException:
            if c.in_transaction:
                c.execute("ROLLBACK")
            raise

    def _wal(self) -> None:
        """WAL mode (kept in the file): set once, by the first process that opens it."""
        deadline = time.monotonic() + BUSY_S
        while self._conn.execute("PRAGMA journal_mode").fetchone()[0] != "wal":
            try:
                self._conn.execute("PRAGMA journal_mode = WAL")
            except sqlite3.OperationalError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.01)

    # -- Memory

    def recall(self, domain: str, world: str, after: int = 0) -> list[Recalled]:
        with self._lock, self._errors():
            rows = self._conn.execute(
                SELECT.format(table="facts") + " WHERE domain = ? AND world IN (?, ?) AND id > ? ORDER BY id",
                (domain, world, DOMAIN_WIDE, after)).fetchall()
        return self._read(rows)

    def learn(self, domain: str, agent: str, run: str, fact: Fact) -> bool:
        values = checked_values(domain, agent, run, fact, utc_now(), self.where)
        with self._lock, self._errors():
            c = self._conn
            c.execute("BEGIN IMMEDIATE")
            try:
                cur = c.execute(INSERT.format(verb="OR IGNORE", table="facts", marks=", ".join("?" * 9), tail=""),
                                values)
                c.execute("COMMIT")
            except BaseException:
                if c.in_transaction:
                    c.execute("ROLLBACK")
                raise
        return cur.rowcount == 1

    # -- managing

    def facts(self, domain: str | None = None, world: str | None = None,
              before: datetime | None = None) -> list[Recalled]:
        return self._read(self._rows(domain, world, before))

    def _rows(self, domain: str | None, world: str | None, before: datetime | None = None) -> list[tuple]:
        where, params = selection(domain, world, before, "?")
        with self._lock, self._errors():
            return self._conn.execute(SELECT.format(table="facts") + where + " ORDER BY id", params).fetchall()

    def forget_ids(self, ids: Iterable[int]) -> int:
        ids = [(int(i),) for i in ids]
        return self._write(lambda c: c.executemany("DELETE FROM facts WHERE id = ?", ids).rowcount if ids else 0)

    def forget(self, domain: str | None = None, world: str | None = None,
               before: datetime | None = None) -> int:
        where, params = selection(domain, world, before, "?")
        return self._write(lambda c: c.execute("DELETE FROM facts" + where, params).rowcount)

    def add(self, recalled: Iterable[Recalled]) -> int:
        rows = [recalled_values(r, self.where) for r in recalled]
        sql = INSERT.format(verb="OR IGNORE", table="facts", marks=", ".join("?" * 9), tail="")
        return self._write(lambda c: c.executemany(sql, rows).rowcount if rows else 0)

    def _write(self, work) -> int:
        with self._lock, self._errors():
            c = self._conn
            c.execute("BEGIN IMMEDIATE")
            try:
                n = work(c)
                c.execute("COMMIT")
            except BaseException:
                if c.in_transaction:
                    c.execute("ROLLBACK")
                raise
        return n

    def summary(self, domain: str | None = None, world: str | None = None) -> Summary:
        where, params = selection(domain, world, None, "?")
        with self._lock, self._errors():
            c = self._conn
            rows = c.execute("SELECT domain, world, kind, COUNT(*) FROM facts" + where +
                             " GROUP BY domain, world, kind ORDER BY domain, world, kind", params).fetchall()
            meta = dict(c.execute("SELECT key, value FROM meta").fetchall())
            version = c.execute("PRAGMA user_version").fetchone()[0]
        return Summary(self.where, self.backend, version, meta.get("created_by", "?"), counts_of(rows))

    def close(self) -> None:
        with self._lock:
            self._conn.close()
