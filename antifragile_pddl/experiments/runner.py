"""Running a batch's jobs: on local worker processes, or on a Dask distributed cluster.

Either way each record is handed to ``on_record`` as its episode finishes (in any order),
in the calling thread, so that the results file is written by one writer.

Local workers are fresh interpreters (``python -c ...worker()``), as multiprocessing's
"spawn" starts them, but without re-running the caller's ``__main__`` (a script that calls
the runner without an ``if __name__ == "__main__"`` guard would start a batch in every
worker): an episode's agent holds threads, and forking a process that holds threads is
unsafe.  Each worker plays one job at a time, sent to it over its end of a socket pair, so
the runner always knows which episode a worker that dies was playing (a process pool
would only say that the pool broke): that episode is tried once more on a fresh worker,
then recorded as failed with the reason.  A worker's planners make their directories below
one of its own (``processes.PLANNER_ROOT``): once it is found dead (a SIGKILL gives it no
time to stop them) the runner kills what still works there and removes it
(``processes.sweep``), and so for every worker at the batch's end.  A worker dies with the
batch (its parent death signal, SIGTERM, on which it unwinds and stops its planner
processes: ``children.py``).  A
worker keeps an ``EpisodeCaches`` between its episodes (the scenarios it read, the game
memos); on Dask a worker plugin holds it (``on_dask.py``).

On Ctrl-C (or SIGTERM) the runner stops handing out jobs, records what had finished,
terminates the workers (SIGTERM: each unwinds, stopping its planner processes and removing
their directories; SIGKILL after a grace period) and raises KeyboardInterrupt.

On Dask, each job is a task with a key of its own, ``("afplan-episode", job id, token of
this run)`` (Dask's keys are deterministic by default and would otherwise hand back an
earlier run's result; one task group, so that the scheduler queues them).  A worker lost
while playing a task is the scheduler's to handle: it runs the task again elsewhere, up to
``distributed.scheduler.allowed-failures`` times, then the task fails with KilledWorker,
which is recorded as the episode's failure.  The scheduler counts a death against every task
it had sent to that worker, queued ones too (``worker-saturation`` above 1.0 sends more
tasks than threads).  afplan's policy -- the episode a dead worker was playing is tried once
more -- is a scheduler with ``allowed-failures: 1`` and ``worker-saturation: 1.0`` (Dask's
defaults are 3 and 1.1); ``cluster_notes`` says so when the scheduler has other settings.
A result that a worker died holding before it was fetched is computed again.
The scheduler lost (killed, its machine gone), its client cancels every task of the batch at
once and tries to reconnect; the batch then ends with an InputError (exit 2) saying how many of
its episodes it recorded (each a whole line, kept for ``--resume``), the client closed without
the traceback its cut-short reconnecting would log.  Dask's workers stop without their scheduler.
"""

from __future__ import annotations

import collections
import contextlib
import dataclasses
import logging
import multiprocessing
import multiprocessing.connection
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import uuid
from concurrent.futures import CancelledError
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator

from ..errors import AfplanError, InputError
from ..planning import processes
from .children import become_child, exit_reason, reap, receive, spawn, wait_or_kill
from .episode import FAILED, EpisodeCaches, error_text, record_of, run_episode
from .spec import Job

RETRIES = 1  # a job whose worker died is tried once more, then recorded as failed
POLL_S = 0.25
TASK = "afplan-episode"

OnRecord = Callable[[dict], None]


@dataclass
class Tally:
    ok: int = 0
    failed: int = 0
    seconds: float = 0.0

    @property
    def done(self) -> int:
        return self.ok + self.failed

    @property
    def rate(self) -> float:
        return self.done / self.seconds if self.seconds > 0 else 0.0


def cores() -> int:
    """The cores this process may run on (its CPU affinity), the default number of workers."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def run_jobs(jobs: list[Job], out_dir: str | Path, on_record: OnRecord, workers: int | None = None,
             scheduler: Any = None, progress: Progress | None = None, traces: bool = False) -> Tally:
    """Play ``jobs``; hand each record to ``on_record`` as it finishes.

    ``scheduler``: a ``distributed.Client`` (or an address, ``tcp://HOST:PORT``) to run on
    a Dask cluster; else ``workers`` local processes (default: ``cores()``).  With
    ``traces``, each record carries its episode's traces back from wherever it was played
    (``episode.run_episode``): the workers need not see the results directory."""
    tally = Tally()
    start = time.perf_counter()

    def record(r: dict) -> None:
        on_record(r)
        if r["status"] == FAILED:
            tally.failed += 1
        else:
            tally.ok += 1
        if progress is not None:
            progress.update(r["status"] == FAILED)

    try:
        if not jobs:
            return tally
        with _stop_on_signals() as stop:
            if scheduler is not None:
                _run_dask(jobs, out_dir, scheduler, record, stop, progress, traces)
            else:
                _run_local(jobs, out_dir, workers or cores(), record, stop, progress, traces)
            if stop.is_set():
                raise KeyboardInterrupt
        return tally
    finally:
        tally.seconds = time.perf_counter() - start
        if progress is not None:
            progress.close()


# -- stopping on Ctrl-C ---------------------------------------------------------------

@contextlib.contextmanager
def _stop_on_signals() -> Iterator[threading.Event]:
    """An event set by the first SIGINT or SIGTERM (the loops then stop at their next poll,
    what finished recorded); a second one raises KeyboardInterrupt at once."""
    stop = threading.Event()

    def handler(signum, frame):
        if stop.is_set():
            raise KeyboardInterrupt
        stop.set()

    if threading.current_thread() is not threading.main_thread():
        yield stop  # signals reach the main thread only: KeyboardInterrupt there as usual
        return
    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for s, h in old.items():
            signal.signal(s, h)


# -- local worker processes -------------------------------------------------------------

@dataclass
class _Worker:
    process: subprocess.Popen
    conn: multiprocessing.connection.Connection
    planners: Path  # where its planners' directories are, swept once the worker is gone
    job: Job | None = None

    @property
    def name(self) -> str:
        return f"{socket.gethostname()}:{self.process.pid}"


def _run_local(jobs: list[Job], out_dir: str | Path, n: int, record: OnRecord, stop: threading.Event,
               progress: Progress | None, traces: bool) -> None:
    queue = collections.deque(jobs)
    deaths: collections.Counter[str] = collections.Counter()
    workers: list[_Worker] = []

    def give(i: int) -> None:
        """The next job to worker ``i`` if it is idle (a fresh worker if it died idle)."""
        w = workers[i]
        if w.job is not None or not queue:
            return
        if w.process.poll() is not None:  # died idle (killed from outside): replace it
            _bury(w)
            workers[i] = w = _start(str(out_dir))
        w.job = queue.popleft()
        try:
            w.conn.send((w.job, traces))
        except OSError:  # it died before it got the job: not the job's fault
            queue.appendleft(w.job)
            w.job = None

    try:
        for _ in range(min(n, len(jobs))):
            workers.append(_start(str(out_dir)))
        while not stop.is_set() and (queue or any(w.job for w in workers)):
            for i in range(len(workers)):
                give(i)
            busy = [w.conn for w in workers if w.job is not None]
            ready = multiprocessing.connection.wait(busy, POLL_S) if busy else []
            for i, w in enumerate(workers):
                if w.job is None or w.conn not in ready:
                    continue
                result = receive(w)
                if result is not None:
                    w.job = None
                    if not stop.is_set():
                        give(i)  # its next job first: it plays while the record is written (fsync)
                    record(result)
                    continue
                job, code = w.job, _bury(w)  # its end of the pipe closed: it died
                w.job = None
                deaths[job.id] += 1
                why = f"its worker process died ({exit_reason(code)})"
                if deaths[job.id] <= RETRIES:
                    queue.appendleft(job)
                    if progress is not None:
                        progress.note(f"{job.id}: {why}; trying it once more")
                else:
                    record(record_of(job, out_dir, FAILED, f"{why}, on each of {deaths[job.id]} tries",
                                     worker=w.name))
                if queue:
                    workers[i] = _start(str(out_dir))
            if progress is not None:
                progress.tick()
        for w in workers:  # what finished while stopping is recorded too
            if w.job is not None:
                result = receive(w)
                if result is not None:
                    w.job = None
                    record(result)
    finally:
        _stop_workers(workers)


def _start(out_dir: str) -> _Worker:
    """A worker: a fresh interpreter running ``worker()`` on its end of a pipe, its planners'
    directories below one of its own (``afplan-worker-*``, there while a planner runs)."""
    root = Path(tempfile.gettempdir()) / f"{processes.TEMP_PREFIX}worker-{uuid.uuid4().hex[:12]}"
    process, conn = spawn("from antifragile_pddl.experiments.runner import worker; worker()", out_dir,
                          environ={processes.PLANNER_ROOT: str(root)})
    return _Worker(process, conn, root)


def _bury(w: _Worker) -> int | None:
    """A dead worker's exit code, once what it left is swept: the planner processes still
    working in its directory (a SIGKILL gave it no time to stop them), and the directory."""
    code = reap(w)
    processes.sweep(w.planners)
    return code


def _stop_workers(workers: list[_Worker]) -> None:
    """Every worker gone, whatever state it is in: idle ones are told to stop, busy ones
    terminated (they unwind, stopping their planner processes), stragglers killed."""
    for w in workers:
        if w.process.poll() is not None:
            continue
        if w.job is None and not w.conn.closed:
            with contextlib.suppress(OSError):
                w.conn.send(None)
        else:
            with contextlib.suppress(OSError):
                w.process.terminate()
    wait_or_kill(workers)
    for w in workers:  # a worker's planners remove their directories; a killed worker's could not
        processes.sweep(w.planners)


def worker() -> None:
    """A worker process (``sys.argv``: its socket's fd, the results directory, the batch's
    pid): plays the jobs it is sent (with whether to send their traces back) until it is
    sent None or its batch goes away."""
    fd, out_dir, parent = int(sys.argv[1]), sys.argv[2], int(sys.argv[3])
    become_child(parent)
    conn = multiprocessing.connection.Connection(fd)
    caches = EpisodeCaches()  # what the worker keeps between its episodes
    try:
        while True:
            try:
                sent = conn.recv()
            except (EOFError, OSError):
                return
            if sent is None:
                return
            job, traces = sent
            conn.send(run_episode(job, out_dir, traces, caches))
    except (KeyboardInterrupt, SystemExit, BrokenPipeError):
        return


# -- a Dask cluster -----------------------------------------------------------------------

def connect(address: str, timeout: float = 10.0) -> Any:
    """A ``distributed.Client`` on the scheduler at ``address``; an InputError (exit 2) when
    Dask is not installed, none answers there, or its workers run another afplan."""
    try:
        from distributed import Client
    except ImportError:
        raise InputError("--scheduler needs Dask distributed: pip install 'antifragile-pddl[dask]'") from None
    _reachable(address, timeout)
    try:
        client = Client(address, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as e:
        raise InputError(f"--scheduler: no Dask scheduler answers at {address}: {e}") from None
    try:
        _check_workers(client)
    except BaseException:
        client.close()
        raise
    return client


def _reachable(address: str, timeout: float) -> None:
    """A TCP address nothing listens at is refused at once (Dask would retry until its timeout)."""
    from distributed.comm.addressing import get_address_host_port, parse_address

    try:
        scheme, _ = parse_address(address)
        if scheme != "tcp":
            return
        host, port = get_address_host_port(address)
    except (ValueError, TypeError) as e:
        raise InputError(f"--scheduler: not an address ({e}): give tcp://HOST:PORT") from None
    try:
        socket.create_connection((host, port), timeout=timeout).close()
    except OSError as e:
        raise InputError(f"--scheduler: no Dask scheduler answers at {address}: "
                         f"{e.strerror or type(e).__name__}") from None


def _check_workers(client) -> None:
    from .. import __version__

    def probe() -> str:
        try:
            import antifragile_pddl
        except ImportError as e:
            return f"none ({e})"
        return antifragile_pddl.__version__

    found = client.run(probe) if client.scheduler_info().get("workers") else {}
    other = {w: v for w, v in found.items() if v != __version__}
    if other:
        worker, version = sorted(other.items())[0]
        raise InputError(f"--scheduler: the Dask worker {worker} runs afplan {version}, this batch "
                         f"afplan {__version__}: start the workers from the same installation")


def cluster_notes(client) -> list[str]:
    """What the user should know about the cluster the batch runs on."""
    notes = []
    workers = client.scheduler_info().get("workers", {})
    if not workers:
        notes.append("the Dask cluster has no worker yet: the episodes wait for workers to join")
    if any(w.get("nthreads", 1) > 1 for w in workers.values()):
        notes.append("Dask workers with several threads play one episode at a time each: start them "
                     "with --nthreads 1 and --nworkers N for N episodes at once")
    try:
        allowed, saturation = client.run_on_scheduler(
            lambda dask_scheduler: (dask_scheduler.allowed_failures, dask_scheduler.WORKER_SATURATION))
    except Exception:
        allowed, saturation = RETRIES, 1.0  # nothing known to say
    if allowed != RETRIES or saturation > 1.0:
        notes.append(f"on this scheduler an episode whose worker dies is run up to {allowed} more times "
                     f"(allowed-failures={allowed}), and counted against each episode queued on that worker "
                     f"(worker-saturation={saturation}); for afplan's policy, one retry of the episode the "
                     f"worker was playing, start the scheduler with "
                     f"DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES={RETRIES} "
                     "DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION=1.0")
    return notes


def _absolute(job: Job, cwd: Path) -> Job:
    """The job with its files named from the root: a Dask worker runs in a directory of its own."""
    source = job.source
    files = {"domain": source.domain, "file": source.file, "problem": source.problem}
    fixed = {k: (v if v is None or Path(v).is_absolute() else cwd / v) for k, v in files.items()}
    return dataclasses.replace(job, source=dataclasses.replace(source, **fixed))


def _run_dask(jobs: list[Job], out_dir: str | Path, scheduler: Any, record: OnRecord,
              stop: threading.Event, progress: Progress | None, traces: bool) -> None:
    """The jobs as tasks on the cluster, each record handed on as its task finishes; the
    scheduler lost (its client cancels every future at once, ``_Lost``): an InputError."""
    client = connect(scheduler) if isinstance(scheduler, str) else scheduler
    owned = isinstance(scheduler, str)
    address = scheduler if owned else getattr(client.scheduler, "address", "?")
    recorded = 0

    def counted(r: dict) -> None:
        nonlocal recorded
        record(r)
        recorded += 1

    futures: list = []
    try:
        try:
            futures, by_key = _submit(client, jobs, out_dir, traces)
            _collect(client, futures, by_key, str(Path(out_dir).absolute()), counted, stop, progress)
        except (OSError, CancelledError, TimeoutError):  # a call to the scheduler cut short
            if client.status == "running":
                raise
            raise _Lost from None
    except _Lost:
        _close_quietly(client)
        raise InputError(f"--scheduler: the Dask scheduler at {address} stopped answering ({recorded} of "
                         f"this run's {len(jobs)} episodes recorded in {out_dir}); start it and its "
                         "workers again and run the same command with --resume") from None
    finally:
        unfinished = [f for f in futures if f.status == "pending"]
        if unfinished and client.status == "running":
            with contextlib.suppress(Exception):
                client.cancel(unfinished, force=True)
        if owned:
            client.close()


class _Lost(Exception):
    """The client lost its scheduler, and with it every task of the batch."""


def _submit(client, jobs: list[Job], out_dir: str | Path, traces: bool) -> tuple[list, dict[tuple, Job]]:
    from .on_dask import CachesPlugin, play

    cwd = Path.cwd()
    out = str(Path(out_dir).absolute())
    token = uuid.uuid4().hex[:12]
    by_key: dict[tuple, Job] = {}
    futures = []
    client.register_plugin(CachesPlugin())  # each worker's caches, kept between its episodes
    for i, job in enumerate(jobs):
        key = (TASK, job.id, token)  # one task group ("afplan-episode"), a key per job and run
        by_key[key] = job
        futures.append(client.submit(play, _absolute(job, cwd), out, traces, key=key, pure=False,
                                     retries=0, priority=-i))
    return futures, by_key


def _collect(client, futures: list, by_key: dict[tuple, Job], out: str, record: OnRecord,
             stop: threading.Event, progress: Progress | None) -> None:
    from distributed import as_completed

    pending = as_completed(futures, loop=client.loop)
    while not stop.is_set() and not pending.is_empty():
        if client.status != "running":  # reconnecting (its futures cancelled) or closed
            raise _Lost
        for future in pending.next_batch(block=False):
            if future.status in ("lost", "pending"):  # finished, then its worker died with the result:
                pending.add(future)  # the scheduler runs it again
                continue
            if future.status == "cancelled" and _cancelled_because(future) == "scheduler-connection-lost":
                raise _Lost
            record(_dask_record(future, by_key[future.key], out))
            future.release()
        if progress is not None:
            progress.tick()
        if not pending.has_ready():
            time.sleep(POLL_S / 5)


def _cancelled_because(future) -> str:
    """Why Dask cancelled ``future`` (``FutureCancelledError.reason``)."""
    try:
        future.result(timeout=POLL_S)
    except CancelledError as e:
        return getattr(e, "reason", "unknown")
    except Exception:
        pass
    return "unknown"


def _close_quietly(client) -> None:
    """Close a client that lost its scheduler: its reconnecting, cut short, would log a traceback."""
    log = logging.getLogger("distributed.client")
    level = log.level
    log.setLevel(logging.CRITICAL + 1)
    try:
        with contextlib.suppress(Exception):
            client.close(timeout=POLL_S * 20)
    finally:
        log.setLevel(level)


def _dask_record(future, job: Job, out_dir: str) -> dict:
    status = future.status
    if status == "finished":
        result = future.result()
        from .variants import is_variant

        named = job.source.file or job.source.problem
        if named is not None and not is_variant(job) and result.get("scenario") is not None:
            result["scenario"] = str(named)  # as the experiment names it, not from the root
        return result
    if status == "error":
        e = future.exception()
        if type(e).__name__ == "KilledWorker":
            tries = getattr(e, "allowed_failures", RETRIES) + 1
            last = getattr(getattr(e, "last_worker", None), "address", "?")
            why = f"its Dask worker died on each of {tries} tries (KilledWorker; the last one was {last})"
        else:
            why = error_text(e)
        return record_of(job, out_dir, FAILED, why)
    raise AfplanError(f"the Dask scheduler dropped the episode {job.id} ({status}): "
                      "run the batch again with --resume")


# -- progress ------------------------------------------------------------------------------

class Progress:
    """A bar (done, failures, rate, ETA) on a terminal; else a line a minute (and at the end)."""

    def __init__(self, total: int, stream=None, every_s: float = 60.0, tty: bool | None = None):
        self.stream = stream if stream is not None else sys.stderr
        self.total, self.done, self.failed = total, 0, 0
        self.every_s = every_s
        self.start = self.last = time.monotonic()
        tty = self.stream.isatty() if tty is None else tty
        self.bar = None
        if tty:
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="episode", file=self.stream, dynamic_ncols=True,
                            smoothing=0.1, desc="afplan batch")
            self.bar.set_postfix_str("0 failed", refresh=False)

    def update(self, failed: bool) -> None:
        self.done += 1
        self.failed += failed
        if self.bar is not None:
            self.bar.set_postfix_str(f"{self.failed} failed", refresh=False)
            self.bar.update(1)
        else:
            self.tick()

    def tick(self) -> None:
        if self.bar is None and time.monotonic() - self.last >= self.every_s:
            self._line()

    def note(self, message: str) -> None:
        if self.bar is not None:
            self.bar.write(f"afplan: {message}", file=self.stream)
        else:
            print(f"afplan: {message}", file=self.stream, flush=True)

    def _line(self) -> None:
        self.last = time.monotonic()
        seconds = self.last - self.start
        rate = self.done / seconds if seconds > 0 else 0.0
        left = self.total - self.done
        eta = f", ETA {_clock(left / rate)}" if rate > 0 and left else ""
        print(f"afplan: {self.done}/{self.total} episodes, {self.failed} failed, {rate:.2f} episodes/s{eta}",
              file=self.stream, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _clock(seconds: float) -> str:
    s = int(round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"
