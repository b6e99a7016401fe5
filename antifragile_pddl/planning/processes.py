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

A caller SIGKILLed runs none of that.  The child of ``run`` gets SIGKILL when
its caller dies (Linux's parent death signal), but no signal reaches what it
started (the driver's translator and search); the forked children below are
tied to their server likewise.  Whoever survives the caller sweeps what it
left (``sweep``): a batch's runner or a fleet gives each worker a directory of
its own for its planners' directories (``PLANNER_ROOT``), and when the worker
dies kills every process working below it and removes it.

``run`` executes a program (Fast Downward's driver).  ``run_forked`` runs a
Python function instead, in a child *forked* from a warm server rather than
started afresh: a new interpreter importing unified-planning costs about 1.5 s
a call, a fork of one that has imported it tens of milliseconds.  The server
is multiprocessing's forkserver (``_context``), started at the first call of
this process, which imports the modules it is given once.  It is not a
"global planner": it holds no planning state and runs nothing itself, every
call still gets a fresh process of its own, with its own memory limit,
directory, environment (the caller's at the time of the call) and process
group.  multiprocessing owns the server's lifetime: it exits when this
process exits, however it ends (at the end of the pipe it holds open; a
forked child closes its copy first, else it would keep the server up).

The forked child first asks Linux to SIGKILL it when its parent (the server)
dies -- ``prctl(PR_SET_PDEATHSIG, SIGKILL)`` -- so a child never outlives a
SIGKILL'd afplan for more than the moment the server takes to see its pipe
close.  Fast Downward's processes under a child so killed are not signalled;
they lose the pipe their log goes to and die at their next line of output.
The child then starts a session of its own, moves into the call's directory
and runs the function with its output in ``planner.log``; the parent waits,
kills and cleans up as for ``run``.  One difference: the server, not the
parent, reaps the child, so the group is killed after the child may have been
reaped; the group id then names a live group as long as a process the child
started is alive, and could name a stranger only once the pid counter has
wrapped around in between, which the kill follows by milliseconds.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import importlib
import io
import multiprocessing
import multiprocessing.context
import multiprocessing.popen_forkserver
import multiprocessing.util
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from multiprocessing import forkserver, reduction, spawn
from typing import Any, Iterator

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


# Where this process's planner calls make their directories, when not in the temporary
# directory: a batch worker's (its batch sweeps it when the worker dies, ``sweep``).  It
# exists while a call runs: a kill of the batch and its workers together leaves no more.
PLANNER_ROOT = "AFPLAN_PLANNER_ROOT"


@contextmanager
def workdir(kind: str) -> Iterator[Path]:
    """A fresh ``afplan-<kind>-*`` directory, removed however the block ends."""
    root = os.environ.get(PLANNER_ROOT) or None
    path = _fresh(kind, root)
    try:
        yield path
    finally:
        shutil.rmtree(path, ignore_errors=True)
        if root is not None:
            with contextlib.suppress(OSError):
                os.rmdir(root)  # no other call is running in it


def _fresh(kind: str, root: str | None) -> Path:
    while True:
        if root is not None:
            os.makedirs(root, exist_ok=True)
        try:
            return Path(tempfile.mkdtemp(prefix=f"{TEMP_PREFIX}{kind}-", dir=root))
        except FileNotFoundError:
            if root is None:
                raise
            # another call's end removed the root in between: made again


def run(cmd: list[str], cwd: Path, deadline: float | None, stdin: Path | None = None,
        memory_bytes: int | None = None) -> Finished:
    """Run ``cmd`` in ``cwd`` until it exits or ``deadline`` (time.monotonic()) passes;
    ``stdin`` is a file to read from, ``memory_bytes`` the child's address-space limit."""
    env = {**os.environ, "TMPDIR": str(cwd)}
    start = time.perf_counter()
    setup = functools.partial(_in_child, memory_bytes)
    with open(cwd / LOG, "wb") as log, open(stdin or os.devnull, "rb") as source:
        proc = subprocess.Popen(cmd, cwd=cwd, stdin=source, stdout=log, preexec_fn=setup,
                                stderr=subprocess.STDOUT, env=env, start_new_session=True)
    try:
        code = _wait(proc.pid, deadline)
    finally:
        _kill_group(proc)
    seconds = time.perf_counter() - start
    return Finished(code, seconds, (cwd / LOG).read_text(errors="replace"))


def _in_child(memory_bytes: int | None) -> None:
    """The child of ``run``, before it executes the program: SIGKILLed when its caller dies
    (a SIGKILLed afplan or batch worker: its programs' own children are swept by whoever
    survives, ``sweep``), its address space limited."""
    set_death_signal(signal.SIGKILL)
    if memory_bytes is not None:
        import resource

        resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))


def sweep(root: Path) -> None:
    """Kill every process working in ``root`` (its working directory or its TMPDIR below it),
    then remove ``root``: what a SIGKILLed caller whose temporary directory ``root`` was left.

    Every planner process works in its call's ``afplan-*`` directory with its TMPDIR there
    (Fast Downward's translator and search too, which no death signal reaches once the
    driver or the forked child above them died); the forkserver has the caller's TMPDIR."""
    inside = os.path.realpath(root) + os.sep
    for pid in _working_in(inside):
        try:
            os.kill(pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
    shutil.rmtree(root, ignore_errors=True)


def _working_in(inside: str) -> list[int]:
    """The live processes whose working directory or TMPDIR is below ``inside`` (Linux's /proc;
    none elsewhere), but this one."""
    found = []
    for entry in Path("/proc").iterdir() if Path("/proc/self").exists() else ():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            cwd = os.readlink(entry / "cwd")
            environ = (entry / "environ").read_bytes().split(b"\0")
        except OSError:
            continue  # gone, or not ours to see
        tmp = [os.fsdecode(v[len(b"TMPDIR="):]) for v in environ if v.startswith(b"TMPDIR=")]
        if any((os.path.realpath(d) + os.sep).startswith(inside) for d in (cwd, *tmp)):
            found.append(int(entry.name))
    return sorted(found)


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


# -- Python functions, in children forked from a warm server ---------------------------

_CONTEXT: Any = None  # multiprocessing's forkserver context, once its server is warm
_CONTEXT_LOCK = threading.Lock()
# Where this module was imported: in the server's own process (a preloaded module's
# import), its pid, which a child forked from the server inherits.
_IMPORTED_IN = os.getpid()
PR_SET_PDEATHSIG = 1


def run_forked(target: str, cwd: Path, deadline: float | None, preload: tuple[str, ...]) -> Finished:
    """Call ``target`` (``"module:function"``, no arguments) in a child forked in ``cwd``.

    As ``run``, until it returns or ``deadline`` passes.  ``preload``: the modules
    the server imports before its first fork (used at this process's first call,
    which waits for those imports, as much of its deadline as a fresh
    interpreter's imports took).  A daemonic process (a multiprocessing Pool's
    worker) may start no multiprocessing child: there, a fresh interpreter runs
    ``target`` through ``run``, the slow way; so it does where the temporary
    directory's path is too long for the server's Unix socket.
    """
    if multiprocessing.current_process().daemon or not _socket_fits():
        module, function = target.split(":")
        return run([sys.executable, "-c", f"import {module}; {module}.{function}()"], cwd, deadline)
    _context(preload)
    env = {**os.environ, "TMPDIR": str(cwd)}
    start = time.perf_counter()
    proc = _Forked(target=_child, args=(target, str(cwd), env), daemon=True)
    proc.start()
    try:
        code = _wait_forked(proc, deadline)
    finally:
        _kill_forked(proc)
    seconds = time.perf_counter() - start
    log = cwd / LOG
    return Finished(code, seconds, log.read_text(errors="replace") if log.exists() else "")


def _context(preload: tuple[str, ...]) -> Any:
    """multiprocessing's forkserver context, its server running and done importing ``preload``.

    The server holds no planning state (see the module docstring): this is a
    process-wide handle on a process factory, not a shared planner.  The first
    call starts it and waits for its imports by having it fork a trivial child,
    so that a Ctrl-C during that wait (which it stops; a later call waits
    again) can strand no more than that child, never a call's.  If this
    process had started multiprocessing's forkserver before, without these
    modules, each child imports them itself (slow, not wrong).
    """
    global _CONTEXT
    with _CONTEXT_LOCK:
        if _CONTEXT is None:
            context = multiprocessing.get_context("forkserver")
            context.set_forkserver_preload(list(preload))
            first = _Forked(target=_nothing, daemon=True)
            first.start()
            first.join()
            first.close()
            _CONTEXT = context
        return _CONTEXT


# A Unix socket's path holds at most 107 bytes on Linux (103 on macOS and BSD);
# the server's listens at <tmp>/pymp-XXXXXXXX/listener-XXXXXXXX.
SOCKET_PATH_MAX, LISTENER_SUFFIX = 103, len("/pymp-12345678/listener-12345678")


def _socket_fits() -> bool:
    """Whether multiprocessing's forkserver can bind its socket in this process's temporary directory."""
    if _CONTEXT is not None:
        return True
    return len(os.fsencode(tempfile.gettempdir())) + LISTENER_SUFFIX <= SOCKET_PATH_MAX


def _nothing() -> None:
    pass


class _Popen(multiprocessing.popen_forkserver.Popen):
    """multiprocessing's forkserver launch, minus running the caller's ``__main__`` again.

    multiprocessing re-imports the parent's main script (as ``__mp_main__``) in
    every child it starts, so that the child can unpickle what it defines; a
    script calling afplan's planner at top level, with no ``if __name__ ==
    "__main__"`` guard, would plan again in the child.  The child here runs
    afplan's functions only.  The rest is multiprocessing 3.11's ``_launch``.
    """

    def _launch(self, process_obj: Any) -> None:
        prep_data = spawn.get_preparation_data(process_obj._name)
        prep_data.pop("init_main_from_name", None)
        prep_data.pop("init_main_from_path", None)
        buf = io.BytesIO()
        multiprocessing.context.set_spawning_popen(self)
        try:
            reduction.dump(prep_data, buf)
            reduction.dump(process_obj, buf)
        finally:
            multiprocessing.context.set_spawning_popen(None)
        self.sentinel, w = forkserver.connect_to_new_process(self._fds)
        _parent_w = os.dup(w)
        self.finalizer = multiprocessing.util.Finalize(self, multiprocessing.util.close_fds,
                                                       (_parent_w, self.sentinel))
        with open(w, "wb", closefd=True) as f:
            f.write(buf.getbuffer())
        self.pid = forkserver.read_signed(self.sentinel)


class _Forked(multiprocessing.context.ForkServerProcess):
    @staticmethod
    def _Popen(process_obj: Any) -> Any:
        return _Popen(process_obj)


def _wait_forked(proc: Any, deadline: float | None) -> int | None:
    """The exit code of ``proc`` once it has exited, or None at the deadline."""
    while proc.exitcode is None:
        left = remaining(deadline)
        if left == 0.0:
            return None
        proc.join(POLL_S if left is None else min(POLL_S, left))
    return proc.exitcode


def _kill_forked(proc: Any) -> None:
    if proc.exitcode is None:  # not reaped yet: the pid is still the child's
        proc.kill()
    try:
        os.killpg(proc.pid, signal.SIGKILL)  # no such group unless the child got to setsid
    except (ProcessLookupError, PermissionError):
        pass
    proc.join()
    proc.close()


def _child(target: str, cwd: str, env: dict[str, str]) -> None:
    """The forked child: tied to the server's life, on its own, in ``cwd``; then ``target()``."""
    _die_with_parent()
    os.setsid()
    os.chdir(cwd)
    os.environ.clear()
    os.environ.update(env)
    tempfile.tempdir = None  # from TMPDIR again, now ``cwd``
    _redirect(cwd)
    module, function = target.split(":")
    getattr(importlib.import_module(module), function)()


def set_death_signal(sig: int) -> None:
    """On Linux, ``sig`` comes to this process when its parent dies (``PR_SET_PDEATHSIG``);
    elsewhere nothing."""
    if sys.platform.startswith("linux"):
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, sig)


def _die_with_parent() -> None:
    set_death_signal(signal.SIGKILL)
    if sys.platform.startswith("linux"):
        if _IMPORTED_IN != os.getpid() and os.getppid() != _IMPORTED_IN:
            os._exit(1)  # the server died before the prctl: no death signal will come
    # A write end of the pipe whose closing tells the server that afplan is gone: kept
    # open here, it would keep the server, and so this child, alive after afplan died.
    alive = getattr(forkserver._forkserver, "_forkserver_alive_fd", None)
    if alive is not None:
        try:
            os.close(alive)
        except OSError:
            pass


def _redirect(cwd: str) -> None:
    """stdin from /dev/null; stdout and stderr (the server's, so far) to ``cwd``'s log."""
    null = os.open(os.devnull, os.O_RDONLY)
    log = os.open(os.path.join(cwd, LOG), os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    os.dup2(null, 0)
    os.dup2(log, 1)
    os.dup2(log, 2)
    os.close(null)
    os.close(log)
