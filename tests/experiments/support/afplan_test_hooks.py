"""Test-only hooks, installed in every process of a batch test (through ``sitecustomize``).

- Faults in chosen episodes, from ``AFPLAN_TEST_FAULTS`` (JSON: a list of ``{"id": job id,
  "fault": "die" | "hold", "once": path or null}``), so that the product needs no test hook:
  ``die`` SIGKILLs the worker process playing the episode; ``hold`` writes its pid to
  ``<once>.pid`` and waits to be killed by the test.  With ``once``, the fault strikes only
  while that file does not exist (it is created first): the retry plays normally.
"""

import importlib.abc
import importlib.machinery
import json
import os
import signal
import sys
import time

FAULTS = "AFPLAN_TEST_FAULTS"
_EPISODE = "antifragile_pddl.experiments.episode"


def _strike(job_id):
    for f in json.loads(os.environ.get(FAULTS) or "[]"):
        if f["id"] != job_id:
            continue
        once = f.get("once")
        if once:
            try:
                os.close(os.open(once, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
            except FileExistsError:
                continue
        if f["fault"] == "die":
            os.kill(os.getpid(), signal.SIGKILL)
        elif f["fault"] == "hold":
            with open(once + ".pid.tmp", "w") as out:
                out.write(str(os.getpid()))
            os.replace(once + ".pid.tmp", once + ".pid")
            while True:
                time.sleep(1)


def _patch(module):
    play = module.run_episode

    def run_episode(job, out_dir, *args, **kw):
        _strike(job.id)
        return play(job, out_dir, *args, **kw)

    module.run_episode = run_episode


class _Loader(importlib.abc.Loader):
    def __init__(self, real):
        self.real = real

    def create_module(self, spec):
        return self.real.create_module(spec)

    def exec_module(self, module):
        self.real.exec_module(module)
        _patch(module)


class _Faults(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path=None, target=None):
        if fullname != _EPISODE or not os.environ.get(FAULTS):
            return None
        spec = importlib.machinery.PathFinder.find_spec(fullname, path)
        if spec is not None:
            spec.loader = _Loader(spec.loader)
        return spec


if not any(type(f).__name__ == "_Faults" for f in sys.meta_path):
    sys.meta_path.insert(0, _Faults())
