"""The knowledge store: where an agent's facts outlive its run, on SQLite or PostgreSQL.

``open_store(spec)`` (the package's) opens one: ``spec`` is a file path (an SQLite file, created when
missing) or a ``postgresql://`` / ``postgres://`` URL.  Every store implements the
agent's ``Memory`` protocol (``recall``, ``learn``) and what ``afplan knowledge`` needs to
show, export, import and forget facts.

One row a fact: (domain, world, kind, key) is its identity, so that learning a fact twice
is learning it once (``learn`` is insert-only: a fact is never updated in place).  The
store gives every fact an id, increasing, never reused (not even after ``forget``), and
the time it was learned (``learned_at``, UTC, ISO 8601, fixed width so that it sorts).

Every store carries a schema version (``SCHEMA_VERSION``): one written by a newer afplan is
refused with a clear message, one written by an older afplan is migrated in one
transaction.  A spec that is not a store (another file, a corrupt or truncated SQLite
file, a server that cannot be reached) raises ``InputError`` naming it, and the store is
left as it was: it is checked read-only before anything is written.
"""

from __future__ import annotations

import abc
import sys
from dataclasses import dataclass
from datetime import date, datetime, timezone
from typing import Any, Iterable, NamedTuple

from ..agent.memory import DOMAIN_WIDE, Fact, Recalled
from ..errors import InputError, Loc
from .facts import MAX_BODY, FactError, check_fact, load_body

FORMAT = "afplan-knowledge"  # the name every store (and every export) carries
SCHEMA_VERSION = 1  # the schema this afplan writes and reads; older ones are migrated
COLUMNS = ("id", "domain", "world", "kind", "key", "body", "mission", "agent", "run", "learned_at")


def afplan_version() -> str:
    from .. import __version__

    return f"afplan {__version__}"


def utc_now() -> str:
    """Now, as the store writes ``learned_at``."""
    return utc_iso(datetime.now(timezone.utc))


def utc_iso(when: datetime | str) -> str:
    """``when`` in UTC as ``YYYY-MM-DDTHH:MM:SS.ffffffZ`` (naive: taken as UTC already).

    Fixed width, so that the text sorts as the time does: the stores compare it as text."""
    if isinstance(when, str):
        when = datetime.fromisoformat(when)  # ValueError for what is not ISO 8601
    if when.tzinfo is None:
        when = when.replace(tzinfo=timezone.utc)
    return when.astimezone(timezone.utc).strftime("%Y-%m-%dT%H:%M:%S.%fZ")


def parse_before(text: str) -> datetime:
    """``YYYY-MM-DD`` (midnight UTC, the start of that day) or an ISO 8601 time (UTC when it
    names no zone); ValueError otherwise."""
    try:
        d = date.fromisoformat(text)
    except ValueError:
        t = datetime.fromisoformat(text)
        return t if t.tzinfo is not None else t.replace(tzinfo=timezone.utc)
    return datetime(d.year, d.month, d.day, tzinfo=timezone.utc)


class Count(NamedTuple):
    domain: str
    world: str  # DOMAIN_WIDE ("") for the domain-wide facts
    kind: str
    facts: int


@dataclass(frozen=True)
class Summary:
    """What a store holds, counted per (domain, world, kind)."""

    store: str  # the path, or the URL with its password masked
    backend: str  # "sqlite" or "postgresql"
    schema_version: int
    created_by: str  # "afplan X.Y.Z" that created the store
    counts: tuple[Count, ...]

    @property
    def total(self) -> int:
        return sum(c.facts for c in self.counts)

    def to_json(self) -> dict[str, Any]:
        return {"store": self.store, "backend": self.backend, "format": FORMAT,
                "schema_version": self.schema_version, "created_by": self.created_by, "total": self.total,
                "counts": [c._asdict() for c in self.counts]}


@dataclass(frozen=True)
class Quarantined:
    """A row that is not a well-formed fact (``store.facts``): kept in the store, never used."""

    id: int
    domain: str  # as stored, made printable
    world: str
    kind: str
    key: str
    learned_at: str
    reason: str  # the field at fault and what is wrong with it

    def to_json(self) -> dict[str, Any]:
        return {"id": self.id, "domain": self.domain, "world": self.world, "kind": self.kind, "key": self.key,
                "learned_at": self.learned_at, "reason": self.reason}


def printable(x: Any, width: int = 80) -> str:
    """A stored value as a message may show it, whatever it holds (lone surrogates, controls)."""
    text = x if isinstance(x, str) else repr(x)
    text = text.encode("utf-8", "backslashreplace").decode("utf-8")
    text = "".join(c if c.isprintable() else f"\\x{ord(c):02x}" for c in text)
    return text if len(text) <= width else text[:width - 3] + "..."


def read_row(row: tuple) -> Recalled | Quarantined:
    """A row in ``COLUMNS`` order, judged: the fact, or why it is quarantined."""
    id_, domain, world, kind, key, body, mission, agent, run, learned_at = row
    try:
        b = load_body(body)
        check_fact(domain, world, kind, key, b, mission, agent, run, learned_at)
    except FactError as e:
        return Quarantined(int(id_), printable(domain), printable(world), printable(kind), printable(key),
                           printable(learned_at, 40), str(e))
    return Recalled(int(id_), domain, Fact(kind, key, b, world, int(mission)), agent, run, learned_at)


def checked_values(domain: str, agent: str, run: str, fact: Fact, learned_at: str, where: str) -> tuple:
    """The row of a fact to be written; InputError (naming the field) for a malformed one."""
    try:
        when = check_fact(domain, fact.world, fact.kind, fact.key, fact.body, fact.mission, agent, run, learned_at)
        values = row_values(domain, agent, run, fact, when)
    except (FactError, ValueError, TypeError) as e:  # TypeError, ValueError: a body json cannot write
        raise InputError(f"refused a malformed {printable(fact.kind, 20)} fact {printable(fact.key, 60)}: {e}",
                         Loc(where)) from None
    if len(values[4]) > MAX_BODY:
        raise InputError(f"refused a {fact.kind} fact of {len(values[4])} characters, at most {MAX_BODY}", Loc(where))
    return values


class KnowledgeStore(abc.ABC):
    """A store of facts (implements ``agent.memory.Memory``).

    A store object is one connection; it may be used from several threads (calls are
    serialised) but not across a fork: each process opens its own.  What it reads is judged
    (``read_row``): a quarantined row is left out of ``recall`` and ``facts`` and reported
    once (``report``) per store object."""

    backend: str
    where: str  # the path, or the URL with its password masked: what messages name
    _verdicts: dict[int, Recalled | Quarantined]  # by id: a row is never updated, an id never reused

    def _read(self, rows: Iterable[tuple]) -> list[Recalled]:
        """The well-formed facts of ``rows``; the others reported (once) and left out."""
        verdicts = self.__dict__.setdefault("_verdicts", {})
        reported = self.__dict__.setdefault("_reported", set())
        out = []
        for row in rows:
            v = verdicts.get(row[0])
            if v is None:
                v = verdicts[row[0]] = read_row(row)
            if isinstance(v, Recalled):
                out.append(v)
            elif v.id not in reported:
                reported.add(v.id)
                self.report(v)
        return out

    def report(self, q: Quarantined) -> None:
        """Say once that fact ``q`` is quarantined (on stderr; a test or a caller may replace it)."""
        sys.stderr.write(f"afplan: {self.where}: fact #{q.id} ({q.kind} {q.key}) quarantined, not used: "
                         f"{q.reason} (afplan knowledge show --quarantined lists such facts, "
                         f"forget --quarantined removes them)\n")

    def quarantined(self, domain: str | None = None, world: str | None = None) -> list[Quarantined]:
        """The rows ``facts(domain, world)`` leaves out, by id, with why."""
        return [v for v in (read_row(r) for r in self._rows(domain, world)) if isinstance(v, Quarantined)]

    @abc.abstractmethod
    def _rows(self, domain: str | None, world: str | None) -> list[tuple]:
        """Every row (``COLUMNS``) of the selection, by id, unjudged."""

    @abc.abstractmethod
    def forget_ids(self, ids: Iterable[int]) -> int:
        """Delete the facts of these ids, in one transaction; how many were deleted."""

    @abc.abstractmethod
    def recall(self, domain: str, world: str, after: int = 0) -> list[Recalled]:
        """The facts of ``domain`` whose world is ``world`` or ``DOMAIN_WIDE``, ids above
        ``after``, by id."""

    @abc.abstractmethod
    def learn(self, domain: str, agent: str, run: str, fact: Fact) -> bool:
        """Keep ``fact`` in its own transaction; False (and nothing written) when
        (domain, fact.world, fact.kind, fact.key) is there already."""

    @abc.abstractmethod
    def facts(self, domain: str | None = None, world: str | None = None,
              before: datetime | None = None) -> list[Recalled]:
        """Every fact, by id; ``domain`` and ``world`` select exactly (``world=""``: the
        domain-wide facts only), ``before`` the facts learned strictly before that time."""

    @abc.abstractmethod
    def forget(self, domain: str | None = None, world: str | None = None,
               before: datetime | None = None) -> int:
        """Delete the facts ``facts(domain, world, before)`` would give (no argument:
        every fact), in one transaction; how many were deleted."""

    @abc.abstractmethod
    def add(self, recalled: Iterable[Recalled]) -> int:
        """Insert facts as they are (agent, run, mission and learned_at kept; new ids), in
        one transaction, skipping those known already; how many were new."""

    @abc.abstractmethod
    def summary(self, domain: str | None = None, world: str | None = None) -> Summary:
        """Counts per (domain, world, kind), optionally of one domain and/or world."""

    @abc.abstractmethod
    def close(self) -> None:
        """Release the connection (the store may not be used after)."""

    def __enter__(self) -> KnowledgeStore:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.where}>"


def selection(domain: str | None, world: str | None, before: datetime | None,
              mark: str) -> tuple[str, list[Any]]:
    """The WHERE clause (``mark`` the driver's placeholder) selecting facts exactly."""
    terms, params = [], []
    if domain is not None:
        terms.append(f"domain = {mark}")
        params.append(domain)
    if world is not None:
        terms.append(f"world = {mark}")
        params.append(world)
    if before is not None:
        terms.append(f"learned_at < {mark}")
        params.append(utc_iso(before))
    return (" WHERE " + " AND ".join(terms)) if terms else "", params


SELECT = "SELECT " + ", ".join(COLUMNS) + " FROM {table}"
INSERT = ("INSERT {verb} INTO {table} (domain, world, kind, key, body, mission, agent, run, learned_at) "
          "VALUES ({marks}) {tail}")


def row_values(domain: str, agent: str, run: str, fact: Fact, learned_at: str) -> tuple:
    return (domain, fact.world, fact.kind, fact.key, fact.body_json(), int(fact.mission), agent, run, learned_at)


def recalled_values(r: Recalled, where: str) -> tuple:
    return checked_values(r.domain, r.agent, r.run, r.fact, r.learned_at, where)


def counts_of(rows: Iterable[tuple]) -> tuple[Count, ...]:
    return tuple(Count(d, w, k, int(n)) for d, w, k, n in rows)


def is_url(spec: str) -> bool:
    return spec.startswith(("postgresql://", "postgres://"))


__all__ = ["COLUMNS", "DOMAIN_WIDE", "FORMAT", "SCHEMA_VERSION", "Count", "KnowledgeStore", "Quarantined", "Summary",
           "is_url", "parse_before", "utc_iso", "utc_now"]
