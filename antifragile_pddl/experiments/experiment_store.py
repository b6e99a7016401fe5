"""An experiment's knowledge store (``knowledge = "..."`` in the experiment file).

The ``antifragile-memory`` and ``fleet-<N>`` episodes each play on a private SQLite store
of their own (so that an episode gives the same record however often, and wherever, it is
played).  With an experiment store, that private store starts from what the experiment's
store held when the batch began -- a snapshot, ``DIR/knowledge-start.json``, written once
and kept on --resume -- and what the episode learned is added to the experiment's store
when it ends (facts it holds already are skipped).  Episodes never read what other
episodes of the same batch add: the snapshot is what they start from.
"""

from __future__ import annotations

import contextlib
import tempfile
from pathlib import Path
from typing import Iterator

SNAPSHOT = "knowledge-start.json"


def take_snapshot(spec: str, out_dir: str | Path) -> Path:
    """``DIR/knowledge-start.json``: the facts of ``spec`` now (kept when it exists: a resume)."""
    from ..store import open_store
    from ..store.exchange import export_text
    from .results_dir import write_atomically

    path = Path(out_dir) / SNAPSHOT
    if not path.exists():
        with open_store(spec) as store:
            write_atomically(path, export_text(store.facts()))
    return path


@contextlib.contextmanager
def private_store(shared: str | None = None, out_dir: str | Path | None = None,
                  start: Path | None = None) -> Iterator:
    """A fresh SQLite store in a directory of its own, removed afterwards; seeded from the
    experiment's snapshot and added back to ``shared`` when one is given; seeded from the
    snapshot ``start`` (the training's, say) when that is given."""
    from ..store import open_store
    from ..store.exchange import read_export

    with tempfile.TemporaryDirectory(prefix="afplan-knowledge-") as d:
        store = open_store(str(Path(d) / "knowledge.sqlite"))
        try:
            if start is not None:
                store.add(read_export(start))
            if shared is not None:
                store.add(read_export(Path(out_dir) / SNAPSHOT))
            yield store
            if shared is not None:
                with open_store(shared) as to:
                    to.add(store.facts())
        finally:
            store.close()
