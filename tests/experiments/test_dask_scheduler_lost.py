"""``afplan batch --scheduler`` when the Dask scheduler is SIGKILLed mid-batch: the batch ends
at once with exit 2 and a one-line message (no traceback), the records it wrote stay whole,
nothing of the batch is left running, and ``--resume`` on a scheduler (and workers: Dask's
stop without it) started again at the same address completes the batch to the records of one
that was never interrupted."""

from __future__ import annotations

import contextlib
import json
import os
import re
import signal
import socket
import subprocess
import time
from pathlib import Path

import pytest
from batch_support import env, reference  # noqa: F401  (fixtures)
from batch_support import FAULTS, batch, by_id, job_ids, records, start_batch, wait_for, write_experiment
from leftovers import assert_nothing_left

distributed = pytest.importorskip("distributed")
from test_dask import DASK, _free_port, _stop  # noqa: E402

SEEDS = (1,)
LOST = re.compile(r"--scheduler: the Dask scheduler at (\S+) stopped answering \((\d+) of this run's (\d+) "
                  r"episodes recorded in (\S+)\); start it and its workers again and run the same command "
                  r"with --resume")


def _scheduler(port: int, denv: dict, log: Path) -> subprocess.Popen:
    """``dask scheduler`` on ``port``, once it listens (the batch refuses an address nothing listens at)."""
    with open(log, "a") as out:
        proc = subprocess.Popen([DASK, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                                env=denv, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)

    def listens() -> bool:
        assert proc.poll() is None, log.read_text()
        with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), timeout=1):
            return True
        return False

    wait_for(listens, 60, "the Dask scheduler to listen", every=0.1)
    return proc


def _workers(address: str, denv: dict, tmp_path: Path) -> subprocess.Popen:
    """``dask worker`` with 2 one-thread workers; the batch need not wait for them (its tasks wait)."""
    with open(tmp_path / "workers.log", "a") as out:
        return subprocess.Popen([DASK, "worker", address, "--nworkers", "2", "--nthreads", "1", "--no-dashboard",
                                 "--local-directory", str(tmp_path / "dask")],
                                env=denv, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)


def _group_gone(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return True
    return False


def test_scheduler_killed_mid_batch_is_exit_2_and_resume_completes(tmp_path, env, isolated, reference):
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    marker = tmp_path / "held"  # the second episode holds its worker until the test stops it, once
    held = job_ids(SEEDS)[1]
    benv = {**env, FAULTS: json.dumps([{"id": held, "fault": "hold", "once": str(marker)}])}
    denv = {**benv, "DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "1",
            "DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION": "1.0", "DASK_TEMPORARY_DIRECTORY": str(tmp_path / "dask")}
    exp = write_experiment(tmp_path / "tiny.toml", SEEDS)
    out = tmp_path / "out"
    jsonl = out / "episodes.jsonl"
    started = []
    try:
        started.append(_scheduler(port, denv, tmp_path / "scheduler.log"))
        started.append(_workers(address, denv, tmp_path))
        proc = start_batch(benv, exp, "-o", out, "--scheduler", address)
        wait_for(lambda: Path(f"{marker}.pid").exists() and jsonl.exists() and jsonl.read_text().count("\n") >= 1,
                 60, "an episode recorded while another is held")
        os.killpg(started[0].pid, signal.SIGKILL)
        started[0].wait()
        gone = time.monotonic()
        _, stderr = proc.communicate(timeout=60)
        took = time.monotonic() - gone
        print(f"\nthe batch ended {took:.1f} s after its scheduler was killed: exit {proc.returncode}\n{stderr}")
        assert proc.returncode == 2, stderr
        assert took < 30
        assert "Traceback" not in stderr and "distributed." not in stderr
        lost = LOST.search(stderr.splitlines()[-1])
        assert lost and lost.group(1) == address and lost.group(3) == str(len(job_ids(SEEDS))), stderr
        kept = by_id(records(out))  # whole lines, each episode once
        assert int(lost.group(2)) == len(kept) and held not in kept
        assert kept == {k: reference[k] for k in kept}
        assert wait_for(lambda: _group_gone(proc.pid), 5, "the batch's processes to end")

        _stop(started.pop())  # the held worker too (without a scheduler, Dask's workers stop anyway)
        started[0] = _scheduler(port, denv, tmp_path / "scheduler.log")  # started again at the same address
        started.append(_workers(address, denv, tmp_path))
        run = batch(benv, exp, "-o", out, "--scheduler", address, "--resume")
        assert run.returncode == 0, run.stderr
        assert f"{len(kept)} of {len(job_ids(SEEDS))} episodes recorded already" in run.stderr
        assert by_id(records(out)) == {k: reference[k] for k in job_ids(SEEDS)}
    finally:
        for p in reversed(started):
            _stop(p)
    assert_nothing_left(*isolated, ours=False)
