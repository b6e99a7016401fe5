"""Knowledge that outlives a run: the stores that keep an agent's facts (``agent.memory``).

``open_store(spec)`` gives a ``KnowledgeStore``: an SQLite file (the default, embedded) or
a PostgreSQL database (a ``postgresql://`` URL; a fleet or a batch on several machines).
``exchange`` reads and writes a store's facts as JSON (``afplan knowledge export/import``).
"""

from .base import FORMAT, SCHEMA_VERSION, Count, KnowledgeStore, Summary, is_url


def open_store(spec: str, create: bool = True) -> KnowledgeStore:
    """The store at ``spec``: a file path (SQLite) or a ``postgresql://`` URL.

    ``create``: make a new store where there is none (a missing file, a database without
    the afplan tables); without it, a missing store is an ``InputError`` ("no such
    knowledge store") and nothing is created.  Raises ``InputError`` (naming the path, or
    the URL with its password masked) for anything that is not a store this afplan reads."""
    spec = str(spec)
    if is_url(spec):
        from .postgres import open_postgres

        return open_postgres(spec, create)
    from .sqlite import open_sqlite

    return open_sqlite(spec, create)


__all__ = ["FORMAT", "SCHEMA_VERSION", "Count", "KnowledgeStore", "Summary", "open_store"]
