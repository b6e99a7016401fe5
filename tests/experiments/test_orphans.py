"""No orphan, ever: a batch worker SIGKILLed in the middle of a planner call leaves no planner
process and no temporary directory once the batch is done (the runner sweeps what its dead
worker left), and the episode it was playing is played again and recorded."""

from __future__ import annotations

import os
import signal
from pathlib import Path

from batch_support import env  # noqa: F401  (fixture)
from batch_support import records, start_batch, wait_for, write_experiment
from leftovers import assert_nothing_left, cmdline, marked, parent_of


def _state(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return ""


def _translator(pid: int) -> bool:
    """Fast Downward's translator itself, under its driver: no death signal reaches it."""
    return b"fast_downward.translate" in cmdline(pid) or b"translate.py" in cmdline(pid)


def _stop_a_translator(mark: str) -> int | None:
    """A running translator of the batch's, stopped (SIGSTOP) so that it outlives its worker
    however quick the call would have been; None if none could be caught running."""
    for pid in marked(mark):
        if not _translator(pid):
            continue
        try:
            os.kill(pid, signal.SIGSTOP)
        except ProcessLookupError:
            continue
        if wait_for(lambda: _state(pid) in ("T", "Z", ""), 5, "the translator to stop") and _state(pid) == "T":
            return pid
    return None


def _worker_above(pid: int, batch: int) -> int:
    """The batch's worker process that ``pid`` runs under."""
    while parent_of(pid) not in (batch, None, 1):
        pid = parent_of(pid)
    assert parent_of(pid) == batch, "the translator runs under no worker of the batch"
    return pid


def test_a_worker_sigkilled_mid_planner_call_leaves_no_process_and_no_directory(tmp_path, env, isolated):
    exp = write_experiment(tmp_path / "one.toml", (1,), designs=("plan-once",))
    out = tmp_path / "out"
    proc = start_batch(env, exp, "-o", out, "--workers", 1)
    translator = None
    try:
        translator = wait_for(lambda: _stop_a_translator(isolated[0]), 60, "a worker's translator to run")
        worker = _worker_above(translator, proc.pid)
        os.kill(worker, signal.SIGKILL)  # the stopped translator would stay, orphaned, for ever
        stdout, stderr = proc.communicate(timeout=60)
        assert proc.returncode == 0, stderr
        assert "its worker process died (killed by SIGKILL); trying it once more" in stderr
        [played] = records(out)
        assert played["status"] == "ok" and played["id"] == "case-study/0/plan-once/1"
        assert_nothing_left(*isolated, ours=False)
    finally:  # a failure leaves nothing running either
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
        if translator is not None and _state(translator) == "T":
            os.kill(translator, signal.SIGKILL)
