"""The run trace: one JSON object per line, in the order things happened.

Event types: ``run``, ``mission``, ``plan``, ``step``, ``hazard``, ``analysis``,
``visibility``, ``reset``, ``goal_achieved``, ``mission_failed`` and a final
``end`` (or ``stopped``, saying why a run ended early).  A ``hazard`` event of a
step that cost more than expected (a cost violation) has ``cost_violation``:
``{"expected": ..., "executed": ...}``; other hazard events have no such key.  Every wall-clock
measurement sits under a key ending in ``_s``: drop those keys and two runs
with the same seed give identical traces.

A trace file has one writer: the run holding an exclusive lock (``flock``) on
it.  The holder writes it from scratch and flushes every event as it comes, so
a killed run keeps every line it wrote; a second run given the same file is
refused (``TraceInUse``) before it writes a byte.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
from pathlib import Path
from typing import IO, Any, Callable, Iterator

from ..errors import InputError, Loc
from ..pddl import model as m


class TraceInUse(InputError):
    """Another process holds the trace file."""


class TraceLock:
    """An exclusive hold on a trace file; creates the file (empty) when it is missing.

    The lock is on the file itself, so it dies with the process holding it.
    ``created`` says whether this hold created the file (nothing else is touched).
    """

    def __init__(self, path: str | Path):
        self.path = Path(path)
        while True:
            try:
                try:
                    fd, self.created = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666), True
                except FileExistsError:
                    fd, self.created = os.open(self.path, os.O_WRONLY), False
            except FileNotFoundError:  # removed between the two opens: try again
                continue
            except OSError as e:
                raise InputError(f"cannot write the trace: {e.strerror}", Loc(str(self.path))) from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                raise TraceInUse(f"trace {self.path} is in use by another afplan run") from None
            try:  # the holder we waited on may have removed the file: lock what the path names
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                self.fd: int | None = fd
                return
            os.close(fd)

    def release(self, discard_if_empty: bool = False) -> None:
        """Let go of the file; with ``discard_if_empty``, first remove it if this hold created
        it and nothing was written (a run that failed before it began)."""
        if self.fd is None:
            return
        if discard_if_empty and self.created and os.fstat(self.fd).st_size == 0:
            self.path.unlink(missing_ok=True)
        os.close(self.fd)
        self.fd = None


@contextlib.contextmanager
def hold(path: str | Path) -> Iterator[TraceLock]:
    """Hold ``path`` for a whole run: a ``Trace`` given the lock this yields writes under it.
    Raises ``TraceInUse`` when another run holds it.  At the end, removes the file again if
    it was created here and nothing was written (a run that failed on its input)."""
    lock = TraceLock(path)
    try:
        yield lock
    finally:
        lock.release(discard_if_empty=True)


def atoms(state, keep=None) -> list[str]:
    """A state as sorted atom strings (only predicates in ``keep`` when given)."""
    if keep is None:
        return sorted([str(a) for a in state])
    return sorted([str(a) for a in state if a.predicate in keep])


def atom_of(text: str) -> m.Atom:
    """The inverse of ``atoms`` for one ground atom: ``(at c1_1)`` read back."""
    words = text.strip().strip("()").split()
    return m.Atom(words[0], tuple(words[1:]))


def event_line(event: dict[str, Any]) -> str:
    """An event as a line of a trace file (JSON, its keys in the order emitted)."""
    return json.dumps(event, sort_keys=False) + "\n"


class Trace:
    """Collects events; writes them as JSON Lines as they come when given a file: a path
    (the Trace holds it while open) or the lock of a caller holding it (``hold``)."""

    def __init__(self, path: str | Path | TraceLock | None = None,
                 listener: Callable[[dict[str, Any]], None] | None = None):
        self.events: list[dict[str, Any]] = []
        self._file: IO[str] | None = None
        self._lock: TraceLock | None = None  # when this Trace took the lock itself
        if isinstance(path, TraceLock):
            path = path.path
        elif path:
            self._lock = TraceLock(path)
        if path:
            self._file = open(path, "w")  # from scratch, under the lock
        self._listener = listener  # e.g. the CLI printing the account as the run goes

    def emit(self, type_: str, **fields: Any) -> dict[str, Any]:
        event = {"type": type_, **fields}
        self.events.append(event)
        if self._file:
            self._file.write(event_line(event))
            self._file.flush()
        if self._listener:
            self._listener(event)
        return event

    def close(self) -> None:
        if self._file:
            self._file.close()
            self._file = None
        if self._lock:
            self._lock.release()
            self._lock = None


def formula_text(f: m.Formula) -> str:
    from ..pddl.writer import write_formula

    return write_formula(f)
