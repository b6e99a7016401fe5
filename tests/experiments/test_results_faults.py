"""The file system failing under a running ``afplan batch``: the results directory removed
(``rm -rf DIR``), made read-only, its disk full.  Each ends the batch with exit 2 and one
line naming the file and the cause, no traceback, no process left; what was recorded before
stays whole, and ``--resume`` completes the batch once the cause is gone.

The faults are real ones: a read-only directory is a chmod under a process without the
capabilities that let root write anyway (``setpriv``); a full disk is a small tmpfs mounted
in a mount namespace of the test's own (``unshare -m``), seen from here through
``/proc/<pid>/root``, filled by the test."""

from __future__ import annotations

import functools
import json
import os
import shutil
import signal
import subprocess
import tempfile
import sys
from pathlib import Path

import pytest
from batch_support import env, reference  # noqa: F401  (fixtures)
from batch_support import (FAULTS, ROOT, batch, batch_command, by_id, job_ids, records, wait_for,
                           write_experiment)
from leftovers import assert_nothing_left

SEEDS = (1, 2)
HELD = job_ids(SEEDS)[-1]  # held by its worker until the test has made the fault
CAPS = "-dac_override,-dac_read_search,-fowner"  # what lets root write into a directory it may not


def _held(env, tmp_path: Path) -> dict[str, str]:
    return {**env, FAULTS: json.dumps([{"id": HELD, "fault": "hold", "once": str(tmp_path / "held")}])}


def _start(env, command: list[str]) -> subprocess.Popen:
    return subprocess.Popen(command, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)


def _count(path: Path) -> int:
    try:
        return len(path.read_text().splitlines())
    except OSError:
        return 0


def _settled(out: Path) -> bool:
    """Every episode but the held one recorded in ``out``, its traces (if any) named."""
    if _count(out / "episodes.jsonl") != len(job_ids(SEEDS)) - 1:
        return False
    traces = out / "traces"
    return not traces.exists() or sorted(p.name for p in traces.iterdir()) == sorted(
        f"{i.replace('/', '__')}.jsonl" for i in job_ids(SEEDS) if i != HELD)


def _all_but_the_held_one(tmp_path: Path, out: Path) -> int:
    """The pid of the worker holding ``HELD``, once every other episode is recorded in ``out``."""
    marker = Path(f"{tmp_path / 'held'}.pid")
    wait_for(lambda: marker.exists() and _settled(out), 60, "every episode but the held one")
    return int(marker.read_text())


def _end(proc: subprocess.Popen) -> tuple[str, str]:
    try:
        return proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()


def _reported(proc: subprocess.Popen, stderr: str) -> str:
    """The batch's last line, once it is sure that it ended in exit 2 and said nothing else amiss."""
    assert proc.returncode == 2, stderr
    assert "Traceback" not in stderr and "internal error" not in stderr, stderr
    return stderr.splitlines()[-1]


def _untraced(rs: dict[str, dict]) -> dict[str, dict]:
    return {k: {**r, "traces": []} for k, r in rs.items()}


def test_results_directory_removed_mid_run(tmp_path, env, isolated):
    exp = write_experiment(tmp_path / "tiny.toml", SEEDS)
    out = tmp_path / "out"
    proc = _start(_held(env, tmp_path), batch_command(exp, "-o", out, "--workers", 2, "--traces"))
    try:
        worker = _all_but_the_held_one(tmp_path, out)
        shutil.rmtree(out)
        os.kill(worker, signal.SIGKILL)  # its episode is played again, and its record has nowhere to go
    finally:
        _, stderr = _end(proc)
    assert _reported(proc, stderr) == (
        f"{out / 'episodes.jsonl'}: cannot record episode {HELD}: the results directory was removed during "
        "the run, and the 3 episodes recorded in it with it; run the batch again")
    assert not out.exists(), "the removed directory was made again (its traces, its meta.json)"
    assert_nothing_left(*isolated, ours=False)


@functools.cache
def _read_only_prefix() -> list[str] | None:
    """What runs a command so that a directory of mode 0555 refuses it (None: nothing here)."""
    if os.geteuid() != 0:
        return []
    setpriv = shutil.which("setpriv")
    if setpriv is None:
        return None
    prefix = [setpriv, f"--inh-caps={CAPS}", f"--bounding-set={CAPS}"]
    probe = Path(tempfile.mkdtemp())
    try:
        probe.chmod(0o555)
        tried = subprocess.run([*prefix, sys.executable, "-c", f"open({str(probe / 'f')!r}, 'w')"],
                               capture_output=True)
        return prefix if tried.returncode != 0 and not (probe / "f").exists() else None
    finally:
        probe.chmod(0o755)
        shutil.rmtree(probe)


def test_results_directory_made_read_only_mid_run(tmp_path, env, isolated, reference):
    """The open episodes.jsonl takes the last record all the same; meta.json cannot take the
    run's end.  Writable again, --resume has nothing to play and ends the run."""
    prefix = _read_only_prefix()
    if prefix is None:
        pytest.skip("no way here to run the batch without root's right to write anywhere (setpriv)")
    exp = write_experiment(tmp_path / "tiny.toml", SEEDS)
    out = tmp_path / "out"
    proc = _start(_held(env, tmp_path), [*prefix, *batch_command(exp, "-o", out, "--workers", 2)])
    try:
        worker = _all_but_the_held_one(tmp_path, out)
        out.chmod(0o555)
        os.kill(worker, signal.SIGKILL)
    finally:
        _, stderr = _end(proc)
        out.chmod(0o755)
    assert _reported(proc, stderr) == (
        f"{out / 'meta.json'}: cannot record the end of the run: Permission denied; make '{out}' writable "
        "and run the same command again with --resume")
    before = records(out)
    assert by_id(before) == {k: reference[k] for k in job_ids(SEEDS)}
    assert not any(p.name.startswith(".") for p in out.iterdir()), "a temporary file left in DIR"
    assert_nothing_left(*isolated, ours=False)

    run = batch(env, exp, "-o", out, "--workers", 1, "--resume")
    assert run.returncode == 0, run.stderr
    assert "4 of 4 episodes recorded already; running the other 0" in run.stderr
    assert records(out) == before
    meta = json.loads((out / "meta.json").read_text())
    assert [r["end"] is not None for r in meta["runs"]] == [False, True] and meta["end"]
    assert_nothing_left(*isolated, ours=False)


@functools.cache
def _can_mount() -> bool:
    """Whether this process may mount a tmpfs in a mount namespace of its own."""
    if shutil.which("unshare") is None:
        return False
    probe = tempfile.mkdtemp()
    try:
        return subprocess.run(["unshare", "-m", "sh", "-c", f"mount -t tmpfs -o size=64k af-probe {probe}"],
                              capture_output=True).returncode == 0
    finally:
        os.rmdir(probe)


# In a mount namespace of its own: a small tmpfs on $1, the command, then what it left on the
# tmpfs copied to $2 (gone with the namespace otherwise).
ON_SMALL_DISK = 'd=$1 s=$2; shift 2; mount -t tmpfs -o size=4m af-test "$d" || exit 97; "$@"; rc=$?; ' \
                'cp -a "$d/." "$s"; exit $rc'


def _on_small_disk(disk: Path, saved: Path, command: list) -> list[str]:
    disk.mkdir()
    return ["unshare", "-m", "sh", "-c", ON_SMALL_DISK, "sh", str(disk), str(saved), *map(str, command)]


def _fill(path: Path) -> None:
    """Every free block of ``path``'s file system taken (a file written until ENOSPC)."""
    chunk = b"\0" * (1 << 16)
    with open(path, "wb", buffering=0) as f:
        try:
            while True:
                f.write(chunk)
        except OSError as e:
            assert e.strerror == "No space left on device", e
    # what fits of a chunk is written; a few bytes more fill the last block
    with open(path, "ab", buffering=0) as f:
        try:
            while True:
                f.write(b"\0")
        except OSError:
            pass


def test_disk_full_mid_run(tmp_path, env, isolated, reference):
    """The held episode's trace finds no space: exit 2; the copy of what the batch left
    (whole lines, no temporary trace) resumed where there is space gives every record."""
    if not _can_mount():
        pytest.skip("no tmpfs can be mounted here (unshare -m, mount)")
    exp = write_experiment(tmp_path / "tiny.toml", SEEDS)
    disk, saved = tmp_path / "disk", tmp_path / "saved"
    out = disk / "out"
    proc = _start(_held(env, tmp_path), _on_small_disk(disk, saved, batch_command(
        exp, "-o", out, "--workers", 2, "--traces")))
    try:
        seen = Path(f"/proc/{proc.pid}/root{disk}")  # the tmpfs, from outside its namespace
        worker = _all_but_the_held_one(tmp_path, seen / "out")
        _fill(seen / "filler")
        os.kill(worker, signal.SIGKILL)
    finally:
        _, stderr = _end(proc)
    trace = out / "traces" / f"{HELD.replace('/', '__')}.jsonl"
    assert _reported(proc, stderr) == (
        f"{trace}: cannot record episode {HELD}: No space left on device; free space on its disk and run "
        "the same command again with --resume")
    assert_nothing_left(*isolated, ours=False)

    (saved / "filler").unlink()  # the space freed: the results go on where they are now
    before = records(saved / "out")
    assert len(before) == 3 and HELD not in by_id(before)
    assert [p.name for p in (saved / "out" / "traces").iterdir() if p.name.startswith(".")] == []
    run = batch(env, exp, "-o", saved / "out", "--workers", 1, "--traces", "--resume")
    assert run.returncode == 0, run.stderr
    after = records(saved / "out")
    assert after[:3] == before
    assert _untraced(by_id(after)) == {k: reference[k] for k in job_ids(SEEDS)}
    assert all((saved / "out" / r["traces"][0]).is_file() for r in after)
    assert_nothing_left(*isolated, ours=False)


CUT = """
import json, sys
from pathlib import Path
from antifragile_pddl.errors import InputError
from antifragile_pddl.experiments.results_dir import open_results, read_records
disk = Path(sys.argv[1])
out = disk / "out"
with open_results(out, "name = 'cut'\\n", False) as results:
    results.append({"id": "first", "status": "ok"})
    with open(disk / "filler", "wb", buffering=0) as f:
        try:
            while True:
                f.write(b"\\0" * 4096)
        except OSError:
            pass
    try:
        results.append({"id": "big", "status": "ok", "padding": "x" * 100_000})
        error = None
    except InputError as e:
        error = str(e)
    recorded = read_records(out / "episodes.jsonl")
print(json.dumps({"error": error, "ids": [r["id"] for r in recorded.records], "torn": recorded.torn,
                  "text": (out / "episodes.jsonl").read_text(), "in_memory": sorted(results.records)}))
"""


def test_a_line_cut_by_a_full_disk_is_taken_back(tmp_path):
    """A record longer than the space left is written in part, then ENOSPC: the part is cut
    off again, so that episodes.jsonl holds whole lines only, and the record is not counted."""
    if not _can_mount():
        pytest.skip("no tmpfs can be mounted here (unshare -m, mount)")
    disk, saved = tmp_path / "disk", tmp_path / "saved"
    run = subprocess.run(_on_small_disk(disk, saved, [sys.executable, "-c", CUT, disk]), cwd=ROOT,
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    got = json.loads(run.stdout)
    assert got["error"] == (f"{disk / 'out' / 'episodes.jsonl'}: cannot record episode big: No space left on "
                            "device; free space on its disk and run the same command again with --resume")
    assert got["text"] == '{"id":"first","status":"ok"}\n' and got["ids"] == ["first"] and not got["torn"]
    assert got["in_memory"] == ["first"]
