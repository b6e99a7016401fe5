"""``afplan batch --scheduler`` on real Dask clusters on this machine: a ``LocalCluster``, and
``dask scheduler`` + ``dask worker`` started as commands.  The same records as local workers;
a lost worker's episode run once more, then recorded as failed; nothing left behind."""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import subprocess
import sys
from pathlib import Path

import pytest
from batch_support import env, reference  # noqa: F401  (fixtures)
from batch_support import (CASE_STUDY, FAULTS, ROOT, batch, by_id, job_ids, records, start_batch, wait_for,
                           write_experiment)
from leftovers import assert_nothing_left

distributed = pytest.importorskip("distributed")
import dask  # noqa: E402

SEEDS = (1, 2, 3)
RATE = re.compile(r"afplan batch: (\d+) ok, (\d+) failed in ([\d.]+) s \(([\d.]+) episodes/s\)")
DASK = Path(sys.executable).parent / "dask"


@pytest.fixture
def cluster_env(env, monkeypatch):
    """This process's environment as the batch's: LocalCluster's workers inherit it."""
    for k in ("TMPDIR", "PYTHONPATH"):
        monkeypatch.setenv(k, env[k])
    return env


def test_local_cluster_same_records_and_a_lost_worker_retried_once(tmp_path, cluster_env, isolated, reference,
                                                                   monkeypatch):
    held, doomed = job_ids(SEEDS, family="faulty")[1], job_ids(SEEDS, family="faulty")[4]
    marker = tmp_path / "held"
    monkeypatch.setenv(FAULTS, json.dumps([{"id": held, "fault": "hold", "once": str(marker)},
                                           {"id": doomed, "fault": "die", "once": None}]))
    with dask.config.set({"distributed.scheduler.allowed-failures": 1, "distributed.scheduler.worker-saturation": 1.0,
                          "temporary-directory": str(tmp_path / "dask")}):
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                           dashboard_address=None, local_directory=str(tmp_path / "dask"),
                                           host="127.0.0.1")
    try:
        exp = write_experiment(tmp_path / "tiny.toml", SEEDS)
        out = tmp_path / "out"
        run = batch(cluster_env, exp, "-o", out, "--scheduler", cluster.scheduler_address)
        assert run.returncode == 0, run.stderr
        summary = RATE.search(run.stdout)
        print(f"\nLocalCluster, 2 workers: {summary.group(4)} episodes/s over {summary.group(3)} s")
        got = by_id(records(out))
        assert sorted(got) == sorted(job_ids(SEEDS)) and got == {k: reference[k] for k in got}
        assert json.loads((out / "meta.json").read_text())["runs"][-1]["scheduler"] == cluster.scheduler_address

        faulty = write_experiment(tmp_path / "faulty.toml", SEEDS, families=(("faulty", CASE_STUDY),))
        out = tmp_path / "faulty"
        proc = start_batch(cluster_env, faulty, "-o", out, "--scheduler", cluster.scheduler_address)
        pid = int(wait_for(lambda: Path(f"{marker}.pid").exists() and Path(f"{marker}.pid").read_text(), 60,
                           "the held episode to start"))
        os.kill(pid, signal.SIGKILL)  # a Dask worker lost while it plays an episode
        stdout, stderr = proc.communicate(timeout=120)
        assert proc.returncode == 1, stderr
        assert RATE.search(stdout).group(1, 2) == ("5", "1")
        got = by_id(records(out))
        failed = got.pop(doomed)
        assert failed["status"] == "failed"
        assert failed["error"].startswith("its Dask worker died on each of 2 tries (KilledWorker")
        same = {k.replace("faulty/", "case-study/"): {**v, "id": v["id"].replace("faulty/", "case-study/"),
                                                      "family": "case-study"} for k, v in got.items()}
        assert same == {k: reference[k] for k in same}  # the held one too, played again
        assert len(got) == 5
    finally:
        cluster.close()
    assert_nothing_left(*isolated)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(proc: subprocess.Popen) -> None:
    """A dask command and whatever it started (its own process group): SIGTERM, then SIGKILL."""
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(20)
        except subprocess.TimeoutExpired:
            pass
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait()


def test_dask_scheduler_and_worker_commands(tmp_path, env, isolated, reference):
    """The cluster the README shows, started from another directory: the experiment and its
    scenario named relative to the batch's directory, the workers still find them."""
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    denv = {**env, "DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "1",
            "DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION": "1.0", "DASK_TEMPORARY_DIRECTORY": str(tmp_path / "dask")}
    logs = tmp_path / "logs"
    logs.mkdir()
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    started = []
    try:
        with open(logs / "scheduler.log", "w") as log:
            started.append(subprocess.Popen([DASK, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                             "--no-dashboard"], cwd=elsewhere, env=denv, stdout=log,
                                            stderr=subprocess.STDOUT, start_new_session=True))
        with open(logs / "worker.log", "w") as log:
            started.append(subprocess.Popen([DASK, "worker", address, "--nworkers", "2", "--nthreads", "1",
                                             "--no-dashboard", "--local-directory", str(tmp_path / "dask")],
                                            cwd=elsewhere, env=denv, stdout=log, stderr=subprocess.STDOUT,
                                            start_new_session=True))
        with distributed.Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=60)
        exp = tmp_path / "tiny.toml"
        write_experiment(exp, SEEDS)
        exp.write_text(exp.read_text().replace(f'"{CASE_STUDY}"', f'"{os.path.relpath(CASE_STUDY, tmp_path)}"'))
        run = batch(env, os.path.relpath(exp, ROOT), "-o", os.path.relpath(tmp_path / "out", ROOT),
                    "--scheduler", address)
        assert run.returncode == 0, run.stderr + (logs / "worker.log").read_text()
        assert "allowed-failures" not in run.stderr and "--nthreads 1" not in run.stderr  # nothing to say
        summary = RATE.search(run.stdout)
        print(f"\ndask scheduler + dask worker --nworkers 2: {summary.group(4)} episodes/s over {summary.group(3)} s")
        got = by_id(records(tmp_path / "out"))
        assert got == {k: reference[k] for k in job_ids(SEEDS)}  # the experiment reader names files from /
        assert len({r["worker"] for r in records(tmp_path / "out")}) == 2
    finally:
        for proc in reversed(started):
            _stop(proc)
    assert_nothing_left(*isolated, ours=False)


def test_no_scheduler_there_is_bad_usage(tmp_path, env):
    exp = write_experiment(tmp_path / "tiny.toml", SEEDS)
    run = batch(env, exp, "-o", tmp_path / "out", "--scheduler", f"tcp://127.0.0.1:{_free_port()}")
    assert run.returncode == 2 and "no Dask scheduler answers" in run.stderr
    assert not (tmp_path / "out").exists()
