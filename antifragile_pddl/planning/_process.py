"""Planner processes that a deadline, a Ctrl-C or a crash never leaves behind.

A planner runs as a child in a session of its own, in a temporary directory
of its own (``afplan-*`` under ``tempfile.gettempdir()``, which is also its
``TMPDIR``, so whatever the planner's own temporary files are, they go there).
Its output goes to a file rather than a pipe: a pipe would keep the parent
waiting for grandchildren that still hold it after the child died.

The parent polls for the child's exit instead of blocking, so a deadline is
met and a KeyboardInterrupt is raised within a poll.  Whatever ends the wait,
the whole process group is killed before the child is reaped: while the
child is an unreaped zombie its process-group id cannot be reused, so the
kill cannot reach a stranger, and it reaches every grandchild (Fast
Downward's translator and search) even when the child itself was killed from
outside.  The directory is removed last.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import tempfile
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

TEMP_PREFIX = "afplan-"
POLL_S = 0.02
LOG = "planner.log"


@dataclass(frozen=True)
class Finished:
    returncode: int | None  # negative: killed by that signal; None: stopped at the deadline
    seconds: float
    log: str


def deadline_after(timeout: float | None) -> float | None:
    return None if timeout is None else time.monotonic() + timeout


def remaining(deadline: float | None) -> float | None:
    return None if deadline is None else max(0.0, deadline - time.monotonic())


@contextmanager
def workdir(kind: str) -> Iterator[Path]:
    """A fresh ``afplan-<kind>-*`` directory, removed however the block ends."""
    path = Path(tempfile.mkdtemp(prefix=f"{TEMP_PREFIX}{kind}-"))
    try:
        yield path
    finally:
        shutil.rmtree(path, ignore_errors=True)


def run(cmd: list[str], cwd: Path, deadline: float | None) -> Finished:
    """Run ``cmd`` in ``cwd`` until it exits or ``deadline`` (time.monotonic()) passes."""
    env = {**os.environ, "TMPDIR": str(cwd)}
    start = time.perf_counter()
    with open(cwd / LOG, "wb") as log:
        proc = subprocess.Popen(cmd, cwd=cwd, stdin=subprocess.DEVNULL, stdout=log,
                                stderr=subprocess.STDOUT, env=env, start_new_session=True)
    try:
        code = _wait(proc.pid, deadline)
    finally:
        _kill_group(proc)
    seconds = time.perf_counter() - start
    return Finished(code, seconds, (cwd / LOG).read_text(errors="replace"))


def _wait(pid: int, deadline: float | None) -> int | None:
    """The exit code of ``pid`` once it has exited (left unreaped), or None at the deadline."""
    while True:
        info = os.waitid(os.P_PID, pid, os.WEXITED | os.WNOWAIT | os.WNOHANG)
        if info is not None and info.si_pid == pid:
            return info.si_status if info.si_code == os.CLD_EXITED else -info.si_status
        left = remaining(deadline)
        if left == 0.0:
            return None
        time.sleep(POLL_S if left is None else min(POLL_S, left))


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass  # the group is gone already
    proc.wait()
