"""The scenarios a process that plays many episodes has read, kept while their files are unchanged.

The episodes of a batch play each scenario many times (designs x seeds), and a Scenario is
a frozen value no game changes: a ``ScenarioCache`` reads a scenario once and reads it again
only when a file it was read from has changed since (its inode, size or modification time).
Whoever plays the episodes creates one and passes it to each (``episode.EpisodeCaches``).
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..authoring.scenario import Scenario


class ScenarioCache:
    """Scenarios by (domain file, scenario or problem file, whether it is a problem file);
    the oldest is dropped past ``kept``."""

    SCENARIOS_KEPT = 64

    def __init__(self, kept: int = SCENARIOS_KEPT):
        self.kept = kept
        self._kept: dict[tuple[str, str, bool], tuple[dict[str, tuple | None], Scenario]] = {}

    def load(self, domain: str, path: str, problem: bool = False) -> Scenario:
        """``agent.episode.load`` of a scenario file (or of a problem file's one-mission
        scenario), read again only when a file it read has changed since."""
        from ..agent.game import load

        key = (domain, path, problem)
        kept = self._kept.get(key)
        if kept is not None and all(_stamp(f) == s for f, s in kept[0].items()):
            return kept[1]
        scenario = load(domain, None, problem=path) if problem else load(domain, path)
        read = {path, scenario.authored.source.name if scenario.authored.source else domain}
        if scenario.problem.loc is not None:
            read.add(scenario.problem.loc.file)
        self._kept.pop(key, None)
        while len(self._kept) >= self.kept:
            del self._kept[next(iter(self._kept))]
        self._kept[key] = ({f: _stamp(f) for f in sorted(read)}, scenario)
        return scenario


def _stamp(path: str) -> tuple | None:
    """What says a file is as it was: its inode, size and modification time (None if gone)."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    return st.st_ino, st.st_size, st.st_mtime_ns
