"""The child processes a batch and a fleet start: fresh interpreters, each on its end of a pipe.

A child is not a fork of its parent, which may hold threads (an episode's agent does, and
forking a process that holds threads is unsafe), but a fresh interpreter (``spawn``) in the
parent's process group, so that a Ctrl-C or a kill of the group reaches it.  In the child,
``become_child`` sets what every such child does: SIGTERM unwinds it (its planner processes
stopped, their directories removed), a Ctrl-C is the parent's to decide, and it gets SIGTERM
when its parent dies, however that dies (Linux's parent death signal).  In the parent,
``receive`` reads what a child sent, ``reap`` gives its exit code once its pipe closed
(``exit_reason`` says it in words) and ``wait_or_kill`` ends a group of children.

The batch's local workers (``runner.py``) and a fleet's agents (``fleet.py``) are such children.
"""

from __future__ import annotations

import contextlib
import multiprocessing.connection
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Iterable, Protocol

from ..planning.processes import set_death_signal

GRACE_S = 5.0  # for a terminated child to unwind before it is killed


class Child(Protocol):
    """A child as its parent holds it: the process and the parent's end of its pipe."""

    process: subprocess.Popen
    conn: multiprocessing.connection.Connection


def spawn(code: str, *args: str, environ: dict[str, str] | None = None
          ) -> tuple[subprocess.Popen, multiprocessing.connection.Connection]:
    """A fresh interpreter running ``code`` with ``sys.argv`` = its end of a pipe's fd, ``args``,
    this process's pid; the afplan this process runs first on its path; ``environ`` added to
    its environment."""
    parent, child = multiprocessing.connection.Pipe()
    root = str(Path(__file__).resolve().parents[2])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (root, os.environ.get("PYTHONPATH")) if p)}
    env.update(environ or {})
    try:
        process = subprocess.Popen([sys.executable, "-c", code, str(child.fileno()), *args, str(os.getpid())],
                                   pass_fds=[child.fileno()], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                   env=env)
    finally:
        child.close()
    return process, parent


def receive(c: Child) -> Any:
    """What the child sent, or None when it died (its pipe closed) before sending."""
    try:
        if not c.conn.closed and c.conn.poll(0):
            return c.conn.recv()
    except Exception:  # closed, or cut off mid-message: it died
        pass
    return None


def reap(c: Child) -> int | None:
    """The child's exit code, its pipe closed (killed if it lingers after its pipe closed)."""
    try:
        code = c.process.wait(GRACE_S)
    except subprocess.TimeoutExpired:  # its pipe closed but it lives on: not to be trusted
        c.process.kill()
        code = c.process.wait()
    c.conn.close()
    return code


def exit_reason(code: int | None) -> str:
    """An exit code in words: ``killed by SIGKILL``, ``exit code 1``."""
    if code is not None and code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit code {code}"


def wait_or_kill(children: Iterable[Child]) -> None:
    """Each child waited for, together at most GRACE_S, then killed; each pipe closed."""
    end = time.monotonic() + GRACE_S
    for c in children:
        try:
            c.process.wait(max(0.0, end - time.monotonic()))
        except subprocess.TimeoutExpired:
            c.process.kill()
            c.process.wait()
        if not c.conn.closed:
            c.conn.close()


def become_child(parent: int) -> None:
    """In a child of ``parent``: SIGTERM unwinds it, SIGINT is ignored (a Ctrl-C reaches the
    whole group: the parent decides), SIGTERM comes when the parent dies; gone at once if it
    already has."""
    signal.signal(signal.SIGTERM, _unwind)
    signal.signal(signal.SIGINT, _ignore)  # a handler, not SIG_IGN: what it starts gets the default back
    with contextlib.suppress(OSError, AttributeError):
        set_death_signal(signal.SIGTERM)
    if os.getppid() != parent:
        raise SystemExit(1)


def _unwind(signum, frame) -> None:
    raise SystemExit(128 + signum)  # planner processes stopped, their directories removed


def _ignore(signum, frame) -> None:
    pass
