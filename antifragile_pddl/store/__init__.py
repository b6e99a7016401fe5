"""Knowledge that outlives a run: the stores that keep an agent's facts (``agent.memory``).

``open_store(spec)`` gives a ``KnowledgeStore``: an SQLite file (the default, embedded) or
a PostgreSQL database (a ``postgresql://`` URL; a fleet or a batch on several machines).
``exchange`` reads and writes a store's facts as JSON (``afplan knowledge export/import``).
"""

from .base import FORMAT, SCHEMA_VERSION, Count, KnowledgeStore, Summary, open_store

__all__ = ["FORMAT", "SCHEMA_VERSION", "Count", "KnowledgeStore", "Summary", "open_store"]
