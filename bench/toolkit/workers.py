"""A benchmark's own script in a fresh process (``--worker NAME ARGS``), its result read back.

What a fresh process costs (the imports, the first translation) or how much memory one
call takes is only seen in a process of its own.  The worker prints its result as one
marked JSON line (``emit``); everything else it prints is ignored.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from .paths import ROOT

MARK = "@@RESULT "


def run_worker(script: str | Path, args: list[str], timeout: float | None = None) -> dict:
    """``script --worker ARGS`` with this Python; the result it emitted, or {"error": why}."""
    cmd = [sys.executable, str(Path(script).resolve()), "--worker", *args]
    try:
        done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"error": f"timed out after {timeout} s"}
    for line in reversed(done.stdout.splitlines()):
        if line.startswith(MARK):
            return json.loads(line[len(MARK):])
    return {"error": f"exit {done.returncode}: {(done.stderr or done.stdout)[-1500:]}"}


def emit(result: dict) -> None:
    """A worker's result, for ``run_worker`` to read."""
    print(MARK + json.dumps(result), flush=True)
