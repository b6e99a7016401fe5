"""The results directory of a batch, and how it survives a kill.

``DIR/experiment.toml``
    a copy of the experiment file as read: a batch into ``DIR`` with another experiment is
    refused (exit 2), so that the records of two experiments never mix.
``DIR/meta.json``
    afplan's and its dependencies' versions, the machine, when the batch started and ended
    (each run of it: a resumed batch adds one); replaced whole, never half-written.
``DIR/episodes.jsonl``
    one JSON line per finished episode, in the order they finished, appended, flushed and
    fsynced as each finishes.  A kill can tear only the last line: it is ignored when the
    file is read and cut off before the next line is appended.
``DIR/traces/<job id, / as __>.jsonl`` (``afplan batch --traces``)
    an episode's trace (a fleet's: ``<...>.agent-<i>.jsonl``), named by its record's
    ``traces``.  Written to ``.<name>.tmp`` and fsynced before its record is appended, renamed
    once the record is on disk: a trace under its own name always has its record.  A kill
    in between leaves the temporary file; the next batch into ``DIR`` renames it if its
    record was written, else removes it (the episode is played again).

A fault of the file system during the run (a full disk, ``DIR`` made read-only or removed,
``episodes.jsonl`` replaced) is an InputError naming the file, the episode and the cause:
the lines written before it stay whole, so that ``--resume`` goes on once it is fixed.

``open_results`` checks everything it refuses before it writes anything, and holds a lock
on ``episodes.jsonl`` while the batch runs (a second batch into the same ``DIR`` is
refused rather than appending the same episodes twice).
"""

from __future__ import annotations

import contextlib
import datetime
import errno
import fcntl
import importlib.metadata
import json
import os
import platform
import re
import socket
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import InputError, Loc

EXPERIMENT, META, EPISODES, TRACES = "experiment.toml", "meta.json", "episodes.jsonl", "traces"
TRACE_TEXTS = "trace_texts"  # a record's traces on their way to the writer: never in episodes.jsonl
TMP = ".tmp"
DISTRIBUTION = "antifragile-pddl"
USED = ("unified-planning", "up-fast-downward", "networkx", "click", "matplotlib", "pandas", "tqdm", "numpy",
        "dask", "distributed")


@dataclass
class Recorded:
    """What ``episodes.jsonl`` holds: the records, and the length of its whole lines."""

    records: list[dict[str, Any]] = field(default_factory=list)
    good_bytes: int = 0  # bytes up to the end of the last whole record; a torn rest after it
    torn: bool = False


def read_records(path: str | Path) -> Recorded:
    """The records of an ``episodes.jsonl`` (none when it does not exist).  A last line that
    is not a whole record (cut by a kill) is left out; any other line that is not a record is
    an InputError at it."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return Recorded()
    out = Recorded()
    offset, number = 0, 0
    while offset < len(data):
        number += 1
        end = data.find(b"\n", offset)
        last = end == -1 or end == len(data) - 1
        line = data[offset:] if end == -1 else data[offset:end]
        record = _record(line)
        if record is None:
            if last:
                out.torn = True
                break
            raise InputError("not an episode record (the results directory is damaged)",
                             Loc(str(path), number, 1))
        if end == -1:  # a whole record but for its newline: written by nothing of ours
            out.torn = True
            break
        out.records.append(record)
        offset = end + 1
        out.good_bytes = offset
    return out


def _record(line: bytes) -> dict | None:
    try:
        value = json.loads(line)
    except ValueError:
        return None
    return value if isinstance(value, dict) and isinstance(value.get("id"), str) else None


def check_results_dir(directory: str | Path, experiment_text: str, resume: bool) -> Recorded:
    """What a batch may not write into (exit 2, nothing touched), else what it holds.

    Refused: a directory holding another experiment; one holding episodes when not
    resuming; results files without the experiment they belong to."""
    d = Path(directory)
    held = d / EXPERIMENT
    episodes = d / EPISODES
    if held.exists():
        try:
            text = held.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as e:
            raise InputError(f"cannot read the experiment this results directory holds: {e}",
                             Loc(str(held), 1, 1)) from None
        if text != experiment_text:
            raise InputError(f"the results directory '{d}' holds another experiment than this one "
                             "(its records would mix): give another -o DIR", Loc(str(held), 1, 1))
    elif (episodes.exists() and episodes.stat().st_size > 0) or (d / META).exists():
        raise InputError(f"the results directory '{d}' holds results but no {EXPERIMENT}: give another -o DIR",
                         Loc(str(episodes if episodes.exists() else d / META), 1, 1))
    recorded = read_records(episodes)
    if recorded.records and not resume:
        raise InputError(f"the results directory '{d}' already holds {len(recorded.records)} episodes of this "
                         "experiment: use --resume to run the ones not recorded (or give another -o DIR)",
                         Loc(str(episodes), 1, 1))
    return recorded


class Results:
    """An open results directory: the records so far, appending new ones, the meta data."""

    def __init__(self, directory: Path, lock_fd: int, recorded: Recorded, meta: dict[str, Any]):
        self.directory = directory
        self._fd = lock_fd
        self.records = {r["id"]: r for r in recorded.records}
        self.meta = meta

    def recorded(self) -> set[str]:
        return set(self.records)

    def append(self, record: dict[str, Any]) -> None:
        """One line, on disk before this returns (flushed and fsynced); the record's traces
        (``TRACE_TEXTS``, taken out of it) written first and named once the line is.

        A fault of the file system (a full disk, a directory made read-only, the directory
        removed during the run) is an InputError naming the file and the episode: the lines
        on disk before it stay whole, the episode is not recorded (``--resume`` plays it)."""
        texts = record.pop(TRACE_TEXTS, None) or {}
        job = record["id"]
        what = f"cannot record episode {job}"
        self._check_in_place(what)  # before anything is written (or made again)
        line = (json.dumps(record, sort_keys=False, separators=(",", ":")) + "\n").encode()
        held: list[tuple[Path, Path]] = []
        writing = self.directory / EPISODES
        try:
            for name, text in sorted(texts.items()):
                writing = self.directory / name
                held.append(_write_temporary(writing, text))
            writing = self.directory / EPISODES
            _append_line(self._fd, line)
        except OSError as e:
            for tmp, _ in held:
                with contextlib.suppress(OSError):
                    tmp.unlink()
            self._check_in_place(what)  # the directory removed: say that
            raise _fault(writing, what, e) from None
        self._check_in_place(what)  # removed while it was written: lost
        self.records.setdefault(job, record)
        try:
            for tmp, path in held:
                writing = path
                os.replace(tmp, path)
            if held:
                _fsync_dir(self.directory / TRACES)
        except OSError as e:  # the record is on disk: the next batch into DIR names the trace
            self._check_in_place(f"cannot name the trace of episode {job}")
            raise _fault(writing, f"cannot name the trace of episode {job}", e) from None

    def finish(self, **run: Any) -> None:
        """The end of this run (and its counts) into meta.json (an InputError if it cannot be)."""
        path = self.directory / META
        self._check_in_place("cannot record the end of the run")
        now = _now()
        self.meta["end"] = now
        self.meta["runs"][-1].update(end=now, **run)
        try:
            _write_json(path, self.meta)
        except OSError as e:
            raise _fault(path, "cannot record the end of the run", e) from None

    def _check_in_place(self, what: str) -> None:
        """An InputError unless ``episodes.jsonl`` is still the file this batch appends to: an
        ``rm -rf DIR`` during the run leaves it appending to a file no name leads to."""
        if self._fd < 0:
            return
        path = self.directory / EPISODES
        held = os.fstat(self._fd)
        try:
            named = os.stat(path)
        except OSError:
            named = None
        if held.st_nlink and named is not None and (named.st_dev, named.st_ino) == (held.st_dev, held.st_ino):
            return
        if not held.st_nlink:
            gone = ("the results directory was removed during the run" if not self.directory.is_dir()
                    else "it was removed during the run")
            raise InputError(f"{what}: {gone}, and the {len(self.records)} episodes recorded in it with it; "
                             "run the batch again", Loc(str(path)))
        raise InputError(f"{what}: it was moved or replaced during the run (the records are in the file it "
                         "was); put that file back and run the same command again with --resume", Loc(str(path)))

    def close(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)  # the lock goes with it
            self._fd = -1

    def __enter__(self) -> Results:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def open_results(directory: str | Path, experiment_text: str, resume: bool,
                 run: dict[str, Any] | None = None) -> Results:
    """Check ``directory`` (``check_results_dir``), then create what is missing in it, lock
    it, cut a torn last line off ``episodes.jsonl`` and start this run in ``meta.json``."""
    d = Path(directory)
    check_results_dir(d, experiment_text, resume)
    created = [p for p in (d, *d.parents) if not p.exists()]
    fresh = not (d / EPISODES).exists()
    try:
        d.mkdir(parents=True, exist_ok=True)
        fd = os.open(d / EPISODES, os.O_WRONLY | os.O_APPEND | os.O_CREAT | os.O_CLOEXEC, 0o644)
    except OSError as e:
        _remove(created)
        raise InputError(f"-o: cannot write the results: {e.strerror}", Loc(str(d))) from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fresh = False  # the other batch's
            raise InputError(f"another afplan batch is writing into '{d}' now", Loc(str(d / EPISODES))) from None
        recorded = check_results_dir(d, experiment_text, resume)  # again, now that it is ours
        if recorded.torn:
            os.ftruncate(fd, recorded.good_bytes)
            os.fsync(fd)
        if not (d / EXPERIMENT).exists():
            write_atomically(d / EXPERIMENT, experiment_text)
        settle_traces(d, recorded.records)
        meta = _read_meta(d / META)
        now = _now()
        meta.update(versions())
        meta["machine"] = machine()
        meta.setdefault("start", now)
        meta["end"] = None
        meta.setdefault("runs", []).append({"start": now, "end": None, "resume": resume,
                                            "host": socket.gethostname(), **(run or {})})
        _write_json(d / META, meta)
        _fsync_dir(d)
    except BaseException:
        os.close(fd)
        if fresh and not (d / EXPERIMENT).exists():
            (d / EPISODES).unlink(missing_ok=True)
            _remove(created)
        raise
    return Results(d, fd, recorded, meta)


def trace_name(job_id: str, suffix: str = "") -> str:
    """The file, relative to the results directory, of an episode's trace (``suffix``:
    ``.agent-<i>`` for a fleet's agents).  Job ids are ``family/world/design/seed`` with no
    ``/`` or ``__`` but in the family: read from the right, the name is the id's alone."""
    return f"{TRACES}/{job_id.replace('/', '__')}{suffix}.jsonl"


def _write_temporary(path: Path, text: str) -> tuple[Path, Path]:
    """``text`` into ``.<name>.tmp`` beside ``path``, fsynced; (that file, ``path``).  On an
    error the temporary file is removed."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}{TMP}")
    try:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    return tmp, path


def _append_line(fd: int, line: bytes) -> None:
    """``line`` at the end of ``fd``, fsynced; on an error (a full disk mid-line, a failed
    fsync) the file is cut back to what it was, its lines whole."""
    size = os.fstat(fd).st_size
    try:
        view = memoryview(line)
        while view:
            view = view[os.write(fd, view):]
        os.fsync(fd)
    except OSError:
        with contextlib.suppress(OSError):
            os.ftruncate(fd, size)
        raise


_NO_SPACE = (errno.ENOSPC, errno.EDQUOT)
_NOT_WRITABLE = (errno.EACCES, errno.EPERM, errno.EROFS)


def _fault(path: Path, what: str, e: OSError) -> InputError:
    """``PATH: what: cause; what to do``, for a file-system fault during the run."""
    if e.errno in _NO_SPACE:
        fix = "free space on its disk"
    elif e.errno in _NOT_WRITABLE:
        fix = f"make '{path.parent}' writable"
    else:
        fix = "fix that"
    cause = e.strerror or str(e)
    return InputError(f"{what}: {cause}; {fix} and run the same command again with --resume", Loc(str(path)))


def settle_traces(directory: Path, records: list[dict[str, Any]]) -> None:
    """What a killed batch left of its traces: each temporary trace renamed when its record
    was written (the kill came between the two), else removed (its episode is played again)."""
    traces = directory / TRACES
    if not traces.is_dir():
        return
    named = {n for r in records for n in r.get("traces") or ()}
    for tmp in sorted(traces.glob(f".*{TMP}")):
        final = f"{TRACES}/{tmp.name[1:-len(TMP)]}"
        if final in named:
            os.replace(tmp, directory / final)
        else:
            tmp.unlink()
    _fsync_dir(traces)


def _remove(dirs: list[Path]) -> None:
    """The directories this call created, deepest first (one holding anything else stays)."""
    for p in dirs:
        try:
            p.rmdir()
        except OSError:
            break


def _read_meta(path: Path) -> dict[str, Any]:
    try:
        value = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return {}
    except (OSError, ValueError):
        return {}  # replaced whole, so never torn; unreadable all the same: start it again
    return value if isinstance(value, dict) else {}


def versions() -> dict[str, Any]:
    """afplan's version and its installed dependencies' (the extras' too, when installed)."""
    from .. import __version__

    deps: dict[str, str] = {}
    try:
        requires = importlib.metadata.requires(DISTRIBUTION) or []
    except importlib.metadata.PackageNotFoundError:
        requires = []
    for requirement in requires:
        name = re.match(r"[A-Za-z0-9._-]+", requirement)
        if name is None:
            continue
        try:
            deps[name.group(0)] = importlib.metadata.version(name.group(0))
        except importlib.metadata.PackageNotFoundError:
            pass  # an extra not installed
    for name in USED:  # also when the installed metadata predates a dependency
        try:
            deps.setdefault(name, importlib.metadata.version(name))
        except importlib.metadata.PackageNotFoundError:
            pass
    return {"afplan": __version__, "dependencies": dict(sorted(deps.items()))}


def machine() -> dict[str, Any]:
    return {"host": socket.gethostname(), "cores": os.cpu_count(), "cpu": cpu_model(),
            "platform": platform.platform(), "python": platform.python_version(),
            "implementation": sys.implementation.name}


def cpu_model() -> str:
    """The CPU's model name (/proc/cpuinfo), as results and benchmarks record it."""
    try:
        for line in Path("/proc/cpuinfo").read_text(errors="replace").splitlines():
            if line.lower().startswith(("model name", "hardware", "cpu model")):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).astimezone().isoformat(timespec="seconds")


def _write_json(path: Path, value: Any) -> None:
    write_atomically(path, json.dumps(value, indent=2) + "\n")


def write_atomically(path: Path, text: str) -> None:
    """Whole or not at all: a temporary file beside it, fsynced, then renamed over it."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _fsync_dir(d: Path) -> None:
    try:
        fd = os.open(d, os.O_RDONLY | os.O_DIRECTORY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
