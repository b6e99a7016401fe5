"""A benchmark's own script in a fresh process (``--worker NAME ARGS``), its result read back.

What a fresh process costs (the imports, the first translation) or how much memory one
call takes is only seen in a process of its own.  The worker prints its result as one
marked JSON line (``emit``); everything else it prints is ignored.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from .paths import ROOT

MARK = "@@RESULT "


def installed_env() -> dict[str, str]:
    """The environment with a bytecode cache, as an installed afplan has: this machine sets
    PYTHONDONTWRITEBYTECODE, so every fresh process would compile afplan's modules again
    (about 0.16 s); the cache is private (PYTHONPYCACHEPREFIX under the system's temporary
    directory), nothing is written into the repository.  The first process fills it."""
    env = {**os.environ, "PYTHONPYCACHEPREFIX": str(Path(tempfile.gettempdir()) / "afplan-bench-pycache")}
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def run_worker(script: str | Path, args: list[str], timeout: float | None = None, installed: bool = False) -> dict:
    """``script --worker ARGS`` with this Python (``installed``: with a bytecode cache,
    ``installed_env``); the result it emitted, or {"error": why}."""
    cmd = [sys.executable, str(Path(script).resolve()), "--worker", *args]
    try:
        done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=timeout,
                              env=installed_env() if installed else None)
    except subprocess.TimeoutExpired:
        return {"error": f"timed out after {timeout} s"}
    for line in reversed(done.stdout.splitlines()):
        if line.startswith(MARK):
            return json.loads(line[len(MARK):])
    return {"error": f"exit {done.returncode}: {(done.stderr or done.stdout)[-1500:]}"}


def emit(result: dict) -> None:
    """A worker's result, for ``run_worker`` to read."""
    print(MARK + json.dumps(result), flush=True)
