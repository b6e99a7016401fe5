"""What a Dask worker keeps between the episodes of a batch it plays: an ``EpisodeCaches`` of
its own, held by a worker plugin (``CachesPlugin``) the batch registers on the cluster, as a
local worker process holds one (``runner.worker``).  ``play`` is the batch's task.

Imported only where Dask distributed is installed (``runner._run_dask``, and the workers,
which unpickle the plugin and the task by their names here).
"""

from __future__ import annotations

from distributed import get_worker
from distributed.diagnostics.plugin import WorkerPlugin

from .episode import EpisodeCaches, run_episode
from .spec import Job

PLUGIN = "afplan-episode-caches"


class CachesPlugin(WorkerPlugin):
    """The worker's EpisodeCaches, made when the plugin is set up on it."""

    name = PLUGIN
    idempotent = True  # registered again by a later batch: the worker keeps the caches it has

    def setup(self, worker) -> None:
        self.caches = EpisodeCaches()


def play(job: Job, out_dir: str, traces: bool) -> dict:
    """``run_episode`` with the worker's caches (its own, on a worker the plugin has not reached)."""
    plugin = get_worker().plugins.get(PLUGIN)
    return run_episode(job, out_dir, traces, getattr(plugin, "caches", None))
